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
    return cfg


def training_od(od_path: str, eval_pair_fraction: float, out_dir: Path) -> str:
    """The OD set with the evaluation pairs added to their class's pool.

    The paper trains on its evaluation ODs (its stages are "three ODs" near /
    mid / far); we keep the city's pools for generalisation and add each
    evaluation pair to the pool of its class often enough that it is drawn
    with probability ``eval_pair_fraction`` within that stage.
    """
    if eval_pair_fraction <= 0:
        return od_path
    od = json.loads(Path(od_path).read_text())
    pools = od.get("pools", {})
    for pair in od.get("eval", []):
        pool = pools.setdefault(pair["class"], [])
        base = len(pool)
        reps = max(1, round(eval_pair_fraction / (1 - eval_pair_fraction) * max(base, 1)))
        entry = {k: pair[k] for k in ("origin", "dest", "distance_m", "origin_area", "dest_area") if k in pair}
        pool.extend([dict(entry) for _ in range(reps)])
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "train_od.json"
    path.write_text(json.dumps(od))
    return str(path)


def make_world(winds: list[str], od: str, cfg: dict, synthetic: str, heldout: bool = False):
    """World of wind assets, or (``synthetic`` = "NX,NY,NZ") a seeded synthetic world.

    The synthetic world is for smoke tests of the learning code only; its
    held-out variant doubles the wind on the same buildings.
    """
    if synthetic:
        shape = tuple(int(v) for v in synthetic.split(","))
        wind = (8.0, 0.0) if heldout else (4.0, 0.0)
        return teevtol.World.synthetic(shape=shape, wind=wind, n_fields=1 if heldout else 2, n_pairs=16, seed=0,
                                       config_json=json.dumps(cfg))
    return teevtol.World.from_assets(list(winds), od=od, config=cfg)


class TrainEnv:
    """The batched Rust env in training mode (auto-reset, curriculum, shaping)."""

    def __init__(self, args):
        od = "" if args.synthetic else training_od(args.od, args.eval_pair_fraction, Path(args.out))
        cfg = env_config(args)
        self.world = make_world(args.winds, od, cfg, args.synthetic)
        self.venv = teevtol.UrbanWindVectorEnv(
            self.world, num_envs=args.num_envs, strategy=args.strategy, seed=args.seed, config=cfg
        )
        self.obs_dim, self.n_actions = teevtol.OBS_DIM, teevtol.N_ACTIONS
        self.spacing = np.asarray(self.world.spacing, np.float32)
        self.start_dist = np.ones(args.num_envs, np.float32)
        self.success_code = teevtol.TERMINATION_NAMES.index("success")

    def _dist_m(self, obs: np.ndarray) -> np.ndarray:
        # Observation columns 0-2: current cell, 3-5: destination cell (DESIGN.md).
        return np.linalg.norm((obs[:, 0:3] - obs[:, 3:6]) * self.spacing, axis=1)

    def reset(self, seed: int) -> np.ndarray:
        obs, _ = self.venv.reset(seed=seed)
        self.start_dist = np.maximum(self._dist_m(obs), 1e-6)
        return np.ascontiguousarray(obs, np.float32)

    def step(self, actions: np.ndarray):
        obs, rew, term, trunc, info = self.venv.step(actions)
        finished = []
        if "episode" in info:
            mask = info["_episode"]
            ep = info["episode"]
            final = info["final_obs"]
            idx = np.nonzero(mask)[0]
            remaining = self._dist_m(final[idx]) / self.start_dist[idx]
            for k, i in enumerate(idx):
                finished.append(
                    {
                        "return": float(ep["return"][i]),
                        "success": bool(ep["cause"][i] == self.success_code),
                        "remaining_frac": float(remaining[k]),
                    }
                )
            self.start_dist[idx] = np.maximum(self._dist_m(obs[idx]), 1e-6)
        return np.ascontiguousarray(obs, np.float32), np.asarray(rew, np.float64), term, trunc, finished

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
            world = make_world(winds, args.od, env_config(args), args.synthetic, heldout=split == "heldout")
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

    def rollout(self, act: Callable[[np.ndarray], np.ndarray]) -> list[dict]:
        rows = []
        for world, cases, meta in self.groups:
            ev = teevtol.UrbanWindVectorEnv.evaluation(world, cases, strategy=self.strategy)
            obs, _ = ev.reset()
            while not ev.all_finished:
                obs, *_ = ev.step(act(np.ascontiguousarray(obs, np.float32)))
            for m, p in zip(meta, ev.paths()):
                e_kj, t_s = p["total_energy_j"] / 1e3, p["total_time_s"]
                de, dt = m["ref"]["energy"][0] / 1e3, m["ref"]["time"][1]
                gap_e = 100 * (e_kj - de) / de if de > 0 else math.nan
                gap_t = 100 * (t_s - dt) / dt if dt > 0 else math.nan
                gap = {"energy": gap_e, "time": gap_t}.get(self.strategy, (gap_e + gap_t) / 2)
                rows.append({
                    "split": m["split"], "field": m["field"], "od": m["od"], "success": p["cause"] == "success",
                    "cause": p["cause"], "energy_kj": e_kj, "time_s": t_s, "dijkstra_energy_kj": de,
                    "dijkstra_time_s": dt, "gap_pct": gap,
                })
        return rows
