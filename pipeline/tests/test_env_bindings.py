"""The Rust env through the teevtol bindings: Gymnasium contract, vector-env
auto-reset, evaluation mode, determinism, and SB3 PPO training unchanged."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import teevtol


def col(first, last=None):
    # Observation columns by their Rust names (teevtol.OBS_NAMES), never by number.
    i = teevtol.OBS_NAMES.index(first)
    return list(range(i, teevtol.OBS_NAMES.index(last or first) + 1))


@pytest.fixture(scope="module")
def world():
    return teevtol.World.synthetic(shape=(20, 14, 6), n_fields=2, n_pairs=12, seed=3)


def test_constants_come_from_rust():
    assert teevtol.OBS_DIM == 22 and len(teevtol.OBS_NAMES) == 22
    assert teevtol.N_ACTIONS == 27 and teevtol.ACTION_OFFSETS.shape == (27, 3)
    for a, (ax, ay, az) in enumerate(teevtol.ACTION_OFFSETS):
        assert teevtol.action_index(int(ax), int(ay), int(az)) == a == (ax + 1) * 9 + (ay + 1) * 3 + (az + 1)
    assert teevtol.STRATEGIES == ("energy", "time", "all")
    assert teevtol.OBS_NAMES[18] == "E_rem"
    # The named ranges tile the newest layout in order (layout 1's ending at OBS_DIM) and agree
    # with the names.
    slices = list(teevtol.OBS_SLICES.items())
    assert [s.start for _, s in slices] == [0] + [s.stop for _, s in slices[:-1]]
    assert slices[-1][1].stop == teevtol.OBS_DIMS[4] == teevtol.OBS_DIM_V4 == 347
    assert teevtol.OBS_SLICES["ray_free"].stop == teevtol.OBS_DIMS[3] == teevtol.OBS_DIM_V3 == 187
    assert teevtol.OBS_SLICES["last_move"].stop == teevtol.OBS_DIMS[2] == teevtol.OBS_DIM_V2 == 79
    assert teevtol.OBS_SLICES["energy_history"].stop == teevtol.OBS_DIM == teevtol.OBS_DIMS[1]
    assert teevtol.OBS_NAMES_OF[1] == teevtol.OBS_NAMES
    names2 = teevtol.OBS_NAMES_OF[2]
    assert names2[:22] == teevtol.OBS_NAMES and len(names2) == 79
    assert names2[teevtol.OBS_SLICES["move_energy"]][0] == "E_a0"
    assert names2[teevtol.OBS_SLICES["last_move"]] == ("last_dx", "last_dy", "last_dz")
    names3 = teevtol.OBS_NAMES_OF[3]
    assert names3[:79] == names2 and len(names3) == 187
    assert names3[teevtol.OBS_SLICES["ray_energy"]][0] == "E2_a0"
    assert names3[teevtol.OBS_SLICES["ray_free"]][-1] == "free_a26"
    names = teevtol.OBS_NAMES
    assert names[teevtol.OBS_SLICES["cell"]] == ("cx", "cy", "cz")
    assert names[teevtol.OBS_SLICES["dest"]] == ("dx_", "dy_", "dz_")
    assert names[teevtol.OBS_SLICES["wind"]] == ("u", "v", "w")
    assert names[teevtol.OBS_SLICES["energy_remaining"]] == ("E_rem",)
    assert names[teevtol.OBS_SLICES["energy_history"]] == ("E_t", "E_t-1", "E_t-2")
    cfg = teevtol.default_config()
    assert cfg["env"]["reward"]["alpha_energy"] == -3.5
    with pytest.raises(ValueError):
        teevtol.action_index(2, 0, 0)


def test_check_env_passes(world):
    env = gym.make(teevtol.ENV_ID, world=world, strategy="energy")
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=5)
    assert obs.dtype == np.float32 and obs.shape == (teevtol.OBS_DIM,)
    assert env.observation_space.contains(obs)


def test_single_env_is_seeded_and_reports_episodes(world):
    env = teevtol.UrbanWindEnv(world, strategy="time")

    def roll(seed):
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for t in range(300):
            obs, r, term, trunc, info = env.step((t * 7) % teevtol.N_ACTIONS)
            out.append(obs)
            if term or trunc:
                assert info["cause"] in teevtol.TERMINATION_NAMES
                assert info["steps"] == t + 1
                break
        return np.stack(out)

    assert np.array_equal(roll(11), roll(11))
    with pytest.raises(ValueError):
        env.step(teevtol.N_ACTIONS)


def test_vector_env_same_step_autoreset_and_info(world):
    n = 64
    venv = teevtol.UrbanWindVectorEnv(world, num_envs=n, strategy="all", seed=1,
                                      autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
    obs, _ = venv.reset(seed=1)
    assert obs.shape == (n, teevtol.OBS_DIM) and obs.dtype == np.float32
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(50):
        obs, rew, term, trunc, info = venv.step(rng.integers(0, teevtol.N_ACTIONS, size=n))
        assert rew.dtype == np.float32 and term.dtype == np.bool_
        done = term | trunc
        if done.any():
            ended += int(done.sum())
            assert np.array_equal(info["_final_obs"], done)
            assert np.array_equal(info["_flight"], done)
            ep = info["flight"]
            assert set(ep) >= {"energy_j", "time_s", "path_m", "steps", "cause", "return", "field", "stage"}
            assert np.all(ep["cause"][done] > 0)
            # The new episode starts fresh: no energy of the last moves yet.
            assert np.all(obs[done][:, col("E_t", "E_t-2")] == 0) and np.all(obs[done][:, col("E_rem")] == 1)
            assert not np.array_equal(info["final_obs"][done], obs[done])
    assert ended > 0
    assert sum(venv.cause_counts.values()) == ended
    venv.stage = 2
    assert venv.stage == 2


def test_evaluation_mode_rolls_out_explicit_cases_once(world):
    pairs = world.eval_pairs
    cases = [(f, p["origin"], p["dest"]) for f in range(world.n_fields) for p in pairs]
    ev = teevtol.UrbanWindVectorEnv.evaluation(world, cases, strategy="energy")
    obs, _ = ev.reset()
    assert np.array_equal(obs[:, col("cx", "cz")], np.array([c[1] for c in cases]))
    for _ in range(100):
        if ev.all_finished:
            break
        # Greedy towards the destination: the sign of the index difference.
        d = np.sign(obs[:, col("dx_", "dz_")] - obs[:, col("cx", "cz")]).astype(np.int64)
        obs, *_ = ev.step((d[:, 0] + 1) * 9 + (d[:, 1] + 1) * 3 + (d[:, 2] + 1))
    assert ev.all_finished
    for p, info_e in zip(ev.paths(), ev.episode_info()["energy_j"]):
        assert p["cells"].shape[0] == len(p["energy_j"]) + 1
        assert p["total_energy_j"] == pytest.approx(info_e, rel=0, abs=1e-9)
        assert p["cause"] != "running"


def test_move_cost_is_the_rust_function(world):
    p = world.eval_pairs[0]
    c = world.move_cost(0, p["origin"], teevtol.STAY_ACTION)
    assert c["time_s"] == pytest.approx(world.spacing[0] / teevtol.default_config()["energy"]["ground_speed_m_s"])
    assert c["length_m"] == 0.0 and c["energy_j"] > 0


def test_sb3_ppo_trains_unchanged(world):
    sb3 = pytest.importorskip("stable_baselines3")
    env = gym.make(teevtol.ENV_ID, world=world, strategy="energy")
    model = sb3.PPO("MlpPolicy", env, n_steps=128, batch_size=64, n_epochs=2, seed=0, device="cpu")
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(total_timesteps=256)
    after = list(model.policy.parameters())
    assert any(not np.allclose(a.detach().numpy(), b.numpy()) for a, b in zip(after, before))
    action, _ = model.predict(env.reset(seed=0)[0], deterministic=True)
    assert 0 <= int(action) < teevtol.N_ACTIONS


def test_config_dict_and_errors(world, tmp_path):
    env = teevtol.UrbanWindEnv(world, config={"env": {"max_steps": 3}})
    env.reset(seed=0)
    out = [env.step(teevtol.STAY_ACTION) for _ in range(3)]
    assert out[-1][3] and out[-1][4]["cause"] == "step_limit"
    with pytest.raises(ValueError, match="mas_kg"):
        teevtol.World.synthetic(config={"energy": {"mas_kg": 3}})
    p = tmp_path / "c.toml"
    p.write_text('[env]\nstrategy = "time"\n')
    teevtol.UrbanWindVectorEnv(world, num_envs=4, config=p)
    with pytest.raises(TypeError):
        teevtol.UrbanWindEnv(world, config=3)


def test_planners_through_python_match_the_env(world):
    p = world.eval_pairs[-1]
    d = world.dijkstra(0, p["origin"], p["dest"], objective="energy")
    t = world.dijkstra(0, p["origin"], p["dest"], objective="time")
    front = world.pareto(0, p["origin"], p["dest"])
    assert front[0, 0] == pytest.approx(d["total_energy_j"], rel=1e-12)
    assert front[-1, 1] == pytest.approx(t["total_time_s"], rel=1e-12)
    assert np.all(np.diff(front[:, 0]) > 0) and np.all(np.diff(front[:, 1]) < 0)
    env = teevtol.UrbanWindEnv(world, config={"env": {"max_steps": 10000}})
    env.reset_to(0, p["origin"], p["dest"])
    cells = d["cells"]
    for a_cell, b_cell in zip(cells[:-1], cells[1:]):
        dx, dy, dz = (int(v) for v in b_cell - a_cell)
        _, _, term, _, info = env.step(teevtol.action_index(dx, dy, dz))
    assert term and info["cause"] == "success"
    assert info["energy_j"] == d["total_energy_j"]
