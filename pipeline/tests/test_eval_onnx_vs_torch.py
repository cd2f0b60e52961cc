"""`teevtol eval` (ONNX through ort in Rust) flies exactly the greedy paths that the
PyTorch policy flies through the bindings' evaluation env, on the same cases."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
teevtol = pytest.importorskip("teevtol")

from teevtol_train import testing  # noqa: E402


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_greedy_onnx_rollout_equals_pytorch_rollout(tmp_path, inputs, world, seed):
    wind, od = inputs
    agent, onnx_path = testing.decisive_policy(world, seed, tmp_path / "energy.onnx")

    cases = [(0, tuple(p["origin"]), tuple(p["dest"])) for p in world.eval_pairs]
    ev = teevtol.UrbanWindVectorEnv.evaluation(world, cases, strategy="energy")
    obs, _ = ev.reset()
    with torch.no_grad():
        while not ev.all_finished:
            obs, *_ = ev.step(agent.logits(torch.as_tensor(obs)).argmax(1).numpy())
    torch_paths = ev.paths()

    out = tmp_path / "eval"
    testing.teevtol_cli("eval", "--policy", str(onnx_path), "--wind", str(wind), "--od", str(od), "--mask", "off",
                        "--out", str(out), "--greedy", "--no-baselines")
    rows = json.loads((out / "eval.json").read_text())["rows"]
    assert [r["od"] for r in rows] == [p["name"] for p in world.eval_pairs]
    for r, p in zip(rows, torch_paths):
        assert r["cells"] == np.asarray(p["cells"]).tolist(), r["od"]
        assert r["cause"] == p["cause"]
        assert r["energy_kj"] == pytest.approx(p["total_energy_j"] / 1e3, rel=1e-12)
    assert max(len(p["cells"]) for p in torch_paths) > 2
