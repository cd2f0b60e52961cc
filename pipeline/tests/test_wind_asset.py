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


SHIPPED = sorted((ROOT / "assets" / "winds").glob("*.h5"))


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_assets_are_converged_and_open_with_named_dims(path):
    with h5py.File(path, "r") as f:
        assert f.attrs["schema"] == "teevtol-wind/1"
        assert int(f.attrs["converged"]) == 1
        assert f.attrs["convergence_criterion"] in ("residuals<1e-5", "topK<0.1%+probesU<0.5%")
        assert int(f.attrs["iterations"]) > 0
        name = f.attrs["name"]
        assert path.stem == name
    ds = xr.open_dataset(path, engine="h5netcdf")
    try:
        assert ds["u"].dims == ("z", "y", "x")
        speed = float(ds.attrs["speed_ms"])
        direction = np.deg2rad(float(ds.attrs["direction_deg"]))
        top = ds.isel(z=-1)
        free = top["solid"].values == 0
        mean_u = float(top["u"].values[free].mean())
        mean_v = float(top["v"].values[free].mean())
        # Above the roofs the mean wind blows where the name says, at about the inflow speed.
        along = mean_u * np.cos(direction) + mean_v * np.sin(direction)
        assert 0.5 * speed < along < 1.5 * speed, (mean_u, mean_v)
        assert np.all(ds["u"].values[ds["solid"].values == 1] == 0)
    finally:
        ds.close()
