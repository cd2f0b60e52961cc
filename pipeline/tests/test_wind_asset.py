"""The Rust writer's `teevtol-wind/1` assets open in stock h5py and in xarray
(h5netcdf engine) with named dimensions, matching DESIGN.md."""

import os
import pathlib
import subprocess

import h5py
import numpy as np
import pytest
import xarray as xr

ROOT = pathlib.Path(__file__).resolve().parents[2]
TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))


@pytest.fixture(scope="module")
def asset(tmp_path_factory):
    out = tmp_path_factory.mktemp("wind") / "D090-S08.h5"
    subprocess.run(
        ["cargo", "run", "--release", "-q", "--example", "wind_sample_asset", "--", str(out)],
        cwd=ROOT,
        check=True,
    )
    return out


def test_h5py_sees_schema_datasets_and_scales(asset):
    with h5py.File(asset, "r") as f:
        assert f.attrs["schema"] == "teevtol-wind/1"
        assert list(f.attrs["shape"]) == [12, 9, 5]
        for name in ["u", "v", "w", "k", "epsilon"]:
            ds = f[name]
            assert ds.dtype == np.float32
            assert ds.shape == (5, 9, 12)
            assert ds.chunks is not None and ds.shuffle and ds.compression == "gzip"
            assert [list(d.keys())[0] for d in ds.dims] == ["z", "y", "x"]
        assert f["solid"].dtype == np.uint8
        assert f["x"].attrs["units"] == "m"
        np.testing.assert_allclose(f["x"][:], 100.0 + (np.arange(12) + 0.5) * 10.0)


def test_xarray_h5netcdf_opens_with_named_dims(asset):
    ds = xr.open_dataset(asset, engine="h5netcdf")
    try:
        assert ds["u"].dims == ("z", "y", "x")
        assert set(ds.coords) >= {"x", "y", "z"}
        assert ds.attrs["schema"] == "teevtol-wind/1"
        assert float(ds.attrs["speed_ms"]) == 8.0
        v = ds["v"].sel(x=155.0, y=-35.0, z=45.0).item()
        assert v == pytest.approx(8.0, rel=1e-6)
        assert int(ds["solid"].sum()) == 2 * 2 * 2
    finally:
        ds.close()
