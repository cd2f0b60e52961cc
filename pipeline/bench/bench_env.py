"""Python side of `make bench-env`: steps/s through the teevtol bindings
(the batched vector env at 1024 envs, and the single Gymnasium env), next to
the reference way of batching a Gymnasium env in Python, SyncVectorEnv over
the same single env, in the same run.

    python pipeline/bench/bench_env.py [--envs 1024] [--seconds 3]
"""

import argparse
import time

import gymnasium as gym
import numpy as np

import teevtol


def actions(rng, shape):
    # Mostly "forward" moves so episodes last tens of steps, as in benches/env.rs.
    a = rng.integers(0, 27, size=shape)
    return np.where(rng.random(shape) < 0.7, 22, a).astype(np.int64)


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
    ap.add_argument("--seconds", type=float, default=3.0)
    a = ap.parse_args()
    world = teevtol.World.synthetic(shape=(106, 170, 10), wind=(8.0, 2.0), n_fields=4, n_pairs=64, seed=0)
    rng = np.random.default_rng(0)

    venv = teevtol.UrbanWindVectorEnv(world, num_envs=a.envs, seed=0)
    venv.reset(seed=0)
    table = actions(rng, (64, a.envs))
    i = [0]

    def vstep():
        venv.step(table[i[0] % 64])
        i[0] += 1

    r_vec = rate(vstep, a.envs, a.seconds)
    print(f"python teevtol.UrbanWindVectorEnv n={a.envs}: {r_vec / 1e6:.2f} M steps/s (target >= 2 M)")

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
    print(f"python teevtol.UrbanWindEnv (single):   {r_single / 1e6:.3f} M steps/s")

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
    print(f"reference gymnasium SyncVectorEnv n={n_ref} over the single env: {r_ref / 1e6:.3f} M steps/s")
    print(f"batched bindings vs SyncVectorEnv: {r_vec / r_ref:.0f}x")


if __name__ == "__main__":
    main()
