"""End-to-end evaluation throughput (`make bench-eval`), in flights per second:

1. `teevtol eval`'s rollout (`policy::rollout`: the Rust batch env + ort,
   one call per policy per step), timed by benches/ort_infer.rs --eval;
2. the bare ort inference of exactly the observation batches that rollout
   fed the policies (same calls, same batch sizes), timed in the same run;
3. a batched Python loop doing the same flights: the Gymnasium vector env
   from `import teevtol` (evaluation mode) + onnxruntime, greedy argmax.

Flights: every policy x every wind field x every pool pair of the OD set,
in the same order on both sides; both sides use one intra-op thread, and
their success counts are compared (same engine, same greedy rule).

    python pipeline/bench/eval_bench.py [--policies P.onnx ...] [--winds W.h5 ...]
        [--od assets/od/helsinki.json] [--out results/bench/eval.json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import onnxruntime as ort

import teevtol

ROOT = Path(__file__).resolve().parents[2]


def rust_side(policies, winds, od) -> dict:
    cmd = ["cargo", "bench", "--quiet", "--bench", "ort_infer", "--", "--eval", "--od", od,
           "--winds", *winds, "--policies", *policies]
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"rust bench failed ({' '.join(cmd[:6])} ...):\n{res.stderr[-3000:]}")
    rows = [json.loads(line) for line in res.stdout.splitlines() if line.startswith("{")]
    if not rows:
        sys.exit(f"rust bench printed no result:\n{res.stdout[-2000:]}")
    return rows[-1]


def pool_pairs(od: str):
    pools = json.load(open(od))["pools"]
    return [(p["origin"], p["dest"]) for cls in ("near", "mid", "far") for p in pools[cls]]


def python_loop(policies, winds, od) -> dict:
    world = teevtol.World.from_assets([str(w) for w in winds], str(od))
    pairs = pool_pairs(od)
    n_fields = len(winds)
    cases = [(f, o, d) for _ in policies for f in range(n_fields) for o, d in pairs]
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    so.inter_op_num_threads = 1
    sessions = [ort.InferenceSession(str(p), so, providers=["CPUExecutionProvider"]) for p in policies]
    names = [s.get_inputs()[0].name for s in sessions]
    per_policy = len(cases) // len(policies)
    rows_of = [np.arange(k * per_policy, (k + 1) * per_policy) for k in range(len(policies))]

    def fly(cases):
        env = teevtol.UrbanWindVectorEnv.evaluation(world, cases)
        obs, _ = env.reset(seed=0)
        actions = np.full(env.num_envs, teevtol.STAY_ACTION, dtype=np.int64)
        calls = 0
        while not env.all_finished:
            finished = env.finished
            for k, sess in enumerate(sessions):
                rows = rows_of[k][rows_of[k] < len(cases)]
                rows = rows[~finished[rows]]
                if rows.size == 0:
                    continue
                out = sess.run(None, {names[k]: obs[rows]})[0]
                actions[rows] = out.argmax(axis=1) if out.ndim == 2 else out.reshape(-1)
                calls += 1
            obs, _, _, _, _ = env.step(actions)
        return env, calls

    fly(cases[: min(64, len(cases))])  # warm-up
    t0, c0 = time.perf_counter(), time.process_time()
    env, calls = fly(cases)
    secs, cpu = time.perf_counter() - t0, time.process_time() - c0
    causes = np.asarray(env.episode_info()["cause"])
    success = teevtol.TERMINATION_NAMES.index("success")
    return {"impl": "python-vector-env+onnxruntime", "flights": len(cases), "seconds": secs, "cpu_s": cpu,
            "ort_calls": calls, "successes": int((causes == success).sum())}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--policies", nargs="*", default=None)
    ap.add_argument("--winds", nargs="*", default=None)
    ap.add_argument("--od", default=str(ROOT / "assets/od/helsinki.json"))
    ap.add_argument("--out", default=str(ROOT / "results/bench/eval.json"))
    a = ap.parse_args()
    policies = a.policies or [str(p) for p in (ROOT / "assets/policies").glob("*.onnx")
                              if p.stem in ("energy", "time", "all")]
    policies = sorted(policies)
    winds = a.winds or sorted(str(p) for p in (ROOT / "assets/winds").glob("D*-S*.h5"))
    if not policies or not winds:
        sys.exit("bench-eval needs policies (assets/policies/*.onnx) and winds (assets/winds/*.h5)")
    r = rust_side(policies, winds, a.od)
    p = python_loop(policies, winds, a.od)
    flights = r["flights"]
    assert p["flights"] == flights
    rust_fps, bare_fps, py_fps = flights / r["rollout_s"], flights / r["bare_inference_s"], flights / p["seconds"]
    print(f"flights: {len(policies)} policies x {r['fields']} fields x {r['pairs']} pool pairs = {flights}; "
          f"{r['env_steps']} env steps, {r['obs_rows']} observations in {r['ort_calls']} ort calls; 1 intra-op thread each")
    print(f"{'':44} {'seconds':>8} {'CPU s':>8} {'flights/s':>10}  (load {os.getloadavg()[0]:.1f})")
    print(f"{'teevtol eval rollout (Rust env + ort)':44} {r['rollout_s']:>8.3f} {r['rollout_cpu_s']:>8.3f} {rust_fps:>10.0f}")
    print(f"{'bare ort inference, same observations':44} {r['bare_inference_s']:>8.3f} {r['bare_inference_cpu_s']:>8.3f} {bare_fps:>10.0f}")
    print(f"{'Python vector env + onnxruntime loop':44} {p['seconds']:>8.3f} {p['cpu_s']:>8.3f} {py_fps:>10.0f}")
    print(f"rollout / bare inference time: {r['rollout_s'] / r['bare_inference_s']:.2f}x (target <= 1.3x); "
          f"rollout vs Python loop: {rust_fps / py_fps:.2f}x the flights/s (target >= 1.5x)")
    print(f"successes: rust {r['successes']}, python {p['successes']} (same flights, same greedy rule)")
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    tmp.write_text(json.dumps({"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                               "load_avg_1m": os.getloadavg()[0], "rust": r, "python": p}, indent=2))
    os.replace(tmp, out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
