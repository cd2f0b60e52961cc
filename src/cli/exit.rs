//! The process exit status of every failure, decided in this one place from
//! the library's error types (sysexits.h numbers, so scripts and schedulers
//! can tell a typo from a corrupt file from a full disk).
//!
//! | code | name        | meaning                                                  |
//! |------|-------------|----------------------------------------------------------|
//! | 0    |             | success                                                  |
//! | 64   | EX_USAGE    | bad command line (clap errors, bad argument values)      |
//! | 65   | EX_DATAERR  | an input file exists but its content is wrong            |
//! | 66   | EX_NOINPUT  | an input file does not exist or cannot be read           |
//! | 69   | EX_UNAVAILABLE | the ONNX Runtime library is missing or unloadable     |
//! | 70   | EX_SOFTWARE | internal error, or a failure not classified here         |
//! | 73   | EX_CANTCREAT| an output file cannot be created                         |
//! | 74   | EX_IOERR    | an I/O error while reading or writing                    |
//!
//! A panic still exits 101 (Rust's default); none is expected.

use std::io::ErrorKind;
use std::path::Path;

use teevtol::city::CityError;
use teevtol::flight::FlightError;
use teevtol::foam::FoamError;
use teevtol::policy::PolicyError;
use teevtol::report::ReportError;
use teevtol::wind::WindError;

/// The sysexits class of a failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    Usage = 64,
    Data = 65,
    NoInput = 66,
    Unavailable = 69,
    Software = 70,
    CantCreate = 73,
    Io = 74,
}

impl Exit {
    pub fn code(self) -> u8 {
        self as u8
    }
}

/// A CLI-level failure whose class is known where it is raised (an argument
/// naming a file that does not exist, a value out of range).
#[derive(Debug, thiserror::Error)]
#[error("{msg}")]
pub struct Fail {
    pub kind: Exit,
    pub msg: String,
}

/// A usage error (exit 64): the command line asks for something impossible.
pub fn usage(msg: impl Into<String>) -> anyhow::Error {
    Fail { kind: Exit::Usage, msg: msg.into() }.into()
}

/// A missing input (exit 66).
pub fn no_input(msg: impl Into<String>) -> anyhow::Error {
    Fail { kind: Exit::NoInput, msg: msg.into() }.into()
}

/// The exit class of an error: the first typed cause in the chain decides
/// (context strings added by the CLI carry no type and are skipped).
pub fn classify(err: &anyhow::Error) -> Exit {
    err.chain().find_map(classify_one).unwrap_or(Exit::Software)
}

