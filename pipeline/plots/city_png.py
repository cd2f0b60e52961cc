"""Top view of a teevtol city: footprints shaded by height, the 18 training
areas, and the three evaluation OD pairs.

    python pipeline/plots/city_png.py --obj assets/city/helsinki.obj \
        --od assets/od/helsinki.json --out assets/city/helsinki.png
"""

import argparse
import json
import os
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402


def read_obj_roofs(path):
    """Per OBJ group: its height and the triangles of its top faces (x, y)."""
    verts, groups, current = [], [], None
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                verts.append(tuple(float(t) for t in line.split()[1:4]))
            elif line.startswith("g ") or line.startswith("o "):
                current = {"name": line.split(maxsplit=1)[1].strip(), "faces": []}
                groups.append(current)
            elif line.startswith("f "):
                if current is None:
                    current = {"name": "unnamed", "faces": []}
                    groups.append(current)
                idx = [int(t.split("/")[0]) for t in line.split()[1:]]
                current["faces"].append([i - 1 if i > 0 else len(verts) + i for i in idx])
    roofs = []
    for g in groups:
        if not g["faces"]:
            continue
        pts = [verts[i] for f in g["faces"] for i in f]
        top = max(p[2] for p in pts)
        tris = []
        for f in g["faces"]:
            fv = [verts[i] for i in f]
            # Upward faces (positive area seen from above) make the footprint.
            area2 = sum(fv[k][0] * fv[(k + 1) % len(fv)][1] - fv[(k + 1) % len(fv)][0] * fv[k][1] for k in range(len(fv)))
            if area2 > 0:
                tris.append([(p[0], p[1]) for p in fv])
        roofs.append((top - min(p[2] for p in pts), tris))
    return roofs


def centre(grid, c):
    return [grid["origin"][a] + (c[a] + 0.5) * grid["spacing"][a] for a in range(3)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--obj", required=True)
    ap.add_argument("--od", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()

    roofs = read_obj_roofs(args.obj)
    with open(args.od) as f:
        od = json.load(f)
    grid = od["grid"]
    polys, heights = [], []
    for h, tris in roofs:
        polys.extend(tris)
        heights.extend([h] * len(tris))

    x0, y0 = grid["origin"][0], grid["origin"][1]
    x1 = x0 + grid["shape"][0] * grid["spacing"][0]
    y1 = y0 + grid["shape"][1] * grid["spacing"][1]
    fig, ax = plt.subplots(figsize=(6.0, 6.0 * (y1 - y0) / (x1 - x0) * 0.8 + 0.4))
    pc = PolyCollection(polys, array=heights, cmap="viridis", edgecolors="none", antialiaseds=False)
    ax.add_collection(pc)
    cb = fig.colorbar(pc, ax=ax, shrink=0.6, pad=0.02)
    cb.set_label("building height (m)")

    sx, sy = grid["spacing"][0], grid["spacing"][1]
    for area in od["areas"]:
        ax0 = x0 + area["i_range"][0] * sx
        ay0 = y0 + area["j_range"][0] * sy
        w = (area["i_range"][1] - area["i_range"][0]) * sx
        h = (area["j_range"][1] - area["j_range"][0]) * sy
        ax.add_patch(Rectangle((ax0, ay0), w, h, fill=False, lw=0.8, ec="0.35", ls="--"))
        ax.text(ax0 + 0.06 * w, ay0 + h - 0.06 * h, str(area["id"]), fontsize=7, color="0.3", va="top")

    colours = {"near": "tab:red", "mid": "tab:orange", "far": "tab:blue"}
    for e in od["eval"]:
        o, d = centre(grid, e["origin"]), centre(grid, e["dest"])
        c = colours.get(e["class"], "k")
        ax.annotate("", xy=(d[0], d[1]), xytext=(o[0], o[1]), arrowprops=dict(arrowstyle="->", color=c, lw=1.8))
        ax.plot([o[0]], [o[1]], "o", color=c, ms=5)
        ax.plot([d[0]], [d[1]], "s", color=c, ms=5)
        right_half = o[0] > 0.5 * (x0 + x1)
        ax.text(o[0], o[1], f" {e['name']} ({e['class']}, {e['distance_m']:.0f} m) ", fontsize=8, color=c,
                fontweight="bold", va="bottom", ha="right" if right_half else "left",
                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))

    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.set_title(f"{od['city']}: {len(roofs)} solids, 18 areas, evaluation OD pairs\n"
                 "(circle origin, square destination)", fontsize=9)
    ax.text(0.99, 0.005, "© OpenStreetMap contributors, ODbL 1.0", transform=ax.transAxes, fontsize=6,
            ha="right", va="bottom", color="0.3")
    fig.tight_layout()
    out_dir = os.path.dirname(os.path.abspath(args.out))
    os.makedirs(out_dir, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=out_dir)
    os.close(fd)
    fig.savefig(tmp, dpi=110)
    os.chmod(tmp, 0o644)  # mkstemp makes it private; the PNG is a shipped asset
    os.replace(tmp, args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
