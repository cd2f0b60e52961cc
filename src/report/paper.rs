//! The paper's Table I, Table II and t-tests, rebuilt from an evaluation run
//! of the three shipped policies (`energy`, `time`, `all`).
//!
//! Table I "Ours' diff. (%)" follows the paper's numbers: (Ours-all −
//! Ours-energy) / Ours-all for energy, (Ours-all − Ours-time) / Ours-all for
//! time (e.g. its D0-4 OD1: (127.67 − 122.78) / 127.67 = 3.83 %).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::eval_table::EvalRow;
use super::stats::{t_test, TTest, TTestKind};

/// The paper's fields (Table I rows) in its order, as asset names.
pub const TABLE1_FIELDS: [&str; 6] = ["D000-S04", "D090-S04", "D180-S04", "D270-S04", "D000-S08", "D000-S12"];
/// Table II's fields (the example-path figure's).
pub const TABLE2_FIELDS: [&str; 3] = ["D000-S04", "D090-S04", "D180-S04"];

/// The paper's short name of an asset name: D090-S08 → D90-8.
pub fn paper_name(field: &str) -> String {
    let parse = || -> Option<String> {
        let (d, s) = field.split_once('-')?;
        let d: u32 = d.strip_prefix('D')?.parse().ok()?;
        let s: u32 = s.strip_prefix('S')?.parse().ok()?;
        Some(format!("D{d}-{s}"))
    };
    parse().unwrap_or_else(|| field.to_string())
}

/// One (field, OD) row of Table I; `None` where that policy failed or the
/// planner found no path.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table1Row {
    pub field: String,
    pub od: String,
    pub dijkstra_energy_kj: Option<f64>,
    pub ours_energy_kj: Option<f64>,
    pub all_energy_kj: Option<f64>,
    pub dijkstra_time_s: Option<f64>,
    pub ours_time_s: Option<f64>,
    pub all_time_s: Option<f64>,
    /// Causes of failed episodes, for the notes under the table.
    pub failures: Vec<String>,
    /// Whether the energy, time and all policies were evaluated on this case.
    pub evaluated: [bool; 3],
}

impl Table1Row {
    pub fn energy_diff_pct(&self) -> Option<f64> {
        let (o, a) = (self.ours_energy_kj?, self.all_energy_kj?);
        Some(100.0 * (a - o) / a)
    }

    pub fn time_diff_pct(&self) -> Option<f64> {
        let (o, a) = (self.ours_time_s?, self.all_time_s?);
        Some(100.0 * (a - o) / a)
    }
}

/// Index of rows by (policy strategy, field, od).
fn index(rows: &[EvalRow]) -> BTreeMap<(String, String, String), &EvalRow> {
    rows.iter().map(|r| ((r.strategy.clone(), r.field.clone(), r.od.clone()), r)).collect()
}

/// Table I over `fields` × every OD present in the run.
pub fn table1(rows: &[EvalRow], fields: &[&str]) -> Vec<Table1Row> {
    let idx = index(rows);
    let mut ods: Vec<String> = rows.iter().map(|r| r.od.clone()).collect();
    ods.sort();
    ods.dedup();
    let mut out = Vec::new();
    for f in fields {
        for od in &ods {
            let get = |s: &str| idx.get(&(s.to_string(), f.to_string(), od.clone())).copied();
            let (e, t, a) = (get("energy"), get("time"), get("all"));
            if e.is_none() && t.is_none() && a.is_none() {
                continue;
            }
            let reference = e.or(t).or(a).map(|r| &r.reference);
            let mut failures = Vec::new();
            for (name, r) in [("Ours-energy", e), ("Ours-time", t), ("Ours-all", a)] {
                match r {
                    Some(r) if !r.success => failures.push(format!("{name}: {}", r.cause)),
                    _ => {}
                }
            }
            out.push(Table1Row {
                field: f.to_string(),
                od: od.clone(),
                dijkstra_energy_kj: reference.and_then(|r| r.dijkstra_energy).map(|x| x.0),
                ours_energy_kj: ok(e).map(|r| r.energy_kj),
                all_energy_kj: ok(a).map(|r| r.energy_kj),
                dijkstra_time_s: reference.and_then(|r| r.dijkstra_time).map(|x| x.1),
                ours_time_s: ok(t).map(|r| r.time_s),
                all_time_s: ok(a).map(|r| r.time_s),
                failures,
                evaluated: [e.is_some(), t.is_some(), a.is_some()],
            });
        }
    }
    out
}

