//! Writes a small synthetic `teevtol-wind/1` asset to the path given as the
//! first argument (optionally a compression as the second, e.g. `zstd`, and
//! a city grid.json as the third, whose `frame` becomes the asset's CRS).
//! Used by `pipeline/tests/test_wind_asset.py` to check that stock h5py and
//! xarray read what the Rust writer produces.

use teevtol::wind::{write_asset, Compression, WindField, WriteOptions};
use teevtol::Grid;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().ok_or("usage: wind_sample_asset OUT.h5 [COMPRESSION [CITY_GRID_JSON]]")?;
    let compression: Compression = match args.next() {
        Some(s) => s.parse()?,
        None => Compression::default(),
    };
    let frame = match args.next() {
        Some(p) => teevtol::city::CityGridFile::load(&p)?.frame,
        None => None,
    };
    let grid = Grid { origin: [100.0, -40.0, 0.0], spacing: [10.0, 10.0, 10.0], shape: [12, 9, 5] };
    let n = grid.n_cells();
    // A 20 m x 20 m x 20 m block in the middle is solid.
    let solid: Vec<u8> = (0..n)
        .map(|i| {
            let [x, y, z] = grid.cell(i);
            u8::from((5..7).contains(&x) && (4..6).contains(&y) && z < 2)
        })
        .collect();
    let mut f = WindField::uniform(grid, solid, [0.0, 8.0, 0.0]);
    for i in 0..n {
        let [x, _, z] = grid.cell(i);
        if f.solid[i] == 0 {
            f.v[i] = 8.0 * ((z as f32 + 1.0) / 5.0).powf(0.2);
            f.u[i] = 0.01 * x as f32;
        }
        f.k[i] = 0.24;
        f.epsilon[i] = 0.01;
    }
    f.meta.name = "D090-S08".into();
    f.meta.speed_ms = 8.0;
    f.meta.direction_deg = 90.0;
    f.meta.solver = "synthetic".into();
    // An analytic field has no solver run to converge: it is a finished field, flown as any
    // converged asset (the refusal of unconverged ones is tested by flipping this attribute).
    f.meta.converged = true;
    f.meta.convergence_criterion = "synthetic".into();
    f.meta.generator_version = format!("teevtol {}", env!("CARGO_PKG_VERSION"));
    write_asset(std::path::Path::new(&out), &f, &WriteOptions { compression, frame, ..Default::default() })?;
    Ok(())
}
