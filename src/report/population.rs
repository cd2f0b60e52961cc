//! Claims about a policy on many pairs: per policy × field class × mask,
//! success with a 95 % Wilson interval, failure causes, the own-objective
//! gap and the gap to the exact Pareto front (mean, median, p95), and the
//! crash analysis of the failed flights.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::eval_table::EvalRow;

/// z of a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Wilson score interval of `k` successes in `n` trials (as fractions);
/// (NaN, NaN) for n = 0.
pub fn wilson(k: usize, n: usize, z: f64) -> (f64, f64) {
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// Mean, median and 95th percentile (nearest rank) of a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    pub n: usize,
    pub mean: f64,
    pub median: f64,
    pub p95: f64,
}

impl Spread {
    pub fn of(values: &[f64]) -> Option<Spread> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let rank = |q: f64| v[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
        let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
        Some(Spread { n, mean: v.iter().sum::<f64>() / n as f64, median, p95: rank(0.95) })
    }
}

/// One line of the population table.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassSummary {
    pub policy: String,
    pub strategy: String,
    pub field_class: String,
    pub mask: String,
    pub episodes: usize,
    pub successes: usize,
    pub fields: usize,
    /// Failures by cause.
    pub causes: BTreeMap<String, usize>,
    pub own_gap: Option<Spread>,
    /// Energy above the front at the flight's own time, over the successful
    /// flights whose pair had its front computed.
    pub front_gap: Option<Spread>,
}

impl ClassSummary {
    pub fn wilson(&self) -> (f64, f64) {
        wilson(self.successes, self.episodes, Z95)
    }
}

const CLASS_ORDER: [&str; 3] = ["trained", "held-out", "unseen"];

fn class_rank(c: &str) -> usize {
    CLASS_ORDER.iter().position(|x| *x == c).unwrap_or(CLASS_ORDER.len())
}

/// Groups rows by (policy, field class, mask), in class order.
pub fn summarise(rows: &[EvalRow]) -> Vec<ClassSummary> {
    let mut groups: BTreeMap<(String, usize, String, String), Vec<&EvalRow>> = BTreeMap::new();
    for r in rows {
        let key = (r.policy.clone(), class_rank(&r.field_class), r.field_class.clone(), r.mask.clone());
        groups.entry(key).or_default().push(r);
    }
    groups
        .into_iter()
        .map(|((policy, _, field_class, mask), rs)| {
            let mut causes = BTreeMap::new();
            for r in rs.iter().filter(|r| !r.success) {
                *causes.entry(r.cause.clone()).or_insert(0) += 1;
            }
            let mut fields: Vec<&str> = rs.iter().map(|r| r.field.as_str()).collect();
            fields.sort_unstable();
            fields.dedup();
            let own: Vec<f64> = rs.iter().filter_map(|r| r.own_gap_pct()).collect();
            let front: Vec<f64> = rs.iter().filter_map(|r| r.pareto_gap_pct()).collect();
            ClassSummary {
                strategy: rs[0].strategy.clone(),
                policy,
                field_class,
                mask,
                episodes: rs.len(),
                successes: rs.iter().filter(|r| r.success).count(),
                fields: fields.len(),
                causes,
                own_gap: Spread::of(&own),
                front_gap: Spread::of(&front),
            }
        })
        .collect()
}

fn spread_cells(s: Option<Spread>) -> String {
    s.map_or_else(|| "– | – | –".into(), |s| format!("{:.2} | {:.2} | {:.2}", s.mean, s.median, s.p95))
}

/// The table: success [95 % Wilson], failures by cause, own-objective and
/// front gaps (mean | median | p95, %).
pub fn summary_markdown(s: &[ClassSummary]) -> String {
    let mut out = String::from(
        "Success with its 95 % Wilson interval; failures by cause; gaps over the successful flights, % \
         (own objective: energy for `energy`, time for `time`, the mean of both for `all`, against the \
         Dijkstra optimum; front: energy above the exact Pareto front at the flight's own time, over the \
         flights whose front was computed, n given). mask `on`: moves into solid or out-of-grid cells get \
         logit −∞; `unmaskable`: an SB3 action output, flown unmasked.\n\n\
         | policy | field class | mask | fields | success | 95 % CI | failures | own gap mean | median | p95 \
         | front gap n | mean | median | p95 |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in s {
        let (lo, hi) = c.wilson();
        let fails = if c.causes.is_empty() {
            "–".to_string()
        } else {
            c.causes.iter().map(|(k, v)| format!("{k} {v}")).collect::<Vec<_>>().join(", ")
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {}/{} ({:.1} %) | [{:.1}, {:.1}] % | {} | {} | {} | {} |",
            c.policy,
            if c.field_class.is_empty() { "?" } else { &c.field_class },
            c.mask,
            c.fields,
            c.successes,
            c.episodes,
            100.0 * c.successes as f64 / c.episodes.max(1) as f64,
            100.0 * lo,
            100.0 * hi,
            fails,
            spread_cells(c.own_gap),
            c.front_gap.map_or(0, |g| g.n),
            spread_cells(c.front_gap),
        );
    }
    out
}

/// Moves at the end of a failed flight looked at for a loop.
const LOOP_TAIL: usize = 100;

