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
