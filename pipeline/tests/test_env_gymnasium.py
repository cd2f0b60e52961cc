"""Gymnasium 1.4 ecosystem on both envs: the declared autoreset mode and its
behaviour, the standard wrappers, pickling (AsyncVectorEnv), gym.make with
defaults and with str/Path arguments, and gym.make_vec's fast path."""

from __future__ import annotations

import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers import vector as vw

import teevtol

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "assets"
FORWARD = teevtol.action_index(1, 0, 0)


@pytest.fixture(scope="module")
def syn():
    return teevtol.World.synthetic(shape=(20, 14, 6), n_fields=2, n_pairs=12, seed=3)


def actions(rng, n):
    # Mostly forward so that episodes end by collisions and successes within tens of steps.
    a = rng.integers(0, teevtol.N_ACTIONS, n)
    return np.where(rng.random(n) < 0.6, FORWARD, a)


def roll(venv, steps, seed=0):
    rng = np.random.default_rng(seed)
    out = [venv.reset(seed=seed)[0].copy()]
    for _ in range(steps):
        obs, rew, term, trunc, _ = venv.step(actions(rng, venv.num_envs))
        out.append((obs.copy(), rew.copy(), term.copy(), trunc.copy()))
    return out


def test_next_step_is_the_default_and_behaves_as_declared(syn):
    n = 32
    nxt = teevtol.UrbanWindVectorEnv(syn, num_envs=n, seed=2)
    same = teevtol.UrbanWindVectorEnv(syn, num_envs=n, seed=2, autoreset_mode=AutoresetMode.SAME_STEP)
    assert nxt.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert same.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    obs_n, _ = nxt.reset(seed=2)
    obs_s, _ = same.reset(seed=2)
    assert np.array_equal(obs_n, obs_s)
    rng = np.random.default_rng(0)
    for _ in range(100):
        a = actions(rng, n)
        o_s, r_s, te_s, tr_s, info_s = same.step(a)
        o_n, r_n, te_n, tr_n, info_n = nxt.step(a)
        # Same moves, same rewards and flags; the ending step shows the last observation.
        assert np.array_equal(r_s, r_n) and np.array_equal(te_s, te_n) and np.array_equal(tr_s, tr_n)
        done = te_n | tr_n
        if not done.any():
            assert np.array_equal(o_s, o_n)
            continue
        assert "final_obs" not in info_n and np.array_equal(info_n["_flight"], done)
        assert np.array_equal(o_n[done], info_s["final_obs"][done])
        assert np.array_equal(info_n["flight"]["return"][done], info_s["flight"]["return"][done])
        # The next step restarts exactly those envs (action ignored, reward 0, flags false),
        # into the episodes same-step mode started one step earlier.
        restart = o_s.copy()
        o_n2, r_n2, te_n2, tr_n2, _ = nxt.step(rng.integers(0, teevtol.N_ACTIONS, n))
        assert np.array_equal(o_n2[done], restart[done])
        assert np.all(r_n2[done] == 0) and not (te_n2[done] | tr_n2[done]).any()
        return
    pytest.fail("no episode ended in 100 steps")


def test_vector_record_episode_statistics_matches_the_rust_returns(syn):
    for mode in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
        venv = vw.RecordEpisodeStatistics(teevtol.UrbanWindVectorEnv(syn, num_envs=16, seed=1, autoreset_mode=mode))
        seen = 0
        venv.reset(seed=1)
        rng = np.random.default_rng(0)
        for _ in range(80):
            # info["flight"] is the env's reused record: read it in the step that returned it.
            obs, rew, term, trunc, info = venv.step(actions(rng, 16))
            done = term | trunc
            if done.any():
                seen += int(done.sum())
                np.testing.assert_allclose(info["episode"]["r"][done], info["flight"]["return"][done], rtol=1e-5)
                assert np.array_equal(info["episode"]["l"][done], info["flight"]["steps"][done])
        assert seen > 0 and venv.episode_count == seen, mode


def test_vector_normalize_and_flatten_observation(syn):
    base = teevtol.UrbanWindVectorEnv(syn, num_envs=16, seed=4)
    venv = vw.FlattenObservation(vw.NormalizeObservation(base))
    raw = []
    obs, _ = venv.reset(seed=4)
    rng = np.random.default_rng(1)
    for _ in range(50):
        obs, *_ = venv.step(actions(rng, 16))
        raw.append(obs.copy())
    assert obs.shape == (16, teevtol.OBS_DIM) and np.isfinite(obs).all()
    rms = venv.env.obs_rms
    assert rms.count > 50 * 16
    # Normalised with the running statistics of the raw observations it saw.
    stacked = np.concatenate(raw[-10:])
    assert abs(float(stacked[:, :3].mean())) < 1.5 and 0.2 < float(stacked[:, :3].std()) < 3


