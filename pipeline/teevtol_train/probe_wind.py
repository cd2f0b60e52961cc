"""Does a policy fail on a field because of the wind it observes? Fly it with the observed wind rescaled.

    python -m teevtol_train.probe_wind POLICY.onnx --winds W.h5 ... [--od assets/od/helsinki.json]
                                       [--cap-ms 12] [--factors 1 0.5 0]

Greedy episodes of the evaluation pairs through the Rust env
(``teevtol.FlightEnv``); before each ONNX call the observation's wind
(u, v, w) is rescaled: ``cap`` brings each field's nominal speed (the ``S``
of its name) down to ``--cap-ms`` (the strongest trained on), each factor
multiplies it. The physics (energy, collisions) always uses the real field.
Prints success per mode and the failed (field, OD, cause).
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import numpy as np

def fly(env, sess, field: int, pair: dict, scale: float, max_steps: int = 2000) -> tuple[str, int]:
    """(termination cause, moves) of one greedy episode with the observed wind times ``scale``."""
    import teevtol

    wind = teevtol.OBS_SLICES["wind"]  # u, v, w: the layout's named range (flight::obs)
    obs = env.reset_to(field, tuple(pair["origin"]), tuple(pair["dest"]))
    for step in range(1, max_steps + 1):
        x = np.asarray(obs, np.float32).copy()
        x[wind] *= scale
        action = int(np.argmax(sess.run(None, {"obs": x[None]})[0][0]))
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return info.get("cause", "?"), step
    return "step_limit", max_steps


def outcomes(sess, world, names: list[str], scales: list[float]) -> list[tuple[str, str, str, int]]:
    """(field, OD, cause, moves) of every evaluation pair on every field of ``world``."""
    import teevtol

    env = teevtol.FlightEnv(world, seed=0)
    return [(name, p["name"], *fly(env, sess, i, p, scales[i]))
            for i, name in enumerate(names) for p in world.eval_pairs]


def main(argv: list[str] | None = None) -> None:
    import onnxruntime as ort
    import teevtol

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("policy")
    ap.add_argument("--winds", nargs="+", required=True)
    ap.add_argument("--od", default=str(Path(__file__).resolve().parents[2] / "assets/od/helsinki.json"))
    ap.add_argument("--cap-ms", type=float, default=12.0)
    ap.add_argument("--factors", nargs="*", type=float, default=[1.0])
    ap.add_argument("--allow-unconverged", action="store_true",
                    help="fly wind assets marked converged = false (refused otherwise)")
    a = ap.parse_args(argv)
    speeds = []
    for w in a.winds:
        m = re.search(r"-S(\d+)", Path(w).stem)
        if not m:
            raise SystemExit(f"{w}: expected a field name like D180-S16 to read its nominal speed from")
        speeds.append(float(m.group(1)))
    sess = ort.InferenceSession(a.policy)
    world = teevtol.World.from_assets(a.winds, od=a.od, allow_unconverged=a.allow_unconverged)
    names = [Path(w).stem for w in a.winds]
    modes = [(f"x{f:g}", [f] * len(speeds)) for f in a.factors]
    modes.append((f"cap {a.cap_ms:g} m/s", [min(1.0, a.cap_ms / s) for s in speeds]))
    for name, scales in modes:
        out = outcomes(sess, world, names, scales)
        ok = sum(o[2] == "success" for o in out)
        print(f"{name}: {ok}/{len(out)} successes; failed: {[o[:3] for o in out if o[2] != 'success']}")


if __name__ == "__main__":
    main()
