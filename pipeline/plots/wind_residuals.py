"""Residual history of every solved condition, one PNG per case, from the
run records (`<case>/teevtol-run.json`) the runner writes.

Usage: python pipeline/plots/wind_residuals.py openfoam_cases --out assets/winds/png [--conditions D030-S14,...]
"""

import argparse
import json
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def plot_one(rec_path: pathlib.Path, out: pathlib.Path) -> pathlib.Path:
    rec = json.loads(rec_path.read_text())
    hist = rec["outcome"]["history"]
    it = [h["time"] for h in hist]
    fig, ax = plt.subplots(figsize=(4.6, 3.0), dpi=80)
    for f in ["Ux", "Uy", "Uz", "p", "k", "epsilon"]:
        ax.semilogy(it, [h["residuals"].get(f, float("nan")) for h in hist], label=f, lw=1)
    ax.axhline(1e-5, color="k", ls=":", lw=0.8)
    verdict = rec["outcome"]["verdict"]
    (kind, why), = verdict.items() if isinstance(verdict, dict) else [(verdict, "")]
    warm = rec.get("warm_start_from")
    ax.set_title(f"{rec['condition']}: {kind} ({why}){', warm from ' + warm if warm else ''}", fontsize=7)
    ax.set_xlabel("SIMPLE iteration", fontsize=8)
    ax.set_ylabel("initial residual", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6, ncol=3)
    fig.tight_layout()
    dst = out / f"{rec['condition']}_residuals.png"
    fig.savefig(dst)
    plt.close(fig)
    return dst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("cases", type=pathlib.Path)
    ap.add_argument("--out", type=pathlib.Path, required=True)
    ap.add_argument("--conditions", default="", help="comma-separated case names; default every case with a run record")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    only = {c for c in a.conditions.split(",") if c}
    for rec in sorted(a.cases.glob("*/teevtol-run.json")):
        if only and rec.parent.name not in only:
            continue
        print(plot_one(rec, a.out))


if __name__ == "__main__":
    main()