/// True when the flight's last [`LOOP_TAIL`] moves shuttle between at most
/// two cells: a greedy policy whose best move from A is B and from B is A
/// (the observation does not change otherwise), which ends at the step
/// limit or with the battery empty.
pub fn ends_in_two_cell_loop(cells: &[[usize; 3]]) -> bool {
    if cells.len() <= LOOP_TAIL {
        return false;
    }
    let tail = &cells[cells.len() - LOOP_TAIL - 1..];
    let first = tail[0];
    let other = tail.iter().find(|&&c| c != first).copied().unwrap_or(first);
    tail.iter().all(|&c| c == first || c == other)
}

/// Crash analysis of the failed flights, per policy and mask: which moves
/// crash (axis-aligned or diagonal), at which height, how near the
/// destination, whether the observation showed the obstacle.
pub fn crash_markdown(rows: &[EvalRow], spacing_m: f64) -> String {
    let mut groups: BTreeMap<(String, String), Vec<&EvalRow>> = BTreeMap::new();
    for r in rows.iter().filter(|r| !r.success) {
        groups.entry((r.policy.clone(), r.mask.clone())).or_default().push(r);
    }
    let mut out = String::from(
        "Per failed flight, the move that ended it. axis / diag-2 / diag-3: moves with 1 / 2 / 3 non-zero \
         components; shown: an axis move whose obstacle distance in the observation was half a cell (the \
         blocked neighbour's face); hint: some component direction of the move was itself blocked; near \
         dest: within 3 cells of the destination; dest in pools: the destination is a training-pool \
         destination; 2-cell loop: the last 100 moves shuttle between two cells (greedy A -> B -> A).\n\n\
         | policy | mask | failures | causes | axis | diag-2 | diag-3 | shown | hint | \
         altitude (m): min / median / max | near dest | dest in pools | 2-cell loop |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for ((policy, mask), rs) in &groups {
        let crashes: Vec<_> = rs.iter().filter_map(|r| r.crash.as_ref()).collect();
        let count = |k: &str| crashes.iter().filter(|c| c.move_kind == k).count();
        let mut causes: BTreeMap<&str, usize> = BTreeMap::new();
        for r in rs {
            *causes.entry(r.cause.as_str()).or_insert(0) += 1;
        }
        let alt: Vec<f64> = crashes.iter().map(|c| c.altitude_m).collect();
        let alt_s = Spread::of(&alt).map_or("–".into(), |_| {
            let mut a = alt.clone();
            a.sort_by(f64::total_cmp);
            format!("{:.0} / {:.0} / {:.0}", a[0], a[a.len() / 2], a[a.len() - 1])
        });
        let _ = writeln!(
            out,
            "| {policy} | {mask} | {} | {} | {} | {} | {} | {} | {} | {alt_s} | {} | {} | {} |",
            rs.len(),
            causes.iter().map(|(k, v)| format!("{k} {v}")).collect::<Vec<_>>().join(", "),
            count("axis"),
            count("diagonal-2"),
            count("diagonal-3"),
            crashes.iter().filter(|c| c.shown_in_obs).count(),
            crashes.iter().filter(|c| c.component_blocked).count(),
            crashes.iter().filter(|c| c.dest_distance_m <= 3.0 * spacing_m + 1e-9).count(),
            crashes.iter().filter(|c| c.dest_in_pools).count(),
            rs.iter().filter(|r| ends_in_two_cell_loop(&r.cells)).count(),
        );
    }
    if groups.is_empty() {
        out.push_str("| – | – | 0 | – | – | – | – | – | – | – | – | – | – |\n");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_the_textbook_values() {
        // 95 % Wilson interval of 8/10: [0.4902, 0.9433] (e.g. Newcombe 1998).
        let (lo, hi) = wilson(8, 10, Z95);
        assert!((lo - 0.4902).abs() < 1e-4 && (hi - 0.9433).abs() < 1e-4, "{lo} {hi}");
        let (lo, hi) = wilson(0, 20, Z95);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.1611).abs() < 1e-4, "{hi}");
        let (lo, hi) = wilson(300, 300, Z95);
        assert!((hi - 1.0).abs() < 1e-12 && (lo - 0.98736).abs() < 1e-4, "{lo} {hi}");
    }

    #[test]
    fn a_two_cell_loop_is_told_from_circling_and_from_short_flights() {
        let (a, b, c) = ([1, 1, 0], [2, 1, 0], [2, 2, 0]);
        let mut shuttle = vec![[0, 0, 0]; 5];
        shuttle.extend((0..LOOP_TAIL + 1).map(|i| if i % 2 == 0 { a } else { b }));
        assert!(ends_in_two_cell_loop(&shuttle));
        let circle: Vec<_> = (0..LOOP_TAIL + 6).map(|i| [a, b, c][i % 3]).collect();
        assert!(!ends_in_two_cell_loop(&circle));
        assert!(!ends_in_two_cell_loop(&shuttle[..LOOP_TAIL]));
        // Hovering in one cell counts (at most two cells).
        assert!(ends_in_two_cell_loop(&vec![a; LOOP_TAIL + 1]));
    }

    #[test]
    fn spread_uses_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let s = Spread::of(&v).unwrap();
        assert_eq!((s.n, s.mean, s.median, s.p95), (100, 50.5, 50.5, 95.0));
        assert_eq!(Spread::of(&[f64::NAN]), None);
        assert_eq!(Spread::of(&[3.0]).unwrap().p95, 3.0);
    }
}
