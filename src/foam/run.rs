//! Running OpenFOAM: meshing once, solving one condition with live log
//! parsing and the convergence gate. Everything is logged to `log.<tool>`
//! in the case directory.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use super::error::FoamError;
use super::gate::{self, GateConfig, Iteration, Verdict};
use super::stop;

/// The environment every OpenFOAM command needs on Debian's v1912.
pub fn foam_command(program: &str, dir: &Path) -> Command {
    let mut c = Command::new(program);
    c.current_dir(dir);
    if std::env::var_os("WM_PROJECT_DIR").is_none() {
        c.env("WM_PROJECT_DIR", "/usr/share/openfoam");
    }
    c
}

/// Runs `program args` in `dir`, stdout+stderr to `dir/log.<log_name>`.
///
/// # Errors
/// [`FoamError::Command`] naming the command, the directory and the log on a non-zero exit.
pub fn run_logged(program: &str, args: &[&str], dir: &Path, log_name: &str) -> Result<(), FoamError> {
    let log = dir.join(format!("log.{log_name}"));
    let f = std::fs::File::create(&log).map_err(FoamError::io(&log))?;
    let f2 = f.try_clone().map_err(FoamError::io(&log))?;
    let mut cmd = foam_command(program, dir);
    cmd.args(args).stdin(Stdio::null()).stdout(Stdio::from(f)).stderr(Stdio::from(f2));
    let (mut child, _reg) = stop::spawn(&mut cmd).map_err(FoamError::io(PathBuf::from(program)))?;
    let status = child.wait().map_err(FoamError::io(PathBuf::from(program)))?;
    if let Some(signal) = stop::requested() {
        return Err(FoamError::Interrupted { signal, during: format!("{program} in {}", dir.display()) });
    }
    if !status.success() {
        return Err(FoamError::Command {
            cmd: format!("{program} {}", args.join(" ")),
            dir: dir.to_path_buf(),
            code: status.code(),
            log,
        });
    }
    Ok(())
}

/// Meshes the shared mesh case: blockMesh, surfaceFeatureExtract,
/// snappyHexMesh -overwrite. Returns the cell count.
pub fn mesh(mesh_dir: &Path) -> Result<u64, FoamError> {
    run_logged("blockMesh", &[], mesh_dir, "blockMesh")?;
    run_logged("surfaceFeatureExtract", &[], mesh_dir, "surfaceFeatureExtract")?;
    run_logged("snappyHexMesh", &["-overwrite"], mesh_dir, "snappyHexMesh")?;
    mesh_cell_count(&mesh_dir.join("constant/polyMesh"))
}

/// Cell count from the `note` of `polyMesh/owner` (written by every mesher).
pub fn mesh_cell_count(poly_mesh: &Path) -> Result<u64, FoamError> {
    let owner = poly_mesh.join("owner");
    let f = std::fs::File::open(&owner).map_err(FoamError::io(&owner))?;
    for (i, line) in BufReader::new(f).lines().take(30).enumerate() {
        let line = line.map_err(FoamError::io(&owner))?;
        if let Some(pos) = line.find("nCells:") {
            let rest = &line[pos + 7..];
            let digits: String = rest.trim_start().chars().take_while(|c| c.is_ascii_digit()).collect();
            return digits.parse().map_err(|_| FoamError::Parse {
                path: owner.clone(),
                line: i + 1,
                expected: "a cell count after `nCells:`".into(),
                found: rest.trim().to_string(),
            });
        }
    }
    Err(FoamError::Parse {
        path: owner,
        line: 1,
        expected: "a header `note` with nCells".into(),
        found: "none in the first 30 lines".into(),
    })
}

/// How one condition's solve ended.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct SolveOutcome {
    pub verdict: Verdict,
    pub iterations: u64,
    pub final_residuals: std::collections::BTreeMap<String, f64>,
    pub history: Vec<Iteration>,
    pub wall_s: f64,
    /// Largest probe change over the last window when the gate last looked.
    pub probe_change: Option<f64>,
}

/// What the progress callback sees.
pub struct Progress<'a> {
    pub iteration: &'a Iteration,
    pub note: &'a str,
}

