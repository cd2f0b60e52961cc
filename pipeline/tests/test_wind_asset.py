"""The Rust writer's `teevtol-wind/1` assets open in stock h5py and in xarray
(h5netcdf engine) with named dimensions, matching DESIGN.md."""

import json
import os
import pathlib
import subprocess

import h5py
import numpy as np
import pyproj
import pytest
import xarray as xr

ROOT = pathlib.Path(__file__).resolve().parents[2]
TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))


CITY_GRID = ROOT / "assets" / "city" / "helsinki.grid.json"


@pytest.fixture(scope="module")
def asset(tmp_path_factory):
    """A small asset written by the Rust writer with the Helsinki frame."""
    out = tmp_path_factory.mktemp("wind") / "D090-S08.h5"
    subprocess.run(
        ["cargo", "run", "--release", "-q", "--example", "wind_sample_asset", "--", str(out), "deflate", str(CITY_GRID)],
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


def test_cf_names_and_positive_up(asset):
    ds = xr.open_dataset(asset, engine="h5netcdf")
    try:
        assert ds.attrs["Conventions"] == "CF-1.8"
        assert ds["u"].attrs["standard_name"] == "eastward_wind"
        assert ds["v"].attrs["standard_name"] == "northward_wind"
        assert ds["w"].attrs["standard_name"] == "upward_air_velocity"
        assert ds["z"].attrs["positive"] == "up"
        assert ds["z"].attrs["standard_name"] == "height"
        assert ds["x"].attrs["standard_name"] == "projection_x_coordinate"
        assert list(ds.attrs["shape_xyz"]) == [12, 9, 5]
        assert ds.attrs["axis_order_of_arrays"] == "z,y,x"
        assert ds["u"].shape == tuple(reversed(ds.attrs["shape_xyz"]))
    finally:
        ds.close()


def test_pyproj_places_the_asset_at_the_city_origin(asset):
    frame = json.loads(CITY_GRID.read_text())["frame"]
    ds = xr.open_dataset(asset, engine="h5netcdf")
    try:
        assert ds["u"].attrs["grid_mapping"] == "crs"
        crs = pyproj.CRS.from_cf(ds["crs"].attrs)
        to_lonlat = pyproj.Transformer.from_crs(crs, "EPSG:4326", always_xy=True)
        # The local frame's (0, 0) is the city origin of grid.json.
        lon, lat = to_lonlat.transform(0.0, 0.0)
        assert lon == pytest.approx(frame["lon0_deg"], abs=1e-9)
        assert lat == pytest.approx(frame["lat0_deg"], abs=1e-9)
        # The first cell centre, by the city's own projection inverted.
        x0, y0 = float(ds["x"][0]), float(ds["y"][0])
        r, lat0 = frame["earth_radius_m"], np.deg2rad(frame["lat0_deg"])
        want_lon = frame["lon0_deg"] + np.rad2deg(x0 / (r * np.cos(lat0)))
        want_lat = frame["lat0_deg"] + np.rad2deg(y0 / r)
        lon, lat = to_lonlat.transform(x0, y0)
        assert (lon, lat) == (pytest.approx(want_lon, abs=1e-9), pytest.approx(want_lat, abs=1e-9))
        assert float(ds["crs"].attrs["longitude_of_projection_origin"]) == frame["lon0_deg"]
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


@pytest.mark.parametrize("name", ["D000-S08", "D225-S18"])
def test_shipped_assets_are_placed_by_pyproj_and_carry_the_cfd_record(name):
    """What a GIS or CFD user opens: the shipped assets themselves (metadata from
    `make winds-metadata`)."""
    frame = json.loads(CITY_GRID.read_text())["frame"]
    ds = xr.open_dataset(ROOT / "assets" / "winds" / f"{name}.h5", engine="h5netcdf")
    try:
        assert ds["u"].attrs["standard_name"] == "eastward_wind" and ds["z"].attrs["positive"] == "up"
        crs = pyproj.CRS.from_cf(ds["crs"].attrs)
        lon, lat = pyproj.Transformer.from_crs(crs, "EPSG:4326", always_xy=True).transform(0.0, 0.0)
        assert (lon, lat) == (pytest.approx(frame["lon0_deg"], abs=1e-9), pytest.approx(frame["lat0_deg"], abs=1e-9))
        assert 0.0 < float(ds.attrs["blockage_ratio"]) < 0.2
        assert "top" in ds.attrs["domain_margins_hmax"]
        assert float(ds.attrs["mesh_uncertainty_dijkstra_energy_p95_pct"]) > 0.0
        assert int(ds.attrs["converged"]) == 1
    finally:
        ds.close()
