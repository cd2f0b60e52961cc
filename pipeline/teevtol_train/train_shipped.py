"""`make train`: the shipped policies (energy, time, all) and the ablation runs of the paper's training figure.

    python -m teevtol_train.train_shipped [--budget-s 600] [--strategies energy time all]
                                          [--ablations] [--runs runs/train] [--dest assets/policies]

Each strategy trains on the training fields (TRAIN_FIELDS: all four
directions at 4, 8 and 12 m/s, which include the paper's Table I fields) with
held-out fields (HELDOUT_FIELDS: the 16 and 20 m/s ones) evaluated along the
way, then its ONNX file goes to ``assets/policies/<strategy>.onnx`` and its
small artefacts (args.json, progress.csv, eval.csv, bc.csv, curves PNG) to
``assets/policies/<strategy>/``. Checkpoints stay under ``runs/`` (not
committed). A field missing from ``assets/winds`` is skipped with a note, so
the script works while the wind stage is still producing assets.

``--recipe fresh`` (the default, issue 10): every strategy is warm-started
from its Dijkstra expert (``all``: the weighted-sum optimum at the knee of the
energy/time front, expert.ALL_WEIGHT) flown over fresh random pairs on every
training field, cloned and refined by DAgger over the same pairs, then
fine-tuned by masked PPO with the cloning term, on OD pools of fresh random
pairs over the whole flight band; invalid-action masking throughout and the
relative features in the graph; ``energy`` and ``all`` take observation
layout 3 (each move's energy and legality, the previous move, each move's
energy 2, 4 and 8 repeats ahead: OBS_VERSIONS) and train on every field also
at 1.6 times its wind (WIND_SCALES), and their actor never undoes its previous move
(NO_REVERSAL: agent.NoReversal inside the network); the whole run
(warm start included) within ``--budget-s``. ``--recipe paper`` is the previous one (Table I's six fields,
PPO from scratch with stage training, the warm-started energy run beside it).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import teevtol

from .ppo import Args, strict_bool, train

ROOT = Path(__file__).resolve().parents[2]
# The paper's Table I fields are the training fields; the 16 m/s fields (all
# four directions) are held out, as is everything else that exists.
PAPER_TRAIN_FIELDS = list(teevtol.TABLE1_FIELDS)
PAPER_HELDOUT_FIELDS = ["D000-S16", "D090-S16", "D180-S16", "D270-S16"]
DIRECTIONS = ["D000", "D090", "D180", "D270"]
TRAIN_FIELDS = [f"{d}-{s}" for s in ("S04", "S08", "S12") for d in DIRECTIONS]
# Evaluated along the way (the 20 m/s ones are held out too, only not flown during training).
HELDOUT_FIELDS = [f"{d}-S16" for d in DIRECTIONS]
# The quick check after training: two trained, two held-out and two unseen-direction fields.
CHECK_FIELDS = ["D000-S08", "D180-S12", "D090-S16", "D270-S20", "D030-S14", "D225-S18"]


def existing(names: list[str], winds_dir: Path) -> list[str]:
    found = [str(winds_dir / f"{n}.h5") for n in names if (winds_dir / f"{n}.h5").exists()]
    missing = [n for n in names if not (winds_dir / f"{n}.h5").exists()]
    if missing:
        print(f"note: not in {winds_dir}: {' '.join(missing)} (skipped)")
    return found


def run_one(args: Args, dest: Path | None, ship_onnx: bool = True) -> dict:
    t0 = time.time()
    train(args)
    wall = time.time() - t0
    out = Path(args.out)
    subprocess.run(
        [sys.executable, str(ROOT / "pipeline/plots/train_curves.py"), str(out / "curves.png"), str(out)], check=False
    )
    # A resumed run's wall time is this call's; its PPO loop time (elapsed_s
    # of the last progress row) spans every call.
    rows = list(csv.DictReader(open(out / "progress.csv"))) if (out / "progress.csv").exists() else []
    ppo_s = float(rows[-1]["elapsed_s"]) if rows else 0.0
    summary = {"strategy": args.strategy, "variant": args.variant, "wall_s": round(max(wall, ppo_s), 1),
               "ppo_s": round(ppo_s, 1),
               "train_fields": [Path(w).stem for w in args.winds],
               "wind_scales": list(getattr(args, "wind_scales", [])),
               "heldout_fields": [Path(w).stem for w in args.eval_winds]}
    if args.expert:
        import numpy as np

        demo = np.load(args.expert)
        summary["demonstrations"] = {"file": Path(args.expert).name, "states": int(demo["action"].shape[0]),
                                     **json.loads(str(demo["stats"]))}
    if rows and "update_s" in rows[0]:
        # Where the PPO time went: stepping the Rust env (+ masks), the rollout's forward passes, the update.
        summary["ppo_time_split_s"] = {k: round(sum(float(r[k] or 0) for r in rows), 1)
                                       for k in ("env_s", "inference_s", "update_s")}
    aggregated = out / "demonstrations.npz"
    if args.expert_dests_per_field > 0 and aggregated.exists():
        import numpy as np

        d = np.load(aggregated)
        bc = list(csv.DictReader(open(out / "bc.csv"))) if (out / "bc.csv").exists() else []
        summary["warm_start"] = {**json.loads(str(d["stats"])), "aggregated_states": int(d["action"].shape[0]),
                                 "cloning_s": float(bc[-1]["wall_s"]) if bc else None,
                                 "final_agreement": float(bc[-1]["accuracy"]) if bc else None}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if dest is not None:
        if ship_onnx:
            ship_run(out, dest, args.strategy)
        else:
            archive_alternative(out, dest)
    return summary


def fresh_recipe(strategy: str, base: dict, runs: Path, a) -> Args:
    """The issue-10 recipe for one strategy (see the module docstring)."""
    extra = [w for w in existing(list(own_shared_or_shipped(a, strategy, "extra_train_fields", EXTRA_TRAIN_FIELDS)),
                                 Path(a.winds_dir)) if w not in base["winds"]]
    if both := sorted(Path(w).stem for w in set(extra) & set(base["eval_winds"])):
        sys.exit(f"{strategy}: extra training fields also held out: {' '.join(both)}")
    base = {**base, "winds": base["winds"] + extra}
    return Args(strategy=strategy, variant="ours", out=str(runs / strategy), time_budget_s=a.budget_s,
                budget_includes_warm_start=True, mask_actions=True, rel_features=True, curriculum=False,
                fresh_pairs_per_class=a.fresh_pairs_per_class, eval_pair_fraction=0.05,
                expert_dests_per_field=-(-own_or_shared(a, strategy, "expert_dests_per_field")
                                         // max(1, len(wind_scales_of(a, strategy)))),
                expert_pairs_per_dest=own_or_shared(a, strategy, "expert_pairs_per_dest"),
                wind_scales=wind_scales_of(a, strategy),
                expert_detour_prob=a.expert_detour_prob,
                dagger_rounds=a.energy_dagger_rounds if strategy == "energy" else a.dagger_rounds,
                bc_epochs=a.fresh_bc_epochs,
                bc_coef=a.bc_coef, bc_until=0.0, hidden=a.expert_hidden, warm_start_frac=a.warm_start_frac,
                obs_version=obs_version_of(a, strategy),
                bc_temperature=float(own_shared_or_shipped(a, strategy, "bc_temperature", BC_TEMPERATURES)),
                no_reversal=bool(own_shared_or_shipped(a, strategy, "no_reversal", NO_REVERSAL)),
                **base).apply_variant()


# Observation layout each strategy ships with (flight::obs), unless --obs-version or
# --<strategy>-obs-version say otherwise. Layout 2 shows each move's energy; with the
# 1.6x wind copies below it lowered energy's population gaps from 9.9 / 33.9 / 31.5 % to
# 8.6 / 22.9 / 27.1 % and all's from 7.5 / 23.2 / 22.8 % to 5.9 / 18.4 / 20.0 % (2026-12-20,
# assets/policies/README.md). Layout 3 adds the look-ahead (2026-12-21: at a 200 s budget
# energy's gaps 10.4 / 34.6 / 26.7 % with layout 2, 8.4 / 21.3 / 27.7 % with layout 3).
# time's 0.2 % gaps need neither.
OBS_VERSIONS = {"energy": 3, "time": 1, "all": 3}
# Wind-speed randomisation each strategy ships with, unless --wind-scales or
# --<strategy>-wind-scales say otherwise (an empty list: each field as solved). Layout 2
# alone was worse at 20 m/s (move energies outside all it trained on); 1.6x covers them.
WIND_SCALES = {"energy": [1.0, 1.6], "time": [], "all": [1.0, 1.6]}
# Solved fields each strategy trains on beyond --train-fields, unless --extra-train-fields or
# --<strategy>-extra-train-fields say otherwise: none of the paper's 20 and neither unseen direction.
EXTRA_TRAIN_FIELDS = {"energy": [], "time": [], "all": []}
# Soft cloning labels (ppo.Args.bc_temperature) each strategy ships with, unless --bc-temperature
# or --<strategy>-bc-temperature say otherwise; 0: the expert's action alone.
BC_TEMPERATURES = {"energy": 0.0, "time": 0.0, "all": 0.0}
# Whether each strategy's actor never undoes its previous move (ppo.Args.no_reversal, agent.NoReversal),
# unless --no-reversal or --<strategy>-no-reversal say otherwise. Layouts 2 and 3 show the previous
# move; `time` (layout 1) has no loops to break.
NO_REVERSAL = {"energy": True, "time": False, "all": True}


def wind_scales_of(a, strategy: str) -> list[float]:
    return list(own_shared_or_shipped(a, strategy, "wind_scales", WIND_SCALES))


def obs_version_of(a, strategy: str) -> int:
    return own_shared_or_shipped(a, strategy, "obs_version", OBS_VERSIONS)


def own_shared_or_shipped(a, strategy: str, name: str, shipped: dict):
    """``--<strategy>-<name>``, else ``--<name>``, else the strategy's entry of ``shipped``."""
    v = own_or_shared(a, strategy, name)
    return shipped[strategy] if v is None else v


