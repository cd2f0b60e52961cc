"""What holds the residuals at ~3e-4 (issue 12.3), by experiment: one meshed
coarse case, solved to its plateau, is continued under each numerical
variant (non-orthogonal correctors, first-order upwind, tighter linear
solvers, classic SIMPLE relaxation) and, separately, restarted from a
potentialFoam field. If the plateau is numerical, one of these moves it; if
none does, it is not the solver settings. The control continuation writes
the residual fields (`writeResidualFields`), and the script reports where
the L1 residual (OpenFOAM's scaled residual is an L1 sum) sits: its share in
the worst cells, and how many of those touch a face that checkMesh flags.

    python openfoam_cases/residual_study.py BASE --start 300 --iterations 150 --out build/resid/runs

BASE is a solved case (constant/polyMesh, the time folder --start, the
system/ of `teevtol cases`), with `checkMesh -allGeometry -allTopology
-writeSets` run on its mesh (constant/polyMesh/sets). Each variant is a copy
of BASE in OUT/<name>; a variant whose log ends with "End" is not rerun
(the study resumes). Runs need WM_PROJECT_DIR (set to Debian's
/usr/share/openfoam when absent).
"""

import argparse
import os
import pathlib
import re
import shutil
import subprocess
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from convergence import probes, residuals  # noqa: E402

FIELDS = ["Ux", "Uy", "Uz", "p", "k", "epsilon"]


def sub(text: str, pattern: str, repl: str, path: pathlib.Path) -> str:
    new, n = re.subn(pattern, repl, text, flags=re.M)
    if n == 0:
        sys.exit(f"{path}: expected a line matching {pattern!r} to edit")
    return new


def edit(path: pathlib.Path, *edits: tuple) -> None:
    text = path.read_text()
    for pattern, repl in edits:
        text = sub(text, pattern, repl, path)
    path.write_text(text)


def variants(start: int, iterations: int) -> dict:
    """name -> (from time 0 with potentialFoam?, [(file, [(pattern, repl)])])."""
    def until(n: int) -> list:
        return [("system/controlDict", [(r"^endTime .*$", f"endTime         {start + n};"),
                                        (r"^writeInterval .*$", f"writeInterval   {start + n};"),
                                        (r"^writeFormat .*$", "writeFormat     ascii;")])]

    end = until(iterations)
    simple = [("system/fvSolution", [
        (r"consistent      yes;", "consistent      no;"),
        (r"^(\s*)U(\s+)0.9;", r"\1U\g<2>0.7;"),
        (r"^relaxationFactors\n\{\n", "relaxationFactors\n{\n    fields\n    {\n        p               0.3;\n    }\n"),
    ])]
    no_stop = [("system/fvSolution", [(r"^(\s*)(p|U|\"\(k\|epsilon\)\")(\s+)1e-5;", r"\1\2\g<3>1e-12;")])]
    return {
        "control": (False, end + no_stop + [("system/controlDict", [(r"writeResidualFields no;", "writeResidualFields yes;")])]),
        "nonorth2": (False, end + no_stop + [("system/fvSolution", [(r"nNonOrthogonalCorrectors 0;", "nNonOrthogonalCorrectors 2;")])]),
        "upwind": (False, end + no_stop + [("system/fvSchemes", [(r"bounded Gauss linearUpwind grad\(U\);", "bounded Gauss upwind;")])]),
        "tight-solvers": (False, end + no_stop + [("system/fvSolution", [(r"relTol          0.1;", "relTol          0.001;")])]),
        "simple-relax": (False, end + no_stop + simple),
        # The same, four times as long: does classic SIMPLE reach 1e-5?
        "simple-relax-long": (False, until(4 * iterations) + no_stop + simple),
        # potentialFoam needs its own solver entry and loop settings.
        "potential-start": (True, end + [
                                   ("system/fvSolution", [
                                       (r"^solvers\n\{\n", "solvers\n{\n    Phi\n    {\n        solver          GAMG;\n"
                                        "        smoother        GaussSeidel;\n        tolerance       1e-6;\n        relTol          0.01;\n    }\n"),
                                       (r"^SIMPLE\n\{", "potentialFlow\n{\n    nNonOrthogonalCorrectors 3;\n}\n\nSIMPLE\n{"),
                                   ]),
                                   ("system/fvSchemes", [(r"^(\s*div\(phi,U\).*)$", "\\1\n    div(div(phi,U)) Gauss linear;")]),
                                   ] + no_stop),
    }


