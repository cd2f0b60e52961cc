"""Training curves of one or more runs (progress.csv from teevtol_train.ppo).

    python pipeline/plots/train_curves.py OUT.png RUN_DIR [RUN_DIR ...]
    python pipeline/plots/train_curves.py --paper OUT.png OURS_DIR NOSTAGE_DIR VANILLA_DIR

The default figure has four panels per run set (episode return, success
rate, remaining distance, evaluation cost gap to Dijkstra). ``--paper`` draws
the paper's training figure: LEFT stage training vs not (return), MIDDLE ours
vs vanilla PPO (return), RIGHT remaining distance of ours vs vanilla.
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def col(rows: list[dict], key: str) -> list[float]:
    out = []
    for r in rows:
        try:
            out.append(float(r[key]))
        except (KeyError, ValueError):
            out.append(math.nan)
    return out


def smooth(y: list[float], k: int = 5) -> list[float]:
    """Trailing mean over the last k finite values (curves are per iteration and noisy)."""
    out, window = [], []
    for v in y:
        if math.isfinite(v):
            window.append(v)
            window = window[-k:]
        out.append(sum(window) / len(window) if window else math.nan)
    return out


def episodes_axis(rows: list[dict]) -> list[float]:
    total, xs = 0.0, []
    for e in col(rows, "episodes"):
        total += e if math.isfinite(e) else 0.0
        xs.append(total)
    return xs


def label_of(run: Path) -> str:
    return run.name


def eval_gap(run: Path, split: str) -> tuple[list[float], list[float], list[float]]:
    """Per evaluation: (env steps, success rate, mean gap % over successes)."""
    rows = [r for r in read_csv(run / "eval.csv") if r.get("split") == split]
    by_step: dict[float, list[dict]] = {}
    for r in rows:
        by_step.setdefault(float(r["global_step"]), []).append(r)
    xs, succ, gap = [], [], []
    for step in sorted(by_step):
        rs = by_step[step]
        ok = [r for r in rs if r["success"] in ("True", "true", "1")]
        gaps = [float(r["gap_pct"]) for r in ok if r["gap_pct"] not in ("", "nan")]
        xs.append(step)
        succ.append(len(ok) / len(rs))
        gap.append(sum(gaps) / len(gaps) if gaps else math.nan)
    return xs, succ, gap


def finish(fig, axes, xlabel: str, legend_fontsize: int, out: Path) -> None:
    """The panel styling both figures share (x label, grid, legend), then the PNG."""
    for ax in axes:
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=legend_fontsize)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


def overview(out: Path, runs: list[Path]) -> None:
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    for run in runs:
        rows = read_csv(run / "progress.csv")
        if not rows:
            continue
        x = col(rows, "global_step")
        axes[0, 0].plot(x, smooth(col(rows, "episode_return")), label=label_of(run))
        axes[0, 1].plot(x, smooth(col(rows, "success_rate")), label=label_of(run))
        axes[1, 0].plot(x, smooth(col(rows, "remaining_frac")), label=label_of(run))
        for split, ls in (("train", "-"), ("heldout", "--")):
            ex, _, gap = eval_gap(run, split)
            if ex:
                axes[1, 1].plot(ex, gap, ls, marker="o", ms=3, label=f"{label_of(run)} {split}")
    titles = ["episode return (raw)", "training success rate", "remaining distance at episode end (fraction)",
              "eval cost gap to Dijkstra, % (successes)"]
    for ax, t in zip(axes.flat, titles):
        ax.set_title(t, fontsize=10)
    finish(fig, axes.flat, "env steps", 7, out)


def paper_figure(out: Path, ours: Path, nostage: Path, vanilla: Path) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    data = {name: read_csv(p / "progress.csv") for name, p in
            (("ours", ours), ("ours w/o stage training", nostage), ("vanilla PPO", vanilla))}
    for name in ("ours", "ours w/o stage training"):
        rows = data[name]
        if rows:
            axes[0].plot(episodes_axis(rows), smooth(col(rows, "episode_return")), label=name)
    for name in ("ours", "vanilla PPO"):
        rows = data[name]
        if rows:
            axes[1].plot(episodes_axis(rows), smooth(col(rows, "episode_return")), label=name)
            axes[2].plot(episodes_axis(rows), smooth(col(rows, "remaining_frac")), label=name)
    axes[0].set_title("LEFT: stage training (ST) vs not", fontsize=10)
    axes[1].set_title("MIDDLE: ours vs vanilla PPO", fontsize=10)
    axes[2].set_title("RIGHT: remaining distance to destination", fontsize=10)
    axes[0].set_ylabel("episode return")
    axes[1].set_ylabel("episode return")
    axes[2].set_ylabel("remaining distance (fraction of initial)")
    finish(fig, axes, "episodes", 8, out)


def main(argv: list[str]) -> None:
    if argv and argv[0] == "--paper":
        out, ours, nostage, vanilla = argv[1:5]
        paper_figure(Path(out), Path(ours), Path(nostage), Path(vanilla))
    else:
        overview(Path(argv[0]), [Path(a) for a in argv[1:]])


if __name__ == "__main__":
    main(sys.argv[1:])
