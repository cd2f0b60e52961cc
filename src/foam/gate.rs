//! The convergence gate, fed one SIMPLE iteration at a time (pure logic; the
//! runner feeds it from the solver log and the probe file).
//!
//! Converged when either
//! 1. every scaled initial residual (Ux Uy Uz p k epsilon) is below 1e-5, or
//! 2. the paper's criterion, the area-averaged k on the top patch changing by
//!    less than 0.1 % over the window, holds together with the stronger
//!    signal inside the city: U at every probe changes by less than 0.5 %
//!    over the same window, relative to max(|U_probe|, 10 % of the inflow
//!    speed) so that near-stagnant probes do not demand absolute zero.
//!
//! Diverged on a non-finite residual/value, or a probe speed above 5× the
//! inflow speed.

use std::collections::BTreeMap;

/// Gate thresholds.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct GateConfig {
    pub residual_tol: f64,
    pub tke_rel_tol: f64,
    pub probe_rel_tol: f64,
    pub window: usize,
    pub max_iterations: usize,
    pub inflow_speed_ms: f64,
}

impl GateConfig {
    pub fn new(window: usize, max_iterations: usize, inflow_speed_ms: f64) -> GateConfig {
        GateConfig {
            residual_tol: 1e-5,
            tke_rel_tol: 1e-3,
            probe_rel_tol: 5e-3,
            window,
            max_iterations,
            inflow_speed_ms,
        }
    }
}

/// What one SIMPLE iteration reported.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Iteration {
    pub time: u64,
    /// First initial residual of each equation in this iteration.
    pub residuals: BTreeMap<String, f64>,
    pub top_k: Option<f64>,
}

/// The verdict after an iteration.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Verdict {
    Running,
    Converged(String),
    Diverged(String),
}

pub const CRITERION_RESIDUALS: &str = "residuals<1e-5";
pub const CRITERION_TKE_PROBES: &str = "topK<0.1%+probesU<0.5%";

/// Residual criterion alone (also what simpleFoam's residualControl checks).
pub fn residuals_converged(it: &Iteration, tol: f64) -> bool {
    let need = ["Ux", "Uy", "Uz", "p", "k", "epsilon"];
    need.iter().all(|f| it.residuals.get(*f).is_some_and(|r| *r < tol))
}

/// Non-finite or exploding values.
pub fn divergence(it: &Iteration) -> Option<String> {
    for (f, r) in &it.residuals {
        if !r.is_finite() {
            return Some(format!("non-finite {f} residual at iteration {}", it.time));
        }
    }
    if let Some(k) = it.top_k {
        if !k.is_finite() {
            return Some(format!("non-finite top-patch k at iteration {}", it.time));
        }
    }
    None
}

/// Whether the top-patch k changed by less than the tolerance over the last
/// `window` iterations (max relative deviation from the newest value).
pub fn tke_steady(history: &[Iteration], cfg: &GateConfig) -> bool {
    if history.len() <= cfg.window {
        return false;
    }
    let tail = &history[history.len() - cfg.window - 1..];
    let Some(now) = tail.last().and_then(|i| i.top_k) else { return false };
    let scale = now.abs().max(1e-12);
    tail.iter().all(|i| i.top_k.is_some_and(|k| ((k - now) / scale).abs() < cfg.tke_rel_tol))
}

/// Max over probes of |U(t) − U(t − window)| / max(|U(t − window)|, 0.1 U_in)
/// from probe rows (time, vectors); `None` when the rows do not span the window.
pub fn probe_change(rows: &[(u64, Vec<[f64; 3]>)], cfg: &GateConfig) -> Option<f64> {
    let (t_now, now) = rows.last()?;
    let t_then = t_now.checked_sub(cfg.window as u64)?;
    let (_, then) = rows.iter().rev().find(|(t, _)| *t <= t_then)?;
    if then.len() != now.len() || now.is_empty() {
        return None;
    }
    let floor = 0.1 * cfg.inflow_speed_ms;
    let mut worst = 0.0f64;
    for (a, b) in then.iter().zip(now).filter(|(a, b)| found(a) && found(b)) {
        let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        let m = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt().max(floor);
        worst = worst.max(d / m);
    }
    Some(worst)
}

