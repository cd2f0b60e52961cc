"""The policy card embeds the population table that `teevtol eval` wrote and
splits the OD1-3 rows by mask."""

import math
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
from teevtol_train import policy_card  # noqa: E402


def test_population_table_is_the_eval_section_verbatim(tmp_path):
    md = tmp_path / "eval.md"
    md.write_text("# Policy evaluation\n\n## Per policy × field class\n\nintro\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n"
                  "## Generalisation: policy × field\n\n| x |\n")
    assert policy_card.population_table(md) == ["intro", "", "| a | b |", "|---|---|", "| 1 | 2 |"]


def test_a_file_without_the_section_is_named(tmp_path):
    md = tmp_path / "other.md"
    md.write_text("# nothing here\n")
    with pytest.raises(SystemExit, match="other.md"):
        policy_card.population_table(md)


def test_gap_is_the_bindings_rule():
    row = {"strategy": "energy", "success": True, "energy_kj": 110.0, "time_s": 90.0,
           "reference": {"dijkstra_energy": [100.0, 80.0], "dijkstra_time": [120.0, 60.0]}}
    assert policy_card.gap(row) == pytest.approx(10.0)
    failed = policy_card.gap({**row, "success": False})
    assert failed is None or math.isnan(failed), "no gap for a failed flight"


def test_a_rewrite_keeps_the_evaluation_sides_last_section(tmp_path):
    (tmp_path / "README.md").write_text("# old card\n\nold text\n\n## Why they crash\n\nfindings\n| t |\n")
    policy_card.write(tmp_path, ["# new card", "", "new text", "", ""])
    assert (tmp_path / "README.md").read_text() == "# new card\n\nnew text\n\n## Why they crash\n\nfindings\n| t |\n"
    (tmp_path / "README.md").write_text("# card without it\n")
    policy_card.write(tmp_path, ["# new card"])
    assert (tmp_path / "README.md").read_text() == "# new card"


def test_gap_anatomy_splits_the_energy_gap_into_path_length_and_energy_per_second(tmp_path):
    cols = ["policy", "field", "mask", "success", "energy_kj", "time_s", "dijkstra_energy_kj",
            "dijkstra_energy_time_s", "dijkstra_time_s"]
    rows = [
        # 20 m/s: 20 % more energy on a 10 % shorter flight -> 1.2 / 0.9 per second.
        ["energy", "D000-S20", "on", "true", 120, 90, 100, 100, 80],
        ["energy", "D090-S20", "on", "true", 120, 90, 100, 100, 80],
        # Not counted: unmasked, failed, another policy.
        ["energy", "D000-S20", "off", "true", 500, 10, 100, 100, 80],
        ["energy", "D000-S20", "on", "false", 500, 10, 100, 100, 80],
        ["all", "D000-S20", "on", "true", 500, 10, 100, 100, 80],
        ["energy", "D000-S04", "on", "true", 100, 50, 100, 50, 50],
        ["energy", "custom", "on", "true", 110, 50, 100, 50, 40],
    ]
    path = tmp_path / "eval.csv"
    path.write_text("\n".join(",".join(map(str, r)) for r in [cols, *rows]) + "\n")
    table = policy_card.gap_anatomy(path)
    assert table[2] == "| 4 m/s | 1 | 1.000 | 1.000 | 1.000 | 1.000 | 1.000 |"
    assert table[3] == "| 20 m/s | 2 | 1.200 | 0.900 | 1.333 | 1.250 | 1.125 |"
    assert table[4] == "| custom | 1 | 1.100 | 1.000 | 1.100 | 1.250 | 1.250 |"
    assert policy_card.gap_anatomy(path, policy="time") == []
