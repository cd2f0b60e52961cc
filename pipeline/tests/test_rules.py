"""The paper's field lists and names come from the crate, and the Python
scripts use them instead of their own copies."""

import importlib.util
import pathlib

import teevtol

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _module(rel: str):
    spec = importlib.util.spec_from_file_location(pathlib.Path(rel).stem, ROOT / rel)
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def test_paper_names_follow_the_report():
    assert teevtol.paper_name("D090-S08") == "D90-8"
    assert teevtol.paper_name("D000-S04") == "D0-4"
    assert teevtol.paper_name("custom-field") == "custom-field"


def test_table_fields_are_paper_conditions_and_shared_by_the_scripts():
    assert set(teevtol.TABLE1_FIELDS) <= set(teevtol.PAPER_FIELDS)
    assert set(teevtol.TABLE2_FIELDS) <= set(teevtol.TABLE1_FIELDS)
    paths = _module("pipeline/plots/report_paths.py")
    assert paths.TABLE1 is teevtol.TABLE1_FIELDS and paths.FIELDS is teevtol.TABLE2_FIELDS
    assert paths.paper_name is teevtol.paper_name
