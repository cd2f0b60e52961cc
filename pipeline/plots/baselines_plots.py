"""PNGs of `teevtol baselines`: per field, the Dijkstra paths over the wind
slice (energy-optimal coloured by per-move energy, time-optimal dashed) and
the exact energy/time Pareto front of each OD pair.

Reads results/baselines/summary.json, paths/*.json, pareto/*.csv and the
slices written by the Rust command; computes nothing physical.

    python pipeline/plots/baselines_plots.py [--out results/baselines] [--slices build/baselines/slices]
"""

import argparse
import json
import os
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load_json(path):
    with open(path) as f:
        return json.load(f)


def save(fig, path):
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=90, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)


def plot_paths(field, cases, out, slices):
    sl = load_json(os.path.join(slices, f"{field}.json"))
    g = sl["grid"]
    nx, ny = g["shape"][0], g["shape"][1]
    x0, y0 = g["origin"][0], g["origin"][1]
    dx, dy = g["spacing"][0], g["spacing"][1]
    u = np.array(sl["u"]).reshape(ny, nx)
    v = np.array(sl["v"]).reshape(ny, nx)
    solid = np.array(sl["solid"]).reshape(ny, nx) > 0
    speed = np.ma.masked_where(solid, np.hypot(u, v))
    extent = [x0, x0 + nx * dx, y0, y0 + ny * dy]
    fig, ax = plt.subplots(figsize=(6, 9))
    ax.imshow(np.where(solid, 1.0, np.nan), origin="lower", extent=extent, cmap="Greys", vmin=0, vmax=1.5)
    im = ax.imshow(speed, origin="lower", extent=extent, cmap="Blues", alpha=0.8)
    step = max(1, nx // 20)
    xs = x0 + (np.arange(nx) + 0.5) * dx
    ys = y0 + (np.arange(ny) + 0.5) * dy
    ax.quiver(xs[::step], ys[::step], u[::step, ::step], v[::step, ::step], color="0.4", width=0.002)
    e_all = []
    for c in cases:
        e_all += load_json(os.path.join(out, f"paths/{c['field']}_{c['od']}_energy.json"))["energy_j"]
    vmax = max(e_all) / 1e3 if e_all else 1.0
    sc = None
    for c in cases:
        pe = load_json(os.path.join(out, f"paths/{c['field']}_{c['od']}_energy.json"))
        pt = load_json(os.path.join(out, f"paths/{c['field']}_{c['od']}_time.json"))
        pos_t = np.array(pt["positions_m"])
        ax.plot(pos_t[:, 0], pos_t[:, 1], "k--", lw=1.0)
        pos = np.array(pe["positions_m"])
        mid = 0.5 * (pos[1:] + pos[:-1])
        sc = ax.scatter(mid[:, 0], mid[:, 1], c=np.array(pe["energy_j"]) / 1e3, cmap="inferno",
                        vmin=0, vmax=vmax, s=12, zorder=3)
        ax.annotate(c["od"], pos[0, :2], fontsize=8, weight="bold")
        ax.plot(*pos[0, :2], "go", ms=5)
        ax.plot(*pos[-1, :2], "rs", ms=5)
    fig.colorbar(im, ax=ax, fraction=0.04, pad=0.01, label=f"wind speed at z = {sl['z_m']:.0f} m (m/s)")
    if sc is not None:
        fig.colorbar(sc, ax=ax, orientation="horizontal", fraction=0.04, pad=0.07,
                     label="energy per move (kJ), Dijkstra-energy")
    ax.set_title(f"{field}: Dijkstra-energy (dots) and Dijkstra-time (dashed)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    save(fig, os.path.join(out, "png", f"{field}_paths.png"))


def plot_pareto(field, cases, out):
    fig, axes = plt.subplots(1, len(cases), figsize=(4 * len(cases), 3.4), squeeze=False)
    for ax, c in zip(axes[0], cases):
        p = os.path.join(out, f"pareto/{c['field']}_{c['od']}.csv")
        if not os.path.exists(p):
            ax.set_visible(False)
            continue
        d = np.loadtxt(p, delimiter=",", skiprows=1, ndmin=2)
        ax.step(d[:, 1], d[:, 2], where="post", color="0.6", lw=0.8)
        ax.plot(d[:, 1], d[:, 2], "o", ms=4, label=f"Pareto front ({len(d)} points)")
        ax.plot(c["energy_opt_time_s"], c["energy_opt_energy_kj"], "v", color="C2", ms=9, label="Dijkstra-energy")
        ax.plot(c["time_opt_time_s"], c["time_opt_energy_kj"], "^", color="C3", ms=9, label="Dijkstra-time (ties broken arbitrarily)")
        ax.set_title(f"{field} {c['od']} ({c['class']})")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("energy (kJ)")
        ax.legend(fontsize=7)
    save(fig, os.path.join(out, "png", f"{field}_pareto.png"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/baselines")
    ap.add_argument("--slices", default="build/baselines/slices")
    a = ap.parse_args()
    summary = load_json(os.path.join(a.out, "summary.json"))
    by_field = defaultdict(list)
    for c in summary["cases"]:
        by_field[c["field"]].append(c)
    os.makedirs(os.path.join(a.out, "png"), exist_ok=True)
    for field, cases in sorted(by_field.items()):
        plot_paths(field, cases, a.out, a.slices)
        plot_pareto(field, cases, a.out)
    print(f"baselines plots: {2 * len(by_field)} PNGs in {os.path.join(a.out, 'png')}")


if __name__ == "__main__":
    main()
