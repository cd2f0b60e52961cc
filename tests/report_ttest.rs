//! The paper's t-tests reproduced from its own Table I, and scipy's values.
//!
//! The paper reports (§IV-C) p = 0.2894 / 0.4446 / 0.1028 / 0.4049 for
//! Dijkstra-energy vs Ours-energy, Ours-energy vs Ours-all, Dijkstra-time vs
//! Ours-time, Ours-time vs Ours-all; these are Student's (pooled) unpaired
//! tests over the 18 rows of Table I. Expected values from
//! `scipy.stats.ttest_ind(a, b, equal_var=…)` (scipy 1.17.1).

use teevtol::report::{t_test, TTestKind};

const D_E: [f64; 18] = [
    114.96, 107.33, 88.57, 113.51, 112.52, 91.12, 107.12, 113.94, 85.19, 122.65, 103.8, 82.64, 117.92,
    108.66, 90.13, 124.90, 109.55, 96.14,
];
const O_E: [f64; 18] = [
    122.78, 108.82, 88.9, 118.64, 113.37, 91.51, 117.53, 116.95, 85.96, 125.21, 107.92, 85.62, 129.36, 114.9,
    94.59, 140.45, 116.86, 104.42,
];
const A_E: [f64; 18] = [
    127.67, 114.21, 89.34, 122.25, 115.21, 97.89, 124.52, 126.14, 86.73, 133.29, 110.72, 87.15, 138.96,
    115.54, 94.90, 151.82, 121.32, 105.56,
];
const O_T: [f64; 18] = [
    87.47, 99.23, 66.03, 87.79, 87.37, 65.34, 87.42, 84.64, 65.35, 92.56, 97.52, 67.0, 87.44, 92.16, 67.4,
    86.95, 85.02, 65.71,
];
const A_T: [f64; 18] = [
    92.30, 100.18, 70.34, 90.43, 89.76, 68.23, 90.82, 87.65, 70.46, 97.22, 98.90, 68.12, 90.31, 96.95, 69.56,
    92.43, 90.76, 68.89,
];

fn d_t() -> Vec<f64> {
    [82.93, 80.53, 64.56].repeat(6)
}

/// One case: sample A (empty: the Dijkstra-time column), sample B,
/// scipy's (t, df, p, mean diff, ci low, ci high, unused), the paper's p.
type Case<'a> = (&'a [f64], Vec<f64>, [f64; 7], f64);

/// Checks (t, df, p, mean diff, ci low, ci high) against scipy.
fn check(a: &[f64], b: &[f64], kind: TTestKind, want: [f64; 7]) {
    let r = t_test(a, b, kind).expect("defined");
    let got = [r.t, r.df, r.p, r.mean_diff, r.ci95.0, r.ci95.1];
    let names = ["t", "df", "p", "mean_diff", "ci_low", "ci_high"];
    for ((g, w), n) in got.iter().zip(&want).zip(names) {
        assert!((g - w).abs() < 1e-7 * w.abs().max(1.0), "{kind:?} {n}: got {g}, want {w}");
    }
}

#[test]
fn student_matches_scipy_and_the_paper() {
    let s = TTestKind::Student;
    let cases: [Case; 4] = [
        (
            &D_E,
            O_E.to_vec(),
            [
                -1.0761745562272282,
                34.0,
                0.28942655576678994,
                -5.174444444444447,
                -14.94584839573008,
                4.596959506841186,
                0.0,
            ],
            0.2894,
        ),
        (
            &O_E,
            A_E.to_vec(),
            [
                -0.7734841508819796,
                34.0,
                0.444580753681494,
                -4.412777777777791,
                -16.00686590421504,
                7.18131034865946,
                0.0,
            ],
            0.4446,
        ),
        (
            &[],
            O_T.to_vec(),
            [
                -1.6766280181392426,
                34.0,
                0.1027878769538601,
                -5.7933333333333366,
                -12.815445411825522,
                1.2287787451588486,
                0.0,
            ],
            0.1028,
        ),
        (
            &O_T,
            A_T.to_vec(),
            [
                -0.8434401187162649,
                34.0,
                0.4048773916783976,
                -3.3838888888888903,
                -11.537271046062616,
                4.769493268284835,
                0.0,
            ],
            0.4049,
        ),
    ];
    for (a, b, want, paper_p) in cases {
        let a = if a.is_empty() { d_t() } else { a.to_vec() };
        check(&a, &b, s, want);
        let p = t_test(&a, &b, s).unwrap().p;
        assert!((p - paper_p).abs() < 5e-5, "paper p {paper_p}, got {p}");
    }
}

#[test]
fn welch_matches_scipy() {
    let w = TTestKind::Welch;
    check(
        &D_E,
        &O_E,
        w,
        [
            -1.0761745562272282,
            32.87431585349344,
            0.28968392953838623,
            -5.174444444444447,
            -14.958187733387746,
            4.609298844498852,
            0.0,
        ],
    );
    check(
        &d_t(),
        &O_T,
        w,
        [
            -1.6766280181392426,
            30.383650456792907,
            0.10387637460963502,
            -5.7933333333333366,
            -12.846360859113723,
            1.259694192447049,
            0.0,
        ],
    );
}