fn ok(r: Option<&EvalRow>) -> Option<&EvalRow> {
    r.filter(|r| r.success)
}

fn cell(x: Option<f64>) -> String {
    x.map_or_else(|| "fail".to_string(), |v| format!("{v:.2}"))
}

/// A policy's value: the number, `fail`, or `–` when it was not evaluated.
fn cell_of(x: Option<f64>, evaluated: bool) -> String {
    if evaluated {
        cell(x)
    } else {
        "–".to_string()
    }
}

fn cell_pct(x: Option<f64>) -> String {
    x.map_or_else(|| "–".to_string(), |v| format!("{v:.2}"))
}

/// How a Table I value column is shown in Markdown.
#[derive(Clone, Copy, Debug)]
enum Shown {
    /// A planner's value: the number or `fail`.
    Planner,
    /// A policy's value, `–` when the policy (index into
    /// [`Table1Row::evaluated`]) was not in the run.
    Policy(usize),
    /// A percentage difference: the number or `–`.
    Diff,
}

/// One value column of Table I: its Markdown header, its CSV name, how the
/// Markdown shows it and the value.
struct Column {
    header: &'static str,
    csv: &'static str,
    shown: Shown,
    value: fn(&Table1Row) -> Option<f64>,
}

/// Table I's value columns after field and OD, in the paper's order: the
/// one list that the Markdown and the CSV forms both write.
const TABLE1_COLUMNS: [Column; 8] = [
    Column {
        header: "Dijkstra-energy",
        csv: "dijkstra_energy_kj",
        shown: Shown::Planner,
        value: |r| r.dijkstra_energy_kj,
    },
    Column {
        header: "Ours-energy",
        csv: "ours_energy_kj",
        shown: Shown::Policy(0),
        value: |r| r.ours_energy_kj,
    },
    Column {
        header: "Ours-all",
        csv: "ours_all_energy_kj",
        shown: Shown::Policy(2),
        value: |r| r.all_energy_kj,
    },
    Column {
        header: "Ours' diff. (%)",
        csv: "energy_diff_pct",
        shown: Shown::Diff,
        value: Table1Row::energy_diff_pct,
    },
    Column {
        header: "Dijkstra-time",
        csv: "dijkstra_time_s",
        shown: Shown::Planner,
        value: |r| r.dijkstra_time_s,
    },
    Column { header: "Ours-time", csv: "ours_time_s", shown: Shown::Policy(1), value: |r| r.ours_time_s },
    Column { header: "Ours-all", csv: "ours_all_time_s", shown: Shown::Policy(2), value: |r| r.all_time_s },
    Column {
        header: "Ours' diff. (%)",
        csv: "time_diff_pct",
        shown: Shown::Diff,
        value: Table1Row::time_diff_pct,
    },
];

