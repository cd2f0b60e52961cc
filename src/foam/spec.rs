//! What a set of OpenFOAM cases is, before any file is written: the
//! resolution presets, the computational domain sized from the city, the
//! inflow turbulence and the per-condition patch roles, and the number
//! formatting every dictionary uses. `dicts` turns this into dictionary texts,
//! `case` writes them; neither is needed to describe a case set.
//!
//! Domain (documented margins): the city's bounding box, widened to contain
//! the asset grid when one is given, plus a lateral margin of
//! `margin_h × H_max` on all four sides (the same on every side, because one
//! mesh serves all four directions), with the top at
//! `max(top_h × H_max, grid top + one background cell)`. The four lateral
//! faces are separate patches `xmin xmax ymin ymax`; the roles
//! inlet/outlet/slip are assigned per condition in `0/` from the sign of
//! `n · U`. Ground (`ground`) and buildings (`buildings`) are no-slip walls with
//! k-ε wall functions; `top` is slip.

use std::fmt::Write as _;
use std::path::PathBuf;

use super::condition::Condition;
use super::error::FoamError;
use super::geometry::Surface;
use crate::Grid;

/// Mesh/solver resolution presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// A few tens of thousands of cells: CI and tests.
    Tiny,
    /// The coarse preset's background coarsened by 1.31 per direction: only
    /// the third grid of the grid-convergence index.
    Xcoarse,
    /// The shipped assets: all 20 conditions in well under an hour on 2 cores.
    Coarse,
    /// The coarse preset's background refined by 1.31 per direction (2.25x the
    /// background cells), everything else unchanged: the mesh-sensitivity step.
    Medium,
    /// The coarse preset's cell sizes in a best-practice domain (COST 732 /
    /// AIJ): at least 15 H_max from the city on every side (so >= 15 H
    /// downstream and >= 5 H upstream and lateral for every direction), top 6 H_max.
    Guideline,
    /// Paper-like resolution for a cluster.
    Fine,
}

impl Preset {
    pub fn name(self) -> &'static str {
        match self {
            Preset::Tiny => "tiny",
            Preset::Xcoarse => "xcoarse",
            Preset::Coarse => "coarse",
            Preset::Medium => "medium",
            Preset::Guideline => "guideline",
            Preset::Fine => "fine",
        }
    }

    pub fn params(self) -> PresetParams {
        match self {
            Preset::Tiny => PresetParams {
                background_cells: 14_000,
                surface_level: 1,
                region_level: 1,
                margin_h: 2.0,
                top_h: 3.0,
                max_iterations: 1000,
                window: 30,
                write_binary: false,
                cell_size_of: None,
            },
            Preset::Xcoarse => PresetParams {
                background_cells: (COARSE_BACKGROUND as f64 / REFINE_RATIO.powi(3)).round() as usize,
                ..Preset::Coarse.params()
            },
            Preset::Medium => PresetParams {
                background_cells: (COARSE_BACKGROUND as f64 * REFINE_RATIO.powi(3)).round() as usize,
                ..Preset::Coarse.params()
            },
            Preset::Guideline => PresetParams {
                margin_h: 15.0,
                top_h: 6.0,
                cell_size_of: Some(Preset::Coarse),
                ..Preset::Coarse.params()
            },
            Preset::Coarse => PresetParams {
                background_cells: COARSE_BACKGROUND,
                surface_level: 2,
                region_level: 1,
                margin_h: 3.0,
                top_h: 4.0,
                max_iterations: 800,
                window: 50,
                write_binary: true,
                cell_size_of: None,
            },
            Preset::Fine => PresetParams {
                background_cells: 400_000,
                surface_level: 3,
                region_level: 2,
                margin_h: 5.0,
                top_h: 6.0,
                max_iterations: 4000,
                window: 200,
                write_binary: true,
                cell_size_of: None,
            },
        }
    }
}

/// Background cells of the shipped coarse preset.
const COARSE_BACKGROUND: usize = 30_000;
/// Refinement ratio between the xcoarse, coarse and medium backgrounds
/// (Celik et al. 2008 ask for > 1.3 per direction).
pub const REFINE_RATIO: f64 = 1.31;

/// The knobs behind a preset.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PresetParams {
    /// blockMesh cells (near-cubic) before refinement.
    pub background_cells: usize,
    /// snappyHexMesh refinement level at building surfaces and edges.
    pub surface_level: u8,
    /// Refinement level inside the city box (ground to 1.5 H_max).
    pub region_level: u8,
    /// Lateral margin in multiples of the tallest building.
    pub margin_h: f64,
    /// Domain height in multiples of the tallest building (at least).
    pub top_h: f64,
    /// SIMPLE iteration cap; reaching it unconverged means no asset.
    pub max_iterations: usize,
    /// Window (iterations) of the TKE/probe convergence criterion.
    pub window: usize,
    /// `writeFormat binary` (faster, smaller) or ascii.
    pub write_binary: bool,
    /// Background cell size taken from this preset's domain for the same city
    /// (instead of `background_cells`): a larger domain at the same resolution.
    pub cell_size_of: Option<Preset>,
}