/// OpenFOAM writes 1e300 for a probe outside the mesh (`# Not Found`).
fn found(v: &[f64; 3]) -> bool {
    v.iter().all(|c| c.abs() < 1e299)
}

/// Probe speeds far above the inflow: the solution is blowing up.
pub fn probe_blowup(rows: &[(u64, Vec<[f64; 3]>)], cfg: &GateConfig) -> Option<String> {
    let (t, now) = rows.last()?;
    for (i, v) in now.iter().enumerate().filter(|(_, v)| found(v)) {
        let m = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if !m.is_finite() || m > 5.0 * cfg.inflow_speed_ms {
            return Some(format!(
                "probe {i} |U| = {m:.3e} m/s at iteration {t} (inflow {} m/s)",
                cfg.inflow_speed_ms
            ));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn it(time: u64, r: f64, k: f64) -> Iteration {
        let residuals = ["Ux", "Uy", "Uz", "p", "k", "epsilon"].iter().map(|f| (f.to_string(), r)).collect();
        Iteration { time, residuals, top_k: Some(k) }
    }

    #[test]
    fn residual_criterion_needs_every_equation() {
        let mut i = it(1, 5e-6, 1.0);
        assert!(residuals_converged(&i, 1e-5));
        i.residuals.insert("p".into(), 2e-5);
        assert!(!residuals_converged(&i, 1e-5));
        i.residuals.remove("p");
        assert!(!residuals_converged(&i, 1e-5));
    }

    #[test]
    fn tke_criterion_uses_the_whole_window() {
        let cfg = GateConfig::new(10, 100, 8.0);
        let mut h: Vec<_> = (0..11).map(|t| it(t, 1e-3, 1.0 + 1e-4 * t as f64)).collect();
        assert!(tke_steady(&h, &cfg));
        h[1].top_k = Some(1.01);
        assert!(!tke_steady(&h, &cfg));
        assert!(!tke_steady(&h[..10], &cfg), "shorter than the window");
    }

    #[test]
    fn probe_change_is_relative_with_a_floor() {
        let cfg = GateConfig::new(10, 100, 10.0);
        let rows = vec![
            (0, vec![[5.0, 0.0, 0.0], [0.0, 0.0, 0.0]]),
            (10, vec![[5.02, 0.0, 0.0], [0.004, 0.0, 0.0]]),
        ];
        // 0.02/5 = 0.4 %; 0.004 / (0.1 * 10) = 0.4 %.
        let c = probe_change(&rows, &cfg).unwrap();
        assert!((c - 0.004).abs() < 1e-9, "{c}");
        assert_eq!(probe_change(&rows[1..], &cfg), None);
    }

    #[test]
    fn nan_and_blowups_are_divergence() {
        let mut i = it(3, 1e-3, 1.0);
        i.residuals.insert("p".into(), f64::NAN);
        assert!(divergence(&i).unwrap().contains("p"));
        let cfg = GateConfig::new(10, 100, 4.0);
        assert!(probe_blowup(&[(5, vec![[30.0, 0.0, 0.0]])], &cfg).is_some());
        assert!(probe_blowup(&[(5, vec![[3.0, 0.0, 0.0]])], &cfg).is_none());
        // Regression: a probe inside a building reads 1e300 ("# Not Found") and
        // was taken for a blow-up of the first Helsinki runs.
        let rows = vec![
            (0, vec![[1e300, 1e300, 1e300], [4.0, 0.0, 0.0]]),
            (10, vec![[1e300, 1e300, 1e300], [4.0, 0.0, 0.0]]),
        ];
        assert!(probe_blowup(&rows, &cfg).is_none());
        assert_eq!(probe_change(&rows, &cfg), Some(0.0));
    }
}
