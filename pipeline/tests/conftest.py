"""The sample wind asset and OD set (teevtol_train.testing), written once per test session.

Writing the asset runs a Rust example through cargo; the tests only read it.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


@pytest.fixture(scope="session")
def inputs(tmp_path_factory):
    """(wind asset named D000-S08.h5, OD set) on the sample grid."""
    from teevtol_train import testing

    d = tmp_path_factory.mktemp("sample")
    return testing.write_sample_asset(d / "D000-S08.h5"), testing.write_sample_od(d / "od.json")


@pytest.fixture(scope="module")
def world(inputs):
    teevtol = pytest.importorskip("teevtol")
    wind, od = inputs
    return teevtol.World.from_assets([str(wind)], od=str(od))
