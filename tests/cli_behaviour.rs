//! The CLI as scripts meet it: condition names wherever assets are,
//! `info --json`, sysexits exit codes, a closed stdout pipe, the .vtp files
//! of `baselines`, and stale temporaries of killed runs cleaned by the next.

use std::os::fd::{FromRawFd, OwnedFd};
use std::os::unix::process::ExitStatusExt;
use std::path::PathBuf;
use std::process::{Command, Stdio};

fn teevtol() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_teevtol"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

#[test]
fn info_json_accepts_paths_and_both_condition_names() {
    let mut docs = Vec::new();
    for arg in ["assets/winds/D090-S08.h5", "D090-S08", "D90-8"] {
        let out = teevtol().args(["info", arg, "--json"]).output().unwrap();
        assert!(out.status.success(), "{arg}: {}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON document");
        assert_eq!(v["schema"], "teevtol-info/1");
        assert_eq!(v["meta"]["name"], "D090-S08");
        assert_eq!(v["grid"]["shape"], serde_json::json!([106, 170, 10]));
        assert_eq!(v["n_cells"], 106 * 170 * 10);
        docs.push(v);
    }
    assert!(docs.windows(2).all(|w| w[0] == w[1]), "a name and its path describe the same asset");
    let out = teevtol().args(["info", "D90-8", "--json", "--stats"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f = v["stats"]["solid_fraction"].as_f64().unwrap();
    assert!(f > 0.0 && f < 1.0, "{f}");
    assert!(v["stats"]["ranges"]["v"]["max"].as_f64().unwrap() > 1.0);
}

#[test]
fn export_takes_a_condition_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f.vti");
    let run = teevtol().args(["export", "vti", "D0-4", "--out"]).arg(&out).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let b = std::fs::read(&out).unwrap();
    assert!(String::from_utf8_lossy(&b[..400]).contains("WholeExtent=\"0 106 0 170 0 10\""));
}

#[test]
fn exit_codes_follow_sysexits() {
    let code = |args: &[&str]| teevtol().args(args).output().unwrap().status.code();
    assert_eq!(code(&["--help"]), Some(0));
    assert_eq!(code(&["--version"]), Some(0));
    assert_eq!(code(&["info", "--help"]), Some(0));
    assert_eq!(code(&["info"]), Some(64), "missing argument");
    assert_eq!(code(&["import", "x", "--out", "y.h5", "--spacing", "0"]), Some(64));
    assert_eq!(code(&["info", "no/such/file.h5"]), Some(66));
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.h5");
    std::fs::write(&junk, b"not hdf5").unwrap();
    assert_eq!(code(&["info", junk.to_str().unwrap()]), Some(65));
    let below_file = junk.join("x.vti");
    assert_eq!(code(&["export", "vti", "D000-S04", "--out", below_file.to_str().unwrap()]), Some(73));
}

/// A pipe whose reading end is already closed: every write to it fails
/// with EPIPE, as when `head -1` has exited.
fn closed_pipe() -> OwnedFd {
    let mut fds = [0; 2];
    // SAFETY: pipe writes two fresh descriptors into fds.
    assert_eq!(unsafe { libc::pipe(fds.as_mut_ptr()) }, 0);
    // SAFETY: both descriptors are ours; the read end is dropped at once.
    unsafe {
        drop(OwnedFd::from_raw_fd(fds[0]));
        OwnedFd::from_raw_fd(fds[1])
    }
}

#[test]
fn a_closed_stdout_ends_quietly_not_with_a_panic() {
    for args in [&["info", "D000-S04"][..], &["info", "D000-S04", "--json"], &["config", "show"], &["--help"]]
    {
        let out =
            teevtol().args(args).stdout(Stdio::from(closed_pipe())).stderr(Stdio::piped()).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        // Killed by SIGPIPE like any Unix filter (the shell shows 141), or a clean exit.
        let quiet = out.status.signal() == Some(libc::SIGPIPE) || out.status.code() == Some(0);
        assert!(quiet, "{args:?}: {:?} {err}", out.status);
    }
}

#[test]
fn baselines_write_vtp_paths_and_clean_a_killed_runs_temporaries() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b");
    std::fs::create_dir_all(&out).unwrap();
    // A temporary left by a run that was killed (its pid no longer runs).
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let stale = out.join(format!(".baselines.csv.tmp-{dead}"));
    std::fs::write(&stale, b"half a table").unwrap();
    let run = teevtol()
        .args(["baselines", "--wind", "D90-8", "--pairs", "OD1", "--no-pareto", "--out"])
        .arg(&out)
        .arg("--slices")
        .arg(dir.path().join("s"))
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(!stale.exists(), "the killed run's temporary is removed");
    let vtp = std::fs::read_to_string(out.join("vtk/D090-S08_OD1_energy.vtp")).unwrap();
    for name in ["energy_j", "time_s", "airspeed_m_s", "power_w", "headwind_m_s", "wind_m_s", "action"] {
        assert!(vtp.contains(&format!("Name=\"{name}\"")), "{name} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary.to_string().contains("vtk/D090-S08_OD1_time.vtp"));
    assert!(repo("assets/winds/D090-S08.h5").is_file());
}

#[test]
fn a_grid_too_fine_for_memory_is_refused_before_anything_is_written() {
    use teevtol::city::{box_object, CityMesh};
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("wide.obj");
    let objects = vec![
        box_object("a", [0.0, 0.0, 0.0], [30.0, 30.0, 40.0]),
        box_object("b", [2970.0, 2970.0, 0.0], [3000.0, 3000.0, 40.0]),
    ];
    CityMesh { objects }.write_obj(&input, "two corners of a 3 km city").unwrap();
    let out = dir.path().join("city/wide.obj");
    let run = teevtol()
        .args(["city", "--spacing", "0.5", "--obj"])
        .arg(&input)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(64), "{err}");
    assert!(err.contains("--spacing 0.5") && err.contains("voxels"), "{err}");
    assert!(!out.exists() && !dir.path().join("city").exists(), "nothing written");
    let ok = teevtol()
        .args(["city", "--spacing", "20", "--obj"])
        .arg(&input)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
}
