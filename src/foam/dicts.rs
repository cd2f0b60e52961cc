//! The OpenFOAM dictionary texts. Kept as plain templates so a CFD engineer
//! reading this file sees exactly what lands in the case.

use super::condition::Condition;
use super::spec::{
    fmt_num, inflow_turbulence, roles, vec3, CaseSet, Domain, Inflow, Role, C_MU, KAPPA, NU,
    TURBULENCE_INTENSITY,
};

pub(crate) fn header(class: &str, location: &str, object: &str) -> String {
    format!(
        "/*--------------------------------*- C++ -*----------------------------------*\\\n\
         | Written by teevtol {ver} (edit freely; `teevtol cases` rewrites it)        |\n\
         \\*---------------------------------------------------------------------------*/\n\
         FoamFile\n{{\n    version     2.0;\n    format      ascii;\n    class       {class};\n    \
         location    \"{location}\";\n    object      {object};\n}}\n\n",
        ver = env!("CARGO_PKG_VERSION")
    )
}

pub fn block_mesh_dict(d: &Domain) -> String {
    box_block_mesh(d.min, d.max, d.n_cells, "1", [("ymin", "patch"), ("ymax", "patch")])
}

/// One hex block from `lo` to `hi` with `cells`, graded vertically by
/// `grading_z`; patches ground (wall), top, xmin, xmax and the two y sides
/// named and typed by `y_sides` (patches of the city domain, `empty` for the
/// 2-D homogeneity case).
pub(crate) fn box_block_mesh(
    lo: [f64; 3],
    hi: [f64; 3],
    cells: [usize; 3],
    grading_z: &str,
    y_sides: [(&str, &str); 2],
) -> String {
    let [x0, y0, z0] = lo;
    let [x1, y1, z1] = hi;
    let mut s = header("dictionary", "system", "blockMeshDict");
    s += "scale 1;\n\nvertices\n(\n";
    for (x, y, z) in [
        (x0, y0, z0),
        (x1, y0, z0),
        (x1, y1, z0),
        (x0, y1, z0),
        (x0, y0, z1),
        (x1, y0, z1),
        (x1, y1, z1),
        (x0, y1, z1),
    ] {
        s += &format!("    {}\n", vec3([x, y, z]));
    }
    let [nx, ny, nz] = cells;
    let [(lo_name, lo_type), (hi_name, hi_type)] = y_sides;
    s += &format!(
        ");\n\nblocks\n(\n    hex (0 1 2 3 4 5 6 7) ({nx} {ny} {nz}) simpleGrading (1 1 {grading_z})\n);\n\nedges ();\n\n\
         boundary\n(\n\
         \x20   ground {{ type wall;  faces ((0 3 2 1)); }}\n\
         \x20   top    {{ type patch; faces ((4 5 6 7)); }}\n\
         \x20   xmin   {{ type patch; faces ((0 4 7 3)); }}\n\
         \x20   xmax   {{ type patch; faces ((1 2 6 5)); }}\n\
         \x20   {lo_name:<6} {{ type {lo_type}; faces ((0 1 5 4)); }}\n\
         \x20   {hi_name:<6} {{ type {hi_type}; faces ((3 7 6 2)); }}\n\
         );\n\nmergePatchPairs ();\n"
    );
    s
}

pub fn surface_feature_extract_dict() -> String {
    header("dictionary", "system", "surfaceFeatureExtractDict")
        + "buildings.stl\n{\n    extractionMethod    extractFromSurface;\n    \
           extractFromSurfaceCoeffs\n    {\n        includedAngle   150;\n    }\n    \
           subsetFeatures\n    {\n        nonManifoldEdges yes;\n        openEdges yes;\n    }\n    \
           writeObj            no;\n}\n"
}

