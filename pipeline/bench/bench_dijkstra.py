"""Reference side of `make bench-dijkstra`: scipy.sparse.csgraph.dijkstra on
exactly the graph and edge costs the Rust bench exported (CSR arrays whose
weights come from THE Rust move cost), timed as graph build (CSR matrix from
the arrays) and solve separately, next to the Rust figures of the same run,
and checked to find the same distances.

    python pipeline/bench/bench_dijkstra.py build/bench/dijkstra
"""

import json
import os
import resource
import sys
import time

import numpy as np
import scipy
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra


def cpu_s():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "build/bench/dijkstra"
    meta = json.load(open(os.path.join(d, "meta.json")))
    n = meta["n"]
    t0 = time.perf_counter()
    indptr = np.fromfile(os.path.join(d, "indptr.i64"), dtype="<i8")
    indices = np.fromfile(os.path.join(d, "indices.i32"), dtype="<i4")
    weights = np.fromfile(os.path.join(d, "weights.f64"), dtype="<f8")
    rust_dist = np.fromfile(os.path.join(d, "dist.f64"), dtype="<f8")
    t_load = time.perf_counter() - t0

    t0, c0 = time.perf_counter(), cpu_s()
    graph = csr_matrix((weights, indices, indptr.astype(np.int32)), shape=(n, n))
    t_build, c_build = time.perf_counter() - t0, cpu_s() - c0

    # Best and median of 5, as the Rust side reports.
    solves = []
    for _ in range(5):
        t0, c0 = time.perf_counter(), cpu_s()
        dist = dijkstra(graph, directed=True, indices=meta["source"])
        solves.append((time.perf_counter() - t0, cpu_s() - c0))
    t_solve, _ = min(solves)
    t_median = sorted(s[0] for s in solves)[2]
    c_solve = sorted(s[1] for s in solves)[2]

    both = np.isfinite(rust_dist) & np.isfinite(dist)
    same_reach = np.array_equal(np.isfinite(rust_dist), np.isfinite(dist))
    max_rel = float(np.max(np.abs(rust_dist[both] - dist[both]) / np.maximum(1.0, np.abs(dist[both]))))

    ours_full = meta["teevtol_solve_s_best"]
    print(f"graph: {n} cells {meta['shape']}, {meta['n_edges']} directed edges, source {meta['source']}")
    print(f"scipy {scipy.__version__}: load arrays {t_load:.2f} s (not counted), "
          f"graph build (csr_matrix) {t_build:.3f} s, solve {t_solve:.3f} s wall (best of 5; median {t_median:.3f} s), "
          f"{c_solve:.3f} CPU-s (median), "
          f"build + solve {t_build + t_solve:.3f} s")
    print(f"teevtol: graph build 0 s (implicit; exporting this CSR took {meta['export_csr_build_s']:.2f} s), "
          f"full solve {ours_full:.3f} s (best of 5, median {meta['teevtol_solve_s_median']:.3f} s), "
          f"{meta['teevtol_solve_cpu_s_median']:.3f} CPU-s")
    print(f"speed-up: teevtol full solve vs scipy solve alone {t_solve / ours_full:.2f}x (best vs best), "
          f"{t_median / meta['teevtol_solve_s_median']:.2f}x (median vs median), "
          f"vs scipy build + solve {(t_build + t_solve) / ours_full:.2f}x (target >= 4x vs solve alone)")
    print(f"speed-up in CPU time (steadier on a shared machine): scipy solve {c_solve:.3f} CPU-s / teevtol "
          f"{meta['teevtol_solve_cpu_s_median']:.3f} CPU-s = {c_solve / meta['teevtol_solve_cpu_s_median']:.2f}x (medians)")
    print(f"agreement: same reachable set {same_reach}, max relative distance difference {max_rel:.2e}")
    if not same_reach or max_rel > 1e-9:
        sys.exit("distances differ between teevtol and scipy")


if __name__ == "__main__":
    main()
