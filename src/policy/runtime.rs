//! Finding and loading the ONNX Runtime shared library (`load-dynamic`).
//!
//! The crate is built without network access, so ort cannot download a
//! runtime; we load the `libonnxruntime.so.*` that ships inside PyPI's
//! `onnxruntime` wheel instead. The search order is: `ORT_DYLIB_PATH`, then a
//! `.venv` in the current directory or any parent, then a `.venv` next to (or
//! above) the executable. The first candidate found is loaded once per
//! process.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use super::error::PolicyError;

/// The environment variable that names the library file explicitly.
pub const ORT_DYLIB_ENV: &str = "ORT_DYLIB_PATH";

static ENVIRONMENT: OnceLock<Result<(ort::environment::Environment, PathBuf), String>> = OnceLock::new();

/// Every `site-packages/onnxruntime/capi/libonnxruntime.so*` below a venv.
fn venv_candidates(venv: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let Ok(libs) = std::fs::read_dir(venv.join("lib")) else {
        return found;
    };
    for py in libs.flatten() {
        let capi = py.path().join("site-packages/onnxruntime/capi");
        let Ok(entries) = std::fs::read_dir(&capi) else {
            continue;
        };
        let mut libs: Vec<PathBuf> = entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("libonnxruntime.so"))
            })
            .collect();
        // Prefer the versioned file (the wheel ships only that one), highest version last.
        libs.sort();
        found.extend(libs.into_iter().rev());
    }
    found
}

/// Directories whose `.venv` we try, nearest first.
fn search_roots() -> Vec<PathBuf> {
    let mut roots = Vec::new();
    if let Ok(cwd) = std::env::current_dir() {
        roots.extend(cwd.ancestors().map(Path::to_path_buf));
    }
    if let Ok(exe) = std::env::current_exe() {
        let exe = exe.canonicalize().unwrap_or(exe);
        if let Some(dir) = exe.parent() {
            roots.extend(dir.ancestors().map(Path::to_path_buf));
        }
    }
    roots.dedup();
    roots
}

/// Locates the ONNX Runtime library without loading it.
///
/// # Errors
/// [`PolicyError::RuntimeEnvPathMissing`] if `ORT_DYLIB_PATH` names a missing
/// file, [`PolicyError::RuntimeNotFound`] (listing the places searched) if no
/// venv holds one.
pub fn find_runtime_library() -> Result<PathBuf, PolicyError> {
    if let Some(p) = std::env::var_os(ORT_DYLIB_ENV).filter(|p| !p.is_empty()) {
        let path = PathBuf::from(p);
        return if path.is_file() { Ok(path) } else { Err(PolicyError::RuntimeEnvPathMissing { path }) };
    }
    let mut searched = vec![format!("${ORT_DYLIB_ENV} (unset)")];
    for root in search_roots() {
        let venv = root.join(".venv");
        if let Some(lib) = venv_candidates(&venv).into_iter().next() {
            return Ok(lib);
        }
        searched.push(format!("{}/lib/python*/site-packages/onnxruntime/capi", venv.display()));
    }
    Err(PolicyError::RuntimeNotFound { searched: searched.join(", ") })
}

/// The process-wide ort environment, loading the library on first use.
///
/// # Errors
/// As [`find_runtime_library`], or [`PolicyError::RuntimeLoad`] if the
/// library does not load (for example an older ONNX Runtime than 1.31).
pub fn environment() -> Result<&'static ort::environment::Environment, PolicyError> {
    let entry = ENVIRONMENT.get_or_init(|| {
        let path = find_runtime_library().map_err(|e| e.to_string())?;
        let builder = ort::init_from(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let env = builder.with_name("teevtol").build().map_err(|e| format!("{}: {e}", path.display()))?;
        Ok((env, path))
    });
    match entry {
        Ok((env, _)) => Ok(env),
        Err(message) => {
            // A missing library is reported as such (with the places searched);
            // anything else failed while loading the library that was found.
            let path = find_runtime_library()?;
            Err(PolicyError::RuntimeLoad { path, message: message.clone() })
        }
    }
}

/// The library file the process loaded, if [`environment`] succeeded.
pub fn loaded_library() -> Option<&'static Path> {
    ENVIRONMENT.get().and_then(|r| r.as_ref().ok()).map(|(_, p)| p.as_path())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn venv_candidates_finds_the_wheel_layout() {
        let dir = tempfile::tempdir().unwrap();
        let capi = dir.path().join(".venv/lib/python3.11/site-packages/onnxruntime/capi");
        std::fs::create_dir_all(&capi).unwrap();
        std::fs::write(capi.join("libonnxruntime.so.1.31.1"), b"").unwrap();
        std::fs::write(capi.join("libonnxruntime_providers_shared.so"), b"").unwrap();
        let found = venv_candidates(&dir.path().join(".venv"));
        assert_eq!(found, vec![capi.join("libonnxruntime.so.1.31.1")]);
    }

    #[test]
    fn empty_venv_has_no_candidates() {
        let dir = tempfile::tempdir().unwrap();
        assert!(venv_candidates(dir.path()).is_empty());
    }
}
