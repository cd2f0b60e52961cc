"""Mesh and domain sensitivity of the wind assets (issue 12.4).

Compares wind assets of the same conditions solved on other meshes/domains
with the shipped coarse ones:
  - voxel |dU| / U_in (3-D vector difference) over free voxels at 10-60 m: rms, p95, max;
  - Dijkstra energy over the OD pairs (`teevtol baselines` on an OD set whose eval
    pairs are all pool pairs): relative change mean, p95, max;
  - grid convergence index at the gate's probe points (Celik et al. 2008,
    three meshes xcoarse/coarse/medium, constant ratio r from the cell counts).

Usage (what openfoam_cases/README.md quotes):
  python openfoam_cases/sensitivity.py --ref assets/winds \
      --variant medium=build/sens/medium/assets --variant guideline=build/sens/guideline/assets \
      --xcoarse build/sens/xcoarse/assets --conditions D000-S08,D090-S12 \
      --od build/sens/bl/od_pools.json --work build/sens/bl
"""

import argparse
import csv
import json
import pathlib
import re
import subprocess

import h5py
import numpy as np


def load(path: pathlib.Path) -> dict:
    with h5py.File(path, "r") as f:
        d = {k: f[k][()].astype(np.float64) for k in ["u", "v", "w"]}
        d["solid"] = f["solid"][()]
        d["attrs"] = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
        d["z"] = f["z"][()] if "z" in f else None
    return d


def flight_band(ref: dict, var: dict) -> np.ndarray:
    """Voxels free in both fields at 10-60 m (the flight band)."""
    nz = ref["u"].shape[0]
    z = ref["z"] if ref["z"] is not None else (np.arange(nz) + 0.5) * 10.0
    lev = (z >= 10.0) & (z <= 60.0)
    free = (ref["solid"] == 0) & (var["solid"] == 0)
    free[~lev] = False
    return free


def voxel_diff(ref: dict, var: dict) -> dict:
    free = flight_band(ref, var)
    d = np.sqrt(sum((var[c] - ref[c]) ** 2 for c in "uvw"))[free] / float(ref["attrs"]["speed_ms"])
    return {"rms": float(np.sqrt(np.mean(d**2))), "p95": float(np.percentile(d, 95)), "max": float(d.max())}


def baselines(teevtol: str, assets: list, od: pathlib.Path, out: pathlib.Path) -> dict:
    csv_path = out / "baselines.csv"
    stamp = out / "inputs.json"
    key = json.dumps(sorted(str(a.resolve()) + ":" + str(a.stat().st_mtime) for a in assets))
    if not (csv_path.exists() and stamp.exists() and stamp.read_text() == key):
        cmd = [teevtol, "baselines", "--od", str(od), "--no-pareto", "--out", str(out), "--slices", str(out / "slices")]
        for a in assets:
            cmd += ["--wind", str(a)]
        subprocess.run(cmd, check=True)
        stamp.write_text(key)
    with open(csv_path) as f:
        return {(r["field"], r["od"]): float(r["dijkstra_energy_kj"]) for r in csv.DictReader(f)}


def energy_change(ref: dict, var: dict, field: str) -> dict:
    keys = [k for k in ref if k[0] == field and k in var]
    rel = np.array([abs(var[k] - ref[k]) / ref[k] for k in keys])
    return {"n": len(keys), "mean": float(rel.mean()), "p95": float(np.percentile(rel, 95)), "max": float(rel.max())}


def probe_points(case_dir: pathlib.Path) -> np.ndarray:
    text = (case_dir / "system/controlDict").read_text()
    block = text.split("probeLocations", 1)[1].split(");", 1)[0]
    pts = re.findall(r"\(\s*([-\d.eE+]+)\s+([-\d.eE+]+)\s+([-\d.eE+]+)\s*\)", block)
    return np.array([[float(a) for a in p] for p in pts])


def at_points(d: dict, pts: np.ndarray, grid: dict) -> np.ndarray:
    o, h, shp = grid["origin"], grid["spacing"], grid["shape"]
    idx = [np.clip(((pts[:, a] - o[a]) / h[a]).astype(int), 0, shp[a] - 1) for a in range(3)]
    i, j, k = idx
    return np.sqrt(sum(d[c][k, j, i] ** 2 for c in "uvw"))