/// Table I as Markdown (the paper's column layout).
pub fn table1_markdown(t: &[Table1Row]) -> String {
    let mut s = String::from("| Wind field | OD |");
    for c in &TABLE1_COLUMNS {
        let _ = write!(s, " {} |", c.header);
    }
    s.push_str("\n|---|---|");
    s.push_str(&"---|".repeat(TABLE1_COLUMNS.len()));
    s.push('\n');
    for r in t {
        let _ = write!(s, "| {} | {} |", paper_name(&r.field), r.od);
        for c in &TABLE1_COLUMNS {
            let v = (c.value)(r);
            let text = match c.shown {
                Shown::Planner => cell(v),
                Shown::Policy(p) => cell_of(v, r.evaluated[p]),
                Shown::Diff => cell_pct(v),
            };
            let _ = write!(s, " {text} |");
        }
        s.push('\n');
    }
    let notes: Vec<String> = t
        .iter()
        .filter(|r| !r.failures.is_empty())
        .map(|r| format!("{} {}: {}", paper_name(&r.field), r.od, r.failures.join(", ")))
        .collect();
    if !notes.is_empty() {
        s.push_str("\nFailed episodes (`fail` above; `–`: policy not in the run): ");
        s.push_str(&notes.join("; "));
        s.push('\n');
    }
    s
}

/// Table I as CSV.
pub fn table1_csv(t: &[Table1Row]) -> String {
    let o = |x: Option<f64>| x.map_or_else(String::new, |v| format!("{v:.4}"));
    let mut s = String::from("field,od");
    for c in &TABLE1_COLUMNS {
        let _ = write!(s, ",{}", c.csv);
    }
    s.push('\n');
    for r in t {
        let _ = write!(s, "{},{}", paper_name(&r.field), r.od);
        for c in &TABLE1_COLUMNS {
            let _ = write!(s, ",{}", o((c.value)(r)));
        }
        s.push('\n');
    }
    s
}

/// Table II: energy and time of each policy on one OD of each field.
pub fn table2_markdown(rows: &[EvalRow], fields: &[&str], od: &str) -> String {
    let idx = index(rows);
    let mut s = format!("OD {od}; energy in kJ, time in s.\n\n| Method |");
    for f in fields {
        let _ = write!(s, " {} Energy | {} Time |", paper_name(f), paper_name(f));
    }
    s.push_str("\n|---|");
    s.push_str(&"---|---|".repeat(fields.len()));
    s.push('\n');
    for (label, strategy) in [("Ours-energy", "energy"), ("Ours-time", "time"), ("Ours-all", "all")] {
        let _ = write!(s, "| {label} |");
        for f in fields {
            match idx.get(&(strategy.to_string(), f.to_string(), od.to_string())) {
                Some(r) if r.success => {
                    let _ = write!(s, " {:.2} | {:.2} |", r.energy_kj, r.time_s);
                }
                Some(r) => {
                    let _ = write!(s, " fail ({}) | |", r.cause);
                }
                None => s.push_str(" – | – |"),
            }
        }
        s.push('\n');
    }
    s
}

/// One of the paper's four comparisons with both tests.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    pub label: String,
    pub student: Option<TTest>,
    pub welch: Option<TTest>,
}

/// The paper's four unpaired comparisons over Table I's rows (each sample
/// holds the values that exist, i.e. successful episodes).
pub fn comparisons(t: &[Table1Row]) -> Vec<Comparison> {
    let col = |f: fn(&Table1Row) -> Option<f64>| t.iter().filter_map(f).collect::<Vec<f64>>();
    let pairs: [(&str, Vec<f64>, Vec<f64>); 4] = [
        ("Energy: Dijkstra-energy vs Ours-energy", col(|r| r.dijkstra_energy_kj), col(|r| r.ours_energy_kj)),
        ("Energy: Ours-energy vs Ours-all", col(|r| r.ours_energy_kj), col(|r| r.all_energy_kj)),
        ("Time: Dijkstra-time vs Ours-time", col(|r| r.dijkstra_time_s), col(|r| r.ours_time_s)),
        ("Time: Ours-time vs Ours-all", col(|r| r.ours_time_s), col(|r| r.all_time_s)),
    ];
    pairs
        .into_iter()
        .map(|(label, a, b)| Comparison {
            label: label.to_string(),
            student: t_test(&a, &b, TTestKind::Student),
            welch: t_test(&a, &b, TTestKind::Welch),
        })
        .collect()
}