pub fn snappy_hex_mesh_dict(cs: &CaseSet) -> String {
    let d = &cs.domain;
    let p = &cs.params;
    let (bmin, bmax) = d.city_box;
    let l = p.surface_level;
    let r = p.region_level;
    let mut s = header("dictionary", "system", "snappyHexMeshDict");
    s += &format!(
        "castellatedMesh true;\nsnap            true;\naddLayers       false;\n\n\
geometry\n{{\n    buildings.stl {{ type triSurfaceMesh; name buildings; }}\n    \
cityBox {{ type searchableBox; min {bmin}; max {bmax}; }}\n}}\n\n\
castellatedMeshControls\n{{\n    maxLocalCells 4000000;\n    maxGlobalCells 40000000;\n    \
minRefinementCells 10;\n    maxLoadUnbalance 0.10;\n    nCellsBetweenLevels 2;\n    \
features ( {{ file \"buildings.eMesh\"; level {l}; }} );\n    \
refinementSurfaces\n    {{\n        buildings {{ level ({l} {l}); patchInfo {{ type wall; }} }}\n    }}\n    \
resolveFeatureAngle 30;\n    \
refinementRegions\n    {{\n        cityBox {{ mode inside; levels ((1e15 {r})); }}\n    }}\n    \
// Found automatically: above every building, inside the lateral margin.\n    \
locationInMesh {lim};\n    allowFreeStandingZoneFaces true;\n}}\n\n\
snapControls\n{{\n    nSmoothPatch 3;\n    tolerance 2.0;\n    nSolveIter 30;\n    nRelaxIter 5;\n    \
nFeatureSnapIter 10;\n    implicitFeatureSnap false;\n    explicitFeatureSnap true;\n    multiRegionFeatureSnap false;\n}}\n\n\
addLayersControls\n{{\n    relativeSizes true;\n    layers {{ }}\n    expansionRatio 1.0;\n    finalLayerThickness 0.3;\n    \
minThickness 0.1;\n    nGrow 0;\n    featureAngle 60;\n    nRelaxIter 3;\n    nSmoothSurfaceNormals 1;\n    \
nSmoothNormals 3;\n    nSmoothThickness 10;\n    maxFaceThicknessRatio 0.5;\n    maxThicknessToMedialRatio 0.3;\n    \
minMedialAxisAngle 90;\n    nBufferCellsNoExtrude 0;\n    nLayerIter 50;\n}}\n\n\
meshQualityControls\n{{\n    maxNonOrtho 65;\n    maxBoundarySkewness 20;\n    maxInternalSkewness 4;\n    \
maxConcave 80;\n    minVol 1e-13;\n    minTetQuality 1e-15;\n    minArea -1;\n    minTwist 0.02;\n    \
minDeterminant 0.001;\n    minFaceWeight 0.05;\n    minVolRatio 0.01;\n    minTriangleTwist -1;\n    \
nSmoothScale 4;\n    errorReduction 0.75;\n    relaxed {{ maxNonOrtho 75; }}\n}}\n\n\
mergeTolerance 1e-6;\n",
        bmin = vec3(bmin),
        bmax = vec3(bmax),
        lim = vec3(d.location_in_mesh),
    );
    s
}

pub fn control_dict(cs: &CaseSet, application: &str) -> String {
    let p = &cs.params;
    let mut probes = String::new();
    for q in &cs.domain.probes {
        probes += &format!("            {}\n", vec3(*q));
    }
    let fmt = if p.write_binary { "binary" } else { "ascii" };
    let mut s = header("dictionary", "system", "controlDict");
    if matches!(cs.inflow, Inflow::Abl { .. }) {
        s += "// atmBoundaryLayerInlet* and nutkAtmRoughWallFunction live here.\nlibs            (\"libatmosphericModels.so\");\n\n";
    }
    s += &format!(
        "application     {application};\nstartFrom       latestTime;\nstartTime       0;\nstopAt          endTime;\n\
// Iteration cap of the `{preset}` preset: reaching it unconverged means no asset.\n\
endTime         {cap};\ndeltaT          1;\nwriteControl    timeStep;\nwriteInterval   {cap};\npurgeWrite      0;\n\
writeFormat     {fmt};\nwritePrecision  8;\nwriteCompression off;\ntimeFormat      general;\ntimePrecision   6;\n\
// The runner stops a converged run by rewriting stopAt to writeNow.\nrunTimeModifiable true;\n\n\
functions\n{{\n    \
solverInfo\n    {{\n        type            solverInfo;\n        libs            (\"libutilityFunctionObjects.so\");\n        \
fields          (U p k epsilon);\n        writeResidualFields no;\n    }}\n    \
topK\n    {{\n        // Paper's criterion: area-averaged k on the top patch.\n        \
type            surfaceFieldValue;\n        libs            (\"libfieldFunctionObjects.so\");\n        \
writeControl    timeStep;\n        writeInterval   1;\n        log             true;\n        writeFields     false;\n        \
regionType      patch;\n        name            top;\n        operation       areaAverage;\n        fields          (k);\n    }}\n    \
probes\n    {{\n        // Second signal of the convergence gate: U inside the city.\n        \
type            probes;\n        libs            (\"libsampling.so\");\n        writeControl    timeStep;\n        \
writeInterval   1;\n        fields          (U);\n        probeLocations\n        (\n{probes}        );\n    }}\n}}\n",
        preset = cs.preset.name(),
        cap = p.max_iterations,
    );
    s
}

