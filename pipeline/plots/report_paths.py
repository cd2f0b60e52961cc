"""Example paths and the Pareto figure of the report, from `teevtol eval`'s eval.json.

    python pipeline/plots/report_paths.py results/eval/eval.json results/figures [--winds-dir assets/winds] [--od OD3]

paths.png: top view of the example pair on D0-4, D90-4, D180-4; top row
Ours-energy vs Ours-all, bottom row Ours-time vs Ours-all; each move's
marker coloured by its energy (kJ), building heights in grey.
pareto.png: per Table I field, the exact energy/time Pareto front of the
example pair, the two Dijkstra optima and where each policy lands.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from teevtol import TABLE1_FIELDS as TABLE1  # noqa: E402  (the crate's lists and names)
from teevtol import TABLE2_FIELDS as FIELDS  # noqa: E402
from teevtol import paper_name  # noqa: E402

STYLE = {"energy": ("^", "tab:red", "Ours-energy"), "time": ("o", "tab:cyan", "Ours-time"),
         "all": ("s", "black", "Ours-all")}


def heights(winds_dir: Path, field: str, spacing_z: float):
    p = winds_dir / f"{field}.h5"
    if not p.exists():
        return None
    import h5py

    try:
        import hdf5plugin  # noqa: F401  (Blosc-compressed assets)
    except ImportError:
        pass
    with h5py.File(p, "r") as f:
        solid = f["solid"][:]  # (z, y, x)
    return solid.sum(axis=0) * spacing_z


def rows_by(run: dict) -> dict:
    return {(r["strategy"], r["field"], r["od"]): r for r in run["rows"]}


def draw_path(ax, r, origin, spacing, vmin, vmax, cmap, style):
    cells = np.asarray(r["cells"], float)
    xy = origin[:2] + (cells[:, :2] + 0.5) * spacing[:2]
    marker, edge, label = style
    ax.plot(xy[:, 0], xy[:, 1], "-", color=edge, lw=0.8, alpha=0.7)
    e = np.asarray(r["move_energy_kj"], float)
    sc = ax.scatter(xy[1:, 0], xy[1:, 1], c=e, cmap=cmap, vmin=vmin, vmax=vmax, marker=marker, s=30,
                    edgecolors=edge, linewidths=0.3,
                    label=f"{label}: {r['energy_kj']:.1f} kJ, {r['time_s']:.1f} s" + ("" if r["success"] else
                                                                                   f" ({r['cause']})"))
    return sc


def paths_figure(run: dict, out: Path, winds_dir: Path, od: str) -> None:
    idx = rows_by(run)
    origin, spacing = np.asarray(run["origin"]), np.asarray(run["spacing"])
    energies = [e for r in run["rows"] if r["field"] in FIELDS and r["od"] == od for e in r["move_energy_kj"]]
    vmin, vmax = (min(energies), max(energies)) if energies else (0, 1)
    fig, axes = plt.subplots(2, 3, figsize=(15, 9), squeeze=False)
    sc = None
    for j, field in enumerate(FIELDS):
        h = heights(winds_dir, field, spacing[2])
        for i, other in enumerate(["energy", "time"]):
            ax = axes[i, j]
            if h is not None:
                ny, nx = h.shape
                ext = [origin[0], origin[0] + nx * spacing[0], origin[1], origin[1] + ny * spacing[1]]
                ax.imshow(np.where(h > 0, h, np.nan), origin="lower", extent=ext, cmap="Greys", alpha=0.6)
            for s in (other, "all"):
                r = idx.get((s, field, od))
                if r is not None:
                    sc = draw_path(ax, r, origin, spacing, vmin, vmax, "viridis", STYLE[s])
                    c0 = origin[:2] + (np.asarray(r["cells"][0][:2]) + 0.5) * spacing[:2]
                    c1 = origin[:2] + (np.asarray(r["cells"][-1][:2]) + 0.5) * spacing[:2]
                    ax.plot(*c0, "g*", ms=12)
                    ax.plot(*c1, "r*", ms=12)
            ax.set_title(f"{paper_name(field)} {od}: Ours-{other} vs Ours-all", fontsize=10)
            ax.set_aspect("equal")
            ax.legend(fontsize=7, loc="best")
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
    if sc is not None:
        fig.colorbar(sc, ax=axes, shrink=0.6, label="energy per move (kJ)")
    fig.savefig(out, dpi=100, bbox_inches="tight")
    plt.close(fig)
    print(f"wrote {out}")


def pareto_figure(run: dict, out: Path, od: str) -> None:
    idx = rows_by(run)
    fig, axes = plt.subplots(2, 3, figsize=(14, 8), squeeze=False)
    for ax, field in zip(axes.flat, TABLE1):
        ref = None
        for s in ("energy", "time", "all"):
            r = idx.get((s, field, od))
            if r is None:
                continue
            ref = ref or r["reference"]
            marker, edge, label = STYLE[s]
            if r["success"]:
                ax.plot(r["time_s"], r["energy_kj"], marker, color=edge, ms=9, label=label, mfc="none" if s == "all" else edge)
        if ref:
            if ref["pareto"]:
                p = np.asarray(ref["pareto"])
                ax.step(p[:, 1], p[:, 0], where="post", color="tab:gray", lw=1)
                ax.plot(p[:, 1], p[:, 0], ".", color="tab:gray", ms=4, label=f"Pareto front ({len(p)} points)")
            if ref["dijkstra_energy"]:
                ax.plot(ref["dijkstra_energy"][1], ref["dijkstra_energy"][0], "P", color="tab:green", ms=9,
                        label="Dijkstra-energy")
            if ref["dijkstra_time"]:
                ax.plot(ref["dijkstra_time"][1], ref["dijkstra_time"][0], "X", color="tab:blue", ms=9,
                        label="Dijkstra-time")
        ax.set_title(f"{paper_name(field)} {od}", fontsize=10)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("energy (kJ)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    print(f"wrote {out}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("eval_json")
    ap.add_argument("out_dir")
    ap.add_argument("--winds-dir", default="assets/winds")
    ap.add_argument("--od", default="OD3")
    a = ap.parse_args()
    run = json.loads(Path(a.eval_json).read_text())
    out = Path(a.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths_figure(run, out / "paths.png", Path(a.winds_dir), a.od)
    pareto_figure(run, out / "pareto.png", a.od)


if __name__ == "__main__":
    main()
