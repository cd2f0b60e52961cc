"""assets/policies/README.md: how the shipped policies were trained and what they reach.

    python -m teevtol_train.policy_card [--eval results/eval/eval.json] [--policies assets/policies]

Training facts come from each policy's summary.json / args.json / progress.csv
(written by ``make train``); success rates and cost gaps come from the Rust
evaluation (``teevtol eval`` through ort, greedy), split into the policy's
training fields (ONNX metadata) and the rest (held out).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
STRATEGY_OBJECTIVE = {"energy": "energy vs Dijkstra-energy", "time": "time vs Dijkstra-time",
                      "all": "mean of the energy and time gaps"}


def gap(row: dict) -> float | None:
    if not row["success"]:
        return None
    ref = row["reference"]
    e = ref.get("dijkstra_energy")
    t = ref.get("dijkstra_time")
    ge = 100 * (row["energy_kj"] - e[0]) / e[0] if e else None
    gt = 100 * (row["time_s"] - t[1]) / t[1] if t else None
    return {"energy": ge, "time": gt}.get(row["strategy"], (ge + gt) / 2 if ge is not None and gt is not None else None)


def stats(rows: list[dict]) -> str:
    if not rows:
        return "– | – | –"
    ok = sum(r["success"] for r in rows)
    gaps = [g for g in (gap(r) for r in rows) if g is not None]
    mean = f"{sum(gaps) / len(gaps):.1f}" if gaps else "–"
    worst = f"{max(gaps):.1f}" if gaps else "–"
    return f"{ok}/{len(rows)} ({100 * ok / len(rows):.0f} %) | {mean} | {worst}"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--eval", default=str(ROOT / "results/eval/eval.json"))
    ap.add_argument("--policies", default=str(ROOT / "assets/policies"))
    ap.add_argument("--title", default="Shipped policies")
    a = ap.parse_args()
    pol = Path(a.policies)
    run = json.loads(Path(a.eval).read_text())
    names = ", ".join(f"`{s}.onnx`" for s in ("energy", "time", "all") if (pol / f"{s}.onnx").exists())
    lines = [
        f"# {a.title}",
        "",
        f"{names}: PPO policies (pipeline/teevtol_train/ppo.py, `make train`) "
        "trained against the Rust environment on the real OpenFOAM wind fields, exported to the ONNX contract "
        "of DESIGN.md (`obs` float32 [N, 22] → `logits` [N, 27] + `value` [N, 1]; observation normalisation "
        "inside the graph; metadata `teevtol.strategy`, `teevtol.wind_fields`). Beside each: `args.json` "
        "(every hyperparameter), `progress.csv` (per iteration: return, success rate, remaining distance, "
        "losses), `eval.csv` (greedy evaluation pairs during training, with the Dijkstra references), "
        "`curves.png`, `summary.json` (wall time, fields), and for a policy warm-started from Dijkstra "
        "demonstrations `bc.csv` (behaviour cloning and DAgger rounds: states, loss, agreement with the expert).",
        "",
        "## Training",
        "",
        "| policy | wall time (s) on the shared 2 cores | env steps | warm start | training fields | held out during training |",
        "|---|---|---|---|---|---|",
    ]
    selections = []
    for s in ("energy", "time", "all"):
        side = pol / s
        if not (side / "summary.json").exists():
            continue
        summ = json.loads((side / "summary.json").read_text())
        sel = summ.get("selection")
        if sel:
            fs, ws = sel["from_scratch"], sel["warm_started"]
            selections += ["", f"`{s}`: two runs, {sel['rule']} decides (last greedy evaluation during training): "
                           f"PPO from scratch {100 * fs['success']:.0f} % success, {fs['gap_pct']:.1f} % gap; "
                           f"warm-started from demonstrations {100 * ws['success']:.0f} % success, "
                           f"{ws['gap_pct']:.1f} % gap. Shipped: {sel['shipped'].replace('_', ' ')}."]
        steps = "?"
        if (side / "progress.csv").exists():
            rows = list(csv.DictReader(open(side / "progress.csv")))
            steps = f"{int(rows[-1]['global_step']):,}" if rows else "?"
        warm = "none (PPO from scratch)"
        demo = summ.get("demonstrations")
        if demo:
            warm = (f"{demo['episodes']} Dijkstra demonstrations ({demo['states']:,} states, "
                    f"{demo.get('wall_s', 0):.0f} s to collect)")
            if (side / "bc.csv").exists():
                bc = list(csv.DictReader(open(side / "bc.csv")))
                if bc:
                    warm += (f", cloning + {int(bc[-1]['round'])} DAgger rounds ({int(bc[-1]['states']):,} states, "
                             f"{100 * float(bc[-1]['accuracy']):.0f} % agreement)")
        wall = summ["wall_s"] + (demo.get("wall_s", 0) if demo else 0)
        lines.append(f"| {s} | {wall:.0f} | {steps} | {warm} | {', '.join(summ['train_fields'])} | "
                     f"{', '.join(summ['heldout_fields']) or '–'} |")
    lines += selections
    lines += [
        "",
        f"## Reached (Rust evaluation through ort, greedy, `{os.path.relpath(a.eval, pol)}`)",
        "",
        "Gap = cost above the Dijkstra optimum of the policy's own objective (energy for `energy`, time for "
        "`time`, the mean of both for `all`), over successful episodes; the evaluation pairs OD1-OD3 of "
        "assets/od/helsinki.json on every field.",
        "",
        "| policy | fields | success | mean gap % | worst gap % |",
        "|---|---|---|---|---|",
    ]
    for s in ("energy", "time", "all"):
        rows = [r for r in run["rows"] if r["strategy"] == s]
        if not rows:
            continue
        trained = set(run["training_fields"].get(rows[0]["policy"], []))
        tr = [r for r in rows if r["field"] in trained]
        ho = [r for r in rows if r["field"] not in trained]
        lines.append(f"| {s} | training ({len({r['field'] for r in tr})}) | {stats(tr)} |")
        lines.append(f"| {s} | held out ({len({r['field'] for r in ho})}) | {stats(ho)} |")
    lines += ["", "Objective of each gap: " + "; ".join(f"`{k}`: {v}" for k, v in STRATEGY_OBJECTIVE.items()), ""]
    out = pol / "README.md"
    tmp = out.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines))
    os.replace(tmp, out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
