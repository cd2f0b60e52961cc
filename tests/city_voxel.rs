//! Voxel mask and obstacle distances: exact on analytic boxes, consistent
//! with parry3d on the shipped city, distances against brute force.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use teevtol::city::{
    box_object, count_solid, grid_for_mesh, solid_mask, solid_mask_parry, CityMesh, ObstacleDistances,
    CEILING_ABOVE_TALLEST_M, GRID_MARGIN_M,
};
use teevtol::Grid;

/// The mask's convention: half-open in x and y, closed in z (a centre at
/// roof height is solid).
fn inside_box(p: [f64; 3], min: [f64; 3], max: [f64; 3]) -> bool {
    (0..2).all(|a| p[a] >= min[a] && p[a] < max[a]) && p[2] >= min[2] && p[2] <= max[2]
}

/// Boxes with faces on, between and off the cell-centre lattice, some
/// overlapping, give exactly the cells whose centres they contain.
#[test]
fn mask_is_exact_on_analytic_boxes() {
    let boxes = [
        ([0.0, 0.0, 0.0], [20.0, 20.0, 20.0]),     // faces on cell faces
        ([33.0, 7.0, 0.0], [58.5, 41.2, 37.3]),    // faces between centres
        ([45.0, 35.0, 0.0], [65.0, 55.0, 25.0]), // faces through centres (x=45, y=35, z=25), overlaps the previous box
        ([-40.0, -30.0, 0.0], [-12.6, 15.0, 8.0]), // low box
        ([70.0, -20.0, 0.0], [71.0, 80.0, 60.0]), // a thin wall narrower than a cell
    ];
    let mesh = CityMesh {
        objects: boxes.iter().enumerate().map(|(n, (a, b))| box_object(&format!("b{n}"), *a, *b)).collect(),
    };
    for spacing in [10.0, 5.0, 2.5] {
        let grid = grid_for_mesh(&mesh, spacing);
        let mask = solid_mask(&mesh, &grid);
        for (idx, &m) in mask.iter().enumerate() {
            let c = grid.centre(grid.cell(idx));
            let expected = boxes.iter().any(|(a, b)| inside_box(c, *a, *b));
            assert_eq!(m == 1, expected, "spacing {spacing}: cell {:?} centre {c:?}", grid.cell(idx));
        }
    }
}

#[test]
fn grid_covers_the_mesh_with_margin_and_ceiling() {
    let mesh = CityMesh { objects: vec![box_object("b", [-103.0, 12.0, 0.0], [250.0, 377.0, 41.0])] };
    let g = grid_for_mesh(&mesh, 10.0);
    assert_eq!(g.origin, [-130.0, -10.0, 0.0]);
    let up = g.upper();
    assert!(up[0] >= 250.0 + GRID_MARGIN_M && up[0] < 250.0 + GRID_MARGIN_M + 10.0);
    assert!(up[1] >= 377.0 + GRID_MARGIN_M && up[1] < 377.0 + GRID_MARGIN_M + 10.0);
    assert_eq!(up[2], 80.0, "41 m + {CEILING_ABOVE_TALLEST_M} m rounded up to whole 10 m cells");
    for a in 0..3 {
        assert_eq!(g.origin[a] % 10.0, 0.0);
    }
}

/// The column scan agrees with parry3d's point containment on the shipped
/// city. Cell centres within a millimetre of a surface may legitimately
/// differ (f32 in parry); there are none at 10 m, so the masks must match.
#[test]
fn mask_matches_parry_on_the_city() {
    let mesh = CityMesh::load_obj(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/city/helsinki.obj")).unwrap();
    let grid = grid_for_mesh(&mesh, 10.0);
    let fast = solid_mask(&mesh, &grid);
    let (reference, skipped) = solid_mask_parry(&mesh, &grid);
    assert_eq!(skipped, 0, "parry refused some objects");
    let differ: Vec<usize> = (0..grid.n_cells()).filter(|&i| fast[i] != reference[i]).collect();
    assert!(
        differ.is_empty(),
        "{} of {} cells differ, first {:?}",
        differ.len(),
        grid.n_cells(),
        differ.iter().take(5).map(|&i| grid.cell(i)).collect::<Vec<_>>()
    );
    assert!(count_solid(&fast) > 1000, "the city must have solid cells");
}

fn brute_distance(grid: &Grid, solid: &[u8], c: [usize; 3], axis: usize, dir: i64) -> f32 {
    let mut p = c.map(|v| v as i64);
    let mut n = 0;
    loop {
        p[axis] += dir;
        n += 1;
        if !grid.contains(p) || solid[grid.index(p.map(|v| v as usize))] != 0 {
            return ((n as f64 - 0.5) * grid.spacing[axis]) as f32;
        }
    }
}

#[test]
fn distances_match_brute_force_on_a_random_grid() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let grid = Grid { origin: [3.0, -2.0, 0.0], spacing: [2.0, 3.0, 5.0], shape: [9, 7, 6] };
    let solid: Vec<u8> = (0..grid.n_cells()).map(|_| u8::from(rng.random_bool(0.25))).collect();
    let d = ObstacleDistances::compute(&grid, &solid);
    for idx in 0..grid.n_cells() {
        let c = grid.cell(idx);
        let got = d.at(idx);
        if solid[idx] != 0 {
            assert_eq!(got, [0.0; 6], "solid cell {c:?}");
            continue;
        }
        let expected = [
            brute_distance(&grid, &solid, c, 0, 1),
            brute_distance(&grid, &solid, c, 0, -1),
            brute_distance(&grid, &solid, c, 1, 1),
            brute_distance(&grid, &solid, c, 1, -1),
            brute_distance(&grid, &solid, c, 2, 1),
            brute_distance(&grid, &solid, c, 2, -1),
        ];
        assert_eq!(got, expected, "cell {c:?}");
    }
}
