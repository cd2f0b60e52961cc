"""`make train`'s choice between the plain and the demonstration-warm-started run, and its field options."""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from teevtol_train import train_shipped  # noqa: E402
from teevtol_train.runlog import EVAL_FIELDS  # noqa: E402


def fake_run(d: Path, outcomes: list[tuple[bool, float]], tag: str) -> Path:
    d.mkdir(parents=True)
    with open(d / "eval.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=EVAL_FIELDS)
        w.writeheader()
        for step in (100, 200):  # only the last evaluation counts
            for i, (ok, gap) in enumerate(outcomes):
                w.writerow({"iteration": 1, "global_step": step, "elapsed_s": 1.0, "split": "train",
                            "field": "F", "od": f"OD{i + 1}", "success": ok if step == 200 else False,
                            "cause": "success" if ok else "collision", "gap_pct": gap})
    (d / "policy.onnx").write_text(tag)
    (d / "summary.json").write_text(json.dumps({"strategy": "energy", "run": tag}))
    (d / "args.json").write_text("{}")
    return d


@pytest.mark.parametrize(
    "plain,warm,shipped",
    [
        ([(True, 12.0), (True, 11.0)], [(True, 2.0), (True, 3.0)], "warm_started"),  # same success, lower gap
        ([(True, 12.0), (True, 11.0)], [(True, 1.0), (False, 0.0)], "from_scratch"),  # lower success loses
        ([(True, 12.0), (False, 0.0)], [(True, 30.0), (True, 30.0)], "warm_started"),  # higher success wins
    ],
)
def test_ship_better_prefers_success_then_gap(tmp_path, plain, warm, shipped):
    p = fake_run(tmp_path / "runs" / "energy", plain, "plain")
    w = fake_run(tmp_path / "runs" / "energy-expert", warm, "warm")
    dest = tmp_path / "policies"
    (dest / "energy").mkdir(parents=True)
    (dest / "energy.onnx").write_text("plain")
    (dest / "energy" / "summary.json").write_text((p / "summary.json").read_text())
    (dest / "energy" / "phase2_eval.csv").write_text("stale")
    kept = train_shipped.ship_better(p, w, dest, "energy")
    assert kept == (shipped == "warm_started")
    assert (dest / "energy.onnx").read_text() == ("warm" if kept else "plain")
    summary = json.loads((dest / "energy" / "summary.json").read_text())
    assert summary["run"] == ("warm" if kept else "plain")
    assert summary["selection"]["shipped"] == shipped
    assert summary["selection"]["warm_started"]["success"] == sum(ok for ok, _ in warm) / len(warm)
    assert (dest / "energy" / "phase2_eval.csv").exists() == (not kept)
    # The run not shipped is kept for the record (and the paper's training figure).
    other = dest / "ablations" / ("energy" if kept else "energy-expert")
    assert json.loads((other / "summary.json").read_text())["run"] == ("plain" if kept else "warm")


def test_a_field_cannot_be_trained_on_and_held_out(tmp_path):
    with pytest.raises(SystemExit, match="both trained on and held out: D090-S08"):
        train_shipped.main(["--train-fields", "D000-S04", "D090-S08", "--heldout-fields", "D090-S08",
                            "--winds-dir", str(tmp_path)])


def test_ship_run_replaces_policy_and_side_files(tmp_path):
    w = fake_run(tmp_path / "runs" / "energy-expert", [(True, 1.0)], "warm")
    dest = tmp_path / "policies"
    (dest / "energy").mkdir(parents=True)
    (dest / "energy.onnx").write_text("old")
    (dest / "energy" / "bc.csv").write_text("stale")
    train_shipped.ship_run(w, dest, "energy")
    assert (dest / "energy.onnx").read_text() == "warm"
    assert not (dest / "energy" / "bc.csv").exists()
    assert json.loads((dest / "energy" / "summary.json").read_text())["run"] == "warm"


def test_fresh_recipe_gives_energy_its_own_dagger_rounds(tmp_path, monkeypatch):
    for name in train_shipped.TRAIN_FIELDS:
        (tmp_path / f"{name}.h5").write_text("")
    seen = {}
    monkeypatch.setattr(train_shipped, "run_one", lambda args, dest: seen.setdefault(args.strategy, args) and {})
    train_shipped.main(["--strategies", "energy", "time", "all", "--winds-dir", str(tmp_path),
                        "--runs", str(tmp_path / "runs"), "--dest", str(tmp_path / "dest")])
    assert {s: a.dagger_rounds for s, a in seen.items()} == {"energy": 1, "time": 5, "all": 5}
    seen.clear()
    train_shipped.main(["--strategies", "energy", "--energy-dagger-rounds", "4", "--wind-scales", "1", "1.5",
                        "--winds-dir", str(tmp_path), "--runs", str(tmp_path / "runs")])
    a = seen["energy"]
    assert a.dagger_rounds == 4 and a.wind_scales == [1.0, 1.5]
    assert a.expert_dests_per_field == 15  # 30 per field shared by the two factors


def _recorded_recipes(tmp_path, monkeypatch, fields) -> tuple[dict, list[str]]:
    """Empty wind files for ``fields`` in tmp_path, ``run_one`` replaced by a recorder of each
    strategy's Args: (the record, train_shipped's directory options)."""
    for name in fields:
        (tmp_path / f"{name}.h5").write_text("")
    seen = {}
    monkeypatch.setattr(train_shipped, "run_one", lambda args, dest: seen.setdefault(args.strategy, args) and {})
    return seen, ["--winds-dir", str(tmp_path), "--runs", str(tmp_path / "runs"), "--dest", str(tmp_path / "dest")]


def test_fresh_recipe_sizes_each_strategys_expert(tmp_path, monkeypatch):
    seen, common = _recorded_recipes(tmp_path, monkeypatch, train_shipped.TRAIN_FIELDS)
    train_shipped.main(["--strategies", "energy", "time", "all", *common])
    sizes = {s: (a.expert_dests_per_field, a.expert_pairs_per_dest) for s, a in seen.items()}
    # energy and all train on two wind scales (WIND_SCALES): their 30 destinations are shared among them.
    assert sizes == {"energy": (15, 6), "time": (180, 1), "all": (15, 6)}
    seen.clear()
    train_shipped.main(["--strategies", "all", "--all-expert-dests-per-field", "90", "--all-expert-pairs-per-dest",
                        "2", "--expert-dests-per-field", "10", *common])
    assert (seen["all"].expert_dests_per_field, seen["all"].expert_pairs_per_dest) == (45, 2)


def test_fresh_recipe_takes_each_strategys_observation_layout_and_wind_scales(tmp_path, monkeypatch):
    seen, common = _recorded_recipes(tmp_path, monkeypatch, train_shipped.TRAIN_FIELDS)
    common += ["--strategies", "energy", "time", "all"]
    train_shipped.main(common)
    assert {s: a.obs_version for s, a in seen.items()} == train_shipped.OBS_VERSIONS
    assert {s: a.wind_scales for s, a in seen.items()} == train_shipped.WIND_SCALES
    assert {s: a.no_reversal for s, a in seen.items()} == train_shipped.NO_REVERSAL
    seen.clear()
    train_shipped.main([*common, "--no-reversal", "false", "--all-no-reversal", "true"])
    assert {s: a.no_reversal for s, a in seen.items()} == {"energy": False, "time": False, "all": True}
    with pytest.raises(SystemExit, match="time: --no-reversal needs the previous move"):
        train_shipped.main([*common, "--time-no-reversal", "true"])
    seen.clear()
    train_shipped.main([*common, "--obs-version", "2", "--time-obs-version", "1", "--wind-scales", "1", "1.5",
                        "--all-wind-scales"])
    assert {s: a.obs_version for s, a in seen.items()} == {"energy": 2, "time": 1, "all": 2}
    assert {s: a.wind_scales for s, a in seen.items()} == {"energy": [1.0, 1.5], "time": [1.0, 1.5], "all": []}
    # The expert's destinations per field are shared among the factors (30 over 2 -> 15 each).
    assert seen["energy"].expert_dests_per_field == 15 and seen["all"].expert_dests_per_field == 30


def test_fresh_recipe_adds_each_strategys_extra_fields_and_soft_labels(tmp_path, monkeypatch):
    fields = [*train_shipped.TRAIN_FIELDS, *train_shipped.HELDOUT_FIELDS, "D045-S10", "D135-S10"]
    seen, common = _recorded_recipes(tmp_path, monkeypatch, fields)
    common += ["--strategies", "energy", "time", "all"]
    train_shipped.main(common)
    for s, a in seen.items():
        extra = [str(tmp_path / f"{n}.h5") for n in train_shipped.EXTRA_TRAIN_FIELDS[s]]
        assert a.winds == [str(tmp_path / f"{n}.h5") for n in train_shipped.TRAIN_FIELDS] + extra
        assert a.bc_temperature == train_shipped.BC_TEMPERATURES[s]
    seen.clear()
    # A missing extra field is skipped with a note, as a missing training field is.
    train_shipped.main([*common, "--extra-train-fields", "D045-S10", "D135-S10", "D999-S99",
                        "--time-extra-train-fields", "--energy-bc-temperature", "0.05"])
    assert seen["energy"].winds[-2:] == [str(tmp_path / "D045-S10.h5"), str(tmp_path / "D135-S10.h5")]
    assert seen["time"].winds == [str(tmp_path / f"{n}.h5") for n in train_shipped.TRAIN_FIELDS]
    assert (seen["energy"].bc_temperature, seen["all"].bc_temperature) == (0.05, train_shipped.BC_TEMPERATURES["all"])
    with pytest.raises(SystemExit, match="also held out: D000-S16"):
        train_shipped.main([*common, "--extra-train-fields", "D000-S16"])