/// Removes earlier results so a solve starts from `0/`.
pub fn clean_results(case: &Path) -> Result<(), FoamError> {
    let rd = std::fs::read_dir(case).map_err(FoamError::io(case))?;
    for e in rd.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let is_time = name != "0" && name.parse::<f64>().is_ok();
        if is_time || name.starts_with("processor") || name == "postProcessing" {
            let p = e.path();
            std::fs::remove_dir_all(&p).map_err(FoamError::io(&p))?;
        }
    }
    Ok(())
}

fn backdate(p: &Path) -> Result<(), FoamError> {
    let f = std::fs::File::options().write(true).open(p).map_err(FoamError::io(p))?;
    let then = std::time::SystemTime::now() - std::time::Duration::from_secs(120);
    f.set_modified(then).map_err(FoamError::io(p))
}

fn set_stop_at_write_now(case: &Path) -> Result<(), FoamError> {
    let p = case.join("system/controlDict");
    let text = std::fs::read_to_string(&p).map_err(FoamError::io(&p))?;
    let new: String = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("stopAt") {
                "stopAt          writeNow;".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n";
    crate::util::write_atomic(&p, new.as_bytes()).map_err(FoamError::io(&p))
}

/// Parses one solver log line into the iteration being assembled. Returns
/// the finished iteration when the next one starts (`Time = `) or the run
/// ends (`End`): function-object output (the top-patch k) is printed after
/// `ExecutionTime`, so an iteration is only complete at the next `Time`.
pub fn parse_log_line(line: &str, cur: &mut Iteration) -> Option<Iteration> {
    let t = line.trim_start();
    let has_data = |c: &Iteration| !c.residuals.is_empty();
    if let Some(rest) = t.strip_prefix("Time = ") {
        if let Ok(v) = rest.trim().parse::<f64>() {
            let next = Iteration { time: v.round() as u64, ..Default::default() };
            let done = std::mem::replace(cur, next);
            return has_data(&done).then_some(done);
        }
    } else if t == "End" {
        let done = std::mem::take(cur);
        return has_data(&done).then_some(done);
    } else if let Some(pos) = t.find("Solving for ") {
        let rest = &t[pos + 12..];
        if let Some((field, tail)) = rest.split_once(',') {
            if let Some(r) = tail.trim_start().strip_prefix("Initial residual = ") {
                let num = r.split(',').next().unwrap_or("").trim();
                let v = num.parse::<f64>().unwrap_or(f64::NAN);
                cur.residuals.entry(field.trim().to_string()).or_insert(v);
            }
        }
    } else if let Some(pos) = t.find("areaAverage(top) of k = ") {
        cur.top_k = t[pos + 24..].trim().parse::<f64>().ok().or(Some(f64::NAN));
    }
    None
}

/// The `max:` of a `bounding <field>, min: a max: b average: c` line.
pub fn bounding_max(line: &str, field: &str) -> Option<f64> {
    let rest = line.trim_start().strip_prefix("bounding ")?.strip_prefix(field)?.strip_prefix(',')?;
    let after = rest.split("max:").nth(1)?;
    after.split_whitespace().next()?.parse::<f64>().ok()
}

/// Reads probe rows (time, vectors) from an OpenFOAM `probes` output file.
pub fn read_probe_rows(path: &Path, last_n: usize) -> Vec<(u64, Vec<[f64; 3]>)> {
    let Ok(text) = std::fs::read_to_string(path) else { return Vec::new() };
    let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()).collect();
    let start = lines.len().saturating_sub(last_n);
    let mut rows = Vec::new();
    for l in &lines[start..] {
        let cleaned = l.replace(['(', ')'], " ");
        let mut it = cleaned.split_whitespace();
        let Some(t) = it.next().and_then(|s| s.parse::<f64>().ok()) else { continue };
        let nums: Vec<f64> = it.filter_map(|s| s.parse::<f64>().ok()).collect();
        if !nums.len().is_multiple_of(3) || nums.is_empty() {
            continue; // a row being written right now
        }
        rows.push((t.round() as u64, nums.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()));
    }
    rows
}

