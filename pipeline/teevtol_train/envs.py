"""The trainer's view of the Rust environment (``teevtol`` bindings, pipeline/pyext/README.md).

Only plumbing: building worlds, turning the vector env's info dicts into the
few numbers the trainer logs, and the greedy evaluation over the OD set's
evaluation pairs next to the Rust Dijkstra. Every reward, cost, termination,
curriculum decision and shaping bonus comes from Rust.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Callable

import numpy as np
import teevtol


def env_config(args) -> dict:
    """Partial flight config for the env: the user's file (if any) plus the curriculum switch."""
    cfg: dict = {}
    if args.config:
        path = Path(args.config)
        if not path.exists():
            raise SystemExit(f"--config {path}: no such file")
        if path.suffix == ".toml":
            import tomllib

            cfg = tomllib.loads(path.read_text())
        else:
            cfg = json.loads(path.read_text())
    cfg.setdefault("env", {}).setdefault("curriculum", {})["enabled"] = bool(args.curriculum)
    cfg["env"].setdefault("reward", {})["alpha_distance"] = float(args.alpha_distance)
    cfg["env"]["obs_version"] = int(getattr(args, "obs_version", teevtol.OBS_VERSION))
    return cfg


def training_od(od_path: str, eval_pair_fraction: float, out_dir: Path, near_m: tuple[float, float] = (20.0, 150.0),
                max_near: int = 256) -> str:
    """The training OD set: a short first stage, the city's pools after it, the evaluation pairs mixed in.

    Stage training only works if the first stage can be solved by exploring:
    the city's "near" pairs (150-400 m, 15-40 cells) are almost never reached
    by a random policy, while pairs of 2-15 cells are (measured on the
    synthetic smoke world). So the training stages are

    * near: pairs of the OD set's own endpoints (free cells at flight altitude)
      that lie ``near_m`` apart, at most ``max_near`` of them (seeded choice);
    * mid: the city's near and mid pools (150-800 m);
    * far: the city's far pool (800 m+) together with its mid pool: the env
      draws only from the current stage, and the final stage is where most of
      the training happens, so it must keep the shorter pairs (measured: a
      policy promoted to a far-only stage at 100 % success looped for 250 s on
      the 290 m pair it had solved before);

    and the evaluation pairs join the stage of their distance, and all of them
    the final stage, often enough to be drawn with probability
    ``eval_pair_fraction`` there (the paper trains on its evaluation ODs).
    Only OD data is rearranged here; the env still checks every cell and
    decides promotions.
    """
    od = json.loads(Path(od_path).read_text())
    pools = od["pools"]
    spacing = np.asarray(od["grid"]["spacing"], float)

    def entry(o, d, oa=0, da=0):
        dist = float(np.linalg.norm((np.asarray(o) - np.asarray(d)) * spacing))
        return {"origin": list(o), "dest": list(d), "distance_m": dist, "origin_area": oa, "dest_area": da}

    ends = {}
    for p in pools["near"] + pools["mid"] + pools["far"]:
        ends.setdefault(tuple(p["origin"]), p["origin_area"])
        ends.setdefault(tuple(p["dest"]), p["dest_area"])
    cells = sorted(ends)
    near = []
    for i, a in enumerate(cells):
        for b in cells[i + 1:]:
            d = float(np.linalg.norm((np.asarray(a) - np.asarray(b)) * spacing))
            if near_m[0] <= d < near_m[1]:
                near.append(entry(a, b, ends[a], ends[b]))
                near.append(entry(b, a, ends[b], ends[a]))
    rng = np.random.default_rng(0)
    if len(near) > max_near:
        near = [near[i] for i in sorted(rng.choice(len(near), max_near, replace=False))]
    stages = {"near": near, "mid": pools["near"] + pools["mid"], "far": pools["far"] + pools["mid"]}
    bounds = {"near": list(near_m), "mid": [near_m[1], od["bounds_m"]["far"][0]], "far": od["bounds_m"]["far"]}
    def class_of(pair):
        d = pair["distance_m"]
        return "near" if d < bounds["near"][1] else "mid" if d < bounds["mid"][1] else "far"

    evals = od.get("eval", [])
    targets = [(class_of(p), p) for p in evals] + [("far", p) for p in evals if class_of(p) != "far"]
    per_class = {c: sum(t == c for t, _ in targets) for c in stages}
    base = {c: len(v) for c, v in stages.items()}
    for cls, pair in targets:
        # Together the evaluation pairs of a stage are `eval_pair_fraction` of its draws.
        reps = 0 if eval_pair_fraction <= 0 else max(
            1, round(eval_pair_fraction / (1 - eval_pair_fraction) * max(base[cls], 1) / per_class[cls]))
        stages[cls].extend(entry(pair["origin"], pair["dest"], pair["origin_area"], pair["dest_area"])
                           for _ in range(reps))
    od["pools"] = stages
    od["bounds_m"] = bounds
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "train_od.json"
    path.write_text(json.dumps(od))
    sizes = {k: len(v) for k, v in stages.items()}
    print(f"training OD set {path}: pools {sizes} (near {near_m[0]:.0f}-{near_m[1]:.0f} m from the OD endpoints)")
    return str(path)


