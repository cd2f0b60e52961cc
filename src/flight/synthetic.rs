//! Seeded synthetic worlds (box buildings, sheared wind) for tests,
//! benchmarks and the bindings' tests; the shipped results never use them.

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::wind::{WindField, WindMeta};
use crate::Grid;

use super::curriculum::OdPools;
use super::energy::EnergyConfig;
use super::scene::{Scene, World};
use crate::city::{pair_name, OdClass, OdPair, POOL_PREFIX};

/// Shape of a synthetic world.
#[derive(Clone, Debug)]
pub struct SyntheticSpec {
    pub shape: [usize; 3],
    pub spacing_m: f64,
    /// Free-stream wind (u, v) at the top of the domain, m/s; field `f` of
    /// `n_fields` rotates it by `f · 90°`.
    pub wind_m_s: [f32; 2],
    pub n_fields: usize,
    /// Pairs per stage (near / mid / far by thirds of the longest pair distance).
    pub n_pairs: usize,
    /// Fraction of ground cells covered by buildings.
    pub building_cover: f64,
    pub seed: u64,
}

impl Default for SyntheticSpec {
    fn default() -> Self {
        SyntheticSpec {
            shape: [24, 16, 6],
            spacing_m: 10.0,
            wind_m_s: [4.0, 0.0],
            n_fields: 1,
            n_pairs: 16,
            building_cover: 0.12,
            seed: 0,
        }
    }
}

/// Solid mask: ground layer k = 0 plus 2×2-cell box buildings of random height.
pub fn synthetic_solid(grid: &Grid, cover: f64, seed: u64) -> Vec<u8> {
    let [nx, ny, nz] = grid.shape;
    let mut solid = vec![0u8; grid.n_cells()];
    for j in 0..ny {
        for i in 0..nx {
            solid[grid.index([i, j, 0])] = 1;
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n_boxes = ((nx * ny) as f64 * cover / 4.0).round() as usize;
    for _ in 0..n_boxes {
        let i0 = rng.random_range(0..nx.saturating_sub(1).max(1));
        let j0 = rng.random_range(0..ny.saturating_sub(1).max(1));
        let h = rng.random_range(1..nz.max(2));
        for k in 0..h.min(nz) {
            for j in j0..(j0 + 2).min(ny) {
                for i in i0..(i0 + 2).min(nx) {
                    solid[grid.index([i, j, k])] = 1;
                }
            }
        }
    }
    solid
}

/// A sheared, laterally varying wind over `solid`: power-law profile
/// (exponent 0.25) towards `dir` plus a cross-wind wave, zero in solids.
pub fn synthetic_field(grid: Grid, solid: Vec<u8>, wind: [f32; 2], name: &str) -> WindField {
    let [nx, ny, nz] = grid.shape;
    let n = grid.n_cells();
    let (mut u, mut v, mut w) = (vec![0f32; n], vec![0f32; n], vec![0f32; n]);
    let mut k = vec![0f32; n];
    let speed = (wind[0] * wind[0] + wind[1] * wind[1]).sqrt();
    for kk in 0..nz {
        let profile = ((kk as f32 + 0.5) / nz as f32).powf(0.25);
        for j in 0..ny {
            for i in 0..nx {
                let idx = grid.index([i, j, kk]);
                if solid[idx] != 0 {
                    continue;
                }
                let wave = (std::f32::consts::TAU * i as f32 / nx as f32).sin()
                    * (std::f32::consts::PI * j as f32 / ny as f32).cos();
                u[idx] = profile * wind[0] - 0.3 * wave * wind[1];
                v[idx] = profile * wind[1] + 0.3 * wave * wind[0];
                w[idx] = 0.05 * wave * speed;
                k[idx] = 0.015 * speed * speed;
            }
        }
    }
    WindField {
        grid,
        u,
        v,
        w,
        epsilon: vec![0.0; n],
        k,
        solid,
        meta: WindMeta { name: name.to_owned(), speed_ms: speed as f64, ..Default::default() },
    }
}

/// Random pairs of free cells (one to four cells above the ground), split
/// into near / mid / far thirds of distance, `n` per stage.
pub fn synthetic_pools(grid: &Grid, solid: &[u8], n: usize, seed: u64) -> OdPools {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x0d0d);
    let [nx, ny, nz] = grid.shape;
    let diag = ((nx * nx + ny * ny) as f64).sqrt() * grid.spacing[0];
    let mut pools = OdPools::default();
    let mut tries = 0;
    while pools.stages.iter().any(|s| s.len() < n) && tries < 200_000 {
        tries += 1;
        let mut cell =
            || [rng.random_range(0..nx), rng.random_range(0..ny), rng.random_range(1..nz.clamp(2, 5))];
        let (o, d) = (cell(), cell());
        if o == d || solid[grid.index(o)] != 0 || solid[grid.index(d)] != 0 {
            continue;
        }
        let dist =
            (0..3).map(|a| ((o[a] as f64 - d[a] as f64) * grid.spacing[a]).powi(2)).sum::<f64>().sqrt();
        let stage = ((dist / diag * 3.0) as usize).min(2);
        let pool = &mut pools.stages[stage];
        if pool.len() < n {
            let class = OdClass::ALL[stage];
            pool.push(OdPair::on_grid(grid, pair_name(POOL_PREFIX, class, pool.len()), class, o, d));
        }
    }
    pools
}

/// Scene from a field, computing its obstacle distances ([`Scene::new`]).
pub fn scene_of(field: &WindField) -> Scene {
    Scene::new(field)
}

/// A whole synthetic world: `n_fields` scenes on one city, wind rotated by
/// 90° per field.
pub fn synthetic_world(spec: &SyntheticSpec, energy: &EnergyConfig) -> Arc<World> {
    let grid = Grid { origin: [0.0; 3], spacing: [spec.spacing_m; 3], shape: spec.shape };
    let solid = synthetic_solid(&grid, spec.building_cover, spec.seed);
    let scenes = (0..spec.n_fields.max(1))
        .map(|f| {
            let [a, b] = spec.wind_m_s;
            let rot = [[a, b], [-b, a], [-a, -b], [b, -a]][f % 4];
            let field = synthetic_field(grid, solid.clone(), rot, &format!("SYN-D{:03}", (f % 4) * 90));
            scene_of(&field)
        })
        .collect();
    let pools = synthetic_pools(&grid, &solid, spec.n_pairs, spec.seed);
    World::new(scenes, energy, pools).expect("synthetic pools hold free cells of the shared grid")
}