/// A controlDict without the city's gate (verification cases): `iterations`
/// SIMPLE steps or the residual criterion, ASCII output at the end.
pub fn control_dict_plain(iterations: usize, abl_libs: bool) -> String {
    let mut s = header("dictionary", "system", "controlDict");
    if abl_libs {
        s += "libs            (\"libatmosphericModels.so\");\n\n";
    }
    s += &format!(
        "application     simpleFoam;\nstartFrom       latestTime;\nstartTime       0;\nstopAt          endTime;\n\
endTime         {iterations};\ndeltaT          1;\nwriteControl    timeStep;\nwriteInterval   {iterations};\npurgeWrite      0;\n\
writeFormat     ascii;\nwritePrecision  8;\nwriteCompression off;\ntimeFormat      general;\ntimePrecision   6;\n\
runTimeModifiable false;\n"
    );
    s
}

pub fn fv_schemes() -> String {
    header("dictionary", "system", "fvSchemes")
        + "ddtSchemes\n{\n    default         steadyState;\n}\n\n\
gradSchemes\n{\n    default         Gauss linear;\n    // Limited gradient for the upwind reconstruction: keeps snapped cells bounded.\n    \
grad(U)         cellLimited Gauss linear 1;\n}\n\n\
divSchemes\n{\n    default         none;\n    // Second-order upwind for advection (paper), the same for k and epsilon.\n    \
div(phi,U)      bounded Gauss linearUpwind grad(U);\n    div(phi,k)      bounded Gauss linearUpwind grad(U);\n    \
div(phi,epsilon) bounded Gauss linearUpwind grad(U);\n    div((nuEff*dev2(T(grad(U))))) Gauss linear;\n}\n\n\
laplacianSchemes\n{\n    default         Gauss linear corrected;\n}\n\n\
interpolationSchemes\n{\n    default         linear;\n}\n\n\
snGradSchemes\n{\n    default         corrected;\n}\n\n\
wallDist\n{\n    method          meshWave;\n}\n"
}

pub fn fv_solution() -> String {
    fv_solution_relaxed(U_RELAXATION)
}

/// U's relaxation factor for the paper's uniform inflow.
pub const U_RELAXATION: f64 = 0.9;

/// U's relaxation factor under the ABL inflow: at 0.9 the city case's Uz
/// residual locked into a 2-cycle (0.058 / 0.063) for hundreds of iterations;
/// a continuation at 0.7 settled it (2.4e-2) and brought the probes inside
/// the gate (openfoam_cases/README.md).
pub const U_RELAXATION_ABL: f64 = 0.7;

/// fvSolution with U relaxed by `u_relax` (k and ε stay at 0.5). At
/// [`U_RELAXATION`] the text is byte for byte what the shipped assets were
/// solved from (their `inputs_sha256` covers it).
pub fn fv_solution_relaxed(u_relax: f64) -> String {
    let abl_note = if u_relax == U_RELAXATION {
        ""
    } else {
        "// U relaxed harder here: the ABL inflow's city case locked Uz into a 2-cycle at 0.9.\n"
    };
    header("dictionary", "system", "fvSolution")
        + "solvers\n{\n    p\n    {\n        solver          GAMG;\n        smoother        GaussSeidel;\n        \
tolerance       1e-7;\n        relTol          0.1;\n    }\n    \"(U|k|epsilon)\"\n    {\n        \
solver          smoothSolver;\n        smoother        symGaussSeidel;\n        tolerance       1e-8;\n        \
relTol          0.1;\n    }\n}\n\n\
SIMPLE\n{\n    nNonOrthogonalCorrectors 0;\n    consistent      yes;\n    \
// Criterion 1 of the gate: every scaled initial residual below 1e-5.\n    \
residualControl\n    {\n        p               1e-5;\n        U               1e-5;\n        \"(k|epsilon)\"   1e-5;\n    }\n}\n\n\
// SIMPLEC (consistent) tolerates light relaxation of U: 0.9 reached residuals\n// < 1e-5 in 183 iterations on the tiny case where 0.7 had not after 500. k and\n// epsilon at 0.9 ran away on the Helsinki mesh (D090-S04, iteration ~40); 0.5 holds.\n"
        + abl_note
        + "relaxationFactors\n{\n    equations\n    {\n        U               "
        + &fmt_num(u_relax)
        + ";\n        \"(k|epsilon)\"   0.5;\n    }\n}\n"
}

