"""Batched policy inference: Rust ort (benches/ort_infer.rs) vs Python onnxruntime, same model, same run.

    python pipeline/bench/ort_bench.py [MODEL.onnx] [--out results/bench/ort.json]

Without a model, a freshly initialised agent of the shipped architecture is
exported to a temp file (same graph size as the shipped policies). Both
sides use one intra-op thread.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import onnxruntime as ort

ROOT = Path(__file__).resolve().parents[2]
BATCHES = [1, 64, 1024]


def python_ort(model: Path) -> list[dict]:
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    so.inter_op_num_threads = 1
    sess = ort.InferenceSession(str(model), so, providers=["CPUExecutionProvider"])
    name = sess.get_inputs()[0].name
    rows = []
    for n in BATCHES:
        obs = np.random.default_rng(0).uniform(0, 50, (n, 22)).astype(np.float32)
        for _ in range(20):
            sess.run(None, {name: obs})
        calls, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < 0.5:
            sess.run(None, {name: obs})
            calls += 1
        secs = time.perf_counter() - t0
        rows.append({"impl": "python-onnxruntime", "batch": n, "calls": calls,
                     "us_per_call": secs / calls * 1e6, "obs_per_s": n * calls / secs})
    return rows


def rust_ort(model: Path) -> list[dict]:
    cmd = ["cargo", "bench", "--quiet", "--bench", "ort_infer", "--", str(model), *map(str, BATCHES)]
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"rust bench failed ({' '.join(cmd)}):\n{res.stderr[-2000:]}")
    return [json.loads(line) for line in res.stdout.splitlines() if line.startswith("{")]


def default_model(tmp: Path) -> Path:
    sys.path.insert(0, str(ROOT / "pipeline"))
    from teevtol_train.agent import Agent
    from teevtol_train.export import export_agent

    return export_agent(Agent(22, 27, 64), tmp / "bench_policy.onnx", {"teevtol.strategy": "bench"})


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("model", nargs="?")
    ap.add_argument("--out", default=str(ROOT / "results/bench/ort.json"))
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        model = Path(a.model) if a.model else default_model(Path(tmp))
        rows = rust_ort(model) + python_ort(model)
    print(f"model: {model if a.model else 'fresh agent (22-64-64-27 actor + critic)'}; 1 intra-op thread each")
    print(f"{'batch':>6} {'rust ort us/call':>17} {'python ort us/call':>19} {'speed-up':>9} {'rust obs/s':>12}")
    by = {(r["impl"], r["batch"]): r for r in rows}
    for n in BATCHES:
        r, p = by[("rust-ort", n)], by[("python-onnxruntime", n)]
        print(f"{n:>6} {r['us_per_call']:>17.1f} {p['us_per_call']:>19.1f} {p['us_per_call'] / r['us_per_call']:>8.2f}x"
              f" {r['obs_per_s']:>12.0f}")
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    meta = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "machine": platform.processor() or platform.machine(),
            "cpus": os.cpu_count(), "onnxruntime": ort.__version__}
    tmp_out = out.with_suffix(".tmp")
    tmp_out.write_text(json.dumps({"meta": meta, "rows": rows}, indent=2))
    os.replace(tmp_out, out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
