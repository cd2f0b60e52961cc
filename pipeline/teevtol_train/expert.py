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

    The current cell and the destination are read through the layout's named
    ranges (``teevtol.OBS_SLICES``); one reverse Dijkstra per (field,
    destination) labels all its states (``World.expert_actions``).
    """
    objective, weight = objective_of(strategy)
    cells = np.rint(obs[:, teevtol.OBS_SLICES["cell"]]).astype(np.int64)
    dests = np.rint(obs[:, teevtol.OBS_SLICES["dest"]]).astype(np.int64)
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


# The `all` expert: the weighted-sum Dijkstra optimum at this energy weight (energy_j·w + time_s·(1−w)).
# Measured over 24 pool pairs on D000-S08 / D090-S16: w = 3e-4 gives +1.7 / +3.6 % energy and
# +0.8 / +1.9 % time over the single-objective optima, w = 1e-3 gives +0.6 / +0.5 % and
# +1.7 / +4.2 %; the reward-equivalent w = 2.8e-3 is +0.1 / +0.0 % energy, +2.8 / +5.4 % time, i.e.
# the energy optimum. 5e-4 sits at the knee of the (L-shaped) front: a weighted-sum optimum lies on
# the exact front by construction, between the energy and time optima on both costs.
ALL_WEIGHT = 5e-4
# The `energy` expert: the weighted-sum optimum at w = 1e-3 rather than the pure energy optimum
# (+0.6 / +0.5 % energy on the pairs above), whose paths meander through the weak wind near the
# ground for fractions of a percent and are hard to imitate from obs v1. Measured 2026-12-20 on the
# population (masked, trained / held-out / unseen, same recipe and budget): pure energy expert
# 99.8 / 97.9 / 99.3 % success, mean energy gaps 12.0 / 45.3 / 37.2 %; w = 1e-3 99.9 / 99.0 / 99.2 %,
# 9.9 / 33.9 / 31.5 % (gaps against the pure energy optimum; PPO's reward stays energy-only).
ENERGY_WEIGHT = 1e-3


def expert_objective(strategy: str) -> tuple[str, float | None]:
    """The Dijkstra objective the strategy's expert follows (``all``: the knee, ALL_WEIGHT;
    ``energy``: ENERGY_WEIGHT, next to the energy optimum)."""
    if strategy == "all":
        return "weighted", ALL_WEIGHT
    if strategy == "energy":
        return "weighted", ENERGY_WEIGHT
    return objective_of(strategy)


def grid_cells(world) -> np.ndarray:
    """Every cell [i, j, k] in flat index order (i fastest), int64 [n_cells, 3]."""
    nx, ny, nz = world.grid_shape
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    return np.stack([i.ravel(), j.ravel(), k.ravel()], 1).astype(np.int64)


def table_key(strategy: str, field: int, dest) -> tuple[int, tuple]:
    """Move times do not depend on the wind (a constant per action), so the time expert's table
    for a destination serves every field."""
    return (0 if strategy == "time" else int(field), tuple(int(x) for x in dest))


def label_tables(world, pairs: list[tuple[int, tuple, tuple]], strategy: str, threads: int = 2) -> dict:
    """{(field, dest): int8 [n_cells]}: the expert's action from every cell towards ``dest`` (-1 at
    ``dest`` or unreachable), one reverse Dijkstra per key (the bindings release the GIL, so
    ``threads`` run at once)."""
    from concurrent.futures import ThreadPoolExecutor

    objective, weight = expert_objective(strategy)
    cells = grid_cells(world)
    keys = sorted({table_key(strategy, f, d) for f, _, d in pairs})

    def one(key):
        return world.expert_actions(key[0], key[1], cells, objective=objective, weight=weight).astype(np.int8)

    with ThreadPoolExecutor(max(threads, 1)) as ex:
        return dict(zip(keys, ex.map(one, keys)))


def regret_labels(world, pairs: list[tuple[int, tuple, tuple]], rows: np.ndarray, obs: np.ndarray, strategy: str,
                  threads: int = 2) -> np.ndarray:
    """Soft labels of the states ``fly`` returned: float32 [M, 27], each action's regret under the
    strategy's expert objective (``World.expert_regrets``: in units of the cheapest legal move from
    the state; 0 for the expert's action, inf for an illegal one). One reverse Dijkstra per
    (field, destination) of the states, ``threads`` at once."""
    from concurrent.futures import ThreadPoolExecutor

    objective, weight = expert_objective(strategy)
    cells = np.rint(obs[:, teevtol.OBS_SLICES["cell"]]).astype(np.int64)
    keys = [table_key(strategy, *pairs[r][::2]) for r in range(len(pairs))]
    groups: dict = {}
    for i, r in enumerate(rows):
        groups.setdefault(keys[r], []).append(i)
    out = np.full((len(obs), teevtol.N_ACTIONS), np.inf, np.float32)

    def one(item):
        (f, d), idx = item
        idx = np.asarray(idx)
        return idx, world.expert_regrets(f, d, np.ascontiguousarray(cells[idx]), objective=objective, weight=weight)

    with ThreadPoolExecutor(max(threads, 1)) as ex:
        for idx, reg in ex.map(one, groups.items()):
            out[idx] = reg
    return out


def fly(world, pairs, strategy: str, tables: dict, act=None, detour_prob: float = 0.0, seed: int = 0,
        max_states: int = 300):
    """Flies every pair at once (evaluation vector env, masked) and returns the states visited
    with the expert's labels: (obs float32 [M, W], mask bool [M, 27], action int64 [M], paths,
    rows int64 [M]: the index in ``pairs`` of the episode each state belongs to).

    ``act(obs, mask) -> actions`` is the policy flown (DAgger); ``None`` flies the expert itself,
    taking a random legal move instead with probability ``detour_prob`` per step (DART-style
    noise: the data also shows the way back from states the optimal path never visits).
    At most ``max_states`` states are kept per episode (a looping policy would otherwise fill the
    data with one loop), and flying stops once every live episode is past that.
    """
    ev = teevtol.UrbanWindVectorEnv.evaluation(world, pairs, strategy=strategy)
    nx, ny, _ = world.grid_shape
    cell_cols = teevtol.OBS_SLICES["cell"]
    keys = list(tables)
    tab = np.stack([tables[k] for k in keys])
    index = {k: i for i, k in enumerate(keys)}
    rows = np.asarray([index[table_key(strategy, f, d)] for f, _, d in pairs])
    rng = np.random.default_rng(seed)
    obs, _ = ev.reset()
    out_obs, out_mask, out_act, out_rows = [], [], [], []
    steps = 0
    while not ev.all_finished and steps < max_states:
        steps += 1
        mask = ev.action_masks()
        c = np.rint(obs[:, cell_cols]).astype(np.int64)
        label = tab[rows, (c[:, 2] * ny + c[:, 1]) * nx + c[:, 0]].astype(np.int64)
        keep = ~np.asarray(ev.finished, bool) & (label >= 0)
        out_obs.append(np.asarray(obs, np.float32)[keep])
        out_mask.append(mask[keep])
        out_act.append(label[keep])
        out_rows.append(np.flatnonzero(keep))
        if act is None:
            a = np.where(label >= 0, label, teevtol.STAY_ACTION)
            detour = np.flatnonzero(rng.random(len(a)) < detour_prob)
            for r in detour:
                legal = np.flatnonzero(mask[r])
                legal = legal[legal != teevtol.STAY_ACTION]
                if len(legal):
                    a[r] = rng.choice(legal)
        else:
            a = act(np.ascontiguousarray(obs, np.float32), mask)
        obs, *_ = ev.step(np.asarray(a, np.int64))
    paths = ev.paths()
    for p, done in zip(paths, np.asarray(ev.finished, bool)):
        if not done:
            p["cause"] = "unfinished"
    return (np.concatenate(out_obs), np.concatenate(out_mask), np.concatenate(out_act), paths,
            np.concatenate(out_rows))


def expert_pairs(od_path: str, world, strategy: str, dests_per_field: int, pairs_per_dest: int,
                 seed: int) -> list[tuple[int, tuple, tuple]]:
    """Fresh pairs for the expert on every field: ``dests_per_field`` destinations, each with
    ``pairs_per_dest`` origins spread over the three distance classes, so one reverse Dijkstra
    (``label_tables``) labels several flights (for ``time`` the destinations are shared by all
    fields, whose tables are the same)."""
    out = []
    for f in range(world.n_fields):
        fs = seed * 1000 + (0 if strategy == "time" else f)
        dests = [tuple(p["dest"]) for p in fresh_pairs(od_path, world, dests_per_field, fs)["near"]]
        n = max(dests_per_field * pairs_per_dest // 3, 1)
        for cls in fresh_pairs(od_path, world, n, seed * 1000 + f + 7, dests=dests).values():
            out += [(f, tuple(p["origin"]), tuple(p["dest"])) for p in cls]
    return out


_FREE_CACHE: dict = {}


def fresh_pairs(od_path: str, world, n_per_class: int, seed: int, dests: list | None = None) -> dict[str, list[dict]]:
    """Fresh random OD pairs per distance class over all free cells of the OD set's flight band,
    for training: never a pair of the evaluation population (the OD set's ``population`` key,
    when present) nor OD1-3, compared exactly (origin and dest)."""
    od = json.loads(Path(od_path).read_text())
    grid = od["grid"]
    spacing, origin = np.asarray(grid["spacing"], float), np.asarray(grid["origin"], float)
    lo, hi = od["altitude_m"]
    nz = world.grid_shape[2]
    ks = [k for k in range(nz) if lo <= origin[2] + (k + 0.5) * spacing[2] <= hi]
    key = (od_path, world.grid_shape, tuple(ks))
    if key not in _FREE_CACHE:
        cells = grid_cells(world)
        cells = cells[np.isin(cells[:, 2], ks)]
        # Every field shares the city's solid mask (World checks each OD cell against all of them).
        free = np.array([world.move_cost(0, tuple(int(x) for x in c), teevtol.STAY_ACTION) is not None
                         for c in cells])
        _FREE_CACHE[key] = cells[free]
    cells = _FREE_CACHE[key]
    dest_cells = cells if not dests else np.asarray(dests, np.int64)
    reserved = {(tuple(p["origin"]), tuple(p["dest"])) for p in od.get("eval", [])}
    for cls_pairs in (od.get("population") or {}).values():
        if isinstance(cls_pairs, list):
            reserved |= {(tuple(p["origin"]), tuple(p["dest"])) for p in cls_pairs}
    rng = np.random.default_rng(seed)
    out = {}
    for cls in ("near", "mid", "far"):
        b_lo, b_hi = od["bounds_m"][cls]
        found, seen = [], set()
        tries = 0
        while len(found) < n_per_class and tries < 2000:
            tries += 1
            o = cells[rng.integers(len(cells), size=4096)]
            d = dest_cells[rng.integers(len(dest_cells), size=4096)]
            dist = np.linalg.norm((o - d) * spacing, axis=1)
            for oo, dd, m in zip(o[(dist >= b_lo) & (dist < b_hi)], d[(dist >= b_lo) & (dist < b_hi)],
                                 dist[(dist >= b_lo) & (dist < b_hi)]):
                key = (tuple(int(x) for x in oo), tuple(int(x) for x in dd))
                if key in reserved or key in seen:
                    continue
                seen.add(key)
                found.append({"origin": list(key[0]), "dest": list(key[1]), "distance_m": float(m),
                              "origin_area": 0, "dest_area": 0})
                if len(found) == n_per_class:
                    break
        out[cls] = found
    return out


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
    extra = {k: data[k] for k in ("mask", "regrets") if data.get(k) is not None}
    np.savez_compressed(tmp, obs=data["obs"], action=data["action"], stats=json.dumps(data["stats"]), **extra)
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