pub fn decompose_par_dict(n: usize) -> String {
    // scotch/metis are stubs in Debian's v1912: hierarchical is what works.
    header("dictionary", "system", "decomposeParDict")
        + &format!(
            "numberOfSubdomains {n};\n\nmethod          hierarchical;\n\nhierarchicalCoeffs\n{{\n    \
n               ({n} 1 1);\n    delta           0.001;\n    order           xyz;\n}}\n"
        )
}

pub fn transport_properties() -> String {
    header("dictionary", "constant", "transportProperties")
        + &format!("transportModel  Newtonian;\n\nnu              {};\n", fmt_num(NU))
}

pub fn turbulence_properties(inflow: &Inflow) -> String {
    let coeffs = match inflow {
        Inflow::Uniform => String::new(),
        // Richards & Hoxey (1993): the log-law profile solves the k-epsilon
        // equations only with sigma_eps = kappa^2 / ((C2 - C1) sqrt(Cmu)).
        Inflow::Abl { .. } => format!(
            "    kEpsilonCoeffs\n    {{\n        Cmu             {C_MU};\n        C1              1.44;\n        \
             C2              1.92;\n        sigmak          1.0;\n        sigmaEps        {};\n    }}\n",
            fmt_num(abl_sigma_eps())
        ),
    };
    header("dictionary", "constant", "turbulenceProperties")
        + &format!(
            "simulationType  RAS;\n\nRAS\n{{\n    RASModel        kEpsilon;\n    turbulence      on;\n    printCoeffs     on;\n{coeffs}}}\n"
        )
}

/// sigma_eps consistent with the ABL log law (Richards & Hoxey 1993).
pub fn abl_sigma_eps() -> f64 {
    KAPPA * KAPPA / ((1.92 - 1.44) * C_MU.sqrt())
}

/// The `atmBoundaryLayer` keywords shared by the U, k and epsilon entries.
pub fn abl_keywords(flow_dir: [f64; 2], speed_ms: f64, zref_m: f64, z0_m: f64) -> String {
    format!(
        "flowDir {}; zDir (0 0 1); Uref {}; Zref {}; z0 uniform {}; zGround uniform 0; kappa {KAPPA}; Cmu {C_MU};",
        vec3([flow_dir[0], flow_dir[1], 0.0]),
        fmt_num(speed_ms),
        fmt_num(zref_m),
        fmt_num(z0_m)
    )
}

/// Patch entries (U, k, epsilon) that impose the ABL profile on a patch
/// (inlet and, for horizontal homogeneity, the top).
pub fn abl_entries(abl: &str, u: [f64; 3], k0: f64, e0: f64) -> [String; 3] {
    [
        format!("type atmBoundaryLayerInletVelocity; {abl} value uniform {};", vec3(u)),
        format!("type atmBoundaryLayerInletK; {abl} value uniform {};", fmt_num(k0)),
        format!("type atmBoundaryLayerInletEpsilon; {abl} value uniform {};", fmt_num(e0)),
    ]
}

/// The ground's nut entry: the rough-wall function with the profile's z0.
pub fn rough_ground_nut(z0_m: f64) -> String {
    format!("type nutkAtmRoughWallFunction; z0 uniform {}; value uniform 0;", fmt_num(z0_m))
}

/// File, class, name and dimensions of one solved field's `0/` file: the
/// one place they are spelled (city cases, ABL cases, homogeneity case).
pub struct FieldKind {
    pub path: &'static str,
    pub class: &'static str,
    pub name: &'static str,
    pub dims: &'static str,
}

pub const U_FIELD: FieldKind =
    FieldKind { path: "0/U", class: "volVectorField", name: "U", dims: "[0 1 -1 0 0 0 0]" };
pub const P_FIELD: FieldKind =
    FieldKind { path: "0/p", class: "volScalarField", name: "p", dims: "[0 2 -2 0 0 0 0]" };