def test_single_env_wrappers(syn):
    env = gym.make(teevtol.ENV_ID, world=syn, max_episode_steps=5)
    env = gym.wrappers.RecordEpisodeStatistics(gym.wrappers.FlattenObservation(gym.wrappers.NormalizeObservation(env)))
    env.reset(seed=0)
    for t in range(5):
        obs, r, term, trunc, info = env.step(teevtol.STAY_ACTION)
    assert obs.shape == (teevtol.OBS_DIM,) and not term and trunc  # TimeLimit truncated at 5
    assert info["episode"]["l"] == 5
    # Rust's own step limit ends with the same return RecordEpisodeStatistics sums.
    env = gym.wrappers.RecordEpisodeStatistics(gym.make(teevtol.ENV_ID, world=syn, config={"env": {"max_steps": 7}}))
    env.reset(seed=1)
    for t in range(7):
        _, _, term, trunc, info = env.step(teevtol.STAY_ACTION)
    assert trunc and info["cause"] == "step_limit"
    assert info["episode"]["r"] == pytest.approx(info["return"]) and info["episode"]["l"] == info["steps"] == 7


def test_make_vec_fast_path_and_time_limit(syn):
    venv = gym.make_vec(teevtol.ENV_ID, num_envs=8, world=syn, max_episode_steps=4)
    assert isinstance(venv.unwrapped, teevtol.UrbanWindVectorEnv) and venv.num_envs == 8
    venv.reset(seed=0)
    for t in range(4):
        _, _, term, trunc, info = venv.step(np.full(8, teevtol.STAY_ACTION))
    assert trunc.all() and not term.any()
    assert {teevtol.TERMINATION_NAMES[c] for c in info["flight"]["cause"]} == {"step_limit"}
    # The sync and async vectorisers build single envs instead.
    sync = gym.make_vec(teevtol.ENV_ID, num_envs=2, vectorization_mode="sync", world=syn)
    assert isinstance(sync, gym.vector.SyncVectorEnv)


def test_worlds_pickle_as_their_recipe(syn, inputs):
    wind, od = inputs
    for w in (syn, teevtol.World.from_assets([wind], od=od, config={"env": {"max_steps": 9}})):
        w2 = pickle.loads(pickle.dumps(w))
        assert w2 is not w and w2.field_names == w.field_names and w2.grid_shape == w.grid_shape
        assert np.array_equal(w2.obs_low, w.obs_low) and np.array_equal(w2.obs_high, w.obs_high)
        assert w2.config_json == w.config_json and w2.eval_pairs == w.eval_pairs
        a = roll(teevtol.UrbanWindVectorEnv(w, num_envs=8, seed=5), 30)
        b = roll(teevtol.UrbanWindVectorEnv(w2, num_envs=8, seed=5), 30)
        assert np.array_equal(a[0], b[0])
        for x, y in zip(a[1:], b[1:]):
            assert all(np.array_equal(p, q) for p, q in zip(x, y))


def test_wind_scales_add_scaled_fields_that_pickle_and_scale_the_observed_wind(inputs):
    wind, od = inputs
    plain = teevtol.World.from_assets([wind], od=od)
    w = teevtol.World.from_assets([wind], od=od, wind_scales=[1.0, 1.5])
    name = plain.field_names[0]
    assert w.field_names == [name, f"{name}x1.5"]
    w2 = pickle.loads(pickle.dumps(w))
    assert w2.field_names == w.field_names
    # The same start in both fields observes different winds.
    pair = plain.eval_pairs[0]
    env = teevtol.UrbanWindEnv(w)
    obs = [env.reset_to(f, pair["origin"], pair["dest"]) for f in range(2)]
    assert not np.array_equal(obs[0], obs[1])
    with pytest.raises(ValueError, match="wind scale"):
        teevtol.World.from_assets([wind], od=od, wind_scales=[0.0])


