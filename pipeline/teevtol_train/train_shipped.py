"""`make train`: the shipped policies (energy, time, all) and the ablation runs of the paper's training figure.

    python -m teevtol_train.train_shipped [--budget-s 600] [--strategies energy time all]
                                          [--ablations] [--runs runs/train] [--dest assets/policies]

Each strategy trains on the training fields (TRAIN_FIELDS, those of the
paper's Table I) with the held-out fields (HELDOUT_FIELDS) evaluated along
the way, then its ONNX file goes to ``assets/policies/<strategy>.onnx`` and
its small artefacts (args.json, progress.csv, eval.csv, curves PNG) to
``assets/policies/<strategy>/``. Checkpoints stay under ``runs/`` (not
committed). A field missing from ``assets/winds`` is skipped with a note, so
the script works while the wind stage is still producing assets.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

from .ppo import Args, train

ROOT = Path(__file__).resolve().parents[2]
# The paper's Table I fields are the training fields; the 16 m/s fields (all
# four directions) are held out, as is everything else that exists.
TRAIN_FIELDS = ["D000-S04", "D090-S04", "D180-S04", "D270-S04", "D000-S08", "D000-S12"]
HELDOUT_FIELDS = ["D000-S16", "D090-S16", "D180-S16", "D270-S16"]


def existing(names: list[str], winds_dir: Path) -> list[str]:
    found = [str(winds_dir / f"{n}.h5") for n in names if (winds_dir / f"{n}.h5").exists()]
    missing = [n for n in names if not (winds_dir / f"{n}.h5").exists()]
    if missing:
        print(f"note: not in {winds_dir}: {' '.join(missing)} (skipped)")
    return found


def run_one(args: Args, dest: Path | None, ship_onnx: bool = True) -> dict:
    t0 = time.time()
    onnx = train(args)
    wall = time.time() - t0
    out = Path(args.out)
    subprocess.run(
        [sys.executable, str(ROOT / "pipeline/plots/train_curves.py"), str(out / "curves.png"), str(out)], check=False
    )
    summary = {"strategy": args.strategy, "variant": args.variant, "wall_s": round(wall, 1),
               "train_fields": [Path(w).stem for w in args.winds],
               "heldout_fields": [Path(w).stem for w in args.eval_winds]}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if dest is not None:
        dest.mkdir(parents=True, exist_ok=True)
        if ship_onnx:
            shutil.copy2(onnx, dest / f"{args.strategy}.onnx")
            side = dest / args.strategy
        else:
            side = dest / "ablations" / Path(args.out).name
        side.mkdir(parents=True, exist_ok=True)
        for name in ("args.json", "progress.csv", "eval.csv", "curves.png", "summary.json"):
            if (out / name).exists():
                shutil.copy2(out / name, side / name)
    return summary


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--budget-s", type=float, default=600.0, help="training time per strategy")
    ap.add_argument("--ablation-budget-s", type=float, default=300.0, help="time per ablation run")
    ap.add_argument("--strategies", nargs="*", default=["energy", "time", "all"])
    ap.add_argument("--ablations", action="store_true", help="also run nostage and vanilla (energy)")
    ap.add_argument("--only-ablations", action="store_true")
    ap.add_argument("--winds-dir", default=str(ROOT / "assets/winds"))
    ap.add_argument("--od", default=str(ROOT / "assets/od/helsinki.json"))
    ap.add_argument("--runs", default=str(ROOT / "runs/train"))
    ap.add_argument("--dest", default=str(ROOT / "assets/policies"))
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--init-from", default="", help="checkpoint dir pattern with {strategy}, to warm-start")
    a = ap.parse_args(argv)
    winds_dir = Path(a.winds_dir)
    train_w = existing(TRAIN_FIELDS, winds_dir)
    held_w = existing(HELDOUT_FIELDS, winds_dir)
    if not train_w:
        sys.exit(f"no training fields in {winds_dir} (expected {' '.join(TRAIN_FIELDS)}); run `make winds` first")
    runs = Path(a.runs)
    summaries = []
    base = dict(winds=train_w, eval_winds=held_w, od=a.od, num_envs=a.num_envs, seed=a.seed)
    if not a.only_ablations:
        for s in a.strategies:
            init = a.init_from.format(strategy=s) if a.init_from else ""
            args = Args(strategy=s, variant="ours", out=str(runs / s), time_budget_s=a.budget_s, init_from=init,
                        **base).apply_variant()
            summaries.append(run_one(args, Path(a.dest)))
    if a.ablations or a.only_ablations:
        for variant in ("nostage", "vanilla"):
            args = Args(strategy="energy", variant=variant, out=str(runs / f"energy-{variant}"),
                        time_budget_s=a.ablation_budget_s, **base).apply_variant()
            summaries.append(run_one(args, Path(a.dest), ship_onnx=False))
    print(json.dumps(summaries, indent=2))


if __name__ == "__main__":
    main()
