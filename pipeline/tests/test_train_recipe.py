"""Issue 10's training recipe: fresh pairs that never touch the evaluation population or OD1-3,
the masked distribution (MaskablePPO), relative features inside the exported graph, the dynamo
exporter against the TorchScript one, the expert's label tables, and a tiny masked end-to-end run."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import pytest
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
teevtol = pytest.importorskip("teevtol")

from teevtol_train import expert  # noqa: E402
from teevtol_train.agent import MASKED_LOGIT, REVERSAL_PENALTY, Agent, obs_columns, reversal_columns  # noqa: E402
from teevtol_train.export import export_agent  # noqa: E402
from teevtol_train.testing import random_observations, trained_like  # noqa: E402


def _keys(pairs: dict) -> set:
    return {(tuple(p["origin"]), tuple(p["dest"])) for cls in pairs.values() for p in cls}


def test_fresh_pairs_are_in_their_class_and_never_population_or_eval_pairs(inputs, world, tmp_path):
    _, od = inputs
    first = expert.fresh_pairs(str(od), world, 20, seed=5)
    d = json.loads(Path(od).read_text())
    for cls, pairs in first.items():
        lo, hi = d["bounds_m"][cls]
        assert len(pairs) == 20 and all(lo <= p["distance_m"] < hi for p in pairs)
        for p in pairs:
            for c in (p["origin"], p["dest"]):
                assert world.move_cost(0, tuple(c), teevtol.STAY_ACTION) is not None, c
    # Declare some of them the evaluation population (and one an OD pair): the same seed must now avoid them.
    taken = {cls: pairs[:5] for cls, pairs in first.items()}
    d["population"] = {"seed": 1, **taken}
    d["eval"][0].update(origin=first["far"][6]["origin"], dest=first["far"][6]["dest"])
    od2 = tmp_path / "od_pop.json"
    od2.write_text(json.dumps(d))
    expert._FREE_CACHE.clear()
    again = expert.fresh_pairs(str(od2), world, 20, seed=5)
    reserved = _keys(taken) | {(tuple(first["far"][6]["origin"]), tuple(first["far"][6]["dest"]))}
    assert not (_keys(again) & reserved)
    assert len(_keys(again)) == 60
    assert _keys(expert.fresh_pairs(str(od2), world, 20, seed=5)) == _keys(again), "reproducible from the seed"


def test_masked_distribution_samples_only_legal_actions_with_finite_entropy():
    torch.manual_seed(0)
    agent = Agent(teevtol.OBS_DIM, teevtol.N_ACTIONS, 16).eval()
    obs = torch.randn(256, teevtol.OBS_DIM)
    mask = torch.rand(256, teevtol.N_ACTIONS) < 0.3
    mask[:, teevtol.STAY_ACTION] = True
    action, logprob, entropy, _ = agent.get_action_and_value(obs, mask=mask)
    assert mask[torch.arange(256), action].all()
    assert torch.isfinite(logprob).all() and torch.isfinite(entropy).all()
    # The masked distribution is the softmax over the legal actions alone.
    logits = agent.logits(obs)
    want = torch.log_softmax(logits.masked_fill(~mask, -torch.inf), 1)[torch.arange(256), action]
    assert torch.allclose(logprob, want, atol=1e-5)
    unmasked_entropy = agent.get_action_and_value(obs, action)[2]
    assert (entropy <= unmasked_entropy + 1e-6).all()
    assert (agent.logits(obs, mask)[~mask] == MASKED_LOGIT).all()


def test_relative_features_are_in_the_exported_graph(world, tmp_path):
    obs = random_observations(world, 20)
    torch.manual_seed(1)
    agent = trained_like(Agent(teevtol.OBS_DIM, teevtol.N_ACTIONS, 32, dropout=0.02,
                                rel_columns=obs_columns()), obs)
    feats = agent.featurize(obs)
    cell, dest = obs_columns()
    rel = obs[:, dest] - obs[:, cell]
    np.testing.assert_allclose(feats[:, teevtol.OBS_DIM:teevtol.OBS_DIM + 3], rel)
    np.testing.assert_allclose(feats[:, teevtol.OBS_DIM + 3], np.linalg.norm(rel, axis=1), rtol=1e-6)
    path = export_agent(agent, tmp_path / "rel.onnx", {"teevtol.strategy": "energy", "teevtol.train_fields": "A"})
    m = onnx.load(path)
    assert [d.dim_value for d in m.graph.input[0].type.tensor_type.shape.dim][1] == teevtol.OBS_DIM
    logits = ort.InferenceSession(str(path)).run(["logits"], {"obs": obs})[0]
    with torch.no_grad():
        want = agent.logits(torch.as_tensor(obs)).numpy()
    assert np.abs(logits - want).max() < 1e-4
    assert (logits.argmax(1) == want.argmax(1)).all()
    assert {p.key: p.value for p in m.metadata_props}["teevtol.train_fields"] == "A"


def test_dynamo_export_matches_the_torchscript_export(world, tmp_path):
    """Re-exporting a policy through the current exporter changes no output (the previous
    exporter, TorchScript, is the reference)."""
    obs = random_observations(world, 20)
    torch.manual_seed(2)
    agent = trained_like(Agent(teevtol.OBS_DIM, teevtol.N_ACTIONS, 64, dropout=0.02), obs)
    new = export_agent(agent, tmp_path / "dynamo.onnx", {"teevtol.strategy": "time"})
    assert onnx.load(new).opset_import[0].version >= 18
    from teevtol_train.agent import ExportedPolicy

    old = tmp_path / "torchscript.onnx"
    torch.onnx.export(ExportedPolicy(agent).eval(), (torch.zeros(2, teevtol.OBS_DIM),), str(old),
                      input_names=["obs"], output_names=["logits", "value"],
                      dynamic_axes={"obs": {0: "N"}, "logits": {0: "N"}, "value": {0: "N"}}, opset_version=17,
                      dynamo=False)
    a = ort.InferenceSession(str(new)).run(None, {"obs": obs})
    b = ort.InferenceSession(str(old)).run(None, {"obs": obs})
    assert np.abs(a[0] - b[0]).max() < 1e-5 and np.abs(a[1] - b[1]).max() < 1e-5
    assert (a[0].argmax(1) == b[0].argmax(1)).all()


@pytest.mark.parametrize("strategy", ["energy", "time", "all"])
def test_expert_tables_fly_the_dijkstra_optimum(inputs, world, strategy):
    _, od = inputs
    pairs = expert.expert_pairs(str(od), world, strategy, dests_per_field=2, pairs_per_dest=3, seed=1)
    tables = expert.label_tables(world, pairs, strategy)
    obs, mask, act, paths, _ = expert.fly(world, pairs, strategy, tables)
    assert all(p["cause"] == "success" for p in paths)
    assert mask[np.arange(len(act)), act].all(), "the expert's action is always legal"
    objective, weight = expert.expert_objective(strategy)
    for (f, o, d), p in zip(pairs, paths):
        ref = world.dijkstra(f, o, d, objective=objective, weight=weight)
        if objective == "weighted":
            def weighted(r):
                return weight * r["total_energy_j"] + (1.0 - weight) * r["total_time_s"]

            assert weighted(p) == pytest.approx(weighted(ref), rel=1e-9)
        else:
            cost = {"energy": "total_energy_j", "time": "total_time_s"}[objective]
            assert p[cost] == pytest.approx(ref[cost], rel=1e-9)


@pytest.mark.parametrize("version", [2, 3, 4])
def test_layout_features_are_in_the_exported_graph(inputs, tmp_path, version):
    """Observation layouts 2 to 4: each move's progress and its energy above the cheapest legal
    move are computed in the first layer (layout 3: also each look-ahead energy above it, layout
    4: also each profile energy), the export takes the layout's width and says its obs_version."""
    wind, od = inputs
    world_v = teevtol.World.from_assets([str(wind)], od=str(od), config={"env": {"obs_version": version}})
    obs = random_observations(world_v, 20)
    width = teevtol.OBS_DIMS[version]
    assert obs.shape[1] == width
    torch.manual_seed(3)
    agent = trained_like(Agent(width, teevtol.N_ACTIONS, 32, dropout=0.02, rel_columns=obs_columns(width)), obs)
    feats = agent.featurize(obs)
    cell, dest = obs_columns()
    rel = obs[:, dest] - obs[:, cell]
    offsets = teevtol.ACTION_OFFSETS.astype(np.float32)
    progress = np.linalg.norm(rel, axis=1)[:, None] - np.linalg.norm(rel[:, None, :] - offsets[None], axis=2)
    base = width + 7
    np.testing.assert_allclose(feats[:, base:base + 27], progress, atol=1e-5)
    energy = obs[:, teevtol.OBS_SLICES["move_energy"]]
    legal = obs[:, teevtol.OBS_SLICES["move_legal"]] > 0.5
    cheapest = np.where(legal, energy, np.inf).min(1, keepdims=True)
    above = energy - cheapest
    np.testing.assert_allclose(feats[:, base + 27:base + 54], above, atol=1e-6)
    assert (above[legal] >= 0).all() and np.isclose(above[legal], 0).any()
    if version >= 3:
        rays = obs[:, teevtol.OBS_SLICES["ray_energy"]]
        np.testing.assert_allclose(feats[:, base + 54:base + 54 + rays.shape[1]], rays - cheapest, atol=1e-5)
    if version >= 4:
        profile = obs[:, teevtol.OBS_SLICES["profile_energy"]]
        np.testing.assert_allclose(feats[:, base + 135:base + 215], profile - cheapest, atol=1e-5)
    assert feats.shape[1] == base + 54 + (81 if version >= 3 else 0) + (80 if version >= 4 else 0)
    path = export_agent(agent, tmp_path / f"v{version}.onnx", {"teevtol.strategy": "energy"})
    m = onnx.load(path)
    assert [d.dim_value for d in m.graph.input[0].type.tensor_type.shape.dim][1] == width
    assert {p.key: p.value for p in m.metadata_props}["teevtol.obs_version"] == str(version)
    logits = ort.InferenceSession(str(path)).run(["logits"], {"obs": obs})[0]
    with torch.no_grad():
        want = agent.logits(torch.as_tensor(obs)).numpy()
    assert np.abs(logits - want).max() < 1e-4


