"""Speed self-similarity of the shipped wind assets.

For every direction and every pair of its solved speeds (a < b), the field of
speed a scaled by b/a against the field solved at b: voxel |dU| / U_in (3-D
vector difference over free voxels at 10-60 m: rms, p95, max) and the median
ratio of k scaled by (b/a)^2 to the solved k. A fully rough, high-Reynolds RANS
solution is independent of the Reynolds number, so it scales with the inflow;
how closely the shipped fields do says how much flow information the speed
axis carries (and whether a scaled field can stand for a solved one, as the
trainer's wind-speed randomisation assumes).

Usage (what openfoam_cases/README.md quotes):
  python openfoam_cases/self_similarity.py [--winds assets/winds] [--json out.json]
"""

import argparse
import json
import pathlib
import re
import sys
from collections import defaultdict

import h5py
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from sensitivity import flight_band  # noqa: E402  (the sensitivity study's 10-60 m band rule)


def load(path: pathlib.Path) -> dict:
    with h5py.File(path, "r") as f:
        d = {k: f[k][()].astype(np.float64) for k in ("u", "v", "w", "k")}
        d["solid"] = f["solid"][()]
        d["z"] = f["z"][()] if "z" in f else None
    return d


def compare(a: dict, b: dict, factor: float, u_in: float) -> dict:
    m = flight_band(a, b)
    du = np.sqrt(sum((factor * a[c] - b[c]) ** 2 for c in ("u", "v", "w")))[m] / u_in
    k_ratio = (factor**2 * a["k"][m]) / np.maximum(b["k"][m], 1e-12)
    return {"rms_pct": 100 * float(np.sqrt(np.mean(du**2))), "p95_pct": 100 * float(np.percentile(du, 95)),
            "max_pct": 100 * float(du.max()), "k_ratio_median": float(np.median(k_ratio)), "voxels": int(m.sum())}


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--winds", default="assets/winds")
    ap.add_argument("--json", default="", help="also write the rows here")
    a = ap.parse_args(argv)
    by_dir = defaultdict(dict)
    for p in sorted(pathlib.Path(a.winds).glob("D*-S*.h5")):
        m = re.fullmatch(r"(D\d{3})-S(\d{2})", p.stem)
        if m:
            by_dir[m[1]][int(m[2])] = p
    if not by_dir:
        raise SystemExit(f"no D???-S??.h5 wind assets in {a.winds}")
    rows = []
    for d, speeds in sorted(by_dir.items()):
        loaded = {s: load(p) for s, p in speeds.items()}
        ordered = sorted(loaded)
        for i, sa in enumerate(ordered):
            for sb in ordered[i + 1:]:
                rows.append({"direction": d, "from": f"S{sa:02d}", "to": f"S{sb:02d}", "factor": sb / sa,
                             **compare(loaded[sa], loaded[sb], sb / sa, float(sb))})
    print("| direction | scaled | onto | factor | voxels | abs(dU)/U_in rms % | p95 % | max % | k ratio median |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['direction']} | {r['from']} | {r['to']} | {r['factor']:.3f} | {r['voxels']} | "
              f"{r['rms_pct']:.2f} | {r['p95_pct']:.2f} | {r['max_pct']:.2f} | {r['k_ratio_median']:.3f} |")
    alone = [f"{d}-S{s:02d}" for d, sp in sorted(by_dir.items()) if len(sp) == 1 for s in sp]
    if alone:
        print(f"\nno other speed of the same direction: {', '.join(alone)}")
    if a.json:
        pathlib.Path(a.json).write_text(json.dumps(rows, indent=1))
    return rows


if __name__ == "__main__":
    main()
