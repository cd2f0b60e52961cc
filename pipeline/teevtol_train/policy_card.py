"""assets/policies/README.md: how the shipped policies were trained and what they reach.

    python -m teevtol_train.policy_card [--eval results/eval/eval.json] [--policies assets/policies]

Training facts come from each policy's summary.json / args.json / progress.csv
(written by ``make train``); success rates and cost gaps come from the Rust
evaluation (``teevtol eval`` through ort, greedy), split into the policy's
training fields (ONNX metadata) and the rest (held out).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import re
from pathlib import Path

import teevtol

ROOT = Path(__file__).resolve().parents[2]
STRATEGY_OBJECTIVE = {"energy": "energy vs Dijkstra-energy", "time": "time vs Dijkstra-time",
                      "all": "mean of the energy and time gaps"}


def gap(row: dict) -> float | None:
    """The own-objective gap by the one rule (report::eval_table, exported by the bindings)."""
    ref = row["reference"]
    de, dt = ref.get("dijkstra_energy"), ref.get("dijkstra_time")
    return teevtol.gap_pct(row["strategy"], bool(row["success"]), row["energy_kj"], row["time_s"],
                           tuple(de) if de else None, tuple(dt) if dt else None)["own"]


def population_table(md: Path) -> list[str]:
    """The per policy x field class table of a population evaluation, as `teevtol eval` wrote it
    (Wilson intervals, causes and gaps are computed once, in Rust)."""
    lines = md.read_text().splitlines()
    try:
        start = lines.index("## Per policy × field class") + 1
    except ValueError as e:
        raise SystemExit(f"{md}: expected a section '## Per policy × field class' (written by teevtol eval)") from e
    out = []
    for line in lines[start:]:
        if line.startswith("## "):
            break
        out.append(line)
    while out and not out[-1].strip():
        out.pop()
    while out and not out[0].strip():
        out.pop(0)
    return out


def _speed_of(field: str) -> str:
    """The inflow speed of a condition name (D090-S16 -> '16 m/s'); other names as they are."""
    m = re.search(r"-S(\d+)$", field)
    return f"{int(m.group(1))} m/s" if m else field


def gap_anatomy(eval_csv: Path, policy: str = "energy") -> list[str]:
    """Where a policy's energy gap comes from, per inflow speed, over its masked successful
    population flights (``teevtol eval``'s eval.csv): energy over the energy optimum's, split into
    flight time over the optimum's (the ground speed is fixed, so this is path length) and energy
    per second over the optimum's; beside it how far each flies beyond the time optimum (the
    detour). Ratios of sums over the flights of each speed."""
    rows = [r for r in csv.DictReader(open(eval_csv))
            if r["policy"] == policy and r["mask"] == "on" and r["success"] == "true"]
    groups: dict[str, list[dict]] = {}
    for r in rows:
        groups.setdefault(_speed_of(r["field"]), []).append(r)
    if not groups:
        return []
    out = ["| inflow | flights | energy / optimum | flight time / optimum's | energy per s / optimum's | "
           "optimum's time / time optimum | policy's time / time optimum |", "|---|---|---|---|---|---|---|"]

    def key(k: str) -> tuple:
        m = re.match(r"(\d+) m/s$", k)
        return (0, int(m.group(1)), "") if m else (1, 0, k)

    for speed in sorted(groups, key=key):
        g = groups[speed]

        def total(col: str) -> float:
            return sum(float(r[col]) for r in g)

        e, eo = total("energy_kj"), total("dijkstra_energy_kj")
        t, to, tt = total("time_s"), total("dijkstra_energy_time_s"), total("dijkstra_time_s")
        out.append(f"| {speed} | {len(g)} | {e / eo:.3f} | {t / to:.3f} | {(e / t) / (eo / to):.3f} | "
                   f"{to / tt:.3f} | {t / tt:.3f} |")
    return out


def stats(rows: list[dict]) -> str:
    if not rows:
        return "– | – | –"
    ok = sum(r["success"] for r in rows)
    gaps = [g for g in (gap(r) for r in rows) if g is not None]
    mean = f"{sum(gaps) / len(gaps):.1f}" if gaps else "–"
    worst = f"{max(gaps):.1f}" if gaps else "–"
    return f"{ok}/{len(rows)} ({100 * ok / len(rows):.0f} %) | {mean} | {worst}"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--eval", default=str(ROOT / "results/eval/eval.json"))
    ap.add_argument("--policies", default=str(ROOT / "assets/policies"))
    ap.add_argument("--population", default=str(ROOT / "results/eval-population/eval.md"),
                    help="eval.md of the population evaluation (make eval-population); 'none' to leave it out")
    ap.add_argument("--title", default="Shipped policies")
    a = ap.parse_args()
    pol = Path(a.policies)
    # "none": no Rust evaluation table (e.g. right after `make train`, before `make demo` has flown
    # the new policies); the quick check below is there either way.
    run = json.loads(Path(a.eval).read_text()) if a.eval != "none" else None
    names = ", ".join(f"`{s}.onnx`" for s in ("energy", "time", "all") if (pol / f"{s}.onnx").exists())
    lines = [
        f"# {a.title}",
        "",
        f"{names}: PPO policies (pipeline/teevtol_train/ppo.py, `make train`) "
        "trained against the Rust environment on the real OpenFOAM wind fields, exported to the ONNX contract "
        "of DESIGN.md (`obs` float32 [N, W], W = 22, 79, 187 or 347 for observation layout 1, 2, 3 or 4, named in "
        "`teevtol.obs_version`: `time` layout 1, `energy` and `all` layout 3; → `logits` [N, 27] + `value` [N, 1]; observation normalisation "
        "inside the graph; metadata `teevtol.strategy`, `teevtol.wind_fields`). Beside each: `args.json` "
        "(every hyperparameter), `progress.csv` (per iteration: return, success rate, remaining distance, "
        "losses), `eval.csv` (greedy evaluation pairs during training, with the Dijkstra references), "
        "`curves.png`, `summary.json` (wall time, fields), and for a policy warm-started from Dijkstra "
        "demonstrations `bc.csv` (behaviour cloning and DAgger rounds: states, loss, agreement with the expert).",
        "",
        "## Training",
        "",
        "| policy | wall time (s) on the shared 2 cores | env steps | warm start | training fields | held out during training |",
        "|---|---|---|---|---|---|",
    ]
    selections = []
    for s in ("energy", "time", "all"):
        side = pol / s
        if not (side / "summary.json").exists():
            continue
        summ = json.loads((side / "summary.json").read_text())
        sel = summ.get("selection")
        if sel:
            fs, ws = sel["from_scratch"], sel["warm_started"]
            selections += ["", f"`{s}`: two runs, {sel['rule']} decides (last greedy evaluation during training): "
                           f"PPO from scratch {100 * fs['success']:.0f} % success, {fs['gap_pct']:.1f} % gap; "
                           f"warm-started from demonstrations {100 * ws['success']:.0f} % success, "
                           f"{ws['gap_pct']:.1f} % gap. Shipped: {sel['shipped'].replace('_', ' ')}."]
        steps = "?"
        if (side / "progress.csv").exists():
            rows = list(csv.DictReader(open(side / "progress.csv")))
            steps = f"{int(rows[-1]['global_step']):,}" if rows else "?"
        warm = "none (PPO from scratch)"
        demo = summ.get("demonstrations")
        ws = summ.get("warm_start")
        if ws:
            warm = (f"Dijkstra expert ({ws['objective'][0]}"
                    f"{'' if ws['objective'][1] is None else ' w=' + str(ws['objective'][1])}) on {ws['pairs']} fresh "
                    f"pairs ({ws['tables']} reverse-Dijkstra tables, {ws['tables_s']:.0f} s), cloning + DAgger "
                    f"to {ws['aggregated_states']:,} states, {100 * (ws['final_agreement'] or 0):.0f} % agreement, "
                    f"{ws['cloning_s'] or 0:.0f} s")
        if demo:
            warm = (f"{demo['episodes']} Dijkstra demonstrations ({demo['states']:,} states, "
                    f"{demo.get('wall_s', 0):.0f} s to collect)")
            if (side / "bc.csv").exists():
                bc = list(csv.DictReader(open(side / "bc.csv")))
                if bc:
                    warm += (f", cloning + {int(bc[-1]['round'])} DAgger rounds ({int(bc[-1]['states']):,} states, "
                             f"{100 * float(bc[-1]['accuracy']):.0f} % agreement)")
        wall = summ["wall_s"] + (demo.get("wall_s", 0) if demo else 0)
        lines.append(f"| {s} | {wall:.0f} | {steps} | {warm} | {', '.join(summ['train_fields'])} | "
                     f"{', '.join(summ['heldout_fields']) or '–'} |")
    lines += selections
    lines += recipe_and_check(pol)
    if run is None:
        lines += ["", "The Rust evaluation table (`teevtol eval`, OD1-3 and the population) comes with `make demo`.", ""]
        return write(pol, lines)
    if a.population != "none":
        lines += [
            "",
            f"## Evaluation of record: the population (`make demo` → `{os.path.relpath(a.population, pol)}`)",
            "",
            "300 fresh pairs (100 per distance class, their own seed, disjoint from the training pools and "
            "OD1-3) on every shipped field, greedy through ort, masked and unmasked.",
            "",
            *population_table(Path(a.population)),
        ]
        anatomy = gap_anatomy(Path(a.population).with_name("eval.csv"))
        if anatomy:
            lines += [
                "",
                "Where `energy`'s gap comes from (masked successful population flights, per inflow speed; "
                "ratios of sums over the flights): its flights are shorter than the energy optimum's and "
                "spend more energy per second; the optimum flies further beyond the shortest (time-optimal) "
                "path than the policy does, the more so the stronger the wind.",
                "",
                *anatomy,
            ]
    lines += [
        "",
        f"## The paper's OD1-3 (Rust evaluation through ort, greedy, `{os.path.relpath(a.eval, pol)}`)",
        "",
        "Three pairs per field only, so not a claim about the policies (the population above is). "
        "Gap = cost above the Dijkstra optimum of the policy's own objective (energy for `energy`, time for "
        "`time`, the mean of both for `all`), over successful episodes.",
        "",
        "| policy | fields | mask | success | mean gap % | worst gap % |",
        "|---|---|---|---|---|---|",
    ]
    for s in ("energy", "time", "all"):
        rows = [r for r in run["rows"] if r["strategy"] == s]
        if not rows:
            continue
        trained = set(run["training_fields"].get(rows[0]["policy"], []))
        for mask in ("off", "on"):
            # `unmaskable` rows (an SB3 action output asked to be masked) count with the masked run.
            mr = [r for r in rows if (r.get("mask", "off") == "off") == (mask == "off")]
            if not mr:
                continue
            tr = [r for r in mr if r["field"] in trained]
            ho = [r for r in mr if r["field"] not in trained]
            lines.append(f"| {s} | training ({len({r['field'] for r in tr})}) | {mask} | {stats(tr)} |")
            lines.append(f"| {s} | held out ({len({r['field'] for r in ho})}) | {mask} | {stats(ho)} |")
    lines += ["", "Objective of each gap: " + "; ".join(f"`{k}`: {v}" for k, v in STRATEGY_OBJECTIVE.items()), ""]
    write(pol, lines)


def recipe_and_check(pol: Path) -> list[str]:
    """The training recipe and the quick held-out check (``check.json`` beside each policy)."""
    checks = {s: json.loads((pol / s / "check.json").read_text()) for s in ("energy", "time", "all")
              if (pol / s / "check.json").exists()}
    if not checks:
        return []
    lines = [
        "",
        "## Recipe (`make train`, `train_shipped --recipe fresh`)",
        "",
        "Why the previous policies crashed (measured last session): 9 of 12 held-out crashes were axis-aligned "
        "moves in the lowest three layers into a solid cell that the observation showed one cell away, and on "
        "fresh pairs the policies failed far more often than on the pairs they had trained on: they had learned "
        "pairs, not the task. What changed: (1) invalid-action masking of moves into solid or out-of-grid cells "
        "in training (sampling, log-prob, entropy, cloning) and in every rollout, so collisions cannot happen "
        "when masked; (2) every strategy is warm-started from its Dijkstra expert (`all`: the weighted-sum "
        "optimum at the knee of the exact energy/time front; `energy`: the weighted-sum optimum at w = 1e-3, 0.5 % "
        "above the energy optimum, whose near-ground meanders it does not copy) flown over fresh random pairs on every training "
        "field, then DAgger over the same pairs, then masked PPO with the cloning term on OD pools of fresh "
        "random pairs over the whole flight band (never a population pair nor OD1-3); (3) `dest - cell`, its "
        "length and direction computed in the first layer inside the ONNX graph; "
        "(4) training fields: all four directions at 4, 8 and 12 m/s (`teevtol.train_fields` in the ONNX "
        "metadata); 16 and 20 m/s are held out, D030-S14, D225-S18, D045-S10, D135-S10 and D315-S10 are unseen directions. Tried and not "
        "adopted (2026-12-20): wind-speed randomisation (`train_shipped --wind-scales 1 1.6`: every training "
        "field also at 1.6 times its wind, which stands for a solved field at that speed because the shipped "
        "fields are self-similar in speed within 0.2 % rms, openfoam_cases/README.md). On the population, "
        "masked, `energy` reached 99.2 / 94.5 / 95.3 % success (trained / held-out / unseen) with mean energy "
        "gaps 13.2 / 39.0 / 45.9 %, against 99.5 / 94.8 / 97.3 % and 11.9 / 42.8 / 45.0 % without it (both "
        "with 5 DAgger rounds, same budget): the failures in strong wind (battery depleted, step limit) are not a shift in the wind "
        "magnitudes seen, since they persist when those magnitudes are trained on. A doubled budget for `energy` "
        "(1680 s, same recipe) gave 99.7 / 97.8 / 97.8 % masked on the check of seed 7 (30 pairs per class, all 22 "
        "fields) against 99.6 / 98.5 / 97.2 % at 840 s: more PPO time does not close the held-out gap. Forbidding "
        "the stay action after training (its logit set to -inf) lowered the previous `time` policy's mean time gaps "
        "1.08 / 0.59 / 0.97 % to 0.97 / 0.51 / 0.37 % and left `energy` and `all` unchanged; it is not a training "
        "fix and is not applied: the 180 single-pair expert destinations per field for `time` (the recipe's "
        "default since 2026-12-20) remove the same loops in training (largest time gap on the population 6.8 %, against 100-450 % on one mid "
        "pair before). The same 180 x 1 expert for `energy` (1 367 label tables, warm start 95 s) lowered its mean "
        "energy gaps to 10.3 / 41.6 / 34.1 % but also its masked success to 99.6 / 95.5 / 97.3 % (population, "
        "against 99.8 / 97.9 / 99.3 %), so `energy` keeps 30 destinations of six pairs. For `all` it gave 99.9 / 99.5 / 99.3 % masked success and "
        "mean front gaps 11.4 / 32.3 / 21.6 % (30-pair sample) against 100.0 / 99.8 / 99.7 % and 7.5 / 29.4 / "
        "25.5 %: not better, `all` keeps 30 x 6 too. Adopted (2026-12-20): `energy`'s expert at the weighted-sum optimum "
        "w = 1e-3 instead of the pure energy optimum (teevtol_train.expert.ENERGY_WEIGHT): population masked "
        "99.9 / 99.0 / 99.2 % and gaps 9.9 / 33.9 / 31.5 % against 99.8 / 97.9 / 99.3 % and 12.0 / 45.3 / 37.2 %, "
        "unmasked 46.6 / 24.7 / 26.2 % against 40.6 / 21.0 / 23.8 %. A wider network for `energy` (`--expert-hidden 512`): cloning "
        "agreement 76 % instead of 73 %, population masked 99.8 / 97.1 / 99.3 % with gaps 10.3 / 43.2 / 39.2 % "
        "(against 99.8 / 97.9 / 99.3 % and 12.0 / 45.3 / 37.2 %): capacity is not what limits `energy`; the "
        "observation is (obs v1 shows the wind of the current cell only, so the energy of the next move "
        "is not in it). Adopted (2026-12-20, later): observation layout 2 for `energy` and `all` (`flight::obs`, "
        "79 entries: layout 1, then each action's energy in the steady field and its legality, then the previous "
        "move; the first layer adds each move's progress towards the destination and its energy above the "
        "cheapest legal move) together with wind-speed randomisation (every training field also at 1.6 times its "
        "wind; train_shipped's OBS_VERSIONS and WIND_SCALES; `time` keeps layout 1). Population, masked, "
        "`energy`: success 99.97 / 99.33 / 99.17 % (trained / held-out / unseen), mean energy gaps 8.6 / 22.9 / "
        "27.1 %, unmasked 52.5 / 27.5 / 34.3 %, against 99.9 / 99.0 / 99.2 %, 9.9 / 33.9 / 31.5 % and 46.6 / "
        "24.7 / 26.2 % with layout 1 and no scaling; `all`: success 99.97 / 99.88 / 99.5 %, own gaps 5.9 / 18.4 / "
        "20.0 % against 7.5 / 23.2 / 22.8 %, front gaps (30-pair sample) 6.1 / 17.1 / 28.2 % against 7.5 / 29.4 / "
        "25.5 %. Layout 2 without the scaled copies (`energy`) gave 99.97 / 95.6 / 94.8 % and gaps 8.6 / 43.0 / "
        "31.3 %: better on the trained and 16 m/s fields, much worse on the 20 m/s ones (mean gap 52-90 %, 86 "
        "flights out of battery), whose move energies lie outside everything it had seen; the 1.6x copies "
        "cover them. Three scales (1, 1.4, 1.8, covering 20 m/s) instead of two: 99.97 / 99.46 / 99.0 % and gaps "
        "8.5 / 22.7 / 28.6 % against 99.97 / 99.33 / 99.17 % and 8.6 / 22.9 / 27.1 %: no clear difference, two "
        "kept. Cloning agreement after the first round: 85 % (layout 2) against 82 % (layout 1). The gaps "
        "still grow with the wind speed on trained fields too (`energy` 4 % at 4 m/s, 13 % at 12 m/s): a "
        "policy that sees one move ahead cannot see where the weak-wind corridors of a strong-wind field are. "
        "Measured 2026-12-21: PPO after cloning barely moves `energy`'s trained-field gap (its training eval "
        "8.8 % after cloning, 7.5 % at the end), so the cloned policy is what limits it; the energy optimum "
        "puts 25 / 49 / 56 % of its cells in the ground layer at 4 / 12 / 20 m/s (mid pairs, the time optimum "
        "0 %), and the layout-2 policy dives too (41-43 %) but picks the wrong canyons. Adopted: observation "
        "layout 3 for `energy` and `all` (187 entries: layout 2, then per action the mean energy of repeating "
        "it 2, 4 and 8 times and how many of 8 repeats are possible; the first layer adds each look-ahead "
        "energy above the cheapest legal move). Quick comparison (`energy`, 200 s budget, population, masked "
        "mean energy gap trained / held-out / unseen): layout 2 10.4 / 34.6 / 26.7 %, layout 3 8.4 / 21.3 / "
        "27.7 %. Shipped (840 s, population, masked, unseen now five fields): `energy` success 100.0 / 99.25 "
        "/ 99.4 %, mean energy gap 7.8 / 19.9 / 18.2 % (on the two old unseen fields 98.5 % and 25.1 %) "
        "against 100.0 / 99.3 / 99.2 % and 8.6 / 22.9 / 27.1 %; `all` success 99.97 / 99.5 / 99.3 %, own "
        "gap 5.9 / 16.8 / 13.0 % (old unseen fields 18.0 %) against 5.9 / 18.4 / 20.0 %, front gap (30-pair "
        "sample) 6.6 / 20.1 / 14.8 % (old unseen fields 19.0 %) against 6.1 / 17.1 / 28.2 %. Tried and not "
        "adopted (2026-12-21, `energy`, 200 s budget, same population): soft cloning labels "
        "(`--bc-temperature 0.05`: cross-entropy against softmax(-regret / T) over the moves, the regret of "
        "each move from the expert's cost-to-go, `World.expert_regrets`) helped layout 2 (10.4 / 34.6 / 26.7 "
        "-> 9.2 / 26.8 / 25.3 %) but not layout 3 (8.2 / 21.4 / 28.0 % against 8.4 / 21.3 / 27.7 %); "
        "three extra training fields at diagonal directions (D045-S10, D135-S10, D315-S10, solved for this) "
        "did not help the unseen 30 and 225 degree fields (21.2 and 37.7 % against 21.3 and 34.1 %) and are "
        "shipped as unseen-direction fields instead. Adopted (2026-12-22): `energy` and `all` never undo their "
        "previous move (`NO_REVERSAL`, `agent.NoReversal`: that move's logit is lowered by 1e4 inside the "
        "network, in training, every rollout and the exported graph; cloning fits the logits before it). A "
        "shortest path never returns to the cell it has just left, and 21 of the 27 masked failures of the "
        "layout-3 `energy` were two-cell loops. The shipped layout-3 `energy` with the rule added to its graph "
        "after training reached 99.83 / 99.87 % masked success on the held-out / unseen fields (against 99.25 / "
        "99.4 %); trained with it (840 s, population, masked): `energy` 100.0 / 99.67 / 99.87 %, mean energy "
        "gap 7.7 / 19.3 / 17.6 % (against 100.0 / 99.25 / 99.4 % and 7.8 / 19.9 / 18.2 %), `all` 100.0 / 99.63 / "
        "100.0 %, own gap 6.0 / 15.7 / 13.6 % (against 99.97 / 99.5 / 99.3 % and 5.9 / 16.8 / 13.0 %). Tried "
        "and not adopted (2026-12-22, `energy`, 200 s budget, both runs side by side, population masked gap "
        "trained / held-out / unseen): observation layout 4 (layout 3 plus, for each horizontal move and each "
        "of the lowest 10 layers of the current column, the mean energy of 16 repeats: which layer and street "
        "is cheap ahead) 8.3 / 21.5 / 17.7 % against 8.3 / 21.1 / 18.4 % with layout 3: the profile of the "
        "energy ahead is not what the policy lacks. Four DAgger rounds for `energy` instead of one (now that "
        "the loops the extra rounds used to bring are gone; 840 s, population, masked): gaps 7.3 / 18.3 / "
        "19.2 % against 7.7 / 19.3 / 17.6 %, success 99.94 / 99.71 / 99.67 %: no clear gain, one round kept. "
        "An `energy` expert nearer the pure energy optimum (w = 1e-2 instead of 1e-3, so that the labels "
        "detour more into weak wind; 840 s): 7.1 / 18.6 / 20.0 %, success 100.0 / 99.42 / 99.27 %: not better. "
        "A fifth of the progress reward in PPO (alpha_distance -0.1 instead of -0.5 per metre, which favours "
        "direct moves; 840 s): 7.6 / 19.3 / 17.7 %, success 100.0 / 99.79 / 99.87 %: the same as with -0.5.",
        "",
        "## Quick held-out check (`teevtol_train.check`, greedy, onnxruntime through the Rust env)",
        "",
        "Fresh pairs of the check's own seed on two trained, two held-out and two unseen-direction fields; "
        "success with its 95 % Wilson interval, masked (illegal logits set to -inf from the scene) and unmasked; "
        "gaps over successful episodes against the Rust Dijkstra optimum of each objective (and for `all` the "
        "energy above the exact front at the policy's own flight time). Not the evaluation of record: "
        "`teevtol eval` on the OD set's population is.",
        "",
        "| policy | fields | episodes | masked success [95 % CI] | unmasked success [95 % CI] | "
        "energy gap % mean / median / p95 | time gap % mean / median / p95 | front gap % mean |",
        "|---|---|---|---|---|---|---|---|",
    ]

    def g(m: dict, key: str) -> str:
        v = m.get(key)
        return f"{v['mean']:.1f} / {v['median']:.1f} / {v['p95']:.1f}" if v else "–"

    for s, c in checks.items():
        for cls, v in c["classes"].items():
            m, u = v["masked"], v["unmasked"]
            front = f"{m['front_gap']['mean']:.1f}" if "front_gap" in m else "–"
            lines.append(
                f"| {s} | {cls}: {', '.join(v['fields'])} | {v['episodes']} | {100 * m['success']:.1f} % "
                f"[{100 * m['wilson95'][0]:.1f}, {100 * m['wilson95'][1]:.1f}] | {100 * u['success']:.1f} % "
                f"[{100 * u['wilson95'][0]:.1f}, {100 * u['wilson95'][1]:.1f}] | {g(m, 'energy_gap')} | "
                f"{g(m, 'time_gap')} | {front} |")
    causes = "; ".join(f"{s} {cls}: masked {v['masked']['causes']}, unmasked {v['unmasked']['causes']}"
                       for s, c in checks.items() for cls, v in c["classes"].items())
    lines += ["", f"Episode ends: {causes}.", ""]
    return lines


# The last section of the card belongs to the evaluation side (written from `teevtol eval`'s crash
# records); every rewrite of the card, after `make train` or `make paper`, carries it over.
KEPT_SECTION = "## Why they crash"


def kept_section(readme: Path) -> list[str]:
    """The README's lines from KEPT_SECTION to its end (none when absent)."""
    if not readme.exists():
        return []
    lines = readme.read_text().split("\n")
    return lines[lines.index(KEPT_SECTION):] if KEPT_SECTION in lines else []


def write(pol: Path, lines: list[str]) -> None:
    out = pol / "README.md"
    kept = kept_section(out)
    if kept:
        while lines and not lines[-1].strip():
            lines = lines[:-1]
        lines = [*lines, "", *kept]
    tmp = out.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines))
    os.replace(tmp, out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