pub const K_FIELD: FieldKind =
    FieldKind { path: "0/k", class: "volScalarField", name: "k", dims: "[0 2 -2 0 0 0 0]" };
pub const EPSILON_FIELD: FieldKind =
    FieldKind { path: "0/epsilon", class: "volScalarField", name: "epsilon", dims: "[0 2 -3 0 0 0 0]" };
pub const NUT_FIELD: FieldKind =
    FieldKind { path: "0/nut", class: "volScalarField", name: "nut", dims: "[0 2 -1 0 0 0 0]" };

impl FieldKind {
    /// The file's text up to and including `internalField`, then
    /// `boundaryField` with `patches` (already formatted entries).
    pub fn file(&self, internal: &str, patches: &str) -> String {
        header(self.class, "0", self.name)
            + &format!(
                "dimensions      {};\n\ninternalField   {internal};\n\nboundaryField\n{{\n{patches}}}\n",
                self.dims
            )
    }
}

/// `0/U p k epsilon nut` for one condition.
pub fn zero_fields(cs: &CaseSet, c: &Condition) -> Vec<(&'static str, String)> {
    let u = c.velocity();
    let (k0, e0) = inflow_turbulence(c.speed_ms as f64, cs.domain.length_scale_m);
    let roles = roles(c);
    let lateral = |inlet: &str, outlet: &str, slip: &str| {
        let mut s = String::new();
        for (name, r) in &roles {
            let body = match r {
                Role::Inlet => inlet,
                Role::Outlet => outlet,
                Role::Slip => slip,
            };
            let role = match r {
                Role::Inlet => "inlet",
                Role::Outlet => "outlet",
                Role::Slip => "side",
            };
            s += &format!("    {name:<11} {{ {body} }} // {role}\n");
        }
        s
    };
    let field = |kind: &FieldKind, internal: &str, lat: String, top: &str, wall: &str| {
        kind.file(
            internal,
            &format!(
                "{lat}    top         {{ {top} }}\n    ground      {{ {wall} }}\n    \"buildings.*\" {{ {wall} }}\n"
            ),
        )
    };
    if let Inflow::Abl { z0_m, zref_m } = cs.inflow {
        return abl_zero_fields(c, z0_m, zref_m, &lateral, &field);
    }
    let uv = vec3(u);
    let note = format!(
        "// Inflow: |U| = {} m/s towards {} deg from +x; I = {} %, l = {} m (0.07 x domain height),\n\
         // k = 1.5 (I U)^2 = {}, epsilon = Cmu^0.75 k^1.5 / l = {} (Cmu = {}).\n",
        c.speed_ms,
        c.direction_deg,
        TURBULENCE_INTENSITY * 100.0,
        fmt_num(cs.domain.length_scale_m),
        fmt_num(k0),
        fmt_num(e0),
        C_MU
    );
    let with_note = |s: String| {
        let i = s.find("dimensions").unwrap_or(0);
        format!("{}{}{}", &s[..i], note, &s[i..])
    };
    let ks = fmt_num(k0);
    let es = fmt_num(e0);
    vec![
        (
            U_FIELD.path,
            with_note(field(
                &U_FIELD,
                &format!("uniform {uv}"),
                lateral(&format!("type fixedValue; value uniform {uv};"), "type zeroGradient;", "type slip;"),
                "type slip;",
                "type noSlip;",
            )),
        ),
        (
            P_FIELD.path,
            field(
                &P_FIELD,
                "uniform 0",
                lateral("type zeroGradient;", "type fixedValue; value uniform 0;", "type slip;"),
                "type slip;",
                "type zeroGradient;",
            ),
        ),
        (
            K_FIELD.path,
            with_note(field(
                &K_FIELD,
                &format!("uniform {ks}"),
                lateral(&format!("type fixedValue; value uniform {ks};"), "type zeroGradient;", "type slip;"),
                "type slip;",
                &format!("type kqRWallFunction; value uniform {ks};"),
            )),
        ),
        (
            EPSILON_FIELD.path,
            with_note(field(
                &EPSILON_FIELD,
                &format!("uniform {es}"),
                lateral(&format!("type fixedValue; value uniform {es};"), "type zeroGradient;", "type slip;"),
                "type slip;",
                &format!("type epsilonWallFunction; value uniform {es};"),
            )),
        ),
        (
            NUT_FIELD.path,
            field(
                &NUT_FIELD,
                "uniform 0",
                lateral(
                    "type calculated; value uniform 0;",
                    "type calculated; value uniform 0;",
                    "type calculated; value uniform 0;",
                ),
                "type calculated; value uniform 0;",
                "type nutkWallFunction; value uniform 0;",
            ),
        ),
    ]
}

