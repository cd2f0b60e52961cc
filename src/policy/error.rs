//! Errors of the ONNX policy runtime.

use std::path::PathBuf;

/// Everything that can go wrong between finding the ONNX Runtime library and
/// getting actions out of a policy.
#[derive(Debug, thiserror::Error)]
pub enum PolicyError {
    /// No usable `libonnxruntime` was found; the message lists where we looked.
    #[error(
        "ONNX Runtime shared library not found (looked at: {searched}); run `make setup` \
         (installs onnxruntime==1.31.1 into .venv) or `pip install onnxruntime==1.31.1` and set \
         ORT_DYLIB_PATH=<site-packages>/onnxruntime/capi/libonnxruntime.so.1.31.1"
    )]
    RuntimeNotFound { searched: String },
    /// ORT_DYLIB_PATH points at something that is not a file.
    #[error("ORT_DYLIB_PATH={path}: no such file (expected the libonnxruntime.so.* shipped in the onnxruntime 1.31.1 wheel)")]
    RuntimeEnvPathMissing { path: PathBuf },
    /// The library exists but could not be loaded (wrong version, not a shared object…).
    #[error("loading ONNX Runtime from {path}: {message}")]
    RuntimeLoad { path: PathBuf, message: String },
    /// The model file could not be opened or parsed by ONNX Runtime.
    #[error("loading ONNX model {path}: {message}")]
    ModelLoad { path: PathBuf, message: String },
    /// The model does not follow the policy contract of DESIGN.md.
    #[error("{path}: not a teevtol policy: {what}: expected {expected}, found {found}")]
    Contract { path: PathBuf, what: String, expected: String, found: String },
    /// The caller passed observations of the wrong width.
    #[error("observation batch has {found} columns, expected {expected}")]
    ObsWidth { expected: usize, found: usize },
    /// ONNX Runtime failed while running the model.
    #[error("running {path}: {message}")]
    Inference { path: PathBuf, message: String },
    /// The model produced something outside the contract at run time
    /// (shape or action index), which the static check cannot always see.
    #[error("{path}: output `{output}`: expected {expected}, found {found}")]
    BadOutput { path: PathBuf, output: String, expected: String, found: String },
    /// The environment refused the rollout (bad case, buffer sizes).
    #[error("evaluation env: {0}")]
    Flight(Box<crate::flight::FlightError>),
    /// A rollout case is inconsistent with the given policies.
    #[error("rollout: {0}")]
    Case(String),
}

impl From<crate::flight::FlightError> for PolicyError {
    fn from(e: crate::flight::FlightError) -> Self {
        // Boxed: the flight error is large and would bloat every Result here.
        PolicyError::Flight(Box::new(e))
    }
}
