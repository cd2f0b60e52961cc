//! Rows of a policy evaluation next to the planners, and their CSV /
//! Markdown / JSON forms (`teevtol eval` writes them, `teevtol report`
//! reads the JSON back).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::util::write_atomic;

use super::error::ReportError;

/// Planner references of one (field, OD) case.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Dijkstra energy-optimal path: (energy kJ, time s).
    pub dijkstra_energy: Option<(f64, f64)>,
    /// Dijkstra time-optimal path: (energy kJ, time s).
    pub dijkstra_time: Option<(f64, f64)>,
    /// Exact (energy kJ, time s) Pareto front, sorted by energy.
    pub pareto: Vec<(f64, f64)>,
}

impl Reference {
    /// Energy of the cheapest front point that is not slower than `time_s`
    /// (the front's energy at the policy's time); `None` if the policy is
    /// faster than every front point.
    pub fn front_energy_at(&self, time_s: f64) -> Option<f64> {
        self.pareto
            .iter()
            .filter(|(_, t)| *t <= time_s * (1.0 + 1e-12))
            .map(|(e, _)| *e)
            .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.min(e))))
    }
}

/// One evaluated episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalRow {
    /// Policy name (file stem, e.g. `energy`).
    pub policy: String,
    /// Strategy from the model metadata (`energy`, `time`, `all`, or `?`).
    pub strategy: String,
    pub field: String,
    pub od: String,
    pub od_class: String,
    pub success: bool,
    pub cause: String,
    pub energy_kj: f64,
    pub time_s: f64,
    pub steps: u32,
    pub path_m: f64,
    /// Moves that needed more airspeed than V_max (priced at V_max under
    /// the default "clamp" rule; a policy's such move ends its flight under
    /// "infeasible").
    #[serde(default)]
    pub capped_moves: u32,
    pub reference: Reference,
    /// Visited cells, origin first.
    pub cells: Vec<[usize; 3]>,
    /// Energy of each move, kJ (`cells.len() - 1` values).
    pub move_energy_kj: Vec<f64>,
    /// Which pairs of the OD set: `eval` (OD1-3), `pools` or `population`.
    #[serde(default)]
    pub pair_set: String,
    /// `trained`, `held-out` or `unseen` (for this row's policy).
    #[serde(default)]
    pub field_class: String,
    /// `on` (illegal actions masked), `off`, or `unmaskable` (masking was
    /// asked for, but the policy is an SB3 action output: flown unmasked).
    #[serde(default = "mask_off")]
    pub mask: String,
    /// For a failed flight: the move that ended it and what the policy saw.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crash: Option<Crash>,
}

fn mask_off() -> String {
    "off".into()
}

/// The failing step of a flight, for the crash analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Crash {
    /// Action index and its cell offset.
    pub action: usize,
    pub offset: [i8; 3],
    /// `axis` (one non-zero component), `diagonal-2`, `diagonal-3` or `stay`.
    pub move_kind: String,
    /// Cell the failing move started from, and its centre height (m).
    pub cell: [usize; 3],
    pub altitude_m: f64,
    /// Straight-line distance from that cell to the destination (m).
    pub dest_distance_m: f64,
    /// The observation's obstacle distance along each non-zero component
    /// of the move (m), in x, y, z order.
    pub axis_distances_m: Vec<f32>,
    /// Whether the observation showed the cell moved into as blocked: an
    /// axis move whose obstacle distance is half a cell (the neighbour's
    /// face). A diagonal move's target lies on none of the six rays.
    pub shown_in_obs: bool,
    /// Whether some component direction of the move was itself blocked
    /// (half-cell distance): a hint the observation did give.
    pub component_blocked: bool,
    /// Whether the pair's destination is a destination of a training pool pair.
    pub dest_in_pools: bool,
}

fn pct(x: f64, reference: f64) -> Option<f64> {
    (reference > 0.0).then(|| 100.0 * (x - reference) / reference)
}

impl EvalRow {
    /// Energy above Dijkstra-energy, % (successful episodes only).
    pub fn energy_gap_pct(&self) -> Option<f64> {
        self.success.then_some(())?;
        pct(self.energy_kj, self.reference.dijkstra_energy?.0)
    }

    /// Time above Dijkstra-time, %.
    pub fn time_gap_pct(&self) -> Option<f64> {
        self.success.then_some(())?;
        pct(self.time_s, self.reference.dijkstra_time?.1)
    }

