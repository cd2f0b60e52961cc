"""A few PPO updates against the Rust env change the parameters, keep the losses finite, log, checkpoint and resume."""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import pytest
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
teevtol = pytest.importorskip("teevtol")

from teevtol_train.checkpoint import load_agent_from_checkpoint, make_agent  # noqa: E402
from teevtol_train.ppo import Args, train  # noqa: E402


def small_args(inputs, out, **kw) -> Args:
    wind, od = inputs
    base = dict(winds=[str(wind)], eval_winds=[str(wind)], od=str(od), out=str(out), num_envs=64, num_steps=16,
                total_timesteps=64 * 16 * 3, time_budget_s=120, eval_every_s=1e9, checkpoint_every_s=0,
                progress=False, threads=1, seed=3)
    base.update(kw)
    return Args(**base).apply_variant()


@pytest.mark.parametrize("variant", ["ours", "vanilla"])
def test_updates_change_parameters_and_losses_stay_finite(inputs, tmp_path, variant):
    args = small_args(inputs, tmp_path / variant, variant=variant)
    torch.manual_seed(args.seed)
    before = make_agent(args, teevtol.OBS_DIM, teevtol.N_ACTIONS).state_dict()
    onnx_path = train(args)
    assert onnx_path.exists()
    after, meta = load_agent_from_checkpoint(tmp_path / variant / "checkpoint.pt")
    changed = [k for k, v in after.state_dict().items() if v.dtype.is_floating_point and k in before
               and not torch.equal(v, before[k])]
    assert any(k.startswith("actor.") for k in changed) and any(k.startswith("critic.") for k in changed)
    assert "obs_norm.mean" in changed, "observation statistics must be learned"
    rows = list(csv.DictReader(open(tmp_path / variant / "progress.csv")))
    assert len(rows) == 3
    for r in rows:
        for key in ("pg_loss", "v_loss", "entropy", "approx_kl"):
            assert math.isfinite(float(r[key])), (key, r)
    assert meta["teevtol.strategy"] == "energy"
    evals = list(csv.DictReader(open(tmp_path / variant / "eval.csv")))
    assert {r["od"] for r in evals} == {"OD1", "OD2", "OD3"}
    assert all(float(r["dijkstra_energy_kj"]) > 0 for r in evals)


def test_resume_continues_the_step_count(inputs, tmp_path):
    args = small_args(inputs, tmp_path / "r", total_timesteps=64 * 16 * 2)
    train(args)
    args2 = small_args(inputs, tmp_path / "r", total_timesteps=64 * 16 * 4)
    train(args2)
    rows = list(csv.DictReader(open(tmp_path / "r" / "progress.csv")))
    steps = [int(r["global_step"]) for r in rows]
    assert steps == sorted(steps) and steps[-1] == 64 * 16 * 4 and len(rows) == 4


def test_variant_presets():
    v = Args(variant="vanilla").apply_variant()
    assert (v.layer_norm, v.batch_norm, v.dropout, v.reward_scaling, v.curriculum) == (False, False, 0.0, False, False)
    n = Args(variant="nostage").apply_variant()
    assert n.curriculum is False and n.layer_norm and n.reward_scaling
    with pytest.raises(SystemExit):
        Args(variant="nope").apply_variant()


def test_resume_drops_rows_logged_after_the_checkpoint(inputs, tmp_path):
    # A run killed between checkpoints logged iterations the resumed run repeats.
    args = small_args(inputs, tmp_path / "k", total_timesteps=64 * 16 * 2)
    train(args)
    with open(tmp_path / "k" / "progress.csv", "a") as f:
        f.write("3,3072,9.9,1,0,0,0,0,0,0,0,0,0,0,0\n")
    train(small_args(inputs, tmp_path / "k", total_timesteps=64 * 16 * 3))
    steps = [int(r["global_step"]) for r in csv.DictReader(open(tmp_path / "k" / "progress.csv"))]
    assert steps == [1024, 2048, 3072]


def test_bool_options_are_strict_and_take_no_forms():
    from teevtol_train.ppo import parse_args

    assert parse_args(["--anneal-lr", "false"]).anneal_lr is False
    assert parse_args(["--no-anneal-lr"]).anneal_lr is False
    assert parse_args(["--anneal-lr"]).anneal_lr is True
    assert parse_args([]).anneal_lr is True
    with pytest.raises(SystemExit):
        parse_args(["--anneal-lr", "flase"])  # a typo is a usage error, not False
    with pytest.raises(SystemExit):
        parse_args(["--anneal-lrr"])


def test_exporter_does_not_import_the_training_loop():
    import subprocess

    code = "import sys, teevtol_train.export; assert 'teevtol_train.ppo' not in sys.modules, sorted(sys.modules)"
    subprocess.run([sys.executable, "-c", code], cwd=Path(__file__).resolve().parents[1], check=True)


def test_train_env_reports_every_ended_episode_from_the_env_record(inputs, tmp_path):
    # SAME_STEP auto-reset, as the PPO loop reads a step: one finished record per ended episode,
    # its return the env's own (the sum of the episode's float32 step rewards); the arrays returned
    # are the trainer's copies, which later steps of the Rust env do not overwrite.
    import numpy as np

    from teevtol_train.envs import TrainEnv

    n = 8
    env = TrainEnv(small_args(inputs, tmp_path / "t", num_envs=n))
    assert env.venv.metadata["autoreset_mode"].name == "SAME_STEP"
    obs = env.reset(seed=0)
    rng = np.random.default_rng(0)
    ret, ended, kept = np.zeros(n), 0, []
    for t in range(400):
        obs, rew, term, trunc, finished = env.step(rng.integers(0, teevtol.N_ACTIONS, n))
        ret += rew
        done = np.nonzero(term | trunc)[0]
        assert len(finished) == len(done)
        for ep, i in zip(finished, done):
            assert ep["return"] == pytest.approx(ret[i], rel=1e-5, abs=1e-4)  # step rewards are float32
            assert ep["remaining_frac"] >= 0
        ret[done] = 0
        ended += len(done)
        kept.append((obs, obs.copy()))
    assert ended > 0, "random actions end some episodes in 400 steps"
    assert all(np.array_equal(a, b) for a, b in kept)
