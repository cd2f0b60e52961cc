"""What a training run leaves beside itself: CSV logs that survive a kill, and their trimming on resume."""

from __future__ import annotations

import csv
import os
from pathlib import Path

PROGRESS_FIELDS = [
    "iteration", "global_step", "elapsed_s", "episodes", "episode_return", "success_rate",
    "remaining_frac", "stage", "lr_actor", "pg_loss", "v_loss", "entropy", "approx_kl", "clipfrac",
    "steps_per_s", "env_s", "inference_s", "update_s",
]
EVAL_FIELDS = [
    "iteration", "global_step", "elapsed_s", "split", "field", "od", "success", "cause", "energy_kj",
    "time_s", "dijkstra_energy_kj", "dijkstra_time_s", "gap_pct",
]


class CsvLog:
    """Appends rows to a CSV (header once), flushing each row so a killed run keeps its log."""

    def __init__(self, path: Path, fields: list[str]):
        new = not path.exists() or path.stat().st_size == 0
        self.f = open(path, "a", newline="")
        self.w = csv.DictWriter(self.f, fieldnames=fields, extrasaction="ignore")
        if new:
            self.w.writeheader()

    def row(self, **kw) -> None:
        self.w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in kw.items()})
        self.f.flush()


def drop_rows_after(path: Path, global_step: int) -> None:
    """Rewrites a CsvLog without its rows past ``global_step`` (atomically)."""
    if not path.exists():
        return
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return
    keep = [r for r in rows if int(r["global_step"]) <= global_step]
    if len(keep) == len(rows):
        return
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(keep)
    os.replace(tmp, path)
