"""|U| at flight altitude with wind vectors, one PNG per wind asset.

Usage: python pipeline/plots/wind_fields.py assets/winds|FILE.h5 ... --out assets/winds/png [--z 45]
Reads the teevtol-wind/1 assets with xarray (h5netcdf), the same way users do.
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402


def plot_one(path: pathlib.Path, out: pathlib.Path, z_m: float) -> pathlib.Path:
    ds = xr.open_dataset(path, engine="h5netcdf")
    try:
        lvl = ds.sel(z=z_m, method="nearest")
        z = float(lvl["z"])
        u, v = lvl["u"].values, lvl["v"].values
        solid = lvl["solid"].values.astype(bool)
        speed = np.hypot(u, v)
        speed = np.ma.masked_where(solid, speed)
        x, y = ds["x"].values, ds["y"].values
        extent = [x[0] - 0.5 * (x[1] - x[0]), x[-1] + 0.5 * (x[1] - x[0]), y[0] - 0.5 * (y[1] - y[0]), y[-1] + 0.5 * (y[1] - y[0])]
        aspect = (extent[3] - extent[2]) / (extent[1] - extent[0])
        fig, ax = plt.subplots(figsize=(4.2, min(3.2 * aspect, 7.0) + 0.8), dpi=80)
        cmap = plt.get_cmap("viridis").copy()
        cmap.set_bad("0.35")
        im = ax.imshow(speed, origin="lower", extent=extent, cmap=cmap, vmin=0.0, vmax=1.4 * float(ds.attrs["speed_ms"]))
        step = max(1, int(round(len(x) / 18)))
        xx, yy = np.meshgrid(x[::step], y[::step])
        uu, vv = u[::step, ::step], v[::step, ::step]
        keep = ~solid[::step, ::step]
        ax.quiver(xx[keep], yy[keep], uu[keep], vv[keep], color="white", scale=25 * float(ds.attrs["speed_ms"]), width=0.004)
        crit = ds.attrs.get("convergence_criterion", "")
        ax.set_title(f"{ds.attrs['name']}: |U| at z = {z:.0f} m\n{int(ds.attrs['iterations'])} it., {crit}", fontsize=8)
        ax.set_xlabel("x (m)", fontsize=8)
        ax.set_ylabel("y (m)", fontsize=8)
        ax.tick_params(labelsize=7)
        cb = fig.colorbar(im, ax=ax, shrink=0.8)
        cb.set_label("|U_h| (m/s)", fontsize=8)
        cb.ax.tick_params(labelsize=7)
        fig.tight_layout()
        dst = out / f"{path.stem}_speed.png"
        fig.savefig(dst, bbox_inches="tight")
        plt.close(fig)
        return dst
    finally:
        ds.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("assets", type=pathlib.Path, nargs="+", help="asset folders (every *.h5) or asset files")
    ap.add_argument("--out", type=pathlib.Path, required=True)
    ap.add_argument("--z", type=float, default=25.0, help="flight altitude (m); nearest voxel level")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    files = [f for p in a.assets for f in (sorted(p.glob("*.h5")) if p.is_dir() else [p])]
    for p in files:
        print(plot_one(p, a.out, a.z))


if __name__ == "__main__":
    main()