def own_or_shared(a, strategy: str, name: str) -> int:
    """Option ``name`` for ``strategy``: ``--<strategy>-<name>`` when given, else the shared ``--<name>``."""
    own = getattr(a, f"{strategy}_{name}", None)
    return getattr(a, name) if own is None else own


def demonstrations(strategy: str, base: dict, runs: Path, pairs_per_field: int, detour_prob: float,
                   seed: int) -> str:
    """The strategy's Dijkstra demonstrations on the training fields (``runs/<strategy>-expert.npz``, reused when present)."""
    from . import expert
    from .envs import make_world, training_od

    path = runs / f"{strategy}-expert.npz"
    if path.exists():
        print(f"demonstrations: reusing {path}")
        return str(path)
    od = training_od(base["od"], Args().eval_pair_fraction, runs / f"{strategy}-expert")
    world = make_world(base["winds"], od, {}, "")
    data = expert.collect(world, expert.training_pairs(od, world, pairs_per_field, seed), strategy, seed, detour_prob)
    return str(expert.save(data, path))


def ship_better(plain: Path, warm: Path, dest: Path, strategy: str) -> bool:
    """Ships the demonstration-warm-started run instead of the plain one when it is better.

    Better = a higher success rate on the training fields' evaluation pairs,
    or the same with a lower mean gap (the criterion ship_phase2 uses). The
    shipped summary.json records both runs either way.
    """
    (s1, g1), (s2, g2) = last_eval(plain), last_eval(warm)
    keep = s2 > s1 or (s2 == s1 and g2 < g1)
    print(f"{strategy}: PPO from scratch success {s1:.0%}, gap {g1:.2f} %; warm-started from demonstrations "
          f"success {s2:.0%}, gap {g2:.2f} % -> {'warm-started' if keep else 'from scratch'} shipped")
    side = dest / strategy
    if keep:
        ship_run(warm, dest, strategy)
    archive_alternative(warm if not keep else plain, dest)
    summary = json.loads((side / "summary.json").read_text())
    summary["selection"] = {
        "rule": "higher success on the training fields' evaluation pairs, then lower mean gap",
        "from_scratch": {"run": plain.name, "success": s1, "gap_pct": g1},
        "warm_started": {"run": warm.name, "success": s2, "gap_pct": g2},
        "shipped": "warm_started" if keep else "from_scratch",
    }
    (side / "summary.json").write_text(json.dumps(summary, indent=2))
    return keep