/// Inflow turbulence (paper: 5 % intensity).
pub const TURBULENCE_INTENSITY: f64 = 0.05;
pub const C_MU: f64 = 0.09;
pub const NU: f64 = 1.5e-5;

/// The computational domain and everything derived from it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Domain {
    pub min: [f64; 3],
    pub max: [f64; 3],
    pub n_cells: [usize; 3],
    pub location_in_mesh: [f64; 3],
    /// City refinement box (min, max).
    pub city_box: ([f64; 3], [f64; 3]),
    /// U probes inside the city (free space) for the convergence gate.
    pub probes: Vec<[f64; 3]>,
    /// Inflow turbulence length scale ℓ (m): 0.07 × domain height, the
    /// classic 7 %-of-the-characteristic-length rule with the boundary-layer
    /// depth (here the domain height) as the length.
    pub length_scale_m: f64,
    pub h_max: f64,
}

impl Domain {
    /// Sizes the domain for `surface` (and `grid`, which must fit inside).
    ///
    /// # Errors
    /// [`FoamError::Geometry`] when the surface has no height.
    pub fn new(surface: &Surface, grid: Option<&Grid>, p: &PresetParams) -> Result<Domain, FoamError> {
        let h_max = surface.max_height();
        if h_max <= 0.0 {
            return Err(FoamError::Geometry {
                path: PathBuf::from("<city surface>"),
                msg: format!("tallest building is {h_max} m high; expected buildings above z = 0"),
            });
        }
        let mut lo = [surface.min[0], surface.min[1]];
        let mut hi = [surface.max[0], surface.max[1]];
        let mut grid_top = 0.0f64;
        if let Some(g) = grid {
            let up = g.upper();
            for a in 0..2 {
                lo[a] = lo[a].min(g.origin[a]);
                hi[a] = hi[a].max(up[a]);
            }
            grid_top = up[2];
        }
        let margin = p.margin_h * h_max;
        let min0 = [lo[0] - margin, lo[1] - margin, 0.0];
        let mut max0 = [hi[0] + margin, hi[1] + margin, (p.top_h * h_max).max(grid_top)];
        let vol = (max0[0] - min0[0]) * (max0[1] - min0[1]) * max0[2];
        let h = match p.cell_size_of {
            Some(other) => {
                let d = Domain::new(surface, grid, &other.params())?;
                let c = d.background_cell_m();
                (c[0] * c[1] * c[2]).cbrt()
            }
            None => (vol / p.background_cells as f64).cbrt(),
        };
        if grid_top > 0.0 && max0[2] < grid_top + h {
            max0[2] = grid_top + h;
        }
        let n_cells = [0, 1, 2].map(|a| (((max0[a] - min0[a]) / h).round() as usize).max(4));
        let city_box = (
            [surface.min[0] - 0.5 * h, surface.min[1] - 0.5 * h, -1.0],
            [surface.max[0] + 0.5 * h, surface.max[1] + 0.5 * h, 1.5 * h_max],
        );
        // Above every building and inside the lateral margin: free space by
        // construction. The odd fractions keep it off cell faces at every
        // refinement level.
        let location_in_mesh = [
            min0[0] + 0.5 * margin + 0.1234 * h,
            min0[1] + 0.5 * margin + 0.2345 * h,
            h_max + 0.5 * (max0[2] - h_max) + 0.0789 * h,
        ];
        let probes = probe_points(surface, h_max);
        Ok(Domain {
            min: min0,
            max: max0,
            n_cells,
            location_in_mesh,
            city_box,
            probes,
            length_scale_m: 0.07 * max0[2],
            h_max,
        })
    }

    pub fn background_cell_m(&self) -> [f64; 3] {
        [0, 1, 2].map(|a| (self.max[a] - self.min[a]) / self.n_cells[a] as f64)
    }
}

/// A 6 × 6 lattice over the inner 80 % of the city at 0.25 and 0.6 × H_max,
/// keeping the points in free space.
fn probe_points(surface: &Surface, h_max: f64) -> Vec<[f64; 3]> {
    let mut v = Vec::new();
    for zf in [0.25, 0.6] {
        for j in 0..6 {
            for i in 0..6 {
                let fx = 0.1 + 0.8 * (i as f64 + 0.5) / 6.0;
                let fy = 0.1 + 0.8 * (j as f64 + 0.5) / 6.0;
                let p = [
                    surface.min[0] + fx * (surface.max[0] - surface.min[0]) + 0.0137,
                    surface.min[1] + fy * (surface.max[1] - surface.min[1]) + 0.0291,
                    (zf * h_max).max(2.0) + 0.0173,
                ];
                if !surface.contains(p) {
                    v.push(p);
                }
            }
        }
    }
    v
}