fn classify_one(e: &(dyn std::error::Error + 'static)) -> Option<Exit> {
    if let Some(f) = e.downcast_ref::<Fail>() {
        return Some(f.kind);
    }
    if let Some(w) = e.downcast_ref::<WindError>() {
        return Some(wind(w));
    }
    if let Some(c) = e.downcast_ref::<CityError>() {
        return Some(city(c));
    }
    if let Some(f) = e.downcast_ref::<FoamError>() {
        return Some(foam(f));
    }
    if let Some(f) = e.downcast_ref::<FlightError>() {
        return Some(flight(f));
    }
    if let Some(p) = e.downcast_ref::<PolicyError>() {
        return Some(policy(p));
    }
    if let Some(r) = e.downcast_ref::<ReportError>() {
        return Some(match r {
            ReportError::Read { path, source } => io_on(Some(path), source),
            ReportError::Write { .. } => Exit::CantCreate,
            ReportError::Parse { .. } | ReportError::Missing { .. } => Exit::Data,
        });
    }
    if let Some(io) = e.downcast_ref::<std::io::Error>() {
        return Some(io_on(None, io));
    }
    if e.is::<serde_json::Error>() || e.is::<toml::de::Error>() {
        return Some(Exit::Data);
    }
    None
}

/// An I/O error on `path` (`None`: a bare `io::Error` with no path). Readers
/// and writers share error variants, so the kind and the file system say
/// which it was: refused permission on a file that exists is an unreadable
/// input, on one that does not an output that cannot be created.
fn io_on(path: Option<&Path>, e: &std::io::Error) -> Exit {
    match e.kind() {
        ErrorKind::NotFound | ErrorKind::IsADirectory | ErrorKind::NotADirectory => Exit::NoInput,
        ErrorKind::PermissionDenied if path.is_some_and(|p| !p.exists()) => Exit::CantCreate,
        ErrorKind::PermissionDenied => Exit::NoInput,
        ErrorKind::AlreadyExists | ErrorKind::ReadOnlyFilesystem | ErrorKind::StorageFull => Exit::CantCreate,
        ErrorKind::InvalidData | ErrorKind::UnexpectedEof => Exit::Data,
        _ => Exit::Io,
    }
}

fn wind(w: &WindError) -> Exit {
    match w {
        WindError::Io { path, cause } => io_on(Some(path), cause),
        WindError::Hdf5 { path, action, .. } => {
            if action.starts_with("creating") {
                Exit::CantCreate
            } else if ["writing", "flushing", "closing"].iter().any(|a| action.starts_with(a)) {
                Exit::Io
            } else if !path.is_file() {
                Exit::NoInput
            } else {
                // The file is there but HDF5 cannot make sense of it.
                Exit::Data
            }
        }
        WindError::Schema { .. }
        | WindError::Missing { .. }
        | WindError::Shape { .. }
        | WindError::Invalid { .. }
        | WindError::FieldLength { .. }
        | WindError::Unconverged { .. } => Exit::Data,
    }
}

fn city(c: &CityError) -> Exit {
    match c {
        CityError::Io { path, source } => io_on(Some(path), source),
        CityError::BadBbox { .. } => Exit::Usage,
        _ => Exit::Data,
    }
}

fn foam(f: &FoamError) -> Exit {
    match f {
        FoamError::Io { path, cause } => io_on(Some(path), cause),
        FoamError::Condition(_) => Exit::Usage,
        FoamError::Command { .. } => Exit::Software,
        FoamError::Case { path, .. } if !path.exists() => Exit::NoInput,
        FoamError::Wind(w) => wind(w),
        _ => Exit::Data,
    }
}

fn flight(f: &FlightError) -> Exit {
    match f {
        FlightError::ReadConfig { path, source } => io_on(Some(path), source),
        FlightError::Wind(w) => wind(w),
        FlightError::City(c) => city(c),
        FlightError::ParseConfig { .. }
        | FlightError::InvalidConfig { .. }
        | FlightError::ArrayLength { .. }
        | FlightError::GridMismatch { .. }
        | FlightError::BadOdCell { .. }
        | FlightError::Empty(_)
        | FlightError::OdGridMismatch { .. }
        | FlightError::AssetGridMismatch { .. } => Exit::Data,
        _ => Exit::Software,
    }
}

fn policy(p: &PolicyError) -> Exit {
    match p {
        PolicyError::RuntimeNotFound { .. }
        | PolicyError::RuntimeEnvPathMissing { .. }
        | PolicyError::RuntimeLoad { .. } => Exit::Unavailable,
        PolicyError::ModelLoad { path, .. } if !path.is_file() => Exit::NoInput,
        PolicyError::ModelLoad { .. }
        | PolicyError::Contract { .. }
        | PolicyError::BadOutput { .. }
        | PolicyError::Inference { .. } => Exit::Data,
        PolicyError::Flight(f) => flight(f),
        PolicyError::ObsWidth { .. } | PolicyError::Case(_) => Exit::Software,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    fn io(kind: ErrorKind) -> std::io::Error {
        std::io::Error::new(kind, "x")
    }

    #[test]
    fn typed_causes_decide_through_context() {
        let missing = Path::new("/nonexistent/teevtol/a.h5").to_path_buf();
        let e = anyhow::Error::from(WindError::Io { path: missing.clone(), cause: io(ErrorKind::NotFound) })
            .context("reading the asset");
        assert_eq!(classify(&e), Exit::NoInput);
        let e = anyhow::Error::from(WindError::Invalid {
            path: missing.clone(),
            field: "solid".into(),
            reason: "0.5".into(),
        });
        assert_eq!(classify(&e), Exit::Data);
        let e = anyhow::Error::from(FlightError::Wind(Box::new(WindError::Schema {
            path: missing,
            found: "x".into(),
            expected: "y".into(),
        })));
        assert_eq!(classify(&e), Exit::Data);
        let e = Err::<(), _>(FoamError::Condition("D9".into())).context("--wind D9").unwrap_err();
        assert_eq!(classify(&e), Exit::Usage);
        assert_eq!(classify(&usage("--x")), Exit::Usage);
        assert_eq!(classify(&anyhow::anyhow!("untyped")), Exit::Software);
        let e = anyhow::Error::from(PolicyError::RuntimeNotFound { searched: "here".into() });
        assert_eq!(classify(&e), Exit::Unavailable);
    }

    #[test]
    fn io_errors_split_into_missing_input_unwritable_output_and_io() {
        let dir = tempfile::tempdir().unwrap();
        let existing = dir.path().join("f");
        std::fs::write(&existing, b"x").unwrap();
        let absent = dir.path().join("g");
        let (existing, absent) = (Some(existing.as_path()), Some(absent.as_path()));
        assert_eq!(io_on(absent, &io(ErrorKind::NotFound)), Exit::NoInput);
        assert_eq!(io_on(existing, &io(ErrorKind::PermissionDenied)), Exit::NoInput);
        assert_eq!(io_on(absent, &io(ErrorKind::PermissionDenied)), Exit::CantCreate);
        assert_eq!(io_on(existing, &io(ErrorKind::StorageFull)), Exit::CantCreate);
        assert_eq!(io_on(existing, &io(ErrorKind::Interrupted)), Exit::Io);
        let e = anyhow::Error::from(serde_json::from_str::<u8>("[").unwrap_err()).context("od.json");
        assert_eq!(classify(&e), Exit::Data);
    }
}
