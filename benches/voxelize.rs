//! `make bench-voxelize`: the Helsinki solid mask at 10 m and 5 m, the
//! column scan (`solid_mask`) against the parry3d per-cell containment
//! reference (`solid_mask_parry`), in the same run; plus the obstacle
//! distance sweeps. Prints cells per second for each.

use std::path::Path;
use std::time::{Duration, Instant};

use teevtol::city::{count_solid, grid_for_mesh, solid_mask, solid_mask_parry, CityMesh, ObstacleDistances};

/// Median wall time of `reps` runs.
fn time<T>(reps: usize, mut f: impl FnMut() -> T) -> (Duration, T) {
    let mut times = Vec::with_capacity(reps);
    let mut out = None;
    for _ in 0..reps {
        let t0 = Instant::now();
        out = Some(std::hint::black_box(f()));
        times.push(t0.elapsed());
    }
    times.sort();
    (times[reps / 2], out.expect("reps > 0"))
}

fn main() {
    let obj = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/city/helsinki.obj");
    let mesh = CityMesh::load_obj(&obj).expect("assets/city/helsinki.obj loads");
    println!(
        "voxelize: {} ({} objects, {} triangles), {} rayon threads",
        obj.display(),
        mesh.objects.len(),
        mesh.n_triangles(),
        rayon::current_num_threads()
    );
    println!(
        "scan: one thread, every column; parry reference: one containment query per cell centre \
         inside each object's bounding box, rayon over objects"
    );
    println!(
        "{:>8} {:>16} {:>10} {:>14} {:>14} {:>14} {:>8} {:>14}",
        "spacing", "shape", "cells", "scan ms", "scan cells/s", "parry cells/s", "speedup", "dist cells/s"
    );
    for spacing in [10.0, 5.0] {
        let grid = grid_for_mesh(&mesh, spacing);
        let n = grid.n_cells() as f64;
        let (t_scan, mask) = time(9, || solid_mask(&mesh, &grid));
        let (t_parry, (reference, skipped)) = time(3, || solid_mask_parry(&mesh, &grid));
        let (t_dist, _) = time(9, || ObstacleDistances::compute(&grid, &mask));
        let differ = mask.iter().zip(&reference).filter(|(a, b)| a != b).count();
        println!(
            "{:>7}m {:>16} {:>10} {:>14.2} {:>14.3e} {:>14.3e} {:>7.0}x {:>14.3e}",
            spacing,
            format!("{:?}", grid.shape),
            grid.n_cells(),
            t_scan.as_secs_f64() * 1e3,
            n / t_scan.as_secs_f64(),
            n / t_parry.as_secs_f64(),
            t_parry.as_secs_f64() / t_scan.as_secs_f64(),
            n / t_dist.as_secs_f64(),
        );
        println!(
            "         solid {} / {} cells; parry reference: {:.0} ms, {} cells differ, {} objects refused by parry",
            count_solid(&mask),
            grid.n_cells(),
            t_parry.as_secs_f64() * 1e3,
            differ,
            skipped
        );
    }
}