/// The t-test table as Markdown (mean difference = first − second).
pub fn comparisons_markdown(c: &[Comparison]) -> String {
    let mut s = String::from(
        "| comparison (A vs B) | test | n A / n B | mean diff. A − B | 95 % CI | t | df | two-tailed p |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for x in c {
        for (name, t) in [("Student", &x.student), ("Welch", &x.welch)] {
            match t {
                Some(t) => {
                    let _ = writeln!(
                        s,
                        "| {} | {name} | {} / {} | {:.2} | [{:.2}, {:.2}] | {:.3} | {:.1} | {:.4} |",
                        x.label, t.n_a, t.n_b, t.mean_diff, t.ci95.0, t.ci95.1, t.t, t.df, t.p
                    );
                }
                None => {
                    let _ = writeln!(
                        s,
                        "| {} | {name} | – | – | – | – | – | undefined (too few values) |",
                        x.label
                    );
                }
            }
        }
    }
    s
}

/// Mean Pareto gap (energy above the front at the policy's time) per policy
/// over `fields`, with the number of successful episodes it averages.
pub fn pareto_summary(rows: &[EvalRow], fields: &[&str]) -> Vec<(String, usize, Option<f64>, usize)> {
    let mut by: BTreeMap<String, (usize, Vec<f64>, usize)> = BTreeMap::new();
    for r in rows.iter().filter(|r| fields.contains(&r.field.as_str())) {
        let e = by.entry(r.strategy.clone()).or_default();
        e.0 += 1;
        if let Some(g) = r.pareto_gap_pct() {
            e.1.push(g);
            if g <= 1e-6 {
                e.2 += 1;
            }
        }
    }
    by.into_iter()
        .map(|(s, (n, g, on))| {
            let mean = (!g.is_empty()).then(|| g.iter().sum::<f64>() / g.len() as f64);
            (s, n, mean, on)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_names() {
        assert_eq!(paper_name("D090-S08"), "D90-8");
        assert_eq!(paper_name("D000-S04"), "D0-4");
        assert_eq!(paper_name("custom"), "custom");
    }

    #[test]
    fn table1_columns_in_the_papers_order() {
        let r = Table1Row {
            field: "D000-S04".into(),
            od: "OD1".into(),
            dijkstra_energy_kj: Some(120.0),
            ours_energy_kj: None,
            all_energy_kj: Some(130.0),
            dijkstra_time_s: Some(80.0),
            ours_time_s: Some(90.0),
            all_time_s: None,
            failures: vec![],
            evaluated: [true, true, false],
        };
        assert_eq!(
            table1_markdown(std::slice::from_ref(&r)),
            "| Wind field | OD | Dijkstra-energy | Ours-energy | Ours-all | Ours' diff. (%) | Dijkstra-time | \
             Ours-time | Ours-all | Ours' diff. (%) |\n|---|---|---|---|---|---|---|---|---|---|\n\
             | D0-4 | OD1 | 120.00 | fail | – | – | 80.00 | 90.00 | – | – |\n"
        );
        assert_eq!(
            table1_csv(&[r]),
            "field,od,dijkstra_energy_kj,ours_energy_kj,ours_all_energy_kj,energy_diff_pct,\
             dijkstra_time_s,ours_time_s,ours_all_time_s,time_diff_pct\n\
             D0-4,OD1,120.0000,,130.0000,,80.0000,90.0000,,\n"
        );
    }

    #[test]
    fn diff_follows_the_papers_definition() {
        let r = Table1Row {
            ours_energy_kj: Some(122.78),
            all_energy_kj: Some(127.67),
            ours_time_s: Some(87.47),
            all_time_s: Some(92.30),
            ..Default::default()
        };
        assert!((r.energy_diff_pct().unwrap() - 3.83).abs() < 0.005);
        assert!((r.time_diff_pct().unwrap() - 5.23).abs() < 0.005);
    }
}
