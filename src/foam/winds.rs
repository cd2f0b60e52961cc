//! The wind stage end to end: mesh once → per condition (warm start, solve,
//! gate) → read → resample → asset. Resumable: a condition whose asset
//! carries the same inputs hash is skipped; a condition whose run record
//! says converged for the same inputs is re-imported without solving.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::condition::Condition;
use super::error::FoamError;
use super::gate::{GateConfig, Iteration, Verdict};
use super::geometry::Surface;
use super::read;
use super::resample;
use super::run::{self, SolveOutcome};
use super::spec::{CaseSet, MESH_CASE};
use super::stop;
use crate::wind::{self, WindMeta, WriteOptions};
use crate::Grid;

/// What `teevtol winds` was asked to do.
pub struct WindsJob<'a> {
    pub cases: &'a CaseSet,
    pub surface: &'a Surface,
    pub grid: Grid,
    pub solid: Vec<u8>,
    /// Where `solid` came from (recorded in the asset; a change re-imports).
    pub solid_source: String,
    pub root: PathBuf,
    pub assets: PathBuf,
    pub conditions: Vec<Condition>,
    /// Cases solved at once (each serial or MPI with `cases.n_procs`).
    pub jobs: usize,
    pub warm_start: bool,
    pub write: WriteOptions,
}

/// The record kept in `<case>/teevtol-run.json`.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RunRecord {
    pub condition: String,
    pub inputs_sha256: String,
    pub preset: String,
    pub n_cfd_cells: u64,
    pub n_procs: usize,
    pub warm_start_from: Option<String>,
    pub outcome: SolveOutcome,
}

/// How a condition ended.
#[derive(Clone, Debug)]
pub enum ConditionResult {
    Skipped {
        asset: PathBuf,
    },
    Written {
        asset: PathBuf,
        iterations: u64,
        criterion: String,
        wall_s: f64,
        warm_from: Option<String>,
    },
    Failed {
        reason: String,
    },
    /// A stop request ended its solve; nothing of it was kept.
    Interrupted,
}

/// What the wind stage reports while it runs; the caller draws it (the
/// library does no terminal IO).
#[derive(Clone, Copy, Debug)]
pub enum WindsEvent<'a> {
    /// The shared mesh is being built (minutes).
    Meshing,
    Meshed {
        cells: u64,
    },
    /// A condition's solve starts; `max_iterations` is the cap.
    Solving {
        condition: Condition,
        warm_from: Option<&'a str>,
        max_iterations: usize,
    },
    Iteration {
        condition: Condition,
        iteration: &'a Iteration,
        note: &'a str,
    },
    /// Something worth a line that changes nothing (a failed warm start).
    Note {
        condition: Condition,
        message: &'a str,
    },
    Finished {
        condition: Condition,
        result: &'a ConditionResult,
    },
}

/// Meshes the shared mesh case unless its mesh matches the current inputs.
pub fn ensure_mesh(cases: &CaseSet, surface: &Surface, root: &Path) -> Result<u64, FoamError> {
    ensure_mesh_with(cases, surface, root, &|_| {})
}

