//! Errors of the OpenFOAM layer (case writing, running, reading). Parse
//! errors name the file, the line and what was expected vs found.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum FoamError {
    #[error("{path}: {cause}")]
    Io { path: PathBuf, cause: std::io::Error },
    #[error("{path}:{line}: expected {expected}, found {found}")]
    Parse { path: PathBuf, line: usize, expected: String, found: String },
    #[error("{path}: {msg}")]
    Geometry { path: PathBuf, msg: String },
    #[error("unknown wind condition `{0}`: expected a name like D090-S08 or the paper's D90-8")]
    Condition(String),
    #[error("{cmd} failed in {dir} (exit {code:?}); see {log}")]
    Command { cmd: String, dir: PathBuf, code: Option<i32>, log: PathBuf },
    #[error("{path}: {msg}")]
    Case { path: PathBuf, msg: String },
    #[error("{0}")]
    Wind(#[from] crate::wind::WindError),
    /// SIGINT/SIGTERM (signal number) asked the run to stop; the child solvers were ended.
    #[error("interrupted by signal {signal} during {during}")]
    Interrupted { signal: i32, during: String },
}

impl FoamError {
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> FoamError {
        let path = path.into();
        move |cause| FoamError::Io { path, cause }
    }
}