def fresh_training_od(args, cfg: dict) -> str:
    """The training OD set of the fresh-pairs recipe (``Args.fresh_pairs_per_class``): per class,
    that many fresh random pairs over the flight band's free cells (``expert.fresh_pairs``: never a
    population pair nor OD1-3), the city's pools, and OD1-3 at ``eval_pair_fraction`` of the draws
    (Table I flies them). One mixed draw over everything (the curriculum is off: the warm start
    already flies every distance)."""
    from .expert import fresh_pairs

    od = json.loads(Path(args.od).read_text())
    world = make_world(args.winds, args.od, cfg, "", allow_unconverged=args.allow_unconverged)
    fresh = fresh_pairs(args.od, world, args.fresh_pairs_per_class, args.seed + 17)
    stages = {c: fresh[c] + od["pools"][c] for c in ("near", "mid", "far")}
    total = sum(len(v) for v in stages.values())
    evals = od.get("eval", [])
    if evals and args.eval_pair_fraction > 0:
        reps = max(1, round(args.eval_pair_fraction / (1 - args.eval_pair_fraction) * total / len(evals)))
        for p in evals:
            stages[p["class"]] += [{k: p[k] for k in ("origin", "dest", "distance_m", "origin_area", "dest_area")}] * reps
    od["pools"] = stages
    od.pop("population", None)
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "train_od.json"
    path.write_text(json.dumps(od))
    print(f"training OD set {path}: pools {({k: len(v) for k, v in stages.items()})} "
          f"({args.fresh_pairs_per_class} fresh pairs per class)", flush=True)
    return str(path)


def make_world(winds: list[str], od: str, cfg: dict, synthetic: str, heldout: bool = False,
               allow_unconverged: bool = False, wind_scales=()):
    """World of wind assets, or (``synthetic`` = "NX,NY,NZ") a seeded synthetic world.

    ``wind_scales``: each asset once per factor, its wind times the factor
    (``World.from_assets``); empty: each asset once, as it is.

    The synthetic world is for smoke tests of the learning code only; its
    held-out variant doubles the wind on the same buildings.
    """
    if synthetic:
        shape = tuple(int(v) for v in synthetic.split(","))
        wind = (8.0, 0.0) if heldout else (4.0, 0.0)
        return teevtol.World.synthetic(shape=shape, wind=wind, n_fields=1 if heldout else 2, n_pairs=16, seed=0,
                                       config=cfg)
    return teevtol.World.from_assets(list(winds), od=od, config=cfg, allow_unconverged=allow_unconverged,
                                     wind_scales=list(wind_scales) or None)


class TrainEnv:
    """The batched Rust env in training mode (auto-reset, curriculum, shaping).

    The PPO loop is CleanRL's, which reads a step as SAME_STEP auto-reset: the
    step that ends an episode already returns the next episode's first
    observation (its ``done`` marks the boundary) and ``info["final_obs"]``
    holds the last one. NEXT_STEP (the vector env's default) would put a
    transition whose action the env ignores into every rollout, so the mode is
    asked for here explicitly.
    """

    def __init__(self, args):
        from gymnasium.vector import AutoresetMode

        cfg = env_config(args)
        if args.synthetic:
            od = ""
        elif getattr(args, "fresh_pairs_per_class", 0) > 0:
            od = fresh_training_od(args, cfg)
        else:
            od = training_od(args.od, args.eval_pair_fraction, Path(args.out))
        self.od_path = od
        self.world = make_world(args.winds, od, cfg, args.synthetic, allow_unconverged=args.allow_unconverged,
                                wind_scales=getattr(args, "wind_scales", ()))
        self.venv = teevtol.UrbanWindVectorEnv(
            self.world, num_envs=args.num_envs, strategy=args.strategy, seed=args.seed, config=cfg,
            autoreset_mode=AutoresetMode.SAME_STEP,
        )
        self.obs_dim, self.n_actions = int(self.venv.single_observation_space.shape[0]), teevtol.N_ACTIONS
        self.spacing = np.asarray(self.world.spacing, np.float32)
        self.start_dist = np.ones(args.num_envs, np.float32)
        self.success_code = teevtol.TERMINATION_NAMES.index("success")

    def _dist_m(self, obs: np.ndarray) -> np.ndarray:
        # Straight-line distance to the destination, by the layout's named ranges (flight::obs).
        cell, dest = teevtol.OBS_SLICES["cell"], teevtol.OBS_SLICES["dest"]
        return np.linalg.norm((obs[:, cell] - obs[:, dest]) * self.spacing, axis=1)

    def reset(self, seed: int) -> np.ndarray:
        obs, _ = self.venv.reset(seed=seed)
        self.start_dist = np.maximum(self._dist_m(obs), 1e-6)
        # The env's arrays are reused by its later steps: the trainer keeps copies.
        return np.array(obs, np.float32)

    def step(self, actions: np.ndarray):
        """(obs, reward, terminated, truncated, finished): copies of the env's reused arrays, and
        one dict per episode that ended (return and success from the env's own episode record,
        ``info["flight"]``; ``remaining_frac``: the distance left at the end over the start's)."""
        obs, rew, term, trunc, info = self.venv.step(actions)
        obs, rew = np.array(obs, np.float32), np.array(rew, np.float64)
        term, trunc = np.array(term, bool), np.array(trunc, bool)
        finished = []
        key = teevtol.INFO_KEY
        if key in info:
            idx = np.nonzero(info["_" + key])[0]
            ep = info[key]
            remaining = self._dist_m(info["final_obs"][idx]) / self.start_dist[idx]
            for k, i in enumerate(idx):
                finished.append(
                    {
                        "return": float(ep["return"][i]),
                        "success": bool(ep["cause"][i] == self.success_code),
                        "remaining_frac": float(remaining[k]),
                    }
                )
            self.start_dist[idx] = np.maximum(self._dist_m(obs[idx]), 1e-6)
        return obs, rew, term, trunc, finished

    def action_masks(self) -> np.ndarray:
        """bool [N, N_ACTIONS]: the legal actions of every env's current cell."""
        return self.venv.action_masks()

    def stage(self) -> int:
        return int(self.venv.stage)

    def set_stage(self, stage: int) -> None:
        self.venv.stage = int(stage)