fn ensure_mesh_with(
    cases: &CaseSet,
    surface: &Surface,
    root: &Path,
    on_event: &(dyn Fn(WindsEvent<'_>) + Sync),
) -> Result<u64, FoamError> {
    let mesh_dir = root.join(MESH_CASE);
    cases.write_all(root, surface, &[])?;
    let want = mesh_hash(cases);
    let stamp = mesh_dir.join("teevtol-mesh.json");
    let owner = mesh_dir.join("constant/polyMesh/owner");
    if owner.is_file() {
        if let Ok(text) = std::fs::read_to_string(&stamp) {
            if text.contains(&want) {
                return run::mesh_cell_count(&mesh_dir.join("constant/polyMesh"));
            }
        }
    }
    // A mesh interrupted half-way must not pass for the stamped one.
    let _ = std::fs::remove_file(&stamp);
    on_event(WindsEvent::Meshing);
    let t0 = std::time::Instant::now();
    let n = run::mesh(&mesh_dir)?;
    on_event(WindsEvent::Meshed { cells: n });
    let rec = serde_json::json!({ "mesh_sha256": want, "n_cells": n, "wall_s": t0.elapsed().as_secs_f64() });
    crate::util::write_atomic(&stamp, rec.to_string().as_bytes()).map_err(FoamError::io(&stamp))?;
    Ok(n)
}

fn mesh_hash(cases: &CaseSet) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    h.update(cases.geometry_sha256.as_bytes());
    for (k, v) in cases.mesh_files() {
        // Only what shapes the mesh; solver settings do not.
        if matches!(
            k,
            "system/blockMeshDict" | "system/surfaceFeatureExtractDict" | "system/snappyHexMeshDict"
        ) {
            h.update(k.as_bytes());
            h.update(v.as_bytes());
        }
    }
    hex::encode(h.finalize())
}

/// Whether `asset` exists and was made from these inputs.
pub fn asset_is_current(asset: &Path, inputs_sha256: &str) -> bool {
    wind::read_header(asset).ok().and_then(|h| h.strings.get("inputs_sha256").cloned()).as_deref()
        == Some(inputs_sha256)
}

/// Runs every condition; failures are reported in the result, never
/// written. After a stop request ([`stop::request`]) no new condition
/// starts, the solves in flight end as [`ConditionResult::Interrupted`]
/// with their partial results removed, and the conditions never started are
/// absent from the result.
pub fn run_winds(
    job: &WindsJob<'_>,
    on_event: &(dyn Fn(WindsEvent<'_>) + Sync),
) -> Result<Vec<(Condition, ConditionResult)>, FoamError> {
    // Mesh only when some condition must be solved: a pass that merely
    // re-imports finished cases must not touch the mesh their results live on.
    let must_solve = job.conditions.iter().any(|c| plan(job, c).is_none_or(|p| p.is_none()));
    let n_cells = if must_solve { ensure_mesh_with(job.cases, job.surface, &job.root, on_event)? } else { 0 };
    let queue = Mutex::new(job.conditions.clone());
    let done: Mutex<BTreeMap<Condition, ConditionResult>> = Mutex::new(BTreeMap::new());
    std::thread::scope(|s| {
        for _ in 0..job.jobs.max(1) {
            s.spawn(|| {
                while let Some(c) = next_condition(&queue) {
                    let warm = if job.warm_start { warm_source(job, &c, &done) } else { None };
                    let res = match run_condition(job, &c, n_cells, warm, on_event) {
                        Ok(res) => res,
                        Err(FoamError::Interrupted { .. }) => {
                            // Nothing half-solved is left for a rerun to mistake.
                            let _ = run::clean_results(&job.root.join(c.name()));
                            ConditionResult::Interrupted
                        }
                        Err(e) => ConditionResult::Failed { reason: e.to_string() },
                    };
                    on_event(WindsEvent::Finished { condition: c, result: &res });
                    done.lock().unwrap_or_else(|e| e.into_inner()).insert(c, res);
                }
            });
        }
    });
    let done = done.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok(job.conditions.iter().filter_map(|c| done.get(c).map(|r| (*c, r.clone()))).collect())
}

/// One-line summary of a condition's result.
pub fn describe(r: &ConditionResult) -> String {
    match r {
        ConditionResult::Skipped { asset } => format!("up to date ({})", asset.display()),
        ConditionResult::Written { asset, iterations, criterion, wall_s, warm_from } => format!(
            "{iterations} iterations, {criterion}, {wall_s:.0} s{} -> {}",
            warm_from.as_ref().map(|w| format!(", warm start from {w}")).unwrap_or_default(),
            asset.display()
        ),
        ConditionResult::Failed { reason } => format!("FAILED ({reason}); no asset written"),
        ConditionResult::Interrupted => "interrupted; no asset written, partial results removed".into(),
    }
}

fn next_condition(queue: &Mutex<Vec<Condition>>) -> Option<Condition> {
    if stop::requested().is_some() {
        return None;
    }
    let mut q = queue.lock().unwrap_or_else(|e| e.into_inner());
    (!q.is_empty()).then(|| q.remove(0))
}

/// The fastest lower speed in the same direction that is converged with a
/// reconstructed (serial) result, if any: its field, scaled, starts this one.
fn warm_source(
    job: &WindsJob<'_>,
    c: &Condition,
    done: &Mutex<BTreeMap<Condition, ConditionResult>>,
) -> Option<Condition> {
    let done = done.lock().unwrap_or_else(|e| e.into_inner());
    done.iter()
        .filter(|(d, r)| {
            d.direction_deg == c.direction_deg
                && d.speed_ms < c.speed_ms
                && matches!(r, ConditionResult::Written { .. } | ConditionResult::Skipped { .. })
                && read::time_dirs(&job.root.join(d.name())).iter().any(|(t, _)| *t > 0.0)
        })
        .map(|(d, _)| *d)
        .max_by_key(|d| d.speed_ms)
}

/// What a condition needs: `None` = its asset is current (skip);
/// `Some(Some(record))` = a converged result for these inputs exists
/// (re-import only); `Some(None)` = it must be solved.
fn plan(job: &WindsJob<'_>, c: &Condition) -> Option<Option<RunRecord>> {
    let name = c.name();
    let asset = job.assets.join(format!("{name}.h5"));
    let hash = job.cases.inputs_hash(c);
    if asset_is_current(&asset, &hash)
        && wind::read_header(&asset).ok().and_then(|h| h.strings.get("solid_mask").cloned()).as_deref()
            == Some(job.solid_source.as_str())
    {
        return None;
    }
    let case = job.root.join(&name);
    let previous: Option<RunRecord> = std::fs::read_to_string(case.join("teevtol-run.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    Some(previous.filter(|r| {
        r.inputs_sha256 == hash
            && matches!(r.outcome.verdict, Verdict::Converged(_))
            && read::time_dirs(&case)
                .iter()
                .chain(read::time_dirs(&case.join("processor0")).iter())
                .any(|(t, _)| *t > 0.0)
    }))
}

fn run_condition(
    job: &WindsJob<'_>,
    c: &Condition,
    n_cells: u64,
    warm: Option<Condition>,
    on_event: &(dyn Fn(WindsEvent<'_>) + Sync),
) -> Result<ConditionResult, FoamError> {
    let name = c.name();
    let asset = job.assets.join(format!("{name}.h5"));
    let hash = job.cases.inputs_hash(c);
    let case = job.root.join(&name);
    let record_path = case.join("teevtol-run.json");
    let reuse = match plan(job, c) {
        None => return Ok(ConditionResult::Skipped { asset }),
        Some(r) => r,
    };
    let record = match reuse {
        Some(r) => r,
        None => {
            job.cases.write_case(&job.root, c)?;
            run::clean_results(&case)?;
            link_mesh(&job.root, &case)?;
            let warm_from = match warm {
                Some(w) => match warm_start(&job.root.join(w.name()), &case, job.cases, c, w) {
                    Ok(()) => Some(w.name()),
                    Err(e) => {
                        let message = format!("warm start from {w} failed ({e}); starting cold");
                        on_event(WindsEvent::Note { condition: *c, message: &message });
                        None
                    }
                },
                None => None,
            };
            let p = &job.cases.params;
            on_event(WindsEvent::Solving {
                condition: *c,
                warm_from: warm_from.as_deref(),
                max_iterations: p.max_iterations,
            });
            let cfg = GateConfig::new(p.window, p.max_iterations, c.speed_ms as f64);
            let solved = run::solve(&case, job.cases.n_procs, &cfg, |pr| {
                on_event(WindsEvent::Iteration { condition: *c, iteration: pr.iteration, note: pr.note });
            });
            // The warm start rewrote 0/ (tracked for the shipped cases): back to the written text.
            job.cases.write_case(&job.root, c)?;
            let outcome = solved?;
            let rec = RunRecord {
                condition: name.clone(),
                inputs_sha256: hash.clone(),
                preset: job.cases.preset.name().into(),
                n_cfd_cells: n_cells,
                n_procs: job.cases.n_procs,
                warm_start_from: warm_from,
                outcome,
            };
            let text = serde_json::to_string(&rec).unwrap_or_default();
            crate::util::write_atomic(&record_path, text.as_bytes()).map_err(FoamError::io(&record_path))?;
            rec
        }
    };
    let criterion = match &record.outcome.verdict {
        Verdict::Converged(c) => c.clone(),
        Verdict::Diverged(why) => return Ok(ConditionResult::Failed { reason: why.clone() }),
        Verdict::Running => return Ok(ConditionResult::Failed { reason: "solver did not finish".into() }),
    };
    let meta = WindMeta {
        name: name.clone(),
        speed_ms: c.speed_ms as f64,
        direction_deg: c.direction_deg as f64,
        geometry_sha256: job.cases.geometry_sha256.clone(),
        openfoam_version: openfoam_version(&case),
        solver: "simpleFoam (steady RANS, standard k-epsilon, SIMPLEC, linearUpwind)".into(),
        n_cfd_cells: record.n_cfd_cells,
        iterations: record.outcome.iterations,
        converged: true,
        convergence_criterion: criterion.clone(),
        final_residuals: record.outcome.final_residuals.clone(),
        generator_version: format!("teevtol {}", env!("CARGO_PKG_VERSION")),
        created: chrono::Utc::now().to_rfc3339_opts(chrono::SecondsFormat::Secs, true),
    };
    let mut write = job.write.clone();
    write.extra_attrs.insert("inputs_sha256".into(), hash);
    write.extra_attrs.insert("preset".into(), job.cases.preset.name().into());
    write.extra_attrs.insert("solid_mask".into(), job.solid_source.clone());
    if let Some(w) = &record.warm_start_from {
        write.extra_attrs.insert("warm_start_from".into(), w.clone());
    }
    for (k, v) in job.cases.asset_attrs(c) {
        write.extra_attrs.insert(k, v);
    }
    import_case(&case, &job.grid, Some(&job.solid), meta, &asset, &write)?;
    Ok(ConditionResult::Written {
        asset,
        iterations: record.outcome.iterations,
        criterion,
        wall_s: record.outcome.wall_s,
        warm_from: record.warm_start_from,
    })
}

/// Reads a finished case (latest time), resamples it and writes the asset.
pub fn import_case(
    case: &Path,
    grid: &Grid,
    solid: Option<&[u8]>,
    meta: WindMeta,
    asset: &Path,
    write: &WriteOptions,
) -> Result<(), FoamError> {
    let cells = read::read_case(case, None)?;
    let field = resample::resample(&cells, grid, solid, meta);
    let mut write = write.clone();
    write.extra_attrs.insert("resample_method".into(), resample::METHOD.into());
    write.extra_attrs.insert("source_case".into(), format!("{} (time {})", case.display(), cells.time));
    wind::write_asset(asset, &field, &write)?;
    Ok(())
}

/// The OpenFOAM build from the solver log banner (`Build  : OPENFOAM=1912 patch=200626`).
pub fn openfoam_version(case: &Path) -> String {
    let text = std::fs::read_to_string(case.join("log.simpleFoam")).unwrap_or_default();
    text.lines()
        .take(40)
        .find_map(|l| l.strip_prefix("Build  :").map(|s| s.trim().to_string()))
        .unwrap_or_else(|| "unknown".into())
}

fn link_mesh(root: &Path, case: &Path) -> Result<(), FoamError> {
    let link = case.join("constant/polyMesh");
    if std::fs::symlink_metadata(&link).is_ok() {
        return Ok(());
    }
    let target = Path::new("../../").join(MESH_CASE).join("constant/polyMesh");
    if !root.join(MESH_CASE).join("constant/polyMesh/owner").is_file() {
        return Err(FoamError::Case {
            path: root.join(MESH_CASE),
            msg: "the shared mesh has not been built".into(),
        });
    }
    std::os::unix::fs::symlink(&target, &link).map_err(FoamError::io(&link))
}

/// Writes `case/0/{U,p,k,epsilon,nut}` from the latest result of `from`
/// scaled to this speed: U and ν_t by r, p and k by r², ε by r³
/// (r = speed ratio), the similarity scaling of the high-Reynolds RANS
/// solution. Boundary conditions stay this condition's own.
pub fn warm_start(
    from: &Path,
    case: &Path,
    cases: &CaseSet,
    c: &Condition,
    w: Condition,
) -> Result<(), FoamError> {
    let r = c.speed_ms as f64 / w.speed_ms as f64;
    let (_, t) = read::time_dirs(from).into_iter().rfind(|(t, _)| *t > 0.0).ok_or_else(|| {
        FoamError::Case { path: from.to_path_buf(), msg: "no reconstructed result to warm-start from".into() }
    })?;
    let files = cases.case_files(c);
    for (field, n_comp, scale) in
        [("U", 3, r), ("p", 1, r * r), ("k", 1, r * r), ("epsilon", 1, r * r * r), ("nut", 1, r)]
    {
        let vals = read::read_internal_field(&from.join(&t).join(field), n_comp, None)?;
        let key = format!("0/{field}");
        let text = files.get(key.as_str()).cloned().unwrap_or_default();
        let n = vals.len() / n_comp;
        let mut list = String::with_capacity(vals.len() * 16);
        let kind = if n_comp == 3 { "vector" } else { "scalar" };
        list.push_str(&format!("nonuniform List<{kind}>\n{n}\n(\n"));
        for chunk in vals.chunks_exact(n_comp) {
            if n_comp == 3 {
                list.push_str(&format!(
                    "({:e} {:e} {:e})\n",
                    chunk[0] * scale,
                    chunk[1] * scale,
                    chunk[2] * scale
                ));
            } else {
                list.push_str(&format!("{:e}\n", chunk[0] * scale));
            }
        }
        list.push(')');
        let Some(start) = text.find("internalField") else {
            return Err(FoamError::Case {
                path: case.join(&key),
                msg: "no internalField entry to replace".into(),
            });
        };
        let end = start + text[start..].find(';').unwrap_or(0);
        let new = format!("{}internalField   {}{}", &text[..start], list, &text[end..]);
        let p = case.join(&key);
        crate::util::write_atomic(&p, new.as_bytes()).map_err(FoamError::io(&p))?;
    }
    Ok(())
}