def test_async_vector_env_in_worker_processes(inputs):
    wind, od = inputs
    kw = {"wind": Path(wind), "od": str(od)}  # paths travel to the workers, each loads its world
    # spawn: rayon's thread pool does not survive fork.
    av = gym.make_vec(teevtol.ENV_ID, num_envs=2, vectorization_mode="async", vector_kwargs={"context": "spawn"}, **kw)
    sv = gym.make_vec(teevtol.ENV_ID, num_envs=2, vectorization_mode="sync", **kw)
    try:
        oa, _ = av.reset(seed=7)
        os_, _ = sv.reset(seed=7)
        assert np.array_equal(oa, os_)
        for t in range(20):
            a = np.array([FORWARD, (t * 5) % teevtol.N_ACTIONS])
            ra, rs = av.step(a), sv.step(a)
            for x, y in zip(ra[:4], rs[:4]):
                assert np.array_equal(x, y)
    finally:
        av.close()
        sv.close()
    # A World argument pickles too.
    av = gym.vector.AsyncVectorEnv([lambda w=teevtol.World.from_assets([wind], od): teevtol.UrbanWindEnv(w)] * 2,
                                   context="spawn")
    try:
        assert av.reset(seed=0)[0].shape == (2, teevtol.OBS_DIM)
    finally:
        av.close()


@pytest.mark.skipif(not (SHIPPED / "od" / "helsinki.json").is_file(), reason="shipped assets not in this checkout")
def test_make_with_defaults_and_path_arguments(monkeypatch, tmp_path):
    env = gym.make(teevtol.ENV_ID)
    w = env.unwrapped.world
    assert w.field_names == list(teevtol.PAPER_FIELDS) and w.n_fields == 20
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    # str, pathlib.Path, a field name, a folder; the default found from another working directory.
    one = SHIPPED / "winds" / "D090-S08.h5"
    for wind in (str(one), one, "D090-S08", [one]):
        e = gym.make(teevtol.ENV_ID, wind=wind, od=SHIPPED / "od" / "helsinki.json")
        assert e.unwrapped.world.field_names == ["D090-S08"], wind
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("TEEVTOL_ASSETS", str(SHIPPED))
    assert teevtol.load_world("D000-S04").field_names == ["D000-S04"]
    monkeypatch.setenv("TEEVTOL_ASSETS", str(tmp_path))
    with pytest.raises(FileNotFoundError, match="TEEVTOL_ASSETS"):
        teevtol.load_world()
    with pytest.raises(ValueError, match="either world= or wind="):
        teevtol.UrbanWindEnv(world=w, wind=one)


def test_reused_arrays_survive_one_step(syn):
    venv = teevtol.UrbanWindVectorEnv(syn, num_envs=4, seed=0)
    o0, _ = venv.reset(seed=0)
    o1, *_ = venv.step(np.full(4, FORWARD))
    keep = o1.copy()
    o2, *_ = venv.step(np.full(4, FORWARD))
    assert o2 is not o1 and np.array_equal(o1, keep)  # intact through the next step
    o3, *_ = venv.step(np.full(4, FORWARD))
    assert o3 is o1  # the buffers alternate: no allocation per step


def test_unconverged_assets_are_refused_unless_allowed(inputs, tmp_path):
    h5py = pytest.importorskip("h5py")
    import shutil

    wind, od = inputs
    bad = tmp_path / "D000-S08.h5"
    shutil.copy(wind, bad)
    with h5py.File(bad, "r+") as f:
        f.attrs["converged"] = np.array([0], dtype=np.int64)
    with pytest.raises(ValueError, match="allow_unconverged=True"):
        teevtol.World.from_assets([bad], od)
    w = teevtol.World.from_assets([bad], od, allow_unconverged=True)
    assert pickle.loads(pickle.dumps(w)).field_names == w.field_names  # the permission travels with the recipe


def test_layout_two_envs_declare_their_width_and_stay_in_bounds(syn):
    """env.obs_version 2 (flight::obs): both envs and their spaces are 79 wide, every observation
    random flight visits lies in the space, and its first 22 entries are layout 1's."""
    cfg = {"env": {"obs_version": 2}}
    env = teevtol.UrbanWindEnv(world=syn, strategy="energy", config=cfg, seed=3)
    assert env.observation_space.shape == (teevtol.OBS_DIMS[2],)
    venv = teevtol.UrbanWindVectorEnv(world=syn, num_envs=8, strategy="energy", config=cfg, seed=3)
    venv1 = teevtol.UrbanWindVectorEnv(world=syn, num_envs=8, strategy="energy", seed=3)
    assert venv.single_observation_space.shape == (79,) and venv1.single_observation_space.shape == (22,)
    obs, _ = venv.reset(seed=3)
    obs1, _ = venv1.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(30):
        assert all(venv.single_observation_space.contains(o) for o in obs)
        assert np.array_equal(obs[:, :22], obs1)
        a = rng.integers(0, teevtol.N_ACTIONS, 8)
        obs, *_ = venv.step(a)
        obs1, *_ = venv1.step(a)
        obs, obs1 = obs.copy(), obs1.copy()
    with pytest.raises(ValueError, match="obs_version"):
        teevtol.UrbanWindVectorEnv(world=syn, num_envs=2, config={"env": {"obs_version": 7}})
