//! Interrupting `teevtol winds` with the real solver (tiny preset, box city):
//! SIGINT while meshing, SIGINT during the first solve, SIGKILL during the
//! second solve, then a rerun. After each: no solver left running, no
//! partial asset or temporary, and the rerun redoes no finished condition.
//! The plain command (no --grid) also shows the default grid: the city's
//! `<stem>.grid.json` next to the OBJ.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use teevtol::foam::write_boxes_obj;
use teevtol::wind::read_header;

struct Run {
    dir: PathBuf,
}

impl Run {
    fn start(&self) -> Child {
        Command::new(env!("CARGO_BIN_EXE_teevtol"))
            .args(["winds", "--preset", "tiny", "--conditions", "D000-S04,D000-S08", "--jobs", "1", "--obj"])
            .arg(self.dir.join("city.obj"))
            .arg("--cases")
            .arg(self.dir.join("cases"))
            .arg("--out")
            .arg(self.dir.join("assets"))
            .env("WM_PROJECT_DIR", "/usr/share/openfoam")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    }

    fn case(&self, name: &str) -> PathBuf {
        self.dir.join("cases").join(name)
    }

    fn asset(&self, name: &str) -> PathBuf {
        self.dir.join("assets").join(format!("{name}.h5"))
    }

    /// Processes whose working directory lies under the test folder (the
    /// OpenFOAM children run in their case directories).
    fn solvers_left(&self) -> Vec<String> {
        let mut v = Vec::new();
        for e in std::fs::read_dir("/proc").unwrap().flatten() {
            let Ok(cwd) = std::fs::read_link(e.path().join("cwd")) else { continue };
            if cwd.starts_with(&self.dir) {
                let cmd = std::fs::read_to_string(e.path().join("comm")).unwrap_or_default();
                v.push(format!("{} {}", e.file_name().to_string_lossy(), cmd.trim()));
            }
        }
        v
    }

    fn wait_no_solvers(&self) {
        let t0 = Instant::now();
        while !self.solvers_left().is_empty() && t0.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(100));
        }
        assert!(self.solvers_left().is_empty(), "orphans: {:?}", self.solvers_left());
    }

    /// Asset files and temporaries in the asset folder.
    fn asset_files(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(self.dir.join("assets"))
            .map(|rd| rd.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect())
            .unwrap_or_default();
        v.sort();
        v
    }
}

fn iterations_logged(case: &Path) -> usize {
    std::fs::read_to_string(case.join("log.simpleFoam"))
        .map(|t| t.lines().filter(|l| l.starts_with("Time = ")).count())
        .unwrap_or(0)
}

fn wait_for(what: &str, child: &mut Child, mut cond: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !cond() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("teevtol ended ({status}) before {what}");
        }
        assert!(t0.elapsed() < Duration::from_secs(600), "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn signal(child: &Child, sig: i32) {
    // SAFETY: plain kill(2) on our own child.
    assert_eq!(unsafe { libc::kill(child.id() as i32, sig) }, 0);
}

fn finish(child: Child) -> (Option<i32>, String, String) {
    let o = child.wait_with_output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn no_results(case: &Path) -> bool {
    !std::fs::read_dir(case)
        .map(|rd| {
            rd.flatten().any(|e| {
                let n = e.file_name().to_string_lossy().into_owned();
                n.starts_with("processor") || (n != "0" && n.parse::<f64>().is_ok())
            })
        })
        .unwrap_or(false)
}

#[test]
fn interrupted_winds_leave_no_solver_no_partial_file_and_resume() {
    let dir =
        PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("foam_interrupt-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    write_boxes_obj(
        &dir.join("city.obj"),
        &[([0.0, 0.0, 0.0], [40.0, 30.0, 30.0]), ([70.0, 10.0, 0.0], [100.0, 40.0, 50.0])],
    )
    .unwrap();
    let grid = teevtol::Grid { origin: [-20.0, -20.0, 0.0], spacing: [10.0; 3], shape: [14, 8, 7] };
    let grid_json = serde_json::json!({ "schema": "teevtol-city-grid/1", "grid": grid });
    std::fs::write(dir.join("city.grid.json"), grid_json.to_string()).unwrap();
    let run = Run { dir: dir.clone() };

    // 1. SIGINT while the shared mesh is being built.
    let mut child = run.start();
    wait_for("meshing", &mut child, || dir.join("cases/mesh/log.blockMesh").exists());
    signal(&child, libc::SIGINT);
    let (code, _, err) = finish(child);
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("interrupted by SIGINT") && err.contains("kept 0"), "{err}");
    run.wait_no_solvers();
    assert!(!dir.join("cases/mesh/teevtol-mesh.json").exists(), "a half-built mesh must not be stamped");
    assert!(run.asset_files().is_empty(), "{:?}", run.asset_files());

    // 2. SIGINT during the first solve.
    let mut child = run.start();
    wait_for("D000-S04 iterating", &mut child, || iterations_logged(&run.case("D000-S04")) >= 5);
    signal(&child, libc::SIGINT);
    let (code, out, err) = finish(child);
    assert_eq!(code, Some(130), "{err}");
    assert!(
        err.contains("stopped 1 solve(s) [D000-S04]") && err.contains("1 condition(s) not started"),
        "{err}"
    );
    assert!(out.contains("D000-S04: interrupted"), "{out}");
    run.wait_no_solvers();
    assert!(run.asset_files().is_empty(), "{:?}", run.asset_files());
    assert!(no_results(&run.case("D000-S04")), "partial results left in D000-S04");
    assert!(!run.case("D000-S04").join("teevtol-run.json").exists());

    // 3. SIGKILL during the second solve, after the first asset is written.
    let mut child = run.start();
    wait_for("D000-S08 iterating", &mut child, || {
        run.asset("D000-S04").exists() && iterations_logged(&run.case("D000-S08")) >= 3
    });
    signal(&child, libc::SIGKILL);
    let (code, _, _) = finish(child);
    assert_eq!(code, None, "killed by a signal");
    // The kernel ends the orphaned solver (parent-death signal).
    run.wait_no_solvers();
    assert_eq!(run.asset_files(), vec!["D000-S04.h5".to_string()]);
    let first = read_header(&run.asset("D000-S04")).unwrap();
    // The plain command used the grid next to the OBJ.
    assert_eq!(first.grid, grid);
    let mtime = std::fs::metadata(run.asset("D000-S04")).unwrap().modified().unwrap();

    // 4. Rerun: D000-S04 is not redone, D000-S08 is solved from scratch.
    let child = run.start();
    let (code, out, err) = finish(child);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("D000-S04: up to date"), "{out}");
    assert!(!err.contains("D000-S04: solving"), "{err}");
    assert!(err.contains("D000-S08: solving"), "{err}");
    assert_eq!(std::fs::metadata(run.asset("D000-S04")).unwrap().modified().unwrap(), mtime);
    assert_eq!(run.asset_files(), vec!["D000-S04.h5".to_string(), "D000-S08.h5".to_string()]);
    assert!(read_header(&run.asset("D000-S08")).unwrap().meta.converged);
    run.wait_no_solvers();
    // The tracked case dictionaries are back as written (the gate's stop
    // request and the warm start edit them while solving).
    let control = std::fs::read_to_string(run.case("D000-S08").join("system/controlDict")).unwrap();
    assert!(control.contains("stopAt          endTime;"), "controlDict left edited");
    let u0 = std::fs::read_to_string(run.case("D000-S08").join("0/U")).unwrap();
    assert!(u0.contains("internalField   uniform"), "0/U left warm-started");
    let _ = std::fs::remove_dir_all(&dir);
}
