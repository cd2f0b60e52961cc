//! Student's t distribution and the unpaired two-sample t-tests of the paper.
//!
//! The distribution itself (CDF, quantile) is `statrs`'s `StudentsT`; this
//! module only forms the test statistics and their degrees of freedom.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// The standard t distribution with `df` degrees of freedom (df > 0, may be
/// fractional); `None` for a df statrs refuses (NaN, <= 0).
fn student(df: f64) -> Option<StudentsT> {
    StudentsT::new(0.0, 1.0, df).ok()
}

/// P(T ≤ t) for Student's t with `df` degrees of freedom; NaN where undefined.
pub fn t_cdf(t: f64, df: f64) -> f64 {
    if t.is_nan() {
        return f64::NAN;
    }
    student(df).map_or(f64::NAN, |d| d.cdf(t))
}

/// The t value with P(T ≤ t) = p (0 < p < 1); NaN outside.
pub fn t_quantile(p: f64, df: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    student(df).map_or(f64::NAN, |d| d.inverse_cdf(p))
}

/// Which variance assumption an unpaired test makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TTestKind {
    /// Pooled variance, df = n₁ + n₂ − 2 (what the paper's numbers match).
    Student,
    /// Separate variances, Welch–Satterthwaite df.
    Welch,
}

/// An unpaired two-sample t-test of mean(a) − mean(b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TTest {
    pub kind: TTestKind,
    pub n_a: usize,
    pub n_b: usize,
    pub mean_diff: f64,
    pub t: f64,
    pub df: f64,
    /// Two-tailed p value.
    pub p: f64,
    /// 95 % confidence interval of the mean difference.
    pub ci95: (f64, f64),
}

fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0);
    (m, v)
}

/// Unpaired t-test; `None` when a sample has fewer than two values or both
/// samples have zero variance (the statistic is undefined).
pub fn t_test(a: &[f64], b: &[f64], kind: TTestKind) -> Option<TTest> {
    if a.len() < 2 || b.len() < 2 {
        return None;
    }
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (ma, va) = mean_var(a);
    let (mb, vb) = mean_var(b);
    let (se, df) = match kind {
        TTestKind::Student => {
            let sp2 = ((na - 1.0) * va + (nb - 1.0) * vb) / (na + nb - 2.0);
            ((sp2 * (1.0 / na + 1.0 / nb)).sqrt(), na + nb - 2.0)
        }
        TTestKind::Welch => {
            let (qa, qb) = (va / na, vb / nb);
            let df = (qa + qb).powi(2) / (qa * qa / (na - 1.0) + qb * qb / (nb - 1.0));
            ((qa + qb).sqrt(), df)
        }
    };
    if se.is_nan() || se <= 0.0 {
        return None;
    }
    let diff = ma - mb;
    let t = diff / se;
    let p = 2.0 * t_cdf(-t.abs(), df);
    let q = t_quantile(0.975, df);
    Some(TTest {
        kind,
        n_a: a.len(),
        n_b: b.len(),
        mean_diff: diff,
        t,
        df,
        p,
        ci95: (diff - q * se, diff + q * se),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(got: f64, want: f64, tol: f64) {
        assert!((got - want).abs() <= tol * want.abs().max(1e-300), "got {got}, want {want} (rel tol {tol})");
    }

    #[test]
    fn t_cdf_matches_scipy() {
        // scipy.stats.t.cdf / .sf / .ppf, scipy 1.17.1.
        close(t_cdf(1.5, 5.0), 0.903_048_159_878_763_4, 1e-10);
        close(t_cdf(-2.3, 12.7), 0.019_546_860_671_415_516, 1e-9);
        close(1.0 - t_cdf(10.0, 2.0), 0.004_926_228_511_662_845, 1e-8);
        close(t_cdf(0.0, 3.0), 0.5, 1e-14);
        close(t_quantile(0.975, 34.0), 2.032_244_509_317_718_6, 1e-9);
        close(t_quantile(0.975, 3.3), 3.024_874_461_840_807, 1e-9);
    }

    #[test]
    fn t_cdf_degenerate_inputs() {
        assert!(t_cdf(1.0, 0.0).is_nan());
        assert_eq!(t_cdf(f64::INFINITY, 4.0), 1.0);
        assert!(t_quantile(1.0, 4.0).is_nan());
    }

    #[test]
    fn t_test_rejects_degenerate_samples() {
        assert!(t_test(&[1.0], &[1.0, 2.0], TTestKind::Student).is_none());
        assert!(t_test(&[2.0, 2.0], &[2.0, 2.0], TTestKind::Welch).is_none());
    }
}
