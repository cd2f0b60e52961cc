"""Stable-Baselines3 PPO trains on the Gymnasium env unchanged, is exported with
SB3's documented ONNX recipe, and `teevtol eval` runs the export."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
import torch as th

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
teevtol = pytest.importorskip("teevtol")
sb3 = pytest.importorskip("stable_baselines3")

from teevtol_train import testing  # noqa: E402


class OnnxableSB3Policy(th.nn.Module):
    """SB3's export recipe (docs/guide/export.rst, PyTorch 2 + opset 14+)."""

    def __init__(self, policy):
        super().__init__()
        self.policy = policy

    def forward(self, observation):
        return self.policy(observation, deterministic=True)


def test_sb3_ppo_export_runs_through_teevtol_eval(tmp_path, inputs, world):
    wind, od = inputs
    env = teevtol.UrbanWindEnv(world, strategy="energy")
    model = sb3.PPO("MlpPolicy", env, n_steps=128, batch_size=64, n_epochs=2, seed=0, device="cpu", verbose=0)
    model.learn(total_timesteps=256)

    onnx_path = tmp_path / "sb3.onnx"
    dummy = th.randn(1, *model.observation_space.shape)
    # SB3's recipe on torch 2.15's default (dynamo) exporter: torch.distributions'
    # argument checks have no ONNX form (aten._is_all_true), so switch them off
    # for the export (DEPENDENCY_NOTES.md); the graph itself is unchanged.
    validate = th.distributions.Distribution._validate_args
    th.distributions.Distribution.set_default_validate_args(False)
    try:
        th.onnx.export(OnnxableSB3Policy(model.policy), dummy, str(onnx_path), opset_version=18,
                       input_names=["input"], dynamo=True)
    finally:
        th.distributions.Distribution.set_default_validate_args(validate)

    out = tmp_path / "eval"
    res = testing.teevtol_cli("eval", "--policy", str(onnx_path), "--wind", str(wind), "--od", str(od), "--mask", "off",
                              "--out", str(out))
    assert "SB3-style actions" in res.stderr, res.stderr
    run = json.loads((out / "eval.json").read_text())
    assert len(run["rows"]) == 3
    assert run["forms"]["sb3"].startswith("SB3-style actions")
    # Same greedy actions as SB3's own predict on the first observation of each case.
    cases = [(0, tuple(p["origin"]), tuple(p["dest"])) for p in world.eval_pairs]
    ev = teevtol.UrbanWindVectorEnv.evaluation(world, cases, strategy="energy")
    obs, _ = ev.reset()
    while not ev.all_finished:
        actions, _ = model.predict(obs, deterministic=True)
        obs, *_ = ev.step(np.asarray(actions))
    for r, p in zip(run["rows"], ev.paths()):
        assert r["cells"] == np.asarray(p["cells"]).tolist(), r["od"]
