"""The VTK XML files the CLI writes open in the `vtk` package with the data
they claim: `export vti` (wind field, cell data) and the `.vtp` paths of
`baselines` (every per-move array), and the ParaView/VTK slice script
renders them."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import h5py
import numpy as np
import pytest
import vtk
from vtk.util.numpy_support import vtk_to_numpy

ROOT = pathlib.Path(__file__).resolve().parents[2]
TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
BIN = TARGET / "release" / "teevtol"
ASSET = ROOT / "assets" / "winds" / "D090-S08.h5"


def teevtol(*args: str) -> str:
    r = subprocess.run([str(BIN), *args], cwd=ROOT, capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    return r.stdout


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("vtk")
    teevtol("export", "vti", "D90-8", "--out", str(d / "f.vti"))
    out = d / "baselines"
    teevtol("baselines", "--wind", "D90-8", "--pairs", "OD1", "--no-pareto", "--out", str(out), "--slices", str(d / "s"))
    return d


def read(reader_cls, path):
    r = reader_cls()
    r.SetFileName(str(path))
    r.Update()
    assert r.GetErrorCode() == 0
    return r.GetOutput()


def test_vti_holds_the_asset_on_its_grid(files):
    img = read(vtk.vtkXMLImageDataReader, files / "f.vti")
    with h5py.File(ASSET, "r") as f:
        nx, ny, nz = (int(v) for v in f.attrs["shape"])
        assert img.GetDimensions() == (nx + 1, ny + 1, nz + 1)
        np.testing.assert_allclose(img.GetOrigin(), f.attrs["origin"])
        np.testing.assert_allclose(img.GetSpacing(), f.attrs["spacing"])
        cells = img.GetCellData()
        u = vtk_to_numpy(cells.GetArray("U"))
        # VTK's cell id runs x fastest: i + nx * (j + ny * k), the C order of (z, y, x).
        for name, comp in [("u", 0), ("v", 1), ("w", 2)]:
            np.testing.assert_array_equal(u[:, comp], f[name][...].ravel())
        np.testing.assert_array_equal(vtk_to_numpy(cells.GetArray("k")), f["k"][...].ravel())
        np.testing.assert_array_equal(vtk_to_numpy(cells.GetArray("solid")), f["solid"][...].ravel())


def test_vtp_carries_every_per_move_array(files):
    out = files / "baselines"
    summary = json.loads((out / "summary.json").read_text())
    text = json.dumps(summary)
    assert "vtk/D090-S08_OD1_energy.vtp" in text
    for obj in ["energy", "time"]:
        poly = read(vtk.vtkXMLPolyDataReader, out / "vtk" / f"D090-S08_OD1_{obj}.vtp")
        doc = json.loads((out / "paths" / f"D090-S08_OD1_{obj}.json").read_text())
        n_moves = doc["n_moves"]
        assert poly.GetNumberOfPoints() == n_moves + 1
        assert poly.GetNumberOfLines() == n_moves
        np.testing.assert_allclose(vtk_to_numpy(poly.GetPoints().GetData()), doc["positions_m"])
        cd = poly.GetCellData()
        names = {cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())}
        assert {"energy_j", "time_s", "airspeed_m_s", "power_w", "length_m", "ground_speed_m_s",
                "headwind_m_s", "wind_m_s", "action"} <= names
        for n in names:
            assert cd.GetArray(n).GetNumberOfTuples() == n_moves, n
        e = vtk_to_numpy(cd.GetArray("energy_j"))
        np.testing.assert_allclose(e, doc["energy_j"], rtol=1e-15)
        t = vtk_to_numpy(cd.GetArray("time_s"))
        p = vtk_to_numpy(cd.GetArray("power_w"))
        # Recorded energy = time x electric power (+ climb energy on climbing moves).
        assert np.all(e >= t * p * (1 - 1e-12))
        cfg = json.loads(teevtol("config", "show"))["energy"]
        air = vtk_to_numpy(cd.GetArray("airspeed_m_s"))
        assert np.all((air >= cfg["airspeed_min_m_s"] - 1e-9) & (air <= cfg["airspeed_max_m_s"] + 1e-9))
        pd = poly.GetPointData()
        used = vtk_to_numpy(pd.GetArray("energy_used_j"))
        assert used[0] == 0.0
        np.testing.assert_allclose(used[-1], doc["total_energy_j"], rtol=1e-12)
        total = poly.GetFieldData().GetArray("total_energy_j").GetValue(0)
        np.testing.assert_allclose(total, doc["total_energy_j"], rtol=1e-12)


def test_slice_script_renders_field_and_paths(files, tmp_path):
    png = tmp_path / "paths.png"
    vtps = sorted(str(p) for p in (files / "baselines" / "vtk").glob("*.vtp"))
    r = subprocess.run(
        [sys.executable, str(ROOT / "pipeline/plots/paraview_paths.py"), str(files / "f.vti"), *vtps, "--out", str(png)],
        capture_output=True, text=True, check=False,
    )
    assert r.returncode == 0, r.stderr
    reader = vtk.vtkPNGReader()
    reader.SetFileName(str(png))
    reader.Update()
    img = reader.GetOutput()
    assert img.GetDimensions()[:2] == (1400, 1000)
    px = vtk_to_numpy(img.GetPointData().GetScalars()).astype(float)
    # A white background with a coloured slice and paths on it, not a blank frame.
    assert px.std() > 10.0
    assert (px[:, :3].min(axis=1) < 200).mean() > 0.05
