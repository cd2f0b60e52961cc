"""The trainer's quick held-out check: an ONNX policy flown greedily (onnxruntime, through the Rust
evaluation env) over fresh pairs of its own seed on chosen fields, masked and unmasked, next to the
Rust Dijkstra optima (and, for ``all``, the exact energy/time front).

Not the evaluation of record (that is ``teevtol eval`` on the OD set's population): a small,
seeded sample used to choose the recipe before a full run.

    python -m teevtol_train.check POLICY.onnx --winds A.h5 B.h5 --od assets/od/helsinki.json \\
        [--pairs-per-class 20] [--seed 99] [--pareto]
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import teevtol

from .expert import fresh_pairs


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of k successes in n trials."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    den = 1 + z * z / n
    c = (p + z * z / (2 * n)) / den
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (c - h, c + h)


def field_class(name: str, train_fields: set[str]) -> str:
    paper = {f"D{d:03d}-S{s:02d}" for d in (0, 90, 180, 270) for s in (4, 8, 12, 16, 20)}
    return "trained" if name in train_fields else "held-out" if name in paper else "unseen"


def fly(world, session, cases, strategy: str, masked: bool) -> list[dict]:
    ev = teevtol.UrbanWindVectorEnv.evaluation(world, cases, strategy=strategy)
    obs, _ = ev.reset()
    while not ev.all_finished:
        logits = session.run(["logits"], {"obs": np.ascontiguousarray(obs, np.float32)})[0]
        if masked:
            logits = np.where(ev.action_masks(), logits, -np.inf)
        obs, *_ = ev.step(logits.argmax(1).astype(np.int64))
    return ev.paths()


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("policy")
    ap.add_argument("--winds", nargs="+", required=True)
    ap.add_argument("--od", required=True)
    ap.add_argument("--pairs-per-class", type=int, default=20)
    ap.add_argument("--seed", type=int, default=99)
    ap.add_argument("--pareto", action="store_true", help="also the gap to the exact front at the policy's time")
    ap.add_argument("--out", default="", help="write the summary JSON here")
    a = ap.parse_args(argv)
    t0 = time.time()
    model = onnx.load(a.policy)
    meta = {p.key: p.value for p in model.metadata_props}
    strategy = meta.get("teevtol.strategy", "all")
    train_fields = set(filter(None, meta.get("teevtol.train_fields", meta.get("teevtol.wind_fields", "")).split(",")))
    session = ort.InferenceSession(a.policy, providers=["CPUExecutionProvider"])
    # The env writes the layout the policy's input takes (its width, as `teevtol eval` reads it).
    try:
        version = teevtol.obs_version_of_width(session.get_inputs()[0].shape[1])
    except ValueError as e:
        raise SystemExit(f"{a.policy}: {e}") from e
    world = teevtol.World.from_assets(list(a.winds), od=a.od, config={"env": {"obs_version": version}})
    pairs = fresh_pairs(a.od, world, a.pairs_per_class, 10_000 + a.seed)
    cases = [(f, tuple(p["origin"]), tuple(p["dest"])) for f in range(world.n_fields)
             for cls in ("near", "mid", "far") for p in pairs[cls]]
    runs = {m: fly(world, session, cases, strategy, m) for m in (True, False)}
    t_fly = time.time() - t0
    rows = []
    for i, (f, o, d) in enumerate(cases):
        name = world.field_names[f]
        row = {"field": name, "class": field_class(name, train_fields)}
        e = world.dijkstra(f, o, d, objective="energy")
        t = world.dijkstra(f, o, d, objective="time")
        for m, tag in ((True, "masked"), (False, "unmasked")):
            p = runs[m][i]
            row[f"{tag}_cause"] = p["cause"]
            if p["cause"] == "success":
                row[f"{tag}_energy_gap"] = 100 * (p["total_energy_j"] / e["total_energy_j"] - 1)
                row[f"{tag}_time_gap"] = 100 * (p["total_time_s"] / t["total_time_s"] - 1)
                if a.pareto and m:
                    front = world.pareto(f, o, d)
                    ok = front[front[:, 1] <= p["total_time_s"] * (1 + 1e-9)]
                    best = ok[:, 0].min() if len(ok) else front[:, 0].min()
                    row["front_gap"] = 100 * (p["total_energy_j"] / best - 1)
        rows.append(row)
    summary = {"policy": a.policy, "strategy": strategy, "pairs_per_class": a.pairs_per_class, "seed": a.seed,
               "fly_s": round(t_fly, 1), "wall_s": round(time.time() - t0, 1), "classes": {}}
    for cls in ("trained", "held-out", "unseen"):
        sub = [r for r in rows if r["class"] == cls]
        if not sub:
            continue
        out = {"episodes": len(sub), "fields": sorted({r["field"] for r in sub})}
        for tag in ("masked", "unmasked"):
            k = sum(r[f"{tag}_cause"] == "success" for r in sub)
            lo, hi = wilson(k, len(sub))
            causes = {}
            for r in sub:
                causes[r[f"{tag}_cause"]] = causes.get(r[f"{tag}_cause"], 0) + 1
            out[tag] = {"success": k / len(sub), "wilson95": [round(lo, 4), round(hi, 4)], "causes": causes}
            for g in ("energy_gap", "time_gap"):
                v = [r[f"{tag}_{g}"] for r in sub if f"{tag}_{g}" in r]
                if v:
                    out[tag][g] = {"mean": float(np.mean(v)), "median": float(np.median(v)),
                                   "p95": float(np.percentile(v, 95))}
        v = [r["front_gap"] for r in sub if "front_gap" in r]
        if v:
            out["masked"]["front_gap"] = {"mean": float(np.mean(v)), "median": float(np.median(v)),
                                          "p95": float(np.percentile(v, 95))}
        summary["classes"][cls] = out
    text = json.dumps(summary, indent=1)
    print(text)
    if a.out:
        Path(a.out).write_text(text)
    return summary


if __name__ == "__main__":
    main()
