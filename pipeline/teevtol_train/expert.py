"""Expert demonstrations from the Rust Dijkstra, for an optional warm start of PPO (``--expert``).

Why: with only the local 22-float observation, PPO alone learns near
time-optimal routes for ``energy`` in strong wind (11-13 % above the
Dijkstra energy on the training fields, measured), while the energy optimum
dives into the street canyons at ground level, a detour PPO's exploration
does not find. Demonstrations show it. The recipe is DAPG's (Rajeswaran et
al., 2018): behaviour cloning first, then PPO with a decaying cloning term
(``Args.bc_coef``), so the environment's reward still decides.

A demonstration is an episode of the Rust env (``teevtol.FlightEnv``) that
follows the strategy's Dijkstra path for a training OD pair; every
observation is the env's own. With probability ``detour_prob`` per step the
episode instead takes a random safe move and the Dijkstra path is replanned
from where it lands (DART-style noise), so the data also shows how to get
back on track from states the optimal path never visits.

    python -m teevtol_train.expert --strategy energy --winds a.h5 b.h5 --od od.json --out runs/expert.npz
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np
import teevtol

# Weighted Dijkstra objective equivalent to the `all` reward's energy and time
# weights: w·E_J + (1−w)·T ∝ α1·E_kJ + α2·T with w/(1−w) = (α1/1000)/α2.
def objective_of(strategy: str, alpha_energy_per_kj: float = 3.5, alpha_time_per_s: float = 1.25):
    if strategy == "energy":
        return "energy", None
    if strategy == "time":
        return "time", None
    r = (alpha_energy_per_kj / 1000.0) / alpha_time_per_s
    return "weighted", r / (1.0 + r)


def _action_of(a: np.ndarray, b: np.ndarray) -> int:
    return int(teevtol.action_index(*(int(x) for x in (b - a))))


def collect(world, pairs: list[tuple[int, tuple, tuple]], strategy: str, seed: int = 0, detour_prob: float = 0.1,
            max_detours: int = 4, progress: bool = True) -> dict[str, np.ndarray]:
    """(obs float32 [N, 22], action int64 [N]) of demonstrations on ``pairs`` = [(field, origin, dest)]."""
    objective, weight = objective_of(strategy)
    rng = np.random.default_rng(seed)
    env = teevtol.FlightEnv(world, seed=seed, strategy=strategy)
    obs_out, act_out = [], []
    stats = {"episodes": 0, "success": 0, "detours": 0, "replans": 0, "unreachable": 0}
    t0 = time.time()
    it = pairs
    if progress:
        from tqdm import tqdm

        it = tqdm(pairs, desc=f"expert {strategy}", unit="ep")

    def plan_from(field, cell, dest):
        return world.dijkstra(field, tuple(int(x) for x in cell), dest, objective=objective, weight=weight)

    for field, origin, dest in it:
        plan = plan_from(field, origin, dest)
        if plan is None:
            stats["unreachable"] += 1
            continue
        stats["episodes"] += 1
        obs = env.reset_to(field, origin, dest)
        cells, k, detours = np.asarray(plan["cells"]), 0, 0
        cell = np.asarray(origin)
        while True:
            if detours < max_detours and rng.random() < detour_prob:
                safe = [a for a in range(teevtol.N_ACTIONS) if a != teevtol.STAY_ACTION
                        and world.move_cost(field, tuple(int(x) for x in cell), a) is not None]
                action = int(rng.choice(safe))
                detours += 1
                stats["detours"] += 1
                expert = False
            else:
                action = _action_of(cells[k], cells[k + 1])
                expert = True
            if expert:
                obs_out.append(obs)
                act_out.append(action)
            obs, _, terminated, truncated, info = env.step(action)
            cell = cell + teevtol.ACTION_OFFSETS[action]
            if terminated or truncated:
                stats["success"] += info.get("cause") == "success"
                break
            if expert:
                k += 1
            else:
                plan = plan_from(field, cell, dest)
                stats["replans"] += 1
                if plan is None:
                    break
                cells, k = np.asarray(plan["cells"]), 0
    stats["wall_s"] = round(time.time() - t0, 1)
    print(f"expert {strategy}: {stats}, {len(act_out)} labelled states")
    return {"obs": np.asarray(obs_out, np.float32), "action": np.asarray(act_out, np.int64), "stats": stats}


def relabel(world, fields: np.ndarray, obs: np.ndarray, strategy: str) -> np.ndarray:
    """The expert's action (int64, -1 for none) at each observation's cell towards its destination.

    Observation columns 0-2 are the current cell and 3-5 the destination
    (DESIGN.md); one reverse Dijkstra per (field, destination) labels all
    its states (``World.expert_actions``).
    """
    objective, weight = objective_of(strategy)
    cells = np.rint(obs[:, 0:3]).astype(np.int64)
    dests = np.rint(obs[:, 3:6]).astype(np.int64)
    labels = np.full(len(obs), -1, np.int64)
    keys = np.concatenate([fields[:, None], dests], axis=1)
    uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
    # Rows of each (field, destination) group as slices of one stable sort.
    order = np.argsort(inverse.ravel(), kind="stable")
    bounds = np.searchsorted(inverse.ravel()[order], np.arange(len(uniq) + 1))
    for g, (f, dx, dy, dz) in enumerate(uniq):
        rows = order[bounds[g]:bounds[g + 1]]
        labels[rows] = world.expert_actions(int(f), (int(dx), int(dy), int(dz)), cells[rows], objective=objective,
                                            weight=weight)
    return labels


def dagger_states(world, pairs: list[tuple[int, tuple, tuple]], strategy: str, act) -> tuple[np.ndarray, np.ndarray]:
    """One DAgger round: the states ``act`` (obs [N, 22] → actions [N]) visits on ``pairs``, with the expert's labels.

    The policy flies every pair at once in the Rust vector env (evaluation
    mode, one episode each); each observation it meets before its episode
    ends is labelled by :func:`relabel`. Returns (obs float32, action int64),
    states without a label left out.
    """
    ev = teevtol.UrbanWindVectorEnv.evaluation(world, pairs, strategy=strategy)
    fields_of = np.asarray([f for f, _, _ in pairs], np.int64)
    obs, _ = ev.reset()
    seen_obs, seen_fields = [], []
    while not ev.all_finished:
        live = ~np.asarray(ev.finished, bool)
        seen_obs.append(np.asarray(obs, np.float32)[live])
        seen_fields.append(fields_of[live])
        obs, *_ = ev.step(act(np.ascontiguousarray(obs, np.float32)))
    o, f = np.concatenate(seen_obs), np.concatenate(seen_fields)
    labels = relabel(world, f, o, strategy)
    keep = labels >= 0
    return o[keep], labels[keep]


def training_pairs(train_od: str, world, n_per_field: int, seed: int) -> list[tuple[int, tuple, tuple]]:
    """OD pairs of the training OD set's stages (the PPO trainer's own draw), ``n_per_field`` per field."""
    od = json.loads(Path(train_od).read_text())
    pool = [p for stage in ("near", "mid", "far") for p in od["pools"][stage]]
    rng = np.random.default_rng(seed)
    out = []
    for f in range(world.n_fields):
        for i in rng.choice(len(pool), min(n_per_field, len(pool)), replace=False):
            p = pool[i]
            out.append((f, tuple(p["origin"]), tuple(p["dest"])))
    return out


def save(data: dict, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp.npz")
    np.savez_compressed(tmp, obs=data["obs"], action=data["action"], stats=json.dumps(data["stats"]))
    os.replace(tmp, path)
    return path


def main(argv: list[str] | None = None) -> None:
    from .envs import make_world, training_od

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--strategy", default="energy", choices=["energy", "time", "all"])
    ap.add_argument("--winds", nargs="+", required=True)
    ap.add_argument("--od", required=True)
    ap.add_argument("--out", required=True, help="output .npz")
    ap.add_argument("--pairs-per-field", type=int, default=400)
    ap.add_argument("--detour-prob", type=float, default=0.1)
    ap.add_argument("--eval-pair-fraction", type=float, default=0.25)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    out = Path(a.out)
    t0 = time.time()
    train_od = training_od(a.od, a.eval_pair_fraction, out.parent)
    world = make_world(a.winds, train_od, {}, "")
    data = collect(world, training_pairs(train_od, world, a.pairs_per_field, a.seed), a.strategy, a.seed,
                   a.detour_prob)
    save(data, out)
    print(f"wrote {out} ({len(data['action'])} states) in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