def run(cmd: list, case: pathlib.Path, log: str) -> None:
    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", "/usr/share/openfoam")
    with open(case / log, "w") as f:
        r = subprocess.run(cmd, cwd=case, stdout=f, stderr=subprocess.STDOUT, env=env)
    if r.returncode != 0:
        sys.exit(f"{case / log}: {cmd[0]} exited with {r.returncode}")


def prepare(base: pathlib.Path, out: pathlib.Path, start: int, from_zero: bool, edits: list) -> None:
    tmp = out.with_name(out.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    shutil.copytree(base / "system", tmp / "system")
    shutil.copytree(base / "constant", tmp / "constant", symlinks=True)
    shutil.copytree(base / ("0" if from_zero else str(start)), tmp / ("0" if from_zero else str(start)))
    for rel, subs in edits:
        edit(tmp / rel, *subs)
    shutil.rmtree(out, ignore_errors=True)
    tmp.rename(out)


def last_levels(case: pathlib.Path, last: int) -> tuple:
    """Median residual per field over the last `last` iterations, the last
    iteration, and per field the median of the final half of that window
    over its first half (< 1: still falling)."""
    hist = residuals(case)
    end = max(max(h) for h in hist.values())
    med = lambda f, lo, hi: float(np.median([r for i, r in hist[f].items() if lo < i <= hi]))  # noqa: E731
    lv = {f: med(f, end - last, end) for f in FIELDS if f in hist}
    trend = {f: med(f, end - last // 2, end) / med(f, end - last, end - last // 2) for f in lv}
    return lv, end, trend


def read_internal(path: pathlib.Path) -> np.ndarray:
    text = path.read_text()
    m = re.search(r"internalField\s+nonuniform\s+List<(scalar|vector)>\s*(\d+)\s*\(", text)
    if not m:
        sys.exit(f"{path}: expected a nonuniform internalField")
    body = text[m.end():]
    n = int(m.group(2))
    vals = np.array(body[: body.index("\n)\n")].replace("(", " ").replace(")", " ").split(), dtype=float)
    return vals.reshape(n, -1) if m.group(1) == "vector" else vals


def read_labels(path: pathlib.Path) -> np.ndarray:
    """A labelList (polyMesh owner/neighbour, a set), ASCII or binary with 32-bit labels."""
    data = path.read_bytes()
    head_end = data.index(b"}") + 1
    binary = re.search(rb"format\s+binary", data[:head_end]) is not None
    if binary and re.search(rb"label=64", data[:head_end]):
        sys.exit(f"{path}: 64-bit labels are not read here")
    m = re.compile(rb"^(\d+)\s*\(", flags=re.M).search(data, head_end)
    if not m:
        sys.exit(f"{path}: expected a label list")
    n = int(m.group(1))
    # Sets are written as ASCII token lists even under `format binary`.
    text = data[m.end():data.find(b")", m.end())]
    if re.fullmatch(rb"[\d\s]*", text) and len(text.split()) == n:
        return np.array(text.split(), dtype=np.int64)
    if not binary:
        sys.exit(f"{path}: expected {n} labels")
    return np.frombuffer(data, dtype="<i4", count=n, offset=m.end()).astype(np.int64)


def locate(case: pathlib.Path, base: pathlib.Path, t: int) -> tuple:
    """Share of the L1 residual in the worst cells, and how many of those are
    (or touch a face) in each checkMesh set; also the cell centres and the
    residual fields read (by name), for the hot-spot probes."""
    mesh = base / "constant" / "polyMesh"
    owner = read_labels(mesh / "owner")
    neigh = read_labels(mesh / "neighbour")
    sets = {}
    for s in sorted((mesh / "sets").glob("*")) if (mesh / "sets").is_dir() else []:
        labels = read_labels(s)
        if "Cells" in s.name:
            sets[s.name] = set(int(c) for c in labels)
        else:
            cells = set(int(owner[f]) for f in labels)
            cells |= set(int(neigh[f]) for f in labels if f < len(neigh))
            sets[s.name] = cells
    rows, residual = [], {}
    if not (case / str(t) / "C").exists():
        run(["postProcess", "-func", "writeCellCentres", "-time", str(t)], case, "log.writeCellCentres")
    centres = read_internal(case / str(t) / "C")
    lo, hi = centres.min(axis=0), centres.max(axis=0)
    for field in ["p", "Ux", "Uy", "Uz"]:
        path = case / str(t) / f"initialResidual:{field}"
        if re.search(r"internalField\s+uniform", path.read_text()):
            # v1912 writes the vector components' residual fields as uniform 0.
            print(f"{path}: uniform (not filled by this OpenFOAM), skipped")
            continue
        r = residual[field] = np.abs(read_internal(path))
        order = np.argsort(r)[::-1]
        total = r.sum()
        for top in [10, 100, 1000]:
            worst = order[:top]
            c = centres[worst]
            # How far the worst cells lie from the domain's sides and top.
            edge = np.minimum(np.minimum(c - lo, hi - c)[:, :2].min(axis=1), hi[2] - c[:, 2])
            where = {
                "z median m": float(np.median(c[:, 2])),
                "within 60 m of a side/top": int((edge < 60.0).sum()),
                "x (median) m": float(np.median(c[:, 0])),
                "y (median) m": float(np.median(c[:, 1])),
            }
            hits = {n: sum(int(x) in cs for x in worst) for n, cs in sets.items()}
            rows.append((field, top, float(r[worst].sum() / total), hits, where))
    return rows, {n: len(cs) for n, cs in sets.items()}, centres, residual


def hotspots(control: pathlib.Path, t: int, iterations: int, speed: float, residual_p: np.ndarray,
             centres: np.ndarray, n: int = 20) -> None:
    """Continues the control run from `t` with probes at the n cells of largest
    p residual and reports whether U there oscillates, drifts or is still."""
    case = control.with_name("hotspots")
    worst = np.argsort(residual_p)[::-1][:n]
    centres = centres[worst]
    log = case / "log.simpleFoam"
    if not (log.exists() and log.read_text(errors="replace").rstrip().endswith("End")):
        tmp = case.with_name("hotspots.tmp")
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir()
        for d in ["system", "constant", str(t)]:
            shutil.copytree(control / d, tmp / d, symlinks=True)
        for f in ["C", "Cx", "Cy", "Cz"]:
            (tmp / str(t) / f).unlink(missing_ok=True)
        locs = "\n".join(f"            ({x:.6f} {y:.6f} {z:.6f})" for x, y, z in centres)
        edit(tmp / "system" / "controlDict",
             (r"^endTime .*$", f"endTime         {t + iterations};"),
             (r"^writeInterval .*$", f"writeInterval   {t + iterations};"),
             (r"writeResidualFields yes;", "writeResidualFields no;"),
             (r"probeLocations\s*\([^)]*(\([^)]*\)\s*)*\);", f"probeLocations\n        (\n{locs}\n        );"))
        shutil.rmtree(case, ignore_errors=True)
        tmp.rename(case)
        print("running hotspots ...", flush=True)
        run(["simpleFoam"], case, "log.simpleFoam")
    _, u = probes(case)
    mag = np.linalg.norm(u, axis=2)
    amp = (mag.max(0) - mag.min(0)) / speed
    it = np.arange(mag.shape[0])
    print(f"U at the {n} cells of largest p residual over {mag.shape[0]} further iterations "
          f"(cells at z {np.median(centres[:, 2]):.1f} m median):")
    print("| cell | z m | mean abs(U) m/s | range / U_in | linear drift / U_in | dominant period (iterations) | its share of the detrended power |")
    print("|---|---|---|---|---|---|---|")
    for j in range(mag.shape[1]):
        x = mag[:, j] - np.polyval(np.polyfit(it, mag[:, j], 1), it)
        spec = np.abs(np.fft.rfft(x * np.hanning(len(x)))) ** 2
        k = 1 + int(np.argmax(spec[1:]))
        drift = np.polyfit(it, mag[:, j], 1)[0] * len(it) / speed
        print(f"| {int(worst[j])} | {centres[j, 2]:.1f} | {mag[:, j].mean():.3f} | {100 * amp[j]:.3f} % | "
              f"{100 * drift:+.3f} % | {len(x) / k:.1f} | {100 * spec[k] / spec[1:].sum():.0f} % |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("base", type=pathlib.Path)
    ap.add_argument("--start", type=int, default=300)
    ap.add_argument("--iterations", type=int, default=150)
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("build/resid/runs"))
    ap.add_argument("--only", help="comma-separated variant names")
    ap.add_argument("--speed", type=float, default=8.0, help="inflow speed (m/s) of the case")
    a = ap.parse_args()
    if not (a.base / str(a.start)).is_dir():
        sys.exit(f"{a.base}: expected the time folder {a.start} of a solved run")
    todo = variants(a.start, a.iterations)
    names = a.only.split(",") if a.only else list(todo)
    for name in names:
        if name not in todo:
            sys.exit(f"--only: unknown variant {name!r}; expected one of {', '.join(todo)}")
        case = a.out / name
        log = case / "log.simpleFoam"
        if log.exists() and log.read_text(errors="replace").rstrip().endswith("End"):
            continue
        from_zero, edits = todo[name]
        prepare(a.base, case, a.start, from_zero, edits)
        print(f"running {name} ...", flush=True)
        if from_zero:
            run(["potentialFoam", "-writep"], case, "log.potentialFoam")
        run(["simpleFoam"], case, "log.simpleFoam")
    base_levels, base_end, _ = last_levels(a.base, 50)
    print(f"plateau of the base run (median of its last 50 of {base_end} iterations): "
          + ", ".join(f"{f} {v:.2e}" for f, v in base_levels.items()))
    print("| variant | iterations | " + " | ".join(FIELDS) + " | max / base max | trend of the max field |")
    print("|---|---|" + "---|" * len(FIELDS) + "---|---|")
    for name in names:
        lv, end, trend = last_levels(a.out / name, 50)
        worst = max(lv, key=lv.get)
        ratio = lv[worst] / max(base_levels.values())
        print(f"| {name} | {end} | " + " | ".join(f"{lv.get(f, float('nan')):.2e}" for f in FIELDS)
              + f" | {ratio:.2f} | {worst} x{trend[worst]:.2f} per 25 it. |")
    if "control" in names:
        rows, sizes, centres, residual = locate(a.out / "control", a.base, a.start + a.iterations)
        names_ = list(sizes)
        print(f"{len(centres)} cells; cells in (or next to a face of) each checkMesh set: {sizes}")
        wnames = list(rows[0][4])
        print("| field | worst cells | share of the L1 residual | " + " | ".join(f"in {n}" for n in names_) + " | "
              + " | ".join(wnames) + " |")
        print("|---|---|---|" + "---|" * (len(names_) + len(wnames)))
        for field, top, share, hits, where in rows:
            print(f"| {field} | {top} | {100 * share:.1f} % | " + " | ".join(str(hits[n]) for n in names_) + " | "
                  + " | ".join(f"{where[w]:.0f}" for w in wnames) + " |")
        hotspots(a.out / "control", a.start + a.iterations, 100, a.speed, residual["p"], centres)


if __name__ == "__main__":
    main()