class EvalSet:
    """Greedy episodes on every evaluation pair of every training and held-out field.

    The Dijkstra references (energy- and time-optimal, Rust planner) are
    computed once; ``gap_pct`` is the strategy's own objective vs its
    Dijkstra (energy for ``energy``, time for ``time``, and for ``all`` the
    mean of the energy and time gaps, the two numbers the paper's Table I
    puts next to Ours-all).
    """

    def __init__(self, args):
        self.strategy = args.strategy
        self.groups = []
        for split, winds in (("train", args.winds), ("heldout", args.eval_winds)):
            if not winds and not args.synthetic:
                continue
            world = make_world(winds, args.od, env_config(args), args.synthetic, heldout=split == "heldout",
                               allow_unconverged=args.allow_unconverged)
            cases, meta = [], []
            for f in range(world.n_fields):
                for pair in world.eval_pairs:
                    cases.append((f, tuple(pair["origin"]), tuple(pair["dest"])))
                    meta.append({"split": split, "field": world.field_names[f], "od": pair["name"],
                                 "ref": self._reference(world, f, pair)})
            self.groups.append((world, cases, meta))

    @staticmethod
    def _reference(world, f: int, pair: dict) -> dict:
        ref = {}
        dijkstra = getattr(world, "dijkstra", None)  # the bindings' planner is landing; NaN until then
        for objective in ("energy", "time"):
            r = None if dijkstra is None else dijkstra(f, tuple(pair["origin"]), tuple(pair["dest"]),
                                                       objective=objective)
            ref[objective] = (r["total_energy_j"], r["total_time_s"]) if r is not None else (math.nan, math.nan)
        return ref

    def rollout(self, act: Callable[[np.ndarray, np.ndarray], np.ndarray]) -> list[dict]:
        """Flies ``act(obs, mask) -> actions`` over every case (mask: bool [N, N_ACTIONS] legal actions)."""
        rows = []
        for world, cases, meta in self.groups:
            ev = teevtol.UrbanWindVectorEnv.evaluation(world, cases, strategy=self.strategy)
            obs, _ = ev.reset()
            while not ev.all_finished:
                obs, *_ = ev.step(act(np.ascontiguousarray(obs, np.float32), ev.action_masks()))
            for m, p in zip(meta, ev.paths()):
                e_kj, t_s = p["total_energy_j"] / 1e3, p["total_time_s"]
                de, dt = m["ref"]["energy"][0] / 1e3, m["ref"]["time"][1]
                success = p["cause"] == "success"
                # The gap rule of `teevtol eval`'s tables (report::eval_table), not restated here:
                # None (logged as NaN) for a failed episode or a missing reference.
                ref = {k: None if math.isnan(v[0]) else (v[0] / 1e3, v[1]) for k, v in m["ref"].items()}
                gap = teevtol.gap_pct(self.strategy, success, e_kj, t_s, ref["energy"], ref["time"])["own"]
                rows.append({
                    "split": m["split"], "field": m["field"], "od": m["od"], "success": success,
                    "cause": p["cause"], "energy_kj": e_kj, "time_s": t_s, "dijkstra_energy_kj": de,
                    "dijkstra_time_s": dt, "gap_pct": math.nan if gap is None else gap,
                })
        return rows