def gci(phi1: np.ndarray, phi2: np.ndarray, phi3: np.ndarray, r: float) -> dict:
    """Celik et al. (2008) with r21 = r32 = r: phi1 finest."""
    e21, e32 = phi2 - phi1, phi3 - phi2
    ok = (np.abs(e21) > 1e-9) & (np.abs(e32) > 1e-9)
    s = np.sign(e32[ok] / e21[ok])
    p = np.abs(np.log(np.abs(e32[ok] / e21[ok]))) / np.log(r)
    ea21 = np.abs((phi1[ok] - phi2[ok]) / phi1[ok])
    g = 1.25 * ea21 / (r**p - 1.0)
    mono = s > 0
    return {
        "n": int(ok.sum()),
        "monotone": int(mono.sum()),
        "p_median": float(np.median(p[mono])) if mono.any() else float("nan"),
        "gci_median": float(np.median(g[mono])) if mono.any() else float("nan"),
        "gci_p95": float(np.percentile(g[mono], 95)) if mono.any() else float("nan"),
        "ea21_median": float(np.median(ea21)),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ref", type=pathlib.Path, required=True, help="folder of the shipped (coarse) assets")
    ap.add_argument("--variant", action="append", default=[], help="NAME=FOLDER of assets to compare with --ref")
    ap.add_argument("--xcoarse", type=pathlib.Path, help="folder of xcoarse assets (third GCI grid)")
    ap.add_argument("--conditions", default="D000-S08,D090-S12")
    ap.add_argument("--od", type=pathlib.Path, required=True)
    ap.add_argument("--work", type=pathlib.Path, required=True)
    ap.add_argument("--teevtol", default="target/release/teevtol")
    ap.add_argument("--cases", type=pathlib.Path, default=pathlib.Path("openfoam_cases"))
    a = ap.parse_args()
    conds = [c for c in a.conditions.split(",") if c]
    variants = dict(v.split("=", 1) for v in a.variant)
    grid = json.loads(pathlib.Path("assets/city/helsinki.grid.json").read_text())["grid"]
    ref_e = baselines(a.teevtol, [a.ref / f"{c}.h5" for c in conds], a.od, a.work / "coarse")
    print("| condition | variant | CFD cells | |dU|/U_in rms | p95 | max | Dijkstra energy change mean | p95 | max | pairs |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    results = {}
    for name, folder in variants.items():
        folder = pathlib.Path(folder)
        have = [c for c in conds if (folder / f"{c}.h5").exists()]
        if not have:
            continue
        var_e = baselines(a.teevtol, [folder / f"{c}.h5" for c in have], a.od, a.work / name)
        for c in have:
            r, v = load(a.ref / f"{c}.h5"), load(folder / f"{c}.h5")
            dv = voxel_diff(r, v)
            de = energy_change(ref_e, var_e, c)
            results[(c, name)] = {"voxel": dv, "energy": de, "cells": int(v["attrs"]["n_cfd_cells"])}
            print(
                f"| {c} | {name} vs coarse | {int(v['attrs']['n_cfd_cells'])} vs {int(r['attrs']['n_cfd_cells'])} "
                f"| {100*dv['rms']:.1f} % | {100*dv['p95']:.1f} % | {100*dv['max']:.0f} % "
                f"| {100*de['mean']:.2f} % | {100*de['p95']:.2f} % | {100*de['max']:.2f} % | {de['n']} |"
            )
    if a.xcoarse and "medium" in variants:
        print()
        print("| condition | cells (xcoarse / coarse / medium) | r | probes | monotone | p median | GCI_fine median | GCI_fine p95 | e_a21 median |")
        print("|---|---|---|---|---|---|---|---|---|")
        for c in conds:
            files = [pathlib.Path(variants["medium"]) / f"{c}.h5", a.ref / f"{c}.h5", a.xcoarse / f"{c}.h5"]
            if not all(f.exists() for f in files):
                continue
            d1, d2, d3 = (load(f) for f in files)
            n = [int(d["attrs"]["n_cfd_cells"]) for d in (d3, d2, d1)]
            r = ((n[2] / n[1]) * (n[1] / n[0])) ** (1.0 / 6.0)
            pts = probe_points(a.cases / c)
            g = gci(*(at_points(d, pts, grid) for d in (d1, d2, d3)), r)
            print(
                f"| {c} | {n[0]} / {n[1]} / {n[2]} | {r:.3f} | {g['n']} | {g['monotone']} | {g['p_median']:.2f} "
                f"| {100*g['gci_median']:.1f} % | {100*g['gci_p95']:.1f} % | {100*g['ea21_median']:.1f} % |"
            )


if __name__ == "__main__":
    main()
