"""teevtol_train.probe_wind flies the ONNX policy with the observed wind rescaled, and nothing else changed."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
teevtol = pytest.importorskip("teevtol")

from teevtol_train import probe_wind, testing  # noqa: E402


def torch_outcomes(world, agent, factor: float) -> list[tuple[str, str, str, int]]:
    cases = [(0, tuple(p["origin"]), tuple(p["dest"])) for p in world.eval_pairs]
    ev = teevtol.UrbanWindVectorEnv.evaluation(world, cases, strategy="energy")
    obs, _ = ev.reset()
    steps = np.zeros(len(cases), int)
    with torch.no_grad():
        while not ev.all_finished:
            steps += ~np.asarray(ev.finished, bool)
            x = np.asarray(obs, np.float32).copy()
            x[:, teevtol.OBS_SLICES["wind"]] *= factor
            obs, *_ = ev.step(agent.logits(torch.as_tensor(x)).argmax(1).numpy())
    return [("D000-S08", p["name"], path["cause"], int(n))
            for p, path, n in zip(world.eval_pairs, ev.paths(), steps)]


def test_probe_flies_what_pytorch_flies_on_the_same_rescaled_observations(tmp_path, capsys, inputs, world):
    import onnxruntime as ort

    wind, od = inputs
    agent, onnx = testing.decisive_policy(world, 1, tmp_path / "energy.onnx")
    sess = ort.InferenceSession(str(onnx))
    flown = {f: probe_wind.outcomes(sess, world, ["D000-S08"], [f]) for f in (1.0, 0.5, 0.0)}
    for f, got in flown.items():
        assert got == torch_outcomes(world, agent, f), f
    # The rescaling reaches the policy: this agent flies differently without the wind.
    assert flown[1.0] != flown[0.0]

    probe_wind.main([str(onnx), "--winds", str(wind), "--od", str(od), "--factors", "1", "0", "--cap-ms", "4"])
    lines = capsys.readouterr().out.strip().splitlines()
    assert [ln.split(":")[0] for ln in lines] == ["x1", "x0", "cap 4 m/s"]
    half = flown[0.5]  # cap 4 m/s on an 8 m/s field halves the observed wind
    ok = sum(o[2] == "success" for o in half)
    assert lines[2] == f"cap 4 m/s: {ok}/{len(half)} successes; failed: {[o[:3] for o in half if o[2] != 'success']}"


def test_a_field_without_a_speed_in_its_name_is_refused(tmp_path):
    with pytest.raises(SystemExit, match="calm.h5: expected a field name like D180-S16"):
        probe_wind.main(["p.onnx", "--winds", str(tmp_path / "calm.h5")])
