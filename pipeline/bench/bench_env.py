"""Python side of `make bench-env`: steps/s through the teevtol bindings next
to the same Rust BatchEnv stepped with no Python between steps, in the same
process and on the same env, and next to Gymnasium's SyncVectorEnv over the
single env (the reference way of batching a Gymnasium env in Python).

Rates are medians over alternating repeats (Rust, bindings, Gymnasium
wrapper, Rust, ...), so load on the machine hits every side alike.

    python pipeline/bench/bench_env.py [--envs 1024] [--seconds 1] [--repeats 5]
"""

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import teevtol

FORWARD = teevtol.action_index(1, 0, 0)


def actions(rng, shape):
    # Mostly "forward" moves so episodes last tens of steps, as in benches/env.rs.
    a = rng.integers(0, teevtol.N_ACTIONS, size=shape)
    return np.where(rng.random(shape) < 0.7, FORWARD, a).astype(np.int64)


def rate(step, n_per_call, seconds):
    step()
    calls, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        step()
        calls += 1
    return calls * n_per_call / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--envs", type=int, default=1024)
    ap.add_argument("--seconds", type=float, default=1.0)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    n = a.envs
    # The shipped Helsinki grid's size, as benches/env.rs.
    world = teevtol.World.synthetic(shape=(106, 170, 10), wind=(8.0, 2.0), n_fields=4, n_pairs=64, seed=0)
    rng = np.random.default_rng(0)
    table = actions(rng, (64, n))

    venv = teevtol.UrbanWindVectorEnv(world, num_envs=n, seed=0, autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
    venv.reset(seed=0)
    raw = venv.unwrapped._env  # the Rust BatchEnv behind it
    i = [0]

    def rust_rounds():
        # 64 rounds per call, all in Rust: the reference for the binding overhead.
        raw.step_rounds_in_rust(table, 64)

    def raw_step():
        raw.step(table[i[0] % 64])
        i[0] += 1

    def gym_step():
        venv.step(table[i[0] % 64])
        i[0] += 1

    sides = {"rust": [], "bindings": [], "vector_env": []}
    for _ in range(a.repeats):
        sides["rust"].append(rate(rust_rounds, 64 * n, a.seconds))
        sides["bindings"].append(rate(raw_step, n, a.seconds))
        sides["vector_env"].append(rate(gym_step, n, a.seconds))
    med = {k: statistics.median(v) for k, v in sides.items()}
    print(f"env steps/s at n={n}, median of {a.repeats} alternating runs of {a.seconds:g} s (same process, same env):")
    print(f"  rust     BatchEnv.step_into, 64 rounds per call, no Python between steps: {med['rust'] / 1e6:7.2f} M steps/s")
    print(f"  python   teevtol.BatchEnv.step (zero-copy bindings):                     {med['bindings'] / 1e6:7.2f} M steps/s"
          f"  ({med['bindings'] / med['rust']:.2f}x rust)")
    print(f"  python   teevtol.UrbanWindVectorEnv.step (Gymnasium VectorEnv):           {med['vector_env'] / 1e6:7.2f} M steps/s"
          f"  ({med['vector_env'] / med['rust']:.2f}x rust; targets >= 10 M steps/s and >= 0.6x)")

    nxt = teevtol.UrbanWindVectorEnv(world, num_envs=n, seed=0)
    nxt.reset(seed=0)

    def next_step():
        nxt.step(table[i[0] % 64])
        i[0] += 1

    print(f"  python   same, autoreset NEXT_STEP (default):                            "
          f"{rate(next_step, n, a.seconds) / 1e6:7.2f} M steps/s")

    env = teevtol.UrbanWindEnv(world)
    env.reset(seed=0)
    seq = actions(rng, 100_000)
    j = [0]

    def sstep():
        _, _, term, trunc, _ = env.step(seq[j[0] % len(seq)])
        j[0] += 1
        if term or trunc:
            env.reset()

    r_single = rate(sstep, 1, a.seconds)
    print(f"  python   teevtol.UrbanWindEnv (single):                                  {r_single / 1e6:7.3f} M steps/s")

    n_ref = 64
    ref = gym.vector.SyncVectorEnv([lambda: teevtol.UrbanWindEnv(world) for _ in range(n_ref)],
                                   autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
    ref.reset(seed=0)
    reft = actions(rng, (64, n_ref))
    k = [0]

    def rstep():
        ref.step(reft[k[0] % 64])
        k[0] += 1

    r_ref = rate(rstep, n_ref, a.seconds)
    print(f"  reference gymnasium SyncVectorEnv n={n_ref} over the single env:           {r_ref / 1e6:7.3f} M steps/s")
    print(f"  batched vector env vs SyncVectorEnv: {med['vector_env'] / r_ref:.0f}x")


if __name__ == "__main__":
    main()
