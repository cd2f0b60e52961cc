"""openfoam_cases/self_similarity.py on hand-made fields with a known answer."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

h5py = pytest.importorskip("h5py")
ROOT = Path(__file__).resolve().parents[2]


def script():
    spec = importlib.util.spec_from_file_location("self_similarity", ROOT / "openfoam_cases/self_similarity.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def write(path: Path, u: np.ndarray, k: np.ndarray, solid: np.ndarray) -> None:
    with h5py.File(path, "w") as f:
        for name, a in (("u", u), ("v", 0.5 * u), ("w", 0 * u), ("k", k), ("solid", solid)):
            f[name] = a
        f["z"] = (np.arange(u.shape[0]) + 0.5) * 10.0


def test_a_scaled_copy_is_zero_and_a_perturbed_voxel_is_measured(tmp_path):
    rng = np.random.default_rng(0)
    shape = (8, 5, 6)  # z = 5..75 m: levels 1-5 are in the 10-60 m band
    u, k = rng.uniform(1, 4, shape), rng.uniform(0.1, 1, shape)
    solid = np.zeros(shape, np.uint8)
    solid[2, 0, 0] = 1
    write(tmp_path / "D000-S04.h5", u, k, solid)
    write(tmp_path / "D000-S12.h5", 3 * u, 9 * k, solid)
    u8 = 2 * u
    u8[3, 2, 2] += 0.8  # 10 % of U_in = 8 m/s at one voxel
    write(tmp_path / "D000-S08.h5", u8, 4 * k, solid)
    write(tmp_path / "D090-S04.h5", u, k, solid)
    rows = {(r["from"], r["to"]): r for r in script().main(["--winds", str(tmp_path)])}
    exact = rows[("S04", "S12")]
    assert exact["rms_pct"] < 1e-9 and exact["k_ratio_median"] == pytest.approx(1.0)
    assert exact["voxels"] == 5 * 5 * 6 - 1  # the solid voxel is left out
    one = rows[("S04", "S08")]
    # u and v both move by 0.8 (v = u / 2 is written from u, the perturbed u included: 0.4).
    d = np.hypot(0.8, 0.4) / 8.0 * 100
    assert one["max_pct"] == pytest.approx(d)
    assert one["rms_pct"] == pytest.approx(d / np.sqrt(149))
    assert len(rows) == 3  # D090 has one speed only


def test_no_assets_is_an_error_naming_the_folder(tmp_path):
    with pytest.raises(SystemExit, match=str(tmp_path)):
        script().main(["--winds", str(tmp_path)])
