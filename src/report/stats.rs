//! Student's t distribution and the unpaired two-sample t-tests of the paper.
//!
//! The CDF goes through the regularised incomplete beta function
//! (`P(|T| > t) = I_{ν/(ν+t²)}(ν/2, 1/2)`), evaluated with Lentz's continued
//! fraction; the quantile (for confidence intervals) by bisection on the CDF,
//! which is monotone and cheap enough for report-sized use.

/// ln Γ(x) for x > 0 (Lanczos, g = 7, 9 terms; ~1e-15 relative).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection keeps the series in its accurate range.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Continued fraction of the incomplete beta function (modified Lentz).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=300 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// Regularised incomplete beta I_x(a, b) for a, b > 0 and x in [0, 1].
pub fn inc_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    // The continued fraction converges fast only below the mean; use the
    // symmetry I_x(a,b) = 1 − I_{1−x}(b,a) above it.
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_cf(a, b, x) / a
    } else {
        1.0 - ln_front.exp() * beta_cf(b, a, 1.0 - x) / b
    }
}

/// P(T ≤ t) for Student's t with `df` degrees of freedom (df > 0, may be fractional).
pub fn t_cdf(t: f64, df: f64) -> f64 {
    if t.is_nan() || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    if t.is_infinite() {
        return if t > 0.0 { 1.0 } else { 0.0 };
    }
    let tail = 0.5 * inc_beta(0.5 * df, 0.5, df / (df + t * t));
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The t value with P(T ≤ t) = p (0 < p < 1).
pub fn t_quantile(p: f64, df: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    let (mut lo, mut hi) = (-1.0, 1.0);
    while t_cdf(lo, df) > p {
        lo *= 2.0;
    }
    while t_cdf(hi, df) < p {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-12 * (1.0 + mid.abs()) {
            break;
        }
    }
    0.5 * (lo + hi)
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
    fn ln_gamma_known_values() {
        assert!(ln_gamma(1.0).abs() < 1e-14);
        close(ln_gamma(5.0), 24.0_f64.ln(), 1e-13);
        close(ln_gamma(0.5), std::f64::consts::PI.sqrt().ln(), 1e-13);
        close(ln_gamma(17.3), 31.515_624_178_175_294, 1e-12);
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
