"""Reference side of `make bench-dijkstra`: scipy.sparse.csgraph.dijkstra on
exactly the graph and edge costs the Rust bench exported (CSR arrays whose
weights come from THE Rust move cost), checked to find the same distances,
and timed INTERLEAVED with our solve: the Rust bench binary runs as a server
(`--serve`, command in meta.json) that does one full single-source solve per
request and reports its own in-process time, so process start-up and graph
setup are not counted. Rep by rep the solves alternate (every order in
turn; ours once on one thread and, where the machine has two cores, once on
two with split buckets, bit-identical), so the drift of the shared VM, which reached ~45 % between the
Rust and the Python timing windows when they ran one after the other, hits
both sides of each pair alike; the figure is the median of the per-pair
ratios.

    python pipeline/bench/bench_dijkstra.py build/bench/dijkstra [--reps N]
"""

import argparse
import itertools
import json
import os
import resource
import statistics
import subprocess
import sys
import time

import numpy as np
import scipy
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra


def cpu_s():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def load_avg():
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def fingerprint(dist):
    """XOR of the float64 bit patterns, as the Rust bench's dist_fingerprint."""
    return f"{int(np.bitwise_xor.reduce(dist.view(np.uint64))):016x}"


class RustSolver:
    """The bench binary in --serve mode: one full solve per request."""

    def __init__(self, cmd):
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline().strip()
        if line != "ready":
            sys.exit(f"bench server did not start: {line!r}")

    def solve(self, threads=1):
        self.proc.stdin.write(f"solve {threads}\n")
        self.proc.stdin.flush()
        wall, cpu, fp = self.proc.stdout.readline().split()
        return float(wall), float(cpu), fp

    def close(self):
        self.proc.stdin.close()
        if self.proc.wait(timeout=60) != 0:
            sys.exit(f"bench server exited with {self.proc.returncode}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir", nargs="?", default="build/bench/dijkstra")
    ap.add_argument("--reps", type=int, default=21, help="interleaved pairs (>= 7; 21 so that one run's median is not moved by a few solves hit by the VM's neighbours)")
    args = ap.parse_args()
    if args.reps < 7:
        sys.exit("--reps must be at least 7 for a median of pairs")
    d = args.dir
    meta = json.load(open(os.path.join(d, "meta.json")))
    n = meta["n"]
    t0 = time.perf_counter()
    indptr = np.fromfile(os.path.join(d, "indptr.i64"), dtype="<i8")
    indices = np.fromfile(os.path.join(d, "indices.i32"), dtype="<i4")
    weights = np.fromfile(os.path.join(d, "weights.f64"), dtype="<f8")
    rust_dist = np.fromfile(os.path.join(d, "dist.f64"), dtype="<f8")
    t_load = time.perf_counter() - t0
    if fingerprint(rust_dist) != meta["dist_fingerprint"]:
        sys.exit("exported distances do not match the bench's fingerprint")

    t0, c0 = time.perf_counter(), cpu_s()
    graph = csr_matrix((weights, indices, indptr.astype(np.int32)), shape=(n, n))
    t_build, c_build = time.perf_counter() - t0, cpu_s() - c0

    def scipy_solve():
        t0, c0 = time.perf_counter(), cpu_s()
        dist = dijkstra(graph, directed=True, indices=meta["source"])
        return time.perf_counter() - t0, cpu_s() - c0, dist

    load_before = load_avg()
    rust = RustSolver(meta["serve_cmd"])
    # The split-bucket search (dijkstra_threads) on two threads where the
    # machine has them: same distances bit for bit, timed in the same pairs.
    threads = min(2, os.cpu_count() or 1)
    # One untimed solve each: first-touch page faults and caches.
    rust.solve()
    if threads > 1:
        rust.solve(threads)
    dist = scipy_solve()[2]
    ours, split, theirs = [], [], []
    solvers = [lambda: ours.append(rust.solve()), lambda: theirs.append(scipy_solve())]
    if threads > 1:
        solvers.append(lambda: split.append(rust.solve(threads)))
    # Every order of the solvers in turn, so drift and caches hit all alike.
    orders = list(itertools.permutations(range(len(solvers))))
    for rep in range(args.reps):
        for i in orders[rep % len(orders)]:
            solvers[i]()
    rust.close()
    load_after = load_avg()

    served_same = all(fp == meta["dist_fingerprint"] for _, _, fp in ours + split)
    both = np.isfinite(rust_dist) & np.isfinite(dist)
    same_reach = np.array_equal(np.isfinite(rust_dist), np.isfinite(dist))
    max_rel = float(np.max(np.abs(rust_dist[both] - dist[both]) / np.maximum(1.0, np.abs(dist[both]))))

    med = statistics.median
    ours_w, ours_c = [o[0] for o in ours], [o[1] for o in ours]
    th_w, th_c = [t[0] for t in theirs], [t[1] for t in theirs]
    ratio_w = [t / o for t, o in zip(th_w, ours_w)]
    ratio_c = [t / o for t, o in zip(th_c, ours_c)]
    print(f"graph: {n} cells {meta['shape']}, {meta['n_edges']} directed edges, source {meta['source']}")
    print(f"scipy {scipy.__version__}: load arrays {t_load:.2f} s (not counted), "
          f"graph build (csr_matrix) {t_build:.3f} s ({c_build:.3f} CPU-s)")
    print(f"interleaved full single-source solves, {args.reps} reps (every order of the solvers in turn; "
          f"load {load_before} before, {load_after} after):")
    print(f"  teevtol (1 thread, in-process time of the --serve bench): median {med(ours_w):.3f} s wall "
          f"(min {min(ours_w):.3f}, max {max(ours_w):.3f}), median {med(ours_c):.3f} thread-CPU-s")
    print(f"  scipy solve: median {med(th_w):.3f} s wall (min {min(th_w):.3f}, max {max(th_w):.3f}), "
          f"median {med(th_c):.3f} CPU-s")
    print(f"  per-pair ratio scipy/teevtol (1 thread): wall median {med(ratio_w):.2f}x "
          f"(min {min(ratio_w):.2f}, max {max(ratio_w):.2f}), CPU median {med(ratio_c):.2f}x "
          f"(target >= 4x, wall, solve alone); vs scipy build + solve "
          f"{(t_build + med(th_w)) / med(ours_w):.2f}x (medians)")
    if split:
        sp_w = [o[0] for o in split]
        ratio_s = [t / o for t, o in zip(th_w, sp_w)]
        print(f"  teevtol ({threads} threads, split buckets, scipy on one): median {med(sp_w):.3f} s wall "
              f"(min {min(sp_w):.3f}, max {max(sp_w):.3f}); per-pair ratio scipy/teevtol wall median "
              f"{med(ratio_s):.2f}x (min {min(ratio_s):.2f}, max {max(ratio_s):.2f}); "
              f"speed-up over 1 thread {med([o / p for o, p in zip(ours_w, sp_w)]):.2f}x")
    print(f"  pairs (teevtol s, scipy s): "
          + ", ".join(f"({o:.3f}, {t:.3f})" for o, t in zip(ours_w, th_w)))
    print(f"agreement: served solves equal the exported distances bit for bit {served_same}, "
          f"same reachable set {same_reach}, max relative distance difference {max_rel:.2e}")
    if not served_same or not same_reach or max_rel > 1e-9:
        sys.exit("distances differ between teevtol and scipy")


if __name__ == "__main__":
    main()