    /// The gap in the policy's own objective: energy for `energy`, time for
    /// `time`, the mean of both for `all` (and unknown strategies).
    pub fn own_gap_pct(&self) -> Option<f64> {
        match self.strategy.as_str() {
            "energy" => self.energy_gap_pct(),
            "time" => self.time_gap_pct(),
            _ => Some((self.energy_gap_pct()? + self.time_gap_pct()?) / 2.0),
        }
    }

    /// Energy above the Pareto front at the policy's own time, %.
    pub fn pareto_gap_pct(&self) -> Option<f64> {
        self.success.then_some(())?;
        pct(self.energy_kj, self.reference.front_energy_at(self.time_s)?)
    }
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(String::new, |v| format!("{v:.digits$}"))
}

fn opt_md(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "–".to_string(), |v| format!("{v:.digits$}"))
}

/// The per-case CSV (one row per episode; paths are in the JSON).
pub fn to_csv(rows: &[EvalRow]) -> String {
    let mut s = String::from(
        "policy,strategy,field,od,od_class,success,cause,energy_kj,time_s,steps,path_m,\
         dijkstra_energy_kj,dijkstra_energy_time_s,dijkstra_time_energy_kj,dijkstra_time_s,\
         energy_gap_pct,time_gap_pct,pareto_points,pareto_energy_gap_pct,pair_set,field_class,mask,capped_moves\n",
    );
    for r in rows {
        let de = r.reference.dijkstra_energy;
        let dt = r.reference.dijkstra_time;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{:.4},{:.4},{},{:.2},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.policy,
            r.strategy,
            r.field,
            r.od,
            r.od_class,
            r.success,
            r.cause,
            r.energy_kj,
            r.time_s,
            r.steps,
            r.path_m,
            opt(de.map(|x| x.0), 4),
            opt(de.map(|x| x.1), 4),
            opt(dt.map(|x| x.0), 4),
            opt(dt.map(|x| x.1), 4),
            opt(r.energy_gap_pct(), 3),
            opt(r.time_gap_pct(), 3),
            r.reference.pareto.len(),
            opt(r.pareto_gap_pct(), 3),
            r.pair_set,
            r.field_class,
            r.mask,
            r.capped_moves,
        );
    }
    s
}

/// Success rate and mean own-objective gap per (policy, field).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MatrixCell {
    pub episodes: usize,
    pub successes: usize,
    pub gaps: Vec<f64>,
}

impl MatrixCell {
    pub fn success_rate(&self) -> f64 {
        if self.episodes == 0 {
            f64::NAN
        } else {
            self.successes as f64 / self.episodes as f64
        }
    }

    pub fn mean_gap(&self) -> Option<f64> {
        (!self.gaps.is_empty()).then(|| self.gaps.iter().sum::<f64>() / self.gaps.len() as f64)
    }
}

const MASKED_SUFFIX: &str = " (masked)";

/// Row key of the matrix: the policy, marked when flown with the mask.
fn matrix_key(r: &EvalRow) -> String {
    if r.mask == "on" {
        format!("{}{MASKED_SUFFIX}", r.policy)
    } else {
        r.policy.clone()
    }
}

/// The generalisation matrix: policy (`name (masked)` for masked flights)
/// → field → cell, in sorted order.
pub fn matrix(rows: &[EvalRow]) -> BTreeMap<String, BTreeMap<String, MatrixCell>> {
    let mut m: BTreeMap<String, BTreeMap<String, MatrixCell>> = BTreeMap::new();
    for r in rows {
        let c = m.entry(matrix_key(r)).or_default().entry(r.field.clone()).or_default();
        c.episodes += 1;
        c.successes += usize::from(r.success);
        if let Some(g) = r.own_gap_pct() {
            c.gaps.push(g);
        }
    }
    m
}