def ship_run(run: Path, dest: Path, strategy: str) -> None:
    """``run``'s policy becomes ``dest/<strategy>.onnx``, its small files ``dest/<strategy>/``."""
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy2(run / "policy.onnx", dest / f"{strategy}.onnx")
    replace_run_files(run, dest / strategy)


def archive_alternative(run: Path, dest: Path) -> Path:
    """The small files of a run not shipped, in ``dest/ablations/<run name>/`` (the paper's training
    figure takes PPO from scratch from there when the warm-started run is shipped)."""
    side = dest / "ablations" / run.name
    replace_run_files(run, side)
    return side


# What of a run sits beside its ONNX file (checkpoints stay under runs/).
RUN_FILES = ("args.json", "progress.csv", "eval.csv", "bc.csv", "curves.png", "summary.json", "check.json")


def replace_run_files(run: Path, side: Path) -> None:
    """``side`` holds ``run``'s small files and nothing else: an earlier run's second-phase or
    cloning logs must not sit beside another run's."""
    side.mkdir(parents=True, exist_ok=True)
    for stale in side.glob("*"):
        stale.unlink()
    for name in RUN_FILES:
        if (run / name).exists():
            shutil.copy2(run / name, side / name)


def last_eval(out: Path, split: str = "train") -> tuple[float, float]:
    """(success rate, mean own-objective gap %) of the last evaluation in ``out/eval.csv``."""
    import math

    rows = list(csv.DictReader(open(out / "eval.csv")))
    if not rows:
        return 0.0, math.inf
    last = max(int(r["global_step"]) for r in rows)
    rows = [r for r in rows if int(r["global_step"]) == last and r["split"] == split]
    ok = [r for r in rows if r["success"] == "True"]
    gaps = [float(r["gap_pct"]) for r in ok if r["gap_pct"] not in ("", "nan")]
    return len(ok) / max(len(rows), 1), (sum(gaps) / len(gaps) if gaps else math.inf)


