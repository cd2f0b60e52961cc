//! The neutral atmospheric boundary layer of the ABL inflow option and its
//! verification case: the empty-domain horizontal-homogeneity test (Richards
//! & Hoxey 1993; Blocken et al. 2007): the inlet profile must arrive
//! unchanged at the far end of an empty, rough domain.

use std::path::Path;

use super::dicts::{
    abl_entries, abl_keywords, box_block_mesh, control_dict_plain, fv_schemes, fv_solution, rough_ground_nut,
    transport_properties, turbulence_properties, FieldKind, EPSILON_FIELD, K_FIELD, NUT_FIELD, P_FIELD,
    U_FIELD,
};
use super::error::FoamError;
use super::spec::{fmt_num, vec3, Inflow, C_MU, KAPPA};

/// Log-law profile: U = u*/κ ln((z + z0)/z0), k = u*²/√Cμ, ε = u*³/(κ (z + z0)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AblProfile {
    pub speed_ms: f64,
    pub zref_m: f64,
    pub z0_m: f64,
}

impl AblProfile {
    /// The profile with `speed_ms` at height `zref_m` over roughness `z0_m`.
    pub fn new(speed_ms: f64, zref_m: f64, z0_m: f64) -> AblProfile {
        AblProfile { speed_ms, zref_m, z0_m }
    }

    pub fn u_star(&self) -> f64 {
        KAPPA * self.speed_ms / ((self.zref_m + self.z0_m) / self.z0_m).ln()
    }

    pub fn u(&self, z: f64) -> f64 {
        self.u_star() / KAPPA * ((z + self.z0_m) / self.z0_m).ln()
    }

    pub fn k(&self) -> f64 {
        self.u_star().powi(2) / C_MU.sqrt()
    }

    pub fn epsilon(&self, z: f64) -> f64 {
        self.u_star().powi(3) / (KAPPA * (z + self.z0_m))
    }
}

/// Size of the empty verification domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmptyDomain {
    pub length_m: f64,
    pub height_m: f64,
    /// Cells along the wind and vertically (one cell across: a 2-D case).
    pub nx: usize,
    pub nz: usize,
    /// Top cell height over ground cell height (geometric grading).
    pub grading: f64,
    pub iterations: usize,
}

impl EmptyDomain {
    /// Height of the first cell (m) of the graded column.
    pub fn first_cell_m(&self) -> f64 {
        let r = self.grading.powf(1.0 / (self.nz as f64 - 1.0));
        self.height_m * (r - 1.0) / (r.powi(self.nz as i32) - 1.0)
    }
}

/// Writes the empty-domain case: inlet `xmin` and the top carry the profile,
/// `xmax` is the outlet, the ground is the rough wall with the same z0,
/// `front`/`back` are empty (2-D). Same schemes, solver settings and wall
/// functions as the city cases with `--inflow abl`.
pub fn write_homogeneity_case(dir: &Path, p: &AblProfile, d: &EmptyDomain) -> Result<(), FoamError> {
    let inflow = Inflow::Abl { z0_m: p.z0_m, zref_m: p.zref_m };
    let abl = abl_keywords([1.0, 0.0], p.speed_ms, p.zref_m, p.z0_m);
    let u = [p.speed_ms, 0.0, 0.0];
    let (k0, e0) = (p.k(), p.epsilon(p.zref_m));
    let [ue, ke, ee] = abl_entries(&abl, u, k0, e0);
    let w = 10.0;
    let bm = box_block_mesh(
        [0.0, 0.0, 0.0],
        [d.length_m, w, d.height_m],
        [d.nx, 1, d.nz],
        &fmt_num(d.grading),
        [("front", "empty"), ("back", "empty")],
    );
    let field = |kind: &FieldKind, internal: String, inlet: &str, outlet: &str, top: &str, ground: &str| {
        kind.file(
            &internal,
            &format!(
                "    xmin        {{ {inlet} }}\n    xmax        {{ {outlet} }}\n    top         {{ {top} }}\n    \
ground      {{ {ground} }}\n    front       {{ type empty; }}\n    back        {{ type empty; }}\n"
            ),
        )
    };
    let files = [
        ("system/blockMeshDict", bm),
        ("system/controlDict", control_dict_plain(d.iterations, true)),
        ("system/fvSchemes", fv_schemes()),
        ("system/fvSolution", fv_solution()),
        ("constant/transportProperties", transport_properties()),
        ("constant/turbulenceProperties", turbulence_properties(&inflow)),
        (
            U_FIELD.path,
            field(&U_FIELD, format!("uniform {}", vec3(u)), &ue, "type zeroGradient;", &ue, "type noSlip;"),
        ),
        (
            P_FIELD.path,
            field(
                &P_FIELD,
                "uniform 0".into(),
                "type zeroGradient;",
                "type fixedValue; value uniform 0;",
                "type zeroGradient;",
                "type zeroGradient;",
            ),
        ),
        (
            K_FIELD.path,
            field(
                &K_FIELD,
                format!("uniform {}", fmt_num(k0)),
                &ke,
                "type zeroGradient;",
                &ke,
                &format!("type kqRWallFunction; value uniform {};", fmt_num(k0)),
            ),
        ),
        (
            EPSILON_FIELD.path,
            field(
                &EPSILON_FIELD,
                format!("uniform {}", fmt_num(e0)),
                &ee,
                "type zeroGradient;",
                &ee,
                &format!(
                    "type epsilonWallFunction; kappa {KAPPA}; Cmu {C_MU}; value uniform {};",
                    fmt_num(e0)
                ),
            ),
        ),
        (
            NUT_FIELD.path,
            field(
                &NUT_FIELD,
                "uniform 0".into(),
                "type calculated; value uniform 0;",
                "type calculated; value uniform 0;",
                "type calculated; value uniform 0;",
                &rough_ground_nut(p.z0_m),
            ),
        ),
    ];
    for (rel, text) in files {
        let path = dir.join(rel);
        crate::util::write_atomic(&path, text.as_bytes()).map_err(FoamError::io(&path))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_profile_has_the_reference_speed_and_the_log_law_shape() {
        let p = AblProfile::new(10.0, 10.0, 0.1);
        assert!((p.u(10.0) - 10.0).abs() < 1e-12);
        // Doubling z + z0 adds u*/kappa ln 2.
        let d = p.u(2.0 * 10.1 - 0.1) - p.u(10.0);
        assert!((d - p.u_star() / KAPPA * 2f64.ln()).abs() < 1e-12);
        assert!((p.k() * C_MU.sqrt() - p.u_star().powi(2)).abs() < 1e-12);
    }

    #[test]
    fn the_graded_column_adds_up_to_the_height() {
        let d =
            EmptyDomain { length_m: 1200.0, height_m: 500.0, nx: 60, nz: 40, grading: 20.0, iterations: 1 };
        let r = 20f64.powf(1.0 / 39.0);
        let sum: f64 = (0..40).map(|i| d.first_cell_m() * r.powi(i)).sum();
        assert!((sum - 500.0).abs() < 1e-9, "{sum}");
    }
}