def test_no_reversal_lowers_exactly_the_undoing_move_in_torch_and_in_the_exported_graph(inputs, tmp_path):
    """agent.NoReversal: after a move d the action of -d drops by REVERSAL_PENALTY and nothing
    else changes; before the first move and after a hover nothing changes; a dead end (only the
    undoing move legal) still takes it; cloning's logits (prior=False) are the raw ones; the
    exported graph does the same."""
    wind, od = inputs
    world_v = teevtol.World.from_assets([str(wind)], od=str(od), config={"env": {"obs_version": 3}})
    obs = random_observations(world_v, 20)
    width = teevtol.OBS_DIMS[3]
    torch.manual_seed(4)
    agent = trained_like(Agent(width, teevtol.N_ACTIONS, 32, dropout=0.02, rel_columns=obs_columns(width),
                               no_reversal=reversal_columns(width)), obs)
    last = obs[:, teevtol.OBS_SLICES["last_move"]]
    offsets = teevtol.ACTION_OFFSETS
    moved = np.abs(last).sum(1) > 0
    assert moved.sum() > 100 and (~moved).sum() > 10
    with torch.no_grad():
        x = torch.as_tensor(obs)
        with_prior, raw = agent.logits(x).numpy(), agent.logits(x, prior=False).numpy()
    for row in range(len(obs)):
        want = raw[row].copy()
        if moved[row]:
            undo = [a for a in range(teevtol.N_ACTIONS) if (offsets[a] == -last[row]).all()]
            assert len(undo) == 1 and undo[0] != teevtol.STAY_ACTION
            want[undo[0]] -= REVERSAL_PENALTY
        np.testing.assert_allclose(with_prior[row], want, atol=1e-2)
    assert (with_prior.argmax(1) != raw.argmax(1)).sum() < moved.sum(), "only undoing choices change"
    # A dead end: every move but the undoing one illegal; it is still the one chosen.
    row = int(np.flatnonzero(moved)[0])
    undo = int(np.flatnonzero((offsets == -last[row]).all(1))[0])
    dead_end = torch.zeros(1, teevtol.N_ACTIONS, dtype=torch.bool)
    dead_end[0, undo] = True
    assert int(agent.logits(x[row:row + 1], dead_end).argmax(1)) == undo
    path = export_agent(agent, tmp_path / "norev.onnx", {"teevtol.strategy": "energy"})
    logits = ort.InferenceSession(str(path)).run(["logits"], {"obs": obs})[0]
    assert np.abs(logits - with_prior).max() < 1e-2
    assert (logits.argmax(1) == with_prior.argmax(1)).all()
    with pytest.raises(ValueError, match="layout >= 2"):
        reversal_columns(teevtol.OBS_DIM)