/// Renders one `0/` file: its kind, internal field, lateral entries, top
/// entry, wall entry.
type FieldFn<'a> = dyn Fn(&FieldKind, &str, String, &str, &str) -> String + 'a;

/// `0/` for the ABL inflow: the profile on the inlets and the top, the
/// rough-wall function with the same z0 on the ground; buildings keep the
/// smooth wall functions.
fn abl_zero_fields(
    c: &Condition,
    z0_m: f64,
    zref_m: f64,
    lateral: &dyn Fn(&str, &str, &str) -> String,
    field: &FieldFn<'_>,
) -> Vec<(&'static str, String)> {
    let u = c.velocity();
    let p = super::abl::AblProfile::new(c.speed_ms as f64, zref_m, z0_m);
    let (k0, e0) = (p.k(), p.epsilon(zref_m));
    let abl = abl_keywords(c.unit(), c.speed_ms as f64, zref_m, z0_m);
    let [ue, ke, ee] = abl_entries(&abl, u, k0, e0);
    let uv = vec3(u);
    let note = format!(
        "// Inflow: {}\n// towards {} deg from +x: {} m/s at z = {} m, u* = {} m/s, k = u*^2/sqrt(Cmu) = {}.\n",
        Inflow::Abl { z0_m, zref_m }.describe(),
        c.direction_deg,
        c.speed_ms,
        fmt_num(zref_m),
        fmt_num(p.u_star()),
        fmt_num(k0)
    );
    let with_note = |s: String| {
        let i = s.find("dimensions").unwrap_or(0);
        format!("{}{}{}", &s[..i], note, &s[i..])
    };
    let wall = |smooth: &str, rough: &str| (smooth.to_string(), rough.to_string());
    let fields = [
        (
            &U_FIELD,
            format!("uniform {uv}"),
            ue.clone(),
            "type zeroGradient;",
            "type slip;",
            ue,
            wall("type noSlip;", "type noSlip;"),
        ),
        (
            &P_FIELD,
            "uniform 0".into(),
            "type zeroGradient;".into(),
            "type fixedValue; value uniform 0;",
            "type slip;",
            "type zeroGradient;".into(),
            wall("type zeroGradient;", "type zeroGradient;"),
        ),
        (
            &K_FIELD,
            format!("uniform {}", fmt_num(k0)),
            ke.clone(),
            "type zeroGradient;",
            "type slip;",
            ke,
            wall(
                &format!("type kqRWallFunction; value uniform {};", fmt_num(k0)),
                &format!("type kqRWallFunction; value uniform {};", fmt_num(k0)),
            ),
        ),
        (
            &EPSILON_FIELD,
            format!("uniform {}", fmt_num(e0)),
            ee.clone(),
            "type zeroGradient;",
            "type slip;",
            ee,
            wall(
                &format!(
                    "type epsilonWallFunction; kappa {KAPPA}; Cmu {C_MU}; value uniform {};",
                    fmt_num(e0)
                ),
                &format!(
                    "type epsilonWallFunction; kappa {KAPPA}; Cmu {C_MU}; value uniform {};",
                    fmt_num(e0)
                ),
            ),
        ),
        (
            &NUT_FIELD,
            "uniform 0".into(),
            "type calculated; value uniform 0;".into(),
            "type calculated; value uniform 0;",
            "type calculated; value uniform 0;",
            "type calculated; value uniform 0;".into(),
            wall("type nutkWallFunction; value uniform 0;", &rough_ground_nut(z0_m)),
        ),
    ];
    fields
        .into_iter()
        .map(|(kind, internal, inlet, outlet, side, top, (buildings, ground))| {
            let text = field(kind, &internal, lateral(&inlet, outlet, side), &top, &buildings);
            // The ground differs from the buildings only in the rough nut.
            let text = text.replacen(
                &format!("ground      {{ {buildings} }}"),
                &format!("ground      {{ {ground} }}"),
                1,
            );
            (kind.path, if kind.name == "p" || kind.name == "nut" { text } else { with_note(text) })
        })
        .collect()
}

