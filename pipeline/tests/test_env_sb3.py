"""Stable-Baselines3 on the batched Rust env: the VecEnv adapter, sb3-contrib's
MaskablePPO with the env's masks, the documented recipe's learning run on
near pairs, and the export (normalisation inside the graph, dynamo exporter)
that `teevtol eval` runs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
teevtol = pytest.importorskip("teevtol")
pytest.importorskip("stable_baselines3")
pytest.importorskip("sb3_contrib")
ort = pytest.importorskip("onnxruntime")
torch = pytest.importorskip("torch")

from sb3_contrib.common.maskable.utils import get_action_masks, is_masking_supported  # noqa: E402
from stable_baselines3.common.vec_env import VecNormalize  # noqa: E402

from teevtol import sb3 as tsb3  # noqa: E402
from teevtol_train import testing  # noqa: E402

torch.set_num_threads(1)  # the tests share two cores

# The recipe's stated result (README): >= 80 % greedy success on near pairs after 20k steps.
RECIPE_STEPS, RECIPE_SUCCESS = 20_000, 0.8
NEAR = {"env": {"curriculum": {"window": 1_000_000}}}  # no promotion: stay on near pairs


@pytest.fixture(scope="module")
def syn():
    return teevtol.World.synthetic(shape=(20, 14, 6), n_fields=2, n_pairs=12, seed=3)


def test_vecenv_steps_as_the_same_step_vector_env(syn):
    n = 16
    sb = tsb3.UrbanWindSB3VecEnv(syn, num_envs=n, seed=3)
    gv = teevtol.UrbanWindVectorEnv(syn, num_envs=n, seed=3, autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
    sb.seed(3)
    assert np.array_equal(sb.reset(), gv.reset(seed=3)[0])
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(60):
        a = np.where(rng.random(n) < 0.6, teevtol.action_index(1, 0, 0), rng.integers(0, teevtol.N_ACTIONS, n))
        obs, rew, dones, infos = sb.step(a)
        o, r, te, tr, info = gv.step(a)
        assert np.array_equal(obs, o) and np.array_equal(rew, r) and np.array_equal(dones, te | tr)
        assert len(infos) == n
        for i in np.flatnonzero(dones):
            ended += 1
            assert np.array_equal(infos[i]["terminal_observation"], info["final_obs"][i])
            assert infos[i]["TimeLimit.truncated"] == bool(tr[i] and not te[i])
            assert infos[i]["episode"]["r"] == pytest.approx(info["flight"]["return"][i])
            assert infos[i]["is_success"] == (infos[i]["cause"] == "success")
        assert all(not infos[i] for i in np.flatnonzero(~dones))
    assert ended > 0


def test_maskable_ppo_takes_only_legal_actions(syn):
    venv = tsb3.recipe_env(syn, num_envs=8)
    assert is_masking_supported(venv)
    np.testing.assert_array_equal(get_action_masks(venv), venv.venv.action_masks())
    model = tsb3.maskable_ppo(venv, n_steps=16, batch_size=64, n_epochs=1)
    model.learn(128)
    obs = venv.reset()
    for _ in range(50):
        masks = get_action_masks(venv)
        a, _ = model.predict(obs, action_masks=masks, deterministic=False)
        assert masks[np.arange(8), a].all()
        obs, _, _, infos = venv.step(a)
        assert not any(i.get("cause") in ("collision", "out_of_bounds") for i in infos)


def greedy_success(onnx_path, world, episodes=300):
    """Greedy masked success of an exported policy on fresh near-pair episodes."""
    sess = ort.InferenceSession(str(onnx_path))
    ev = tsb3.UrbanWindSB3VecEnv(world, num_envs=64, strategy="energy", seed=123, config=NEAR, max_episode_steps=40)
    obs = ev.reset()
    wins = total = 0
    while total < episodes:
        logits = sess.run(["logits"], {"obs": obs})[0]
        logits[~ev.action_masks()] = -np.inf
        obs, _, dones, infos = ev.step(logits.argmax(1))
        for i in np.flatnonzero(dones):
            total += 1
            wins += infos[i]["is_success"]
    return wins / total


def test_recipe_learns_near_pairs(syn, tmp_path):
    venv = tsb3.recipe_env(syn, config=NEAR)
    model = tsb3.maskable_ppo(venv)
    before = greedy_success(tsb3.export_onnx(model, tmp_path / "before.onnx", strategy="energy"), syn)
    model.learn(RECIPE_STEPS)
    after = greedy_success(tsb3.export_onnx(model, tmp_path / "after.onnx", strategy="energy"), syn)
    assert before < 0.5, before  # the untrained policy does not already solve it
    assert after >= RECIPE_SUCCESS, (before, after)


def test_export_folds_normalisation_and_matches_torch(syn, tmp_path):
    venv = VecNormalize(tsb3.UrbanWindSB3VecEnv(syn, num_envs=8), norm_obs=True)
    model = tsb3.maskable_ppo(venv, n_steps=16, batch_size=64, n_epochs=1, policy_kwargs={})
    model.learn(256)
    venv.training = False  # freeze the statistics the export folds in
    path = tsb3.export_onnx(model, tmp_path / "p.onnx", vec_normalize=venv, strategy="energy", train_fields=syn.field_names)
    sess = ort.InferenceSession(str(path))
    meta = sess.get_modelmeta().custom_metadata_map
    assert meta["teevtol.obs_version"] == str(teevtol.OBS_VERSION) and meta["teevtol.train_fields"] == "SYN-D000,SYN-D090"
    raw = [venv.get_original_obs().copy()]
    for _ in range(5):
        venv.step(np.full(8, teevtol.action_index(1, 0, 0)))
        raw.append(venv.get_original_obs().copy())
    raw = np.concatenate(raw).astype(np.float32)
    logits, value = sess.run(None, {"obs": raw})
    assert logits.shape == (len(raw), teevtol.N_ACTIONS) and value.shape == (len(raw), 1)
    with torch.no_grad():
        norm = torch.as_tensor(venv.normalize_obs(raw))
        probs = model.policy.get_distribution(norm).distribution.probs.numpy()
        v = model.policy.predict_values(norm).numpy()
    e = np.exp(logits - logits.max(1, keepdims=True))
    np.testing.assert_allclose(e / e.sum(1, keepdims=True), probs, atol=1e-5)
    np.testing.assert_allclose(value, v, atol=1e-4)


def test_export_runs_through_teevtol_eval(inputs, world, tmp_path):
    wind, od = inputs
    venv = tsb3.recipe_env(world, num_envs=8)
    model = tsb3.maskable_ppo(venv, n_steps=16, batch_size=64, n_epochs=1)
    model.learn(256)
    path = tsb3.export_onnx(model, tmp_path / "sb3.onnx", strategy="energy")
    out = tmp_path / "eval"
    help_text = testing.teevtol_cli("eval", "--help").stdout
    mask = ["--mask", "off"] if "--mask" in help_text else []
    testing.teevtol_cli("eval", "--policy", str(path), "--wind", str(wind), "--od", str(od), "--out", str(out), *mask)
    run = json.loads((out / "eval.json").read_text())
    assert len(run["rows"]) == len(world.eval_pairs)
    # Rust's greedy rollout of the export equals ours with onnxruntime (unmasked, as asked).
    sess = ort.InferenceSession(str(path))
    cases = [(0, tuple(p["origin"]), tuple(p["dest"])) for p in world.eval_pairs]
    ev = teevtol.UrbanWindVectorEnv.evaluation(world, cases, strategy="energy")
    obs, _ = ev.reset()
    while not ev.all_finished:
        obs, *_ = ev.step(sess.run(["logits"], {"obs": obs})[0].argmax(1))
    for r, p in zip(run["rows"], ev.paths()):
        assert r["cells"] == np.asarray(p["cells"]).tolist(), r["od"]