/// Inflow k and ε for a speed: k = 1.5 (I U)², ε = C_μ^0.75 k^1.5 / ℓ.
pub fn inflow_turbulence(speed_ms: f64, length_scale_m: f64) -> (f64, f64) {
    let k = 1.5 * (TURBULENCE_INTENSITY * speed_ms).powi(2);
    let eps = C_MU.powf(0.75) * k.powf(1.5) / length_scale_m;
    (k, eps)
}

/// Role of a lateral patch for one condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Inlet,
    Outlet,
    Slip,
}

pub const LATERAL: [(&str, [f64; 2]); 4] =
    [("xmin", [-1.0, 0.0]), ("xmax", [1.0, 0.0]), ("ymin", [0.0, -1.0]), ("ymax", [0.0, 1.0])];

/// Inlet where the wind enters (n · U < 0), outlet where it leaves, slip
/// where it runs parallel.
pub fn roles(c: &Condition) -> Vec<(&'static str, Role)> {
    let u = c.unit();
    LATERAL
        .iter()
        .map(|(name, n)| {
            let d = n[0] * u[0] + n[1] * u[1];
            let r = if d < -1e-6 {
                Role::Inlet
            } else if d > 1e-6 {
                Role::Outlet
            } else {
                Role::Slip
            };
            (*name, r)
        })
        .collect()
}

/// Everything the writer needs for one set of cases.
#[derive(Clone, Debug)]
pub struct CaseSet {
    pub preset: Preset,
    pub params: PresetParams,
    pub domain: Domain,
    pub geometry_sha256: String,
    /// MPI ranks per case (1 = serial); decomposeParDict is written either way.
    pub n_procs: usize,
    /// The city surface the domain was sized for (blockage, margins).
    pub surface: Surface,
    pub inflow: Inflow,
}

/// The inlet profile.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum Inflow {
    /// The paper's: uniform U with k and ε from 5 % intensity (the default).
    Uniform,
    /// Neutral atmospheric boundary layer (Richards & Hoxey 1993): log-law U
    /// reaching the condition's speed at `zref_m`, k = u*²/√Cμ,
    /// ε = u*³/(κ(z + z0)); the ground uses the rough-wall function with the
    /// same z0, the top holds the profile's values (Hargreaves & Wright 2007).
    Abl { z0_m: f64, zref_m: f64 },
}

impl Inflow {
    /// Recorded in the asset (`inflow` attribute) and README.case.
    pub fn describe(&self) -> String {
        match self {
            Inflow::Uniform => "uniform (I = 5 %, l = 0.07 x domain height)".into(),
            Inflow::Abl { z0_m, zref_m } => format!(
                "neutral ABL log law (Richards & Hoxey 1993), z0 = {} m, speed at z = {} m, kappa = {KAPPA}, Cmu = {C_MU}",
                fmt_num(*z0_m),
                fmt_num(*zref_m)
            ),
        }
    }
}

/// How many times the preset's iteration cap an ABL case may run.
pub const ABL_CAP_FACTOR: usize = 2;

/// von Kármán constant of the ABL profile and the rough-wall functions.
pub const KAPPA: f64 = 0.41;

/// How much of the domain's cross-section the city blocks for one direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Blockage {
    /// The city's silhouette seen along the wind (m²).
    pub frontal_m2: f64,
    /// The domain's cross-section normal to the wind (m²).
    pub cross_section_m2: f64,
    /// frontal / cross-section; the guidelines ask for <= 3 %.
    pub ratio: f64,
}

/// Distances from the city's bounding box to the domain boundary, in H_max.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margins {
    pub xmin: f64,
    pub xmax: f64,
    pub ymin: f64,
    pub ymax: f64,
    /// Domain top over H_max (the guidelines ask for >= 5–6).
    pub top: f64,
}

impl Margins {
    /// `xmin 3.0 xmax 3.0 ymin 3.0 ymax 3.0 top 4.0` (the asset attribute).
    pub fn describe(&self) -> String {
        format!(
            "xmin {:.1} xmax {:.1} ymin {:.1} ymax {:.1} top {:.1}",
            self.xmin, self.xmax, self.ymin, self.ymax, self.top
        )
    }
}

/// The sub-directory holding the shared mesh.
pub const MESH_CASE: &str = "mesh";

