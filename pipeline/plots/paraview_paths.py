"""A horizontal slice of a wind field with flight paths on it, from the
files `teevtol export vti` and `teevtol baselines` / `eval --vtk` write.

    teevtol export vti D090-S08 --out build/D090-S08.vti
    teevtol baselines --wind D090-S08 --pairs OD1 --no-pareto
    pvpython pipeline/plots/paraview_paths.py build/D090-S08.vti \
        results/baselines/vtk/D090-S08_OD1_*.vtp --out build/paths.png --state build/paths.pvsm

Under ParaView's `pvpython` it builds a ParaView pipeline (slice coloured by
wind speed, paths as tubes coloured by per-move energy) and can save it as
a state file (--state) to open in the ParaView GUI. Under plain Python with
the `vtk` package (pipeline/requirements.txt) it renders the same scene
off-screen with VTK and writes the PNG.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def read_xml(reader_class, path: Path):
    """A VTK XML reader (`reader_class`) of `path`, already updated."""
    r = reader_class()
    r.SetFileName(str(path))
    r.Update()
    return r


def add_coloured(ren, port, array: str, scalar_range: tuple[float, float], lut=None):
    """Adds to `ren` the polydata of `port` coloured by its cell array `array`
    over `scalar_range` (through `lut` when given); returns the mapper."""
    import vtk

    m = vtk.vtkPolyDataMapper()
    m.SetInputConnection(port)
    m.SetScalarModeToUseCellFieldData()
    m.SelectColorArray(array)
    if lut is not None:
        m.SetLookupTable(lut)
    m.SetScalarRange(*scalar_range)
    a = vtk.vtkActor()
    a.SetMapper(m)
    ren.AddActor(a)
    return m


def path_altitude(vtps: list[Path]) -> float | None:
    """Mean height of the paths' points (m), where the slice is cut by default."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy

    zs = []
    for p in vtps:
        pts = read_xml(vtk.vtkXMLPolyDataReader, p).GetOutput().GetPoints()
        if pts is not None:
            zs.extend(vtk_to_numpy(pts.GetData())[:, 2].tolist())
    return sum(zs) / len(zs) if zs else None


def with_paraview(vti: Path, vtps: list[Path], z: float, out: Path, state: Path | None) -> None:
    import paraview.simple as pv  # noqa: PLC0415 (only under pvpython)

    field = pv.XMLImageDataReader(FileName=[str(vti)])
    points = pv.CellDatatoPointData(Input=field)
    speed = pv.Calculator(Input=points, ResultArrayName="speed", Function="mag(U)")
    cut = pv.Slice(Input=speed)
    cut.SliceType = "Plane"
    cut.SliceType.Origin = [0.0, 0.0, z]
    cut.SliceType.Normal = [0.0, 0.0, 1.0]
    view = pv.GetActiveViewOrCreate("RenderView")
    d = pv.Show(cut, view)
    pv.ColorBy(d, ("POINTS", "speed"))
    d.SetScalarBarVisibility(view, True)
    for p in vtps:
        tube = pv.Tube(Input=pv.XMLPolyDataReader(FileName=[str(p)]), Radius=6.0)
        t = pv.Show(tube, view)
        pv.ColorBy(t, ("CELLS", "energy_j"))
        t.SetScalarBarVisibility(view, True)
    view.CameraPosition = [0.0, -1500.0, 1800.0]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.ResetCamera()
    pv.SaveScreenshot(str(out), view, ImageResolution=[1400, 1000])
    if state is not None:
        pv.SaveState(str(state))


def with_vtk(vti: Path, vtps: list[Path], z: float, out: Path) -> None:
    import numpy as np
    import vtk
    from vtk.util.numpy_support import numpy_to_vtk, vtk_to_numpy

    image = read_xml(vtk.vtkXMLImageDataReader, vti).GetOutput()
    cells = image.GetCellData()
    u = vtk_to_numpy(cells.GetArray("U"))
    speed = np.linalg.norm(u, axis=1)
    s = numpy_to_vtk(speed.astype(np.float32), deep=True)
    s.SetName("speed")
    cells.AddArray(s)
    plane = vtk.vtkPlane()
    plane.SetOrigin(0.0, 0.0, z)
    plane.SetNormal(0.0, 0.0, 1.0)
    cut = vtk.vtkCutter()
    cut.SetInputData(image)
    cut.SetCutFunction(plane)
    ren = vtk.vtkRenderer()
    ren.SetBackground(1.0, 1.0, 1.0)
    slice_mapper = add_coloured(ren, cut.GetOutputPort(), "speed", (0.0, float(speed.max()) or 1.0))
    bar = vtk.vtkScalarBarActor()
    bar.SetLookupTable(slice_mapper.GetLookupTable())
    bar.SetTitle("wind speed (m/s)")
    for prop in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty()):
        prop.SetColor(0.0, 0.0, 0.0)
        prop.ShadowOff()
    ren.AddViewProp(bar)
    lut = vtk.vtkLookupTable()
    # Paths in greys (light = cheap move, black = costly) so they stand out on the rainbow slice.
    lut.SetHueRange(0.0, 0.0)
    lut.SetSaturationRange(0.0, 0.0)
    lut.SetValueRange(0.6, 0.0)
    lut.Build()
    energies = []
    readers = []
    for p in vtps:
        pr = read_xml(vtk.vtkXMLPolyDataReader, p)
        readers.append(pr)
        energies.extend(vtk_to_numpy(pr.GetOutput().GetCellData().GetArray("energy_j")).tolist())
    for pr in readers:
        tube = vtk.vtkTubeFilter()
        tube.SetInputConnection(pr.GetOutputPort())
        tube.SetRadius(6.0)
        tube.SetNumberOfSides(12)
        add_coloured(ren, tube.GetOutputPort(), "energy_j", (min(energies), max(energies)), lut)
    cam = ren.GetActiveCamera()
    cam.SetPosition(0.0, -1500.0, 1800.0)
    cam.SetViewUp(0.0, 0.0, 1.0)
    ren.ResetCamera()
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.AddRenderer(ren)
    win.SetSize(1400, 1000)
    win.Render()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.Update()
    w = vtk.vtkPNGWriter()
    w.SetFileName(str(out))
    w.SetInputConnection(grab.GetOutputPort())
    w.Write()


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vti", type=Path, help="wind field from `teevtol export vti`")
    ap.add_argument("vtp", type=Path, nargs="*", help="path files (.vtp) from baselines or eval --vtk")
    ap.add_argument("--z", type=float, help="slice height in metres (default: the paths' mean height)")
    ap.add_argument("--out", type=Path, default=Path("build/paths.png"), help="PNG to write")
    ap.add_argument("--state", type=Path, help="ParaView state file to write (pvpython only)")
    args = ap.parse_args(argv)
    z = args.z if args.z is not None else path_altitude(args.vtp)
    if z is None:
        ap.error("give --z or at least one .vtp path")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    try:
        import paraview.simple  # noqa: F401
    except ImportError:
        if args.state is not None:
            ap.error("--state needs ParaView's pvpython")
        with_vtk(args.vti, args.vtp, z, args.out)
    else:
        with_paraview(args.vti, args.vtp, z, args.out, args.state)
    print(f"wrote {args.out} (slice at z = {z:.1f} m, {len(args.vtp)} paths)")


if __name__ == "__main__":
    main()
