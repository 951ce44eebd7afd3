//! The statistics every report uses, one definition each: means with 95%
//! confidence intervals (Student's t, from `statrs`), nearest-rank
//! percentiles and paired differences (`bench`, `sim`, `solver-bench`),
//! medians, the paired t-test, and the Holm–Bonferroni adjustment of a
//! family of p-values (`bench --compare`, the study report).
//!
//! Percentiles are not `statrs`'s: it interpolates, a different definition
//! from the nearest rank the bench's tables use.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// The mean (0 for no values).
pub fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() { 0.0 } else { xs.iter().sum::<f64>() / xs.len() as f64 }
}

/// Half-width of the 95% confidence interval of the mean: the 97.5%
/// quantile of Student's t with n − 1 degrees of freedom times the sample
/// standard error (0 below two values). Not 1.96: with 5 values that would
/// be 29% too narrow.
pub fn ci95(xs: &[f64]) -> f64 {
    sd(xs).map_or(0.0, |s| t975((xs.len() - 1) as f64) * s / (xs.len() as f64).sqrt())
}

/// The p-th percentile (0..=100) of sorted values, nearest rank (so p99 of
/// 50 values is the maximum); the default value (0) when empty.
pub fn percentile<T: Copy + Default>(sorted: &[T], p: f64) -> T {
    if sorted.is_empty() {
        return T::default();
    }
    let rank = ((p / 100.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

/// The mean of the paired differences `a[i] - b[i]` and the half-width of
/// its 95% interval: how much `a` beats `b` on the same problems.
pub fn paired_difference(a: &[f64], b: &[f64]) -> (f64, f64) {
    assert_eq!(a.len(), b.len(), "paired samples have one value per problem each");
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    (mean(&d), ci95(&d))
}

/// The median (`None` for no values).
pub fn median(xs: &[f64]) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    let mut s = xs.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    Some(if s.len().is_multiple_of(2) { (s[m - 1] + s[m]) / 2.0 } else { s[m] })
}

/// The sample standard deviation (n − 1), for two values or more.
pub fn sd(xs: &[f64]) -> Option<f64> {
    (xs.len() >= 2).then(|| {
        let m = mean(xs);
        (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (xs.len() - 1) as f64).sqrt()
    })
}

/// The `q` quantile (0 < q < 1) of Student's t with `df` degrees of
/// freedom (NaN for df ≤ 0).
pub fn t_quantile(q: f64, df: f64) -> f64 {
    StudentsT::new(0.0, 1.0, df).map_or(f64::NAN, |t| t.inverse_cdf(q))
}

/// The 97.5% quantile of Student's t with `df` degrees of freedom: the
/// factor of a two-sided 95% interval.
pub fn t975(df: f64) -> f64 {
    t_quantile(0.975, df)
}

/// Holm–Bonferroni: the adjusted p-values of a family of tests, in the
/// order given. The i-th smallest of m is multiplied by m − i + 1, kept at
/// least as large as the one before it (step-down) and at most 1; reject
/// where the adjusted p is below α, which keeps the family-wise error rate
/// at α. A p-value that is `None` (no test) stays `None` and is not counted
/// in the family.
pub fn holm(ps: &[Option<f64>]) -> Vec<Option<f64>> {
    let mut order: Vec<usize> = (0..ps.len()).filter(|&i| ps[i].is_some()).collect();
    order.sort_by(|&i, &j| ps[i].unwrap().total_cmp(&ps[j].unwrap()).then(i.cmp(&j)));
    let m = order.len();
    let mut out = vec![None; ps.len()];
    let mut running: f64 = 0.0;
    for (rank, &i) in order.iter().enumerate() {
        running = running.max(((m - rank) as f64 * ps[i].unwrap()).min(1.0));
        out[i] = Some(running);
    }
    out
}

/// A mean with its 95% confidence interval (Student's t; none below two
/// values).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Estimate {
    pub n: usize,
    pub mean: Option<f64>,
    pub ci_low: Option<f64>,
    pub ci_high: Option<f64>,
}

impl Estimate {
    pub fn of(xs: &[f64]) -> Estimate {
        let m = (!xs.is_empty()).then(|| mean(xs));
        let half = sd(xs).map(|s| t975((xs.len() - 1) as f64) * s / (xs.len() as f64).sqrt());
        Estimate { n: xs.len(), mean: m, ci_low: m.zip(half).map(|(m, h)| m - h), ci_high: m.zip(half).map(|(m, h)| m + h) }
    }
}

/// The paired t-test of differences (H0: mean difference 0), two-sided.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PairedTest {
    /// The mean difference with its 95% CI; `n` is the number of pairs.
    pub diff: Estimate,
    pub t: Option<f64>,
    pub p: Option<f64>,
}

