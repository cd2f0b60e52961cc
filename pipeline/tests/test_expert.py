"""Dijkstra demonstrations (teevtol_train.expert) and the cloning warm start of PPO (``--expert``)."""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
teevtol = pytest.importorskip("teevtol")

from teevtol_train import expert  # noqa: E402
from teevtol_train.checkpoint import load_agent_from_checkpoint  # noqa: E402
from teevtol_train.ppo import Args, train  # noqa: E402


def eval_cases(world):
    return [(0, tuple(p["origin"]), tuple(p["dest"])) for p in world.eval_pairs]


def test_demonstrations_replay_the_dijkstra_optimum(world):
    cases = eval_cases(world)
    data = expert.collect(world, cases, "energy", seed=0, detour_prob=0.0, progress=False)
    # One labelled state per move of each optimal path, in order.
    plans = [world.dijkstra(f, o, d, objective="energy") for f, o, d in cases]
    assert len(data["action"]) == sum(len(p["cells"]) - 1 for p in plans)
    assert data["stats"]["success"] == len(cases) and data["stats"]["detours"] == 0
    # Replaying the labels through the env costs exactly the Dijkstra energy.
    k = 0
    for (f, o, d), plan in zip(cases, plans):
        env = teevtol.FlightEnv(world, seed=0, strategy="energy")
        obs = env.reset_to(f, o, d)
        np.testing.assert_array_equal(obs, data["obs"][k])
        total = 0.0
        for _ in range(len(plan["cells"]) - 1):
            obs, _, term, _, info = env.step(int(data["action"][k]))
            total += info["move_energy_j"]
            k += 1
        assert term and info["cause"] == "success"
        assert total == pytest.approx(plan["total_energy_j"], rel=1e-12)


def test_detours_replan_and_still_arrive(world):
    cases = eval_cases(world) * 4
    data = expert.collect(world, cases, "energy", seed=1, detour_prob=0.3, max_detours=3, progress=False)
    st = data["stats"]
    assert st["detours"] > 0 and st["replans"] == st["detours"]
    assert st["success"] == st["episodes"] == len(cases)
    assert data["obs"].shape == (len(data["action"]), teevtol.OBS_DIM)
    assert data["action"].min() >= 0 and data["action"].max() < teevtol.N_ACTIONS


def test_objective_of_all_matches_the_reward_weights():
    obj, w = expert.objective_of("all")
    assert obj == "weighted"
    # w·E_J + (1−w)·T is proportional to 3.5·E_kJ + 1.25·T.
    assert w / (1 - w) == pytest.approx(3.5e-3 / 1.25)


def test_ppo_warm_started_from_demonstrations_clones_then_trains(inputs, world, tmp_path):
    data = expert.collect(world, eval_cases(world) * 8, "energy", seed=2, detour_prob=0.2, progress=False)
    demo = expert.save(data, tmp_path / "demo.npz")
    wind, od = inputs
    args = Args(winds=[str(wind)], eval_winds=[], od=str(od), out=str(tmp_path / "run"), num_envs=64, num_steps=16,
                total_timesteps=64 * 16 * 3, time_budget_s=120, eval_every_s=1e9, checkpoint_every_s=0,
                progress=False, threads=1, seed=3, expert=str(demo), bc_epochs=40, critic_warmup_iters=1,
                dagger_rounds=1, dagger_pairs_per_field=6)
    train(args)
    bc = list(csv.DictReader(open(tmp_path / "run" / "bc.csv")))
    first = [r for r in bc if r["round"] == "0"]
    assert len(first) == 40
    assert float(first[-1]["loss"]) < float(first[0]["loss"])
    # The DAgger round refits on more states: the cloned policy's own.
    second = [r for r in bc if r["round"] == "1"]
    assert second and int(second[0]["states"]) > int(first[0]["states"])
    agent, _ = load_agent_from_checkpoint(tmp_path / "run" / "checkpoint.pt")
    agent.eval()
    with torch.no_grad():
        agree = (agent.logits(torch.as_tensor(data["obs"])).argmax(1).numpy() == data["action"]).mean()
    # 27 actions: chance is under 4 %; the cloned actor follows the expert on most states.
    assert agree > 0.5, agree


def test_expert_actions_lead_to_the_goal_at_the_optimal_cost(world):
    for f, o, d in eval_cases(world):
        plan = world.dijkstra(f, o, d, objective="energy")
        env = teevtol.FlightEnv(world, seed=0, strategy="energy")
        obs = env.reset_to(f, o, d)
        total, steps = 0.0, 0
        while True:
            (a,) = expert.relabel(world, np.array([f]), obs[None, :], "energy")
            assert a >= 0
            obs, _, term, trunc, info = env.step(int(a))
            total += info["move_energy_j"]
            steps += 1
            if term or trunc:
                break
        assert info["cause"] == "success"
        assert total == pytest.approx(plan["total_energy_j"], rel=1e-9)
    # At the destination there is no move to label.
    f, _, d = eval_cases(world)[0]
    assert list(world.expert_actions(f, d, np.array([d], np.int64))) == [-1]
    with pytest.raises(ValueError, match="outside the grid"):
        world.expert_actions(f, d, np.array([[99, 0, 0]], np.int64))
    # Nor any regret: the row is infinite; bad cells and shapes are refused the same way.
    assert np.isinf(world.expert_regrets(f, d, np.array([d], np.int64))).all()
    with pytest.raises(ValueError, match="outside the grid"):
        world.expert_regrets(f, d, np.array([[99, 0, 0]], np.int64))
    with pytest.raises(ValueError, match=r"shape \[N, 3\]"):
        world.expert_regrets(f, d, np.zeros((2, 2), np.int64))


def test_dagger_labels_the_states_a_policy_visits(world):
    cases = eval_cases(world)
    rng = np.random.default_rng(0)
    obs, act = expert.dagger_states(world, cases, "energy", lambda o: rng.integers(0, teevtol.N_ACTIONS, len(o)))
    # A random policy crashes soon: at least the start of every episode is labelled.
    assert len(obs) >= len(cases)
    starts = {tuple(np.rint(o[:3]).astype(int)) for o in obs}
    assert all(tuple(c[1]) in starts for c in cases)
    assert act.min() >= 0 and act.max() < teevtol.N_ACTIONS


def test_sampled_dagger_actions_follow_the_softmax_and_are_seeded():
    from teevtol_train.agent import sampled_actions

    class Peaked:
        """Logits with most mass on action 5 and the rest on action 20."""

        def logits(self, obs, mask=None):
            lg = torch.full((obs.shape[0], 27), -30.0)
            lg[:, 5], lg[:, 20] = np.log(0.8), np.log(0.2)
            return lg

    obs = np.zeros((20_000, 22), np.float32)
    a = sampled_actions(Peaked(), obs, torch.Generator().manual_seed(7))
    assert set(np.unique(a)) == {5, 20}
    assert abs((a == 20).mean() - 0.2) < 0.01
    b = sampled_actions(Peaked(), obs, torch.Generator().manual_seed(7))
    assert (a == b).all()
