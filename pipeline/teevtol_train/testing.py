"""Small real inputs for the trainer's tests: a wind asset written by the Rust
writer (``examples/wind_sample_asset.rs``) and an OD set on its grid.

The OD set follows ``teevtol-od/1`` (the city stage's schema) so that the
same files go through ``teevtol.World.from_assets`` and ``teevtol eval``.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))

# The sample asset's grid (examples/wind_sample_asset.rs): 12 x 9 x 5 cells of
# 10 m from (100, -40, 0), a 2 x 2 x 2 block at x 5..7, y 4..6, z 0..2.
SAMPLE_GRID = {"origin": [100.0, -40.0, 0.0], "spacing": [10.0, 10.0, 10.0], "shape": [12, 9, 5]}


def write_sample_asset(path: Path) -> Path:
    subprocess.run(
        ["cargo", "run", "--release", "-q", "--example", "wind_sample_asset", "--", str(path)],
        cwd=ROOT, check=True,
    )
    return path


def _pair(o, d):
    dist = sum(((a - b) * 10.0) ** 2 for a, b in zip(o, d)) ** 0.5
    return {"origin": list(o), "dest": list(d), "distance_m": dist, "origin_area": 0, "dest_area": 0}


def areas(nx: int, ny: int) -> list[dict]:
    """The 6 x 3 areas of the OD schema (6 slabs along the longer axis, as the city stage numbers them)."""
    ax, ay = (6, 3) if nx >= ny else (3, 6)
    return [{"id": b * ax + a, "i_range": [a * nx // ax, (a + 1) * nx // ax], "j_range": [b * ny // ay, (b + 1) * ny // ay]}
            for b in range(ay) for a in range(ax)]


def write_sample_od(path: Path) -> Path:
    """Pools and three evaluation pairs around the block, all in free cells."""
    near = [_pair((1, 1, 1), (3, 2, 1)), _pair((8, 6, 2), (10, 7, 2)), _pair((2, 7, 1), (4, 7, 2))]
    mid = [_pair((1, 1, 1), (6, 2, 2)), _pair((3, 7, 1), (9, 6, 2)), _pair((10, 1, 1), (5, 2, 3))]
    far = [_pair((1, 1, 1), (10, 7, 1)), _pair((1, 7, 2), (10, 1, 1)), _pair((0, 4, 1), (11, 5, 1))]
    evals = [
        {"name": "OD1", "class": "near", **_pair((2, 5, 1), (4, 6, 1))},
        {"name": "OD2", "class": "mid", **_pair((3, 3, 1), (8, 5, 1))},
        {"name": "OD3", "class": "far", **_pair((1, 4, 1), (10, 5, 1))},
    ]
    od = {
        "schema": "teevtol-od/1", "city": "sample", "grid": SAMPLE_GRID, "seed": 0,
        "bounds_m": {"near": [0.0, 40.0], "mid": [40.0, 80.0], "far": [80.0, 1000.0]},
        "altitude_m": [0.0, 50.0], "areas": areas(12, 9),
        "pools": {"near": near, "mid": mid, "far": far}, "eval": evals,
    }
    path.write_text(json.dumps(od, indent=1))
    return path


def teevtol_cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs the `teevtol` binary (built by `cargo run` if needed)."""
    return subprocess.run(
        ["cargo", "run", "--release", "-q", "--bin", "teevtol", "--", *args],
        cwd=ROOT, check=check, capture_output=True, text=True,
    )


def decisive_policy(world, seed: int, onnx_path: Path):
    """A randomly initialised energy agent with decisive logits, and its ONNX export.

    Random-init logits are near-uniform; the last layer is scaled so that the
    argmax is decisive and greedy paths are long enough to mean something.
    Observation statistics come from one reset of 16 envs.
    """
    import teevtol
    import torch

    from .agent import Agent, RunningMeanStd
    from .export import export_agent

    torch.manual_seed(seed)
    agent = Agent(teevtol.OBS_DIM, teevtol.N_ACTIONS, 32, layer_norm=True, batch_norm=True, dropout=0.02)
    rms = RunningMeanStd((teevtol.OBS_DIM,))
    venv = teevtol.UrbanWindVectorEnv(world, num_envs=16, strategy="energy", seed=seed)
    obs, _ = venv.reset(seed=seed)
    rms.update(obs)
    agent.obs_norm.set_stats(rms)
    with torch.no_grad():
        agent.actor[-1].weight.mul_(300.0)
    agent.eval()
    return agent, export_agent(agent, onnx_path, {"teevtol.strategy": "energy"})


def random_observations(world, n_steps: int, num_envs: int = 32):
    """Observations (float32 [(n_steps + 1) * num_envs, OBS_DIM]) that random actions visit in the
    Rust vector env, seeded: real inputs for the policy tests."""
    import numpy as np
    import teevtol

    venv = teevtol.UrbanWindVectorEnv(world, num_envs=num_envs, strategy="all", seed=0)
    obs, _ = venv.reset(seed=0)
    rng = np.random.default_rng(0)
    seen = [obs.copy()]  # the env reuses its arrays: keep copies
    for _ in range(n_steps):
        obs, *_ = venv.step(rng.integers(0, teevtol.N_ACTIONS, num_envs))
        seen.append(obs.copy())
    return np.concatenate(seen).astype(np.float32)


def trained_like(agent, obs, passes: int = 3):
    """``agent`` with the statistics training would give it on ``obs``: the observation
    normaliser's (over what it sees, ``agent.featurize``) and BatchNorm's running ones
    (``passes`` forward passes in train mode); returned in eval mode."""
    import torch

    from .agent import RunningMeanStd

    rms = RunningMeanStd(agent.obs_norm.mean.shape)
    rms.update(agent.featurize(obs))
    agent.obs_norm.set_stats(rms)
    agent.train()
    with torch.no_grad():
        for _ in range(passes):
            agent.logits(torch.as_tensor(obs))
            agent.get_value(torch.as_tensor(obs))
    return agent.eval()
