"""What holds the residuals at ~3e-4 (issue 12.3): residual levels and the
probe signals' amplitude and spectrum over the last iterations of a run.

Usage: python openfoam_cases/convergence.py CASE [--last 150] [--speed 14]
CASE holds log.simpleFoam* and postProcessing/probes/*/U (every restart's
folder is read and joined by iteration).
"""

import argparse
import pathlib
import re

import numpy as np


def residuals(case: pathlib.Path) -> dict:
    hist: dict = {}
    it = None
    for log in sorted(case.glob("log.simpleFoam*")):
        if log.name.endswith("stderr"):
            continue
        seen = set()
        for line in log.read_text(errors="replace").splitlines():
            m = re.match(r"^Time = (\d+)", line)
            if m:
                it, seen = int(m.group(1)), set()
                continue
            m = re.search(r"Solving for (\w+), Initial residual = ([-\d.eE+]+)", line)
            if m and it is not None and m.group(1) not in seen:
                seen.add(m.group(1))
                hist.setdefault(m.group(1), {})[it] = float(m.group(2))
    return hist


def probes(case: pathlib.Path) -> tuple:
    rows = {}
    for f in sorted(case.glob("postProcessing/probes/*/U")):
        for line in f.read_text().splitlines():
            if line.startswith("#") or not line.strip():
                continue
            nums = [float(x) for x in line.replace("(", " ").replace(")", " ").split()]
            if (len(nums) - 1) % 3 == 0:
                rows[int(round(nums[0]))] = np.array(nums[1:]).reshape(-1, 3)
    its = np.array(sorted(rows))
    return its, np.stack([rows[i] for i in its])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", type=pathlib.Path)
    ap.add_argument("--last", type=int, default=150)
    ap.add_argument("--speed", type=float, required=True, help="inflow speed (m/s)")
    a = ap.parse_args()
    hist = residuals(a.case)
    last_it = max(max(h) for h in hist.values())
    print(f"{a.case}: {last_it} iterations; residuals over the last {a.last}:")
    for f in ["Ux", "Uy", "Uz", "p", "k", "epsilon"]:
        if f in hist:
            v = np.array([r for i, r in hist[f].items() if i > last_it - a.last])
            print(f"  {f:8s} median {np.median(v):.2e}  min {v.min():.2e}  max {v.max():.2e}")
    its, u = probes(a.case)
    keep = its > its[-1] - a.last
    # Probes outside every cell read -VGREAT: dropped, as the gate does.
    found = (np.abs(u) < 1e6).all(axis=(0, 2))
    u = u[:, found]
    mag = np.linalg.norm(u[keep], axis=2)  # (iterations, probes)
    amp = (mag.max(0) - mag.min(0)) / a.speed
    print(
        f"probe |U| range over the last {keep.sum()} iterations / U_in: median {100*np.median(amp):.2f} %, "
        f"p95 {100*np.percentile(amp, 95):.2f} %, max {100*amp.max():.2f} %; probes above 1 %: {int((amp > 0.01).sum())} of {len(amp)} in cells"
    )
    # Spectrum of the detrended signal of the probes that still move most.
    worst = np.argsort(amp)[::-1][:5]
    t = np.arange(mag.shape[0])
    for j in worst:
        x = mag[:, j] - np.polyval(np.polyfit(t, mag[:, j], 1), t)
        spec = np.abs(np.fft.rfft(x * np.hanning(len(x)))) ** 2
        freq = np.fft.rfftfreq(len(x))
        k = 1 + int(np.argmax(spec[1:]))
        share = spec[k] / spec[1:].sum()
        drift = abs(np.polyfit(t, mag[:, j], 1)[0]) * len(t) / a.speed
        print(
            f"  probe {j:2d}: range {100*amp[j]:.2f} % of U_in, linear drift {100*drift:.2f} %, "
            f"dominant period {1/freq[k]:.1f} iterations ({100*share:.0f} % of the detrended power)"
        )


if __name__ == "__main__":
    main()