/// Solves one case (already holding `constant/polyMesh` and `0/`) with the
/// gate. `n_procs > 1` decomposes (hierarchical) and runs under MPI; the
/// result stays decomposed (the reader reads `processor*/` directly).
pub fn solve(
    case: &Path,
    n_procs: usize,
    cfg: &GateConfig,
    mut progress: impl FnMut(Progress<'_>),
) -> Result<SolveOutcome, FoamError> {
    let t0 = Instant::now();
    // OpenFOAM only re-reads a file whose time stamp moved by more than
    // fileModificationSkew (10 s) past the one it read. A fast case can meet
    // the gate within 10 s of the case being written, so the stop request
    // went unseen and the tiny runs went on to the cap: date the dictionary
    // back so any later rewrite counts as a modification.
    let control = case.join("system/controlDict");
    let control_text = std::fs::read_to_string(&control).map_err(FoamError::io(&control))?;
    backdate(&control)?;
    let result = solve_inner(case, n_procs, cfg, &mut progress, t0);
    // The gate's stop request edits the case's controlDict; put it back so a
    // run leaves the (tracked) case dictionaries as written.
    crate::util::write_atomic(&control, control_text.as_bytes()).map_err(FoamError::io(&control))?;
    result
}

fn solve_inner(
    case: &Path,
    n_procs: usize,
    cfg: &GateConfig,
    progress: &mut impl FnMut(Progress<'_>),
    t0: Instant,
) -> Result<SolveOutcome, FoamError> {
    let mut cmd = if n_procs > 1 {
        run_logged("decomposePar", &["-force"], case, "decomposePar")?;
        let np = n_procs.to_string();
        let mut c = foam_command("mpirun", case);
        c.args(["--allow-run-as-root", "-np", &np, "simpleFoam", "-parallel"]);
        c
    } else {
        foam_command("simpleFoam", case)
    };
    cmd.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    let (mut child, _reg) = stop::spawn(&mut cmd).map_err(FoamError::io(PathBuf::from("simpleFoam")))?;

    let log_path = case.join("log.simpleFoam");
    let mut log =
        std::io::BufWriter::new(std::fs::File::create(&log_path).map_err(FoamError::io(&log_path))?);
    // stderr goes to its own log so a crash message survives.
    let stderr_path = case.join("log.simpleFoam.stderr");
    if let Some(err) = child.stderr.take() {
        let p = stderr_path.clone();
        std::thread::spawn(move || {
            if let Ok(mut f) = std::fs::File::create(&p) {
                let _ = std::io::copy(&mut BufReader::new(err), &mut f);
            }
        });
    }
    let stdout = child.stdout.take().ok_or_else(|| FoamError::Case {
        path: case.to_path_buf(),
        msg: "simpleFoam started without a stdout pipe".into(),
    })?;
    let probe_file = case.join("postProcessing/probes/0/U");
    let mut history: Vec<Iteration> = Vec::new();
    let mut cur = Iteration::default();
    let mut verdict = Verdict::Running;
    let mut residual_stop = false;
    let mut last_probe_check = 0u64;
    let mut probe_change = None;
    let mut stop_requested_at: Option<u64> = None;
    for line in BufReader::new(stdout).lines() {
        let Ok(line) = line else { break };
        let _ = writeln!(log, "{line}");
        if line.contains("SIMPLE solution converged") && verdict == Verdict::Running {
            residual_stop = true;
        }
        if let Some(kmax) = bounding_max(&line, "k") {
            // k scales with U²; a hundred times the inflow's U² is a runaway.
            let limit = 100.0 * cfg.inflow_speed_ms.powi(2);
            if (kmax.is_nan() || kmax >= limit) && verdict == Verdict::Running {
                verdict = Verdict::Diverged(format!(
                    "k runaway at iteration {}: max k = {kmax:.3e} m2/s2 > {limit:.0}",
                    cur.time
                ));
                let _ = child.kill();
                break;
            }
        }
        // Crashes (sigFpe and the like) show up as a non-zero exit below.
        if line.contains("FOAM FATAL") {
            verdict = Verdict::Diverged(format!("solver error: {}", line.trim()));
        }
        let Some(done) = parse_log_line(&line, &mut cur) else { continue };
        if let Some(why) = gate::divergence(&done) {
            verdict = Verdict::Diverged(why);
        }
        history.push(done);
        let last = history.last().cloned().unwrap_or_default();
        let mut note = String::new();
        if verdict == Verdict::Running && !residual_stop && gate::tke_steady(&history, cfg) {
            note.push_str("topK steady");
            if last.time >= last_probe_check + 5 {
                last_probe_check = last.time;
                let rows = read_probe_rows(&probe_file, cfg.window + 20);
                if let Some(why) = gate::probe_blowup(&rows, cfg) {
                    verdict = Verdict::Diverged(why);
                } else {
                    probe_change = gate::probe_change(&rows, cfg);
                    if probe_change.is_some_and(|c| c < cfg.probe_rel_tol) {
                        verdict = Verdict::Converged(gate::CRITERION_TKE_PROBES.into());
                        set_stop_at_write_now(case)?;
                        stop_requested_at = Some(last.time);
                    }
                }
            }
            if let Some(c) = probe_change {
                note.push_str(&format!(", probes Δ {:.2} %", 100.0 * c));
            }
        }
        // Belt and braces: repeat the request if the solver has not stopped.
        if let Some(t) = stop_requested_at {
            if last.time > t && (last.time - t) % 10 == 0 {
                backdate(&case.join("system/controlDict"))?;
                set_stop_at_write_now(case)?;
            }
        }
        progress(Progress { iteration: &last, note: &note });
        if matches!(verdict, Verdict::Diverged(_)) {
            let _ = child.kill();
            break;
        }
    }
    let _ = log.flush();
    let status = child.wait().map_err(FoamError::io(case))?;
    if let Some(signal) = stop::requested() {
        return Err(FoamError::Interrupted { signal, during: format!("simpleFoam in {}", case.display()) });
    }
    let iterations = history.last().map(|i| i.time).unwrap_or(0);
    let final_residuals = history.last().map(|i| i.residuals.clone()).unwrap_or_default();
    if verdict == Verdict::Running {
        verdict = if !status.success() {
            let tail = std::fs::read_to_string(&stderr_path).unwrap_or_default();
            let msg = tail.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("").trim().to_string();
            Verdict::Diverged(format!("simpleFoam exited with {:?}: {msg}", status.code()))
        } else if residual_stop
            || history.last().is_some_and(|i| gate::residuals_converged(i, cfg.residual_tol))
        {
            Verdict::Converged(gate::CRITERION_RESIDUALS.into())
        } else {
            Verdict::Running
        };
    }
    if verdict == Verdict::Running {
        verdict = Verdict::Diverged(format!("unconverged: iteration cap {} reached", cfg.max_iterations));
    }
    Ok(SolveOutcome {
        verdict,
        iterations,
        final_residuals,
        history,
        wall_s: t0.elapsed().as_secs_f64(),
        probe_change,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_lines_fill_an_iteration() {
        let log = "Time = 12\n\nsmoothSolver:  Solving for Ux, Initial residual = 1.5e-03, Final residual = 6e-07, No Iterations 2\n\
GAMG:  Solving for p, Initial residual = 0.25, Final residual = 0.01, No Iterations 3\n\
GAMG:  Solving for p, Initial residual = 0.1, Final residual = 0.01, No Iterations 3\n\
ExecutionTime = 10.87 s  ClockTime = 17 s\n\nsurfaceFieldValue topK write:\n    areaAverage(top) of k = 0.053139905\n\nTime = 13\n";
        let mut cur = Iteration::default();
        let done: Vec<Iteration> = log.lines().filter_map(|l| parse_log_line(l, &mut cur)).collect();
        assert_eq!(done.len(), 1);
        assert_eq!(cur.time, 13);
        let it = &done[0];
        assert_eq!(it.time, 12);
        assert_eq!(it.residuals["Ux"], 1.5e-3);
        assert_eq!(it.residuals["p"], 0.25, "first p solve of the iteration counts");
        assert_eq!(it.top_k, Some(0.053139905));
    }

    #[test]
    fn bounding_lines_give_the_maximum() {
        let l = "bounding k, min: -11044157 max: 4.0332191e+18 average: 1.3640941e+16";
        assert_eq!(bounding_max(l, "k"), Some(4.0332191e18));
        assert_eq!(bounding_max(l, "epsilon"), None);
        assert_eq!(bounding_max("bounding epsilon, min: -1 max: 2 average: 0", "epsilon"), Some(2.0));
    }

    #[test]
    fn probe_rows_parse_and_skip_partial_lines() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("U");
        std::fs::write(
            &p,
            "# Probe 0 (1 2 3)\n# Probe 1 (1 2 4)\n#  Time\n  1  (1 2 3)  (4 5 6)\n  2  (1.5 2 3)  (4 5 6)\n  3  (1.5 2",
        )
        .unwrap();
        let rows = read_probe_rows(&p, 10);
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[1], (2, vec![[1.5, 2.0, 3.0], [4.0, 5.0, 6.0]]));
    }
}