impl PairedTest {
    pub const NAME: &'static str = "paired t-test, two-sided (Student's t of statrs)";

    pub fn of(diffs: &[f64]) -> PairedTest {
        let diff = Estimate::of(diffs);
        let (t, p) = match (diff.mean, sd(diffs)) {
            // A spread of rounding noise is none.
            (Some(m), Some(s)) if s > 1e-12 * (1.0 + m.abs()) => {
                let t = m / (s / (diffs.len() as f64).sqrt());
                let dist = StudentsT::new(0.0, 1.0, (diffs.len() - 1) as f64).ok();
                (Some(t), dist.map(|d| 2.0 * (1.0 - d.cdf(t.abs()))))
            }
            // Every difference equal: no spread to test against.
            _ => (None, None),
        };
        PairedTest { diff, t, p }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_interval() {
        assert_eq!(mean(&[1.0, 2.0, 3.0]), 2.0);
        assert_eq!(mean(&[]), 0.0);
        // Sample variance 1/3 over 4 values; t(3) 97.5% quantile is 3.182446.
        let ci = ci95(&[1.0, 2.0, 1.0, 2.0]);
        assert!((ci - 3.182446 * (1.0f64 / 3.0 / 4.0).sqrt()).abs() < 1e-6, "{ci}");
        assert_eq!(ci95(&[5.0]), 0.0);
        // Two values: t(1) = 12.706, not 1.96.
        assert!((ci95(&[0.0, 2.0]) - 12.706205).abs() < 1e-5);
        assert!((ci95(&[1.0, 2.0, 3.0, 4.0, 5.0]) - 2.776445 * 1.581139 / 5f64.sqrt()).abs() < 1e-5);
    }

    #[test]
    fn nearest_rank_percentiles() {
        let v: Vec<u64> = (1..=100).collect();
        assert_eq!(percentile(&v, 50.0), 50);
        assert_eq!(percentile(&v, 99.0), 99);
        assert_eq!(percentile(&v, 100.0), 100);
        assert_eq!(percentile(&[7u64], 99.0), 7);
        assert_eq!(percentile::<u64>(&[], 50.0), 0);
        let fifty: Vec<f64> = (1..=50).map(f64::from).collect();
        assert_eq!(percentile(&fifty, 99.0), 50.0);
    }

    #[test]
    fn paired_differences_cancel_what_the_pairs_share() {
        let (d, ci) = paired_difference(&[10.0, 20.0, 30.0], &[9.0, 19.0, 29.0]);
        assert_eq!((d, ci), (1.0, 0.0));
        let (d, _) = paired_difference(&[1.0, 3.0], &[2.0, 2.0]);
        assert_eq!(d, 0.0);
    }
}

#[cfg(test)]
mod holm_tests {
    use super::*;

    #[test]
    fn against_r_p_adjust() {
        // R: p.adjust(c(0.01, 0.04, 0.03, 0.005), "holm") = 0.03 0.06 0.06 0.02.
        let adj = holm(&[Some(0.01), Some(0.04), Some(0.03), Some(0.005)]);
        let want = [0.03, 0.06, 0.06, 0.02];
        for (a, w) in adj.iter().zip(want) {
            assert!((a.unwrap() - w).abs() < 1e-12, "{adj:?}");
        }
        // Capped at 1; a missing test is no member of the family.
        assert_eq!(holm(&[Some(0.6), None, Some(0.9)]), vec![Some(1.0), None, Some(1.0)]);
        assert_eq!(holm(&[None, Some(0.02)]), vec![None, Some(0.02)]);
        assert_eq!(holm(&[]), Vec::<Option<f64>>::new());
    }

    #[test]
    fn t_quantiles_against_tables() {
        assert!((t975(1.0) - 12.706205).abs() < 1e-5);
        assert!((t975(10.0) - 2.228139).abs() < 1e-5);
        assert!((t_quantile(0.95, 5.0) - 2.015048).abs() < 1e-5);
        assert!((t975(1000.0) - 1.962339).abs() < 1e-5, "{}", t975(1000.0));
        assert!(t975(0.0).is_nan());
    }
}

#[cfg(test)]
mod student_tests {
    use super::*;

    #[test]
    fn against_textbook_values() {
        // t(4) 97.5% quantile is 2.776.
        let e = Estimate::of(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(e.mean, Some(3.0));
        assert!((e.ci_high.unwrap() - (3.0 + 2.776445 * 1.581139 / 5f64.sqrt())).abs() < 1e-5);
        assert_eq!(median(&[3.0, 1.0, 2.0, 10.0]), Some(2.5));
        // R: t.test(c(1, 2, 0, 3, 1, 2)) gives t = 3.5032, p = 0.01725.
        let p = PairedTest::of(&[1.0, 2.0, 0.0, 3.0, 1.0, 2.0]);
        assert!((p.t.unwrap() - 3.5032).abs() < 1e-3, "{p:?}");
        assert!((p.p.unwrap() - 0.01725).abs() < 1e-4, "{p:?}");
        assert_eq!(PairedTest::of(&[1.0, 1.0]).p, None);
        assert_eq!(Estimate::of(&[]).mean, None);
    }
}