@pytest.mark.parametrize("strategy", ["energy", "all"])
def test_regret_labels_rank_every_move_against_the_experts(inputs, world, strategy):
    """Soft labels: the expert's own action has regret 0, every move the mask forbids is infinite,
    the rest are finite and not negative; a move's regret matches flying it and then the
    expert's optimum from where it lands (weighted objective, in units of the cheapest move)."""
    _, od = inputs
    pairs = expert.expert_pairs(str(od), world, strategy, dests_per_field=2, pairs_per_dest=3, seed=4)
    tables = expert.label_tables(world, pairs, strategy)
    obs, mask, act, paths, rows = expert.fly(world, pairs, strategy, tables)
    assert rows.shape == act.shape and rows.max() < len(pairs)
    reg = expert.regret_labels(world, pairs, rows, obs, strategy)
    assert reg.shape == (len(act), teevtol.N_ACTIONS)
    assert (reg[np.arange(len(act)), act] == 0).all()
    assert np.isinf(reg[~mask]).all()
    finite = np.isfinite(reg)
    assert (reg[finite] >= 0).all() and (finite.sum(1) >= 2).all()
    objective, weight = expert.expert_objective(strategy)

    def cost(r):
        return weight * r["total_energy_j"] + (1.0 - weight) * r["total_time_s"]

    cells = np.rint(obs[:, teevtol.OBS_SLICES["cell"]]).astype(int)
    checked = 0
    for i in range(0, len(act), max(len(act) // 15, 1)):
        f, _, dest = pairs[rows[i]]
        c = tuple(int(x) for x in cells[i])
        a = int(np.flatnonzero(finite[i] & (reg[i] > 0))[0])
        n = tuple(int(x) for x in cells[i] + teevtol.ACTION_OFFSETS[a])
        best = world.dijkstra(f, c, tuple(dest), objective=objective, weight=weight)
        via = world.dijkstra(f, n, tuple(dest), objective=objective, weight=weight)
        move = world.move_cost(f, c, a)
        step = weight * move["energy_j"] + (1.0 - weight) * move["time_s"]
        cheapest = min(weight * m["energy_j"] + (1.0 - weight) * m["time_s"]
                       for b in np.flatnonzero(finite[i])
                       if (m := world.move_cost(f, c, int(b))) is not None)
        want = (step + (cost(via) if n != tuple(dest) else 0.0) - cost(best)) / cheapest
        assert reg[i, a] == pytest.approx(want, rel=1e-4, abs=1e-6), (i, a)
        checked += 1
    assert checked >= 10


def test_soft_targets_weigh_moves_by_regret_and_reduce_to_the_experts_action():
    from teevtol_train.cloning import as_demos, bc_loss, soft_targets

    reg = torch.tensor([[0.0, 0.05, np.inf, 1.0], [0.3, 0.0, 0.0, np.inf]])
    p = soft_targets(reg, 0.05)
    assert torch.allclose(p.sum(1), torch.ones(2))
    assert p[0, 2] == 0 and p[1, 3] == 0
    assert p[0, 0] > p[0, 1] > p[0, 3] and p[1, 1] == p[1, 2]
    assert torch.allclose(p[0, 1] / p[0, 0], torch.tensor(np.exp(-1.0), dtype=torch.float32))
    # A tiny temperature is the cross-entropy on the zero-regret action.
    torch.manual_seed(0)
    agent = Agent(teevtol.OBS_DIM, teevtol.N_ACTIONS, 16).eval()
    torch.nn.init.normal_(agent.actor[-1].weight, std=1.0)  # logits far from uniform
    obs = np.random.default_rng(0).normal(size=(32, teevtol.OBS_DIM)).astype(np.float32)
    act = np.random.default_rng(1).integers(1, teevtol.N_ACTIONS, 32)
    regrets = np.full((32, teevtol.N_ACTIONS), 2.0, np.float32)
    regrets[np.arange(32), act] = 0.0
    regrets[:, 0] = np.inf
    demos = as_demos(obs, act, None, regrets)
    idx = torch.arange(32)
    with torch.no_grad():
        hard = bc_loss(agent, as_demos(obs, act), idx, False)
        soft = bc_loss(agent, demos, idx, False, temperature=1e-3)
        warm = bc_loss(agent, demos, idx, False, temperature=1e6)
        logp = torch.log_softmax(agent.logits(torch.as_tensor(obs)), 1)
    assert float(soft) == pytest.approx(float(hard), rel=1e-4)
    # A hot one is the cross-entropy against all moves with a finite regret alike.
    assert float(warm) == pytest.approx(float(-logp[:, 1:].mean()), rel=1e-4)
    assert float(bc_loss(agent, demos, idx, False, temperature=0.0)) == pytest.approx(float(hard))


@pytest.mark.parametrize("obs_version,bc_temperature,no_reversal", [(1, 0.0, False), (2, 0.0, False),
                                                                     (3, 0.05, True)])
def test_masked_fresh_recipe_end_to_end(inputs, tmp_path, obs_version, bc_temperature, no_reversal):
    from teevtol_train.ppo import Args, train

    wind, od = inputs
    args = Args(winds=[str(wind)], eval_winds=[], od=str(od), out=str(tmp_path / "run"), strategy="all",
                num_envs=64, num_steps=8, total_timesteps=64 * 8 * 2, time_budget_s=600, eval_every_s=1e9,
                checkpoint_every_s=0, progress=False, seed=2, mask_actions=True, rel_features=True,
                fresh_pairs_per_class=10, expert_dests_per_field=3, expert_pairs_per_dest=3, dagger_rounds=1,
                bc_epochs=2, hidden=32, curriculum=False, budget_includes_warm_start=True,
                wind_scales=[1.0, 1.4], obs_version=obs_version, bc_temperature=bc_temperature,
                no_reversal=no_reversal).apply_variant()
    path = train(args)
    model = onnx.load(path)
    meta = {p.key: p.value for p in model.metadata_props}
    assert meta["teevtol.obs_version"] == str(obs_version)
    width = [d.dim_value for d in model.graph.input[0].type.tensor_type.shape.dim][1]
    assert width == teevtol.OBS_DIMS[obs_version]
    assert meta["teevtol.train_fields"] == "D000-S08" and meta["teevtol.masked_training"] == "true"
    # The scaled copy is trained on, but the policy's field classes still name the solved asset.
    assert meta["teevtol.wind_scales"] == "1,1.4"
    assert meta["teevtol.no_reversal"] == str(no_reversal).lower()
    assert (tmp_path / "run" / "policy_bc.onnx").exists()
    demos = np.load(tmp_path / "run" / "demonstrations.npz")
    assert ("regrets" in demos.files) == (bc_temperature > 0)
    if bc_temperature > 0:
        assert demos["regrets"].shape == (len(demos["action"]), teevtol.N_ACTIONS)
    rows = (tmp_path / "run" / "progress.csv").read_text().splitlines()
    assert rows[0].endswith("env_s,inference_s,update_s") and len(rows) == 3
    pools = json.loads((tmp_path / "run" / "train_od.json").read_text())["pools"]
    assert all(len(pools[c]) >= 10 for c in ("near", "mid", "far"))