/// Markdown: the per-case table and the policy × field matrix.
///
/// `training_fields` maps a policy to the fields it was trained on (from
/// the ONNX metadata), so that the matrix can mark held-out fields.
pub fn to_markdown(rows: &[EvalRow], training_fields: &BTreeMap<String, Vec<String>>) -> String {
    let mut s = String::from("# Policy evaluation\n\n");
    if rows.iter().any(|r| !r.field_class.is_empty()) {
        s.push_str("## Per policy × field class\n\n");
        s.push_str(&super::population::summary_markdown(&super::population::summarise(rows)));
        s.push('\n');
    }
    if rows.len() > MAX_CASE_ROWS {
        let _ = writeln!(
            s,
            "{} episodes: the per-case table is in eval.csv (Markdown lists it up to {MAX_CASE_ROWS}).\n",
            rows.len()
        );
        s.push_str(&matrix_markdown(rows, training_fields));
        return s;
    }
    s.push_str(
        "Energy in kJ, time in s. Gaps are relative to the Dijkstra optimum of the same objective \
         (successful episodes only); the Pareto gap is the energy above the exact energy/time front \
         at the policy's own flight time.\n\n",
    );
    s.push_str(
        "| policy | field | OD | success | cause | energy | time | Dijkstra-energy | Dijkstra-time | \
         energy gap % | time gap % | Pareto gap % |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.2} | {:.2} | {} | {} | {} | {} | {} |",
            r.policy,
            r.field,
            r.od,
            if r.success { "yes" } else { "no" },
            r.cause,
            r.energy_kj,
            r.time_s,
            opt_md(r.reference.dijkstra_energy.map(|x| x.0), 2),
            opt_md(r.reference.dijkstra_time.map(|x| x.1), 2),
            opt_md(r.energy_gap_pct(), 2),
            opt_md(r.time_gap_pct(), 2),
            opt_md(r.pareto_gap_pct(), 2),
        );
    }
    s.push('\n');
    s.push_str(&matrix_markdown(rows, training_fields));
    s
}

/// Episodes up to which eval.md lists every case.
const MAX_CASE_ROWS: usize = 500;

/// The policy × field matrix section.
pub fn matrix_markdown(rows: &[EvalRow], training_fields: &BTreeMap<String, Vec<String>>) -> String {
    let mut s = String::new();
    s.push_str("## Generalisation: policy × field\n\n");
    s.push_str(
        "Success rate over the evaluation ODs and, in brackets, the mean gap in the policy's own \
         objective (energy, time, or the mean of both for `all`). `*` marks a field the policy \
         was trained on.\n\n",
    );
    let m = matrix(rows);
    let mut fields: Vec<&String> = m.values().flat_map(|f| f.keys()).collect();
    fields.sort();
    fields.dedup();
    s.push_str("| policy |");
    for f in &fields {
        let _ = write!(s, " {f} |");
    }
    s.push_str("\n|---|");
    s.push_str(&"---|".repeat(fields.len()));
    s.push('\n');
    for (p, row) in &m {
        let trained = training_fields.get(p.trim_end_matches(MASKED_SUFFIX));
        let _ = write!(s, "| {p} |");
        for f in &fields {
            let mark = if trained.is_some_and(|t| t.iter().any(|x| x == *f)) { "*" } else { "" };
            match row.get(*f) {
                Some(c) => {
                    let _ =
                        write!(s, " {:.0}%{mark} ({}) |", 100.0 * c.success_rate(), opt_md(c.mean_gap(), 1));
                }
                None => s.push_str(" |"),
            }
        }
        s.push('\n');
    }
    s
}

/// Everything of one evaluation run, as written to `eval.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EvalRun {
    pub schema: String,
    /// Policy name → fields it was trained on (ONNX metadata).
    pub training_fields: BTreeMap<String, Vec<String>>,
    /// Policy name → output form found in the model.
    pub forms: BTreeMap<String, String>,
    pub mode: String,
    pub seed: u64,
    /// Grid origin and spacing, for plotting cells in metres.
    pub origin: [f64; 3],
    pub spacing: [f64; 3],
    pub rows: Vec<EvalRow>,
    pub wall_s: f64,
    /// What the run says about itself (e.g. a policy that cannot be masked).
    #[serde(default)]
    pub notes: Vec<String>,
    pub ort_calls: u64,
    pub steps: u32,
}

pub const EVAL_SCHEMA: &str = "teevtol-eval/1";