impl CaseSet {
    pub fn new(
        surface: &Surface,
        geometry_sha256: String,
        grid: Option<&Grid>,
        preset: Preset,
        n_procs: usize,
    ) -> Result<CaseSet, FoamError> {
        let params = preset.params();
        let domain = Domain::new(surface, grid, &params)?;
        Ok(CaseSet {
            preset,
            params,
            domain,
            geometry_sha256,
            n_procs: n_procs.max(1),
            surface: surface.clone(),
            inflow: Inflow::Uniform,
        })
    }

    /// The same cases with another inlet profile.
    /// Under the ABL inflow U is relaxed harder and the iteration cap is
    /// doubled: the city case at 0.9 had not passed the gate by the preset's
    /// cap, and slower relaxation needs more iterations to get as far.
    pub fn with_inflow(mut self, inflow: Inflow) -> CaseSet {
        if matches!(inflow, Inflow::Abl { .. }) && !matches!(self.inflow, Inflow::Abl { .. }) {
            self.params.max_iterations *= ABL_CAP_FACTOR;
        }
        self.inflow = inflow;
        self
    }

    /// U's relaxation factor in fvSolution for this inflow.
    pub fn u_relaxation(&self) -> f64 {
        match self.inflow {
            Inflow::Uniform => super::dicts::U_RELAXATION,
            Inflow::Abl { .. } => super::dicts::U_RELAXATION_ABL,
        }
    }

    /// Attributes every asset of this case set records: the inflow, the
    /// blockage ratio for its direction and the domain margins in H_max.
    pub fn asset_attrs(&self, c: &Condition) -> Vec<(String, String)> {
        let b = self.blockage(c);
        vec![
            ("inflow".into(), self.inflow.describe()),
            ("blockage_ratio".into(), format!("{:.4}", b.ratio)),
            ("domain_margins_hmax".into(), self.margins().describe()),
        ]
    }

    /// Blockage ratio for a condition's direction (frontal area rasterised at 1 m).
    pub fn blockage(&self, c: &Condition) -> Blockage {
        let u = c.unit();
        let d = &self.domain;
        let (lx, ly, lz) = (d.max[0] - d.min[0], d.max[1] - d.min[1], d.max[2] - d.min[2]);
        let cross = (lx * u[1].abs() + ly * u[0].abs()) * lz;
        let frontal = self.surface.frontal_area(u, 1.0);
        Blockage { frontal_m2: frontal, cross_section_m2: cross, ratio: frontal / cross }
    }

    /// The domain's margins around the city, in multiples of H_max.
    pub fn margins(&self) -> Margins {
        let (d, s) = (&self.domain, &self.surface);
        let h = d.h_max;
        Margins {
            xmin: (s.min[0] - d.min[0]) / h,
            xmax: (d.max[0] - s.max[0]) / h,
            ymin: (s.min[1] - d.min[1]) / h,
            ymax: (d.max[1] - s.max[1]) / h,
            top: d.max[2] / h,
        }
    }
}

/// OpenFOAM vector literal.
pub(crate) fn vec3(v: [f64; 3]) -> String {
    let mut s = String::from("(");
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{}", fmt_num(*x));
    }
    s.push(')');
    s
}

/// Short number formatting for dictionaries: 6 decimals from 1e-3 up, else
/// 7 significant digits. (The shipped assets' inputs hashes depend on it.)
pub(crate) fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if x.abs() >= 1e-3 && x.abs() < 1e7 {
        let s = format!("{x:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{x:.6e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roles_follow_the_direction_the_wind_blows_towards() {
        let r = roles(&Condition { direction_deg: 0, speed_ms: 4 });
        assert_eq!(
            r,
            vec![("xmin", Role::Inlet), ("xmax", Role::Outlet), ("ymin", Role::Slip), ("ymax", Role::Slip)]
        );
        let r = roles(&Condition { direction_deg: 270, speed_ms: 4 });
        assert_eq!(
            r,
            vec![("xmin", Role::Slip), ("xmax", Role::Slip), ("ymin", Role::Outlet), ("ymax", Role::Inlet)]
        );
    }

    #[test]
    fn inflow_turbulence_matches_the_paper_formulas() {
        let (k, e) = inflow_turbulence(8.0, 10.0);
        assert!((k - 0.24).abs() < 1e-12);
        assert!((e - 0.09f64.powf(0.75) * 0.24f64.powf(1.5) / 10.0).abs() < 1e-15);
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!(fmt_num(4.0), "4");
        assert_eq!(fmt_num(0.24), "0.24");
        assert_eq!(fmt_num(1.5e-5), "1.500000e-5");
        assert_eq!(vec3([1.0, -2.5, 0.0]), "(1 -2.5 0)");
    }
}
