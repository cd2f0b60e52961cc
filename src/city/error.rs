//! Errors of the city stage. Every variant names the file or object and says
//! what was expected and what was found.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum CityError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: cannot read OpenStreetMap PBF: {message}")]
    Pbf { path: PathBuf, message: String },
    #[error("{path}: no usable buildings ({detail})")]
    NoBuildings { path: PathBuf, detail: String },
    #[error("{path}: cannot parse OBJ: {message}")]
    ObjParse { path: PathBuf, message: String },
    #[error("{path}: line {line}: face refers to vertex {index}, but {n_vertices} vertices are defined {scope} (expected an index in 1..={n_vertices}, or -1..=-{n_vertices} counting back)")]
    ObjFaceIndex { path: PathBuf, line: usize, index: i64, n_vertices: usize, scope: &'static str },
    #[error("{path}: OBJ holds no faces (expected at least one closed building solid)")]
    EmptyMesh { path: PathBuf },
    #[error("{path}: object '{object}': vertex {vertex} is not finite ({value})")]
    NonFiniteVertex { path: PathBuf, object: String, vertex: usize, value: String },
    #[error("{path}: object '{object}': face {face} refers to vertex {index}, but the object has {n_vertices} vertices")]
    BadIndex { path: PathBuf, object: String, face: usize, index: usize, n_vertices: usize },
    #[error("{path}: object '{object}': not watertight: edge {a:?}-{b:?} is shared by {count} face(s), expected exactly 2{hint}")]
    NotWatertight {
        path: PathBuf,
        object: String,
        a: [f64; 3],
        b: [f64; 3],
        count: usize,
        hint: &'static str,
    },
    #[error("{path}: object '{object}': winding cannot be made consistent (non-orientable surface near edge {a:?}-{b:?})")]
    NonOrientable { path: PathBuf, object: String, a: [f64; 3], b: [f64; 3] },
    #[error("{path}: object '{object}': encloses no volume (signed volume {volume_m3:.3e} m³)")]
    ZeroVolume { path: PathBuf, object: String, volume_m3: f64 },
    #[error("{path}: implausible extent {extent_m:?} m (expected metres, each axis between {min_m} m and {max_m} m; degrees or millimetres?)")]
    BadExtent { path: PathBuf, extent_m: [f64; 3], min_m: f64, max_m: f64 },
    #[error("{path}: {message}")]
    Json { path: PathBuf, message: String },
    #[error("{path}: schema is '{found}', expected '{expected}'")]
    Schema { path: PathBuf, expected: &'static str, found: String },
    #[error("invalid bbox '{text}': {reason} (expected lon0,lat0,lon1,lat1 in degrees)")]
    BadBbox { text: String, reason: String },
    #[error("OD sampling: {0}")]
    OdSampling(String),
    #[error("grid {shape:?} has {found} mask cells, expected {expected}")]
    MaskSize { shape: [usize; 3], expected: usize, found: usize },
}

impl CityError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        CityError::Io { path: path.into(), source }
    }
}