def finetune_energy(base: dict, runs: Path, dest: Path, budget_s: float) -> dict | None:
    """Second phase for `energy`: γ = 0.999 from the first phase's weights.

    With γ = 0.99 the discounted +1000 and the progress term favour short
    flights: one 37-step instead of 50-step flight is worth ≈ 84 reward in
    the discounted success bonus, about what 37 kJ of saved energy pays
    (3.5 per kJ), so the first phase learns near time-optimal routes. At
    γ = 0.999 that bias drops to ≈ 13. The phase-2 policy replaces the
    phase-1 one only if it keeps the success rate and lowers the mean
    energy gap on the training fields' evaluation pairs.
    """
    first = runs / "energy"
    out = runs / "energy-g999"
    args = Args(strategy="energy", variant="ours", out=str(out), time_budget_s=budget_s, gamma=0.999,
                actor_lr=3e-4, critic_lr=3e-4, eval_every_s=90, init_from=str(first / "checkpoint.pt"),
                **base).apply_variant()
    summary = run_one(args, None)
    ship_phase2(runs, dest, summary["wall_s"])
    return summary


def ship_phase2(runs: Path, dest: Path, wall_s: float) -> bool:
    """Replaces the shipped energy policy by phase 2 if that is better (see finetune_energy)."""
    first, out = runs / "energy", runs / "energy-g999"
    (s1, g1), (s2, g2) = last_eval(first), last_eval(out)
    keep = s2 >= s1 and g2 < g1
    print(f"energy phase 1: success {s1:.0%}, gap {g1:.2f} %; phase 2 (γ 0.999): success {s2:.0%}, gap {g2:.2f} %"
          f" -> {'phase 2 shipped' if keep else 'phase 1 kept'}")
    if keep:
        shutil.copy2(out / "policy.onnx", dest / "energy.onnx")
        side = dest / "energy"
        for name in ("args.json", "progress.csv", "eval.csv", "curves.png"):
            if (out / name).exists():
                shutil.copy2(out / name, side / f"phase2_{name}")
        s_first = json.loads((side / "summary.json").read_text())
        s_first["phase2"] = {"gamma": 0.999, "wall_s": wall_s, "success": s2, "gap_pct": g2,
                             "phase1_success": s1, "phase1_gap_pct": g1}
        s_first["wall_s"] = round(s_first["wall_s"] + wall_s, 1)
        (side / "summary.json").write_text(json.dumps(s_first, indent=2))
    return keep


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--budget-s", type=float, default=600.0, help="training time per strategy")
    ap.add_argument("--ablation-budget-s", type=float, default=300.0, help="time per ablation run")
    ap.add_argument("--strategies", nargs="*", default=["energy", "time", "all"])
    ap.add_argument("--ablations", action="store_true", help="also run nostage and vanilla (energy)")
    ap.add_argument("--only-ablations", action="store_true")
    ap.add_argument("--winds-dir", default=str(ROOT / "assets/winds"))
    ap.add_argument("--od", default=str(ROOT / "assets/od/helsinki.json"))
    ap.add_argument("--runs", default=str(ROOT / "runs/train"))
    ap.add_argument("--dest", default=str(ROOT / "assets/policies"))
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--init-from", default="", help="checkpoint dir pattern with {strategy}, to warm-start")
    ap.add_argument("--energy-phase2-s", type=float, default=0.0,
                    help="seconds of the γ = 0.999 second phase for `energy` (0: none)")
    ap.add_argument("--only-energy-phase2", action="store_true")
    ap.add_argument("--expert-strategies", nargs="*", default=["energy"],
                    help="strategies warm-started from Dijkstra demonstrations (teevtol_train.expert); none: pure PPO")
    ap.add_argument("--expert-pairs-per-field", type=int, default=400)
    ap.add_argument("--expert-detour-prob", type=float, default=0.1)
    ap.add_argument("--bc-epochs", type=int, default=60)
    ap.add_argument("--dagger-rounds", type=int, default=5)
    ap.add_argument("--energy-dagger-rounds", type=int, default=1,
                    help="fresh recipe: DAgger rounds of `energy` (its 358 label tables make a round the costliest; "
                         "measured 2026-12-20 on 30 fresh pairs per class over all 22 fields, seed 7, masked success "
                         "trained / held-out / unseen: 5 rounds 99.4 / 94.9 / 97.2 %%, 2 rounds 99.7 / 96.5 / 97.8 %%, "
                         "1 round 99.6 / 98.5 / 97.2 %%: the PPO time a round frees helps more than the round)")
    ap.add_argument("--expert-hidden", type=int, default=256,
                    help="hidden width of the warm-started run (cloning needs more than PPO's 64: "
                         "82 %% vs 92 %% agreement with the expert, measured)")
    ap.add_argument("--dagger-sample", action="store_true",
                    help="DAgger rounds sample the cloned policy's actions instead of taking the argmax")
    ap.add_argument("--bc-until", type=float, default=0.0,
                    help="fraction of the budget over which the cloning term decays to 0 (0: constant)")
    ap.add_argument("--train-fields", nargs="+", default=TRAIN_FIELDS,
                    help="wind fields trained on (default: the paper's Table I fields)")
    ap.add_argument("--heldout-fields", nargs="*", default=HELDOUT_FIELDS,
                    help="wind fields evaluated during training but never trained on")
    ap.add_argument("--expert-only", action="store_true",
                    help="for the --expert-strategies, skip PPO from scratch and ship the warm-started run")
    ap.add_argument("--recipe", choices=["fresh", "paper"], default="fresh",
                    help="fresh: issue 10's recipe (module docstring); paper: the previous one")
    ap.add_argument("--fresh-pairs-per-class", type=int, default=4000,
                    help="fresh recipe: random pairs per distance class in the env's OD pools")
    ap.add_argument("--expert-dests-per-field", type=int, default=30,
                    help="fresh recipe: expert destinations per training field (one reverse Dijkstra each)")
    ap.add_argument("--expert-pairs-per-dest", type=int, default=6)
    ap.add_argument("--time-expert-dests-per-field", type=int, default=180,
                    help="fresh recipe: expert destinations per field for `time` (its label tables are cheap, "
                         "2.8 s for 180; measured 2026-12-20 on the population, masked: 180 x 1 pair gives "
                         "own time gaps 0.25 / 0.29 / 0.26 %% trained / held-out / unseen against 1.1 / 0.6 / "
                         "1.0 %% with 30 x 6: more destinations teach the detours around more buildings)")
    ap.add_argument("--time-expert-pairs-per-dest", type=int, default=1)
    ap.add_argument("--obs-version", type=int, default=None, choices=list(teevtol.OBS_VERSIONS),
                    help="fresh recipe: observation layout the policies take (flight::obs; 2 adds each move's "
                         "energy and legality and the previous move; 3 adds each move's energy 2, 4 and 8 moves ahead; "
                         "4 adds each horizontal move's energy 16 moves ahead at each of the lowest 10 layers; "
                         "default: each strategy's, OBS_VERSIONS)")
    for s in ("energy", "time", "all"):
        ap.add_argument(f"--{s}-obs-version", type=int, default=None, choices=list(teevtol.OBS_VERSIONS),
                        help=f"fresh recipe: as --obs-version, for `{s}` only")
    ap.add_argument("--energy-expert-dests-per-field", type=int, default=None,
                    help="fresh recipe: as --time-expert-dests-per-field, for `energy` (default: --expert-dests-per-field)")
    ap.add_argument("--energy-expert-pairs-per-dest", type=int, default=None)
    ap.add_argument("--all-expert-dests-per-field", type=int, default=None)
    ap.add_argument("--all-expert-pairs-per-dest", type=int, default=None)
    ap.add_argument("--bc-coef", type=float, default=0.5, help="weight of the cloning term in PPO (DAPG)")
    ap.add_argument("--fresh-bc-epochs", type=int, default=15,
                    help="fresh recipe: cloning epochs of the first round (a third of it per DAgger round)")
    ap.add_argument("--warm-start-frac", type=float, default=0.85,
                    help="fresh recipe: cloning + DAgger stop at this fraction of --budget-s; PPO gets the rest "
                         "(measured on 4 fields: 168 s of PPO after cloning changed neither success nor gaps)")
    ap.add_argument("--wind-scales", type=float, nargs="*", default=None,
                    help="fresh recipe: wind-speed randomisation, each training field once per factor (wind and "
                         "gust sigma times it; the expert destinations per field divided among the factors so "
                         "the warm start's size stays); given without factors: each field as solved; default: "
                         "each strategy's, WIND_SCALES")
    for s in ("energy", "time", "all"):
        ap.add_argument(f"--{s}-wind-scales", type=float, nargs="*", default=None,
                        help=f"fresh recipe: as --wind-scales, for `{s}` only")
    ap.add_argument("--extra-train-fields", nargs="*", default=None,
                    help="fresh recipe: solved fields trained on beyond --train-fields (default: each "
                         "strategy's, EXTRA_TRAIN_FIELDS; given without names: none)")
    for s in ("energy", "time", "all"):
        ap.add_argument(f"--{s}-extra-train-fields", nargs="*", default=None,
                        help=f"fresh recipe: as --extra-train-fields, for `{s}` only")
    ap.add_argument("--bc-temperature", type=float, default=None,
                    help="fresh recipe: > 0, cloning fits softmax(-regret / T) over the moves instead of the "
                         "expert's action (regret in units of the cheapest legal move; default: each "
                         "strategy's, BC_TEMPERATURES)")
    for s in ("energy", "time", "all"):
        ap.add_argument(f"--{s}-bc-temperature", type=float, default=None,
                        help=f"fresh recipe: as --bc-temperature, for `{s}` only")
    ap.add_argument("--no-reversal", type=strict_bool, default=None, metavar="BOOL",
                    help="fresh recipe: the actor never undoes its previous move (needs observation layout >= 2; "
                         "default: each strategy's, NO_REVERSAL)")
    for s in ("energy", "time", "all"):
        ap.add_argument(f"--{s}-no-reversal", type=strict_bool, default=None, metavar="BOOL",
                        help=f"fresh recipe: as --no-reversal, for `{s}` only")
    ap.add_argument("--check-pairs-per-class", type=int, default=0,
                    help="after training: teevtol_train.check on this many fresh pairs per class on a trained, "
                         "held-out and unseen-direction sample of fields -> <dest>/<strategy>/check.json")
    a = ap.parse_args(argv)
    if a.recipe == "paper":
        if a.train_fields == TRAIN_FIELDS:
            a.train_fields = PAPER_TRAIN_FIELDS
        if a.heldout_fields == HELDOUT_FIELDS:
            a.heldout_fields = PAPER_HELDOUT_FIELDS
    if overlap := set(a.train_fields) & set(a.heldout_fields):
        sys.exit(f"fields both trained on and held out: {' '.join(sorted(overlap))}")
    winds_dir = Path(a.winds_dir)
    train_w = existing(a.train_fields, winds_dir)
    held_w = existing(a.heldout_fields, winds_dir)
    if not train_w:
        sys.exit(f"no training fields in {winds_dir} (expected {' '.join(a.train_fields)}); run `make winds` first")
    runs = Path(a.runs)
    summaries = []
    base = dict(winds=train_w, eval_winds=held_w, od=a.od, num_envs=a.num_envs, seed=a.seed)
    if a.only_energy_phase2:
        finetune_energy(base, runs, Path(a.dest), a.energy_phase2_s)
        return
    if a.recipe == "fresh" and not a.only_ablations:
        for s in a.strategies:
            summaries.append(run_one(fresh_recipe(s, base, runs, a), Path(a.dest)))
        if a.check_pairs_per_class > 0:
            fields = existing(CHECK_FIELDS, winds_dir)
            for s in a.strategies:
                from . import check

                check.main([str(Path(a.dest) / f"{s}.onnx"), "--winds", *fields, "--od", a.od, "--pairs-per-class",
                            str(a.check_pairs_per_class), "--out", str(Path(a.dest) / s / "check.json")]
                           + (["--pareto"] if s == "all" else []))
    elif not a.only_ablations:
        for s in a.strategies:
            init = a.init_from.format(strategy=s) if a.init_from else ""
            warm_only = a.expert_only and s in a.expert_strategies
            if not warm_only:
                args = Args(strategy=s, variant="ours", out=str(runs / s), time_budget_s=a.budget_s,
                            init_from=init, **base).apply_variant()
                summaries.append(run_one(args, Path(a.dest)))
            if s in a.expert_strategies:
                demo = demonstrations(s, base, runs, a.expert_pairs_per_field, a.expert_detour_prob, a.seed)
                eargs = Args(strategy=s, variant="ours", out=str(runs / f"{s}-expert"), time_budget_s=a.budget_s,
                             expert=demo, bc_epochs=a.bc_epochs, dagger_rounds=a.dagger_rounds, bc_until=a.bc_until,
                             hidden=a.expert_hidden, dagger_sample=a.dagger_sample, **base).apply_variant()
                summaries.append(run_one(eargs, None))
                if warm_only:
                    ship_run(runs / f"{s}-expert", Path(a.dest), s)
                else:
                    ship_better(runs / s, runs / f"{s}-expert", Path(a.dest), s)
        if "energy" in a.strategies and a.energy_phase2_s > 0:
            finetune_energy(base, runs, Path(a.dest), a.energy_phase2_s)
    if a.ablations or a.only_ablations:
        for variant in ("nostage", "vanilla"):
            args = Args(strategy="energy", variant=variant, out=str(runs / f"energy-{variant}"),
                        time_budget_s=a.ablation_budget_s, **base).apply_variant()
            summaries.append(run_one(args, Path(a.dest), ship_onnx=False))
    print(json.dumps(summaries, indent=2))


if __name__ == "__main__":
    main()