impl EvalRun {
    /// Writes `eval.csv`, `eval.md`, `eval.json` into `dir` (atomically).
    ///
    /// # Errors
    /// [`ReportError::Write`] naming the file.
    pub fn write(&self, dir: &Path) -> Result<(), ReportError> {
        let werr = |path: &Path, e: &dyn std::fmt::Display| ReportError::Write {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        std::fs::create_dir_all(dir).map_err(|e| werr(dir, &e))?;
        let csv = dir.join("eval.csv");
        write_atomic(&csv, to_csv(&self.rows).as_bytes()).map_err(|e| werr(&csv, &e))?;
        let md = dir.join("eval.md");
        write_atomic(&md, to_markdown(&self.rows, &self.training_fields).as_bytes())
            .map_err(|e| werr(&md, &e))?;
        let js = dir.join("eval.json");
        let text = serde_json::to_string(self).map_err(|e| werr(&js, &e))?;
        write_atomic(&js, text.as_bytes()).map_err(|e| werr(&js, &e))
    }

    /// Reads an `eval.json`.
    ///
    /// # Errors
    /// Unreadable file, bad JSON (with line/column) or a foreign schema.
    pub fn read(path: &Path) -> Result<Self, ReportError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| ReportError::Read { path: path.to_path_buf(), source })?;
        let run: EvalRun = serde_json::from_str(&text).map_err(|e| ReportError::Parse {
            path: path.to_path_buf(),
            message: format!("line {} column {}: {e}", e.line(), e.column()),
        })?;
        if run.schema != EVAL_SCHEMA {
            return Err(ReportError::Parse {
                path: path.to_path_buf(),
                message: format!("schema: expected {EVAL_SCHEMA}, found {:?}", run.schema),
            });
        }
        Ok(run)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(strategy: &str, success: bool, e: f64, t: f64) -> EvalRow {
        EvalRow {
            policy: strategy.into(),
            strategy: strategy.into(),
            field: "D000-S04".into(),
            od: "OD1".into(),
            od_class: "far".into(),
            success,
            cause: if success { "success" } else { "collision" }.into(),
            energy_kj: e,
            time_s: t,
            steps: 10,
            path_m: 100.0,
            capped_moves: 0,
            reference: Reference {
                dijkstra_energy: Some((100.0, 90.0)),
                dijkstra_time: Some((120.0, 80.0)),
                pareto: vec![(100.0, 90.0), (110.0, 85.0), (120.0, 80.0)],
            },
            cells: vec![[0, 0, 0], [1, 0, 0]],
            move_energy_kj: vec![e],
            pair_set: "eval".into(),
            field_class: "trained".into(),
            mask: "off".into(),
            crash: None,
        }
    }

    #[test]
    fn gaps_are_relative_to_the_right_optimum() {
        let r = row("energy", true, 105.0, 88.0);
        assert!((r.energy_gap_pct().unwrap() - 5.0).abs() < 1e-12);
        assert!((r.time_gap_pct().unwrap() - 10.0).abs() < 1e-12);
        assert_eq!(r.own_gap_pct(), r.energy_gap_pct());
        // Front at t = 88 s: the cheapest point with t ≤ 88 is (110, 85).
        assert!((r.pareto_gap_pct().unwrap() - (105.0 - 110.0) / 110.0 * 100.0).abs() < 1e-12);
        let all = row("all", true, 105.0, 88.0);
        assert!((all.own_gap_pct().unwrap() - 7.5).abs() < 1e-12);
        assert_eq!(row("energy", false, 105.0, 88.0).energy_gap_pct(), None);
    }

    #[test]
    fn front_energy_at_a_time_faster_than_the_front_is_none() {
        assert_eq!(row("time", true, 1.0, 1.0).reference.front_energy_at(79.0), None);
    }

    #[test]
    fn matrix_counts_successes_and_marks_training_fields() {
        let rows = vec![row("energy", true, 105.0, 88.0), row("energy", false, 0.0, 0.0)];
        let m = matrix(&rows);
        let c = &m["energy"]["D000-S04"];
        assert_eq!((c.episodes, c.successes), (2, 1));
        let md = to_markdown(&rows, &BTreeMap::from([("energy".into(), vec!["D000-S04".into()])]));
        assert!(md.contains("| energy | 50%* (5.0) |"), "{md}");
    }

    #[test]
    fn json_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let run = EvalRun {
            schema: EVAL_SCHEMA.into(),
            rows: vec![row("time", true, 1.0, 2.0)],
            ..Default::default()
        };
        run.write(dir.path()).unwrap();
        assert_eq!(EvalRun::read(&dir.path().join("eval.json")).unwrap(), run);
        let csv = std::fs::read_to_string(dir.path().join("eval.csv")).unwrap();
        assert_eq!(csv.lines().count(), 2);
    }
}