pub fn allrun(cs: &CaseSet, c: &Condition) -> String {
    let n = cs.n_procs;
    format!(
        "#!/bin/sh\n\
# {name}: mesh (if needed) and solve this case by hand on Debian's OpenFOAM v1912.\n\
# `teevtol winds` does the same for all conditions, meshing once and resuming.\n\
# Usage: ./Allrun            serial\n\
#        NP=2 ./Allrun       MPI, hierarchical decomposition\n\
cd \"${{0%/*}}\" || exit 1\n\
set -e\n\
# Debian's OpenFOAM finds none of its etc/ files without this.\n\
export WM_PROJECT_DIR=\"${{WM_PROJECT_DIR:-/usr/share/openfoam}}\"\n\
NP=\"${{NP:-{n}}}\"\n\
if [ ! -s constant/polyMesh/faces ]; then\n\
    if [ -s ../{mesh}/constant/polyMesh/faces ]; then\n\
        cp -r ../{mesh}/constant/polyMesh constant/\n\
    else\n\
        blockMesh > log.blockMesh 2>&1\n\
        surfaceFeatureExtract > log.surfaceFeatureExtract 2>&1\n\
        snappyHexMesh -overwrite > log.snappyHexMesh 2>&1\n\
    fi\n\
fi\n\
if [ \"$NP\" -gt 1 ]; then\n\
    sed -i \"s/^numberOfSubdomains .*/numberOfSubdomains $NP;/; s/^\\( *n  *\\)(.*);/\\1($NP 1 1);/\" system/decomposeParDict\n\
    decomposePar -force > log.decomposePar 2>&1\n\
    mpirun --allow-run-as-root -np \"$NP\" simpleFoam -parallel > log.simpleFoam 2>&1\n\
    reconstructPar -latestTime > log.reconstructPar 2>&1\n\
else\n\
    simpleFoam > log.simpleFoam 2>&1\n\
fi\n",
        name = c.name(),
        mesh = super::spec::MESH_CASE,
    )
}

pub fn case_readme(cs: &CaseSet, c: &Condition) -> String {
    let d = &cs.domain;
    let (k0, e0) = inflow_turbulence(c.speed_ms as f64, d.length_scale_m);
    let mut s = format!(
        "Case {name} (preset {preset}), written by teevtol {ver}.\n\n\
Wind: {sp} m/s blowing towards {dir} deg from +x.\n\
Domain: x {x0}..{x1}, y {y0}..{y1}, z 0..{z1} m; background cells {nx} x {ny} x {nz}\n\
(lateral margin {mh} x H_max = {m} m on every side, H_max = {h} m).\n\
Inflow turbulence: I = 5 %, l = {l} m, k = {k}, epsilon = {e}.\n\
Patch roles:\n",
        name = c.name(),
        preset = cs.preset.name(),
        ver = env!("CARGO_PKG_VERSION"),
        sp = c.speed_ms,
        dir = c.direction_deg,
        x0 = fmt_num(d.min[0]),
        x1 = fmt_num(d.max[0]),
        y0 = fmt_num(d.min[1]),
        y1 = fmt_num(d.max[1]),
        z1 = fmt_num(d.max[2]),
        nx = d.n_cells[0],
        ny = d.n_cells[1],
        nz = d.n_cells[2],
        mh = cs.params.margin_h,
        m = fmt_num(cs.params.margin_h * d.h_max),
        h = fmt_num(d.h_max),
        l = fmt_num(d.length_scale_m),
        k = fmt_num(k0),
        e = fmt_num(e0),
    );
    s = s.replace("Patch roles:\n", &format!("Inflow: {}\nPatch roles:\n", cs.inflow.describe()));
    for (p, r) in roles(c) {
        s += &format!("  {p}: {r:?}\n");
    }
    s += "  top: Slip; ground, buildings: no-slip walls with k-epsilon wall functions\n";
    let b = cs.blockage(c);
    let m = cs.margins();
    s += &format!(
        "Blockage ratio: {:.2} % (city frontal area {:.0} m2 seen along the wind / domain cross-section \
         {:.0} m2; guidelines: <= 3 %).\n\
         Margins from the city's bounding box, in H_max: {} (guidelines: ~5 upstream and lateral, \
         15 downstream, 5-6 top).\n",
        100.0 * b.ratio,
        b.frontal_m2,
        b.cross_section_m2,
        m.describe()
    );
    s
}
