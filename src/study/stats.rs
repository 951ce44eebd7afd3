//! Small-sample statistics of the report: means with Student-t 95%
//! confidence intervals, medians, and the paired t-test (the t
//! distribution from `statrs`).

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// The mean (0 for no values).
pub fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() { 0.0 } else { xs.iter().sum::<f64>() / xs.len() as f64 }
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
fn sd(xs: &[f64]) -> Option<f64> {
    (xs.len() >= 2).then(|| {
        let m = mean(xs);
        (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (xs.len() - 1) as f64).sqrt()
    })
}

/// The 97.5% quantile of Student's t with `df` degrees of freedom.
fn t975(df: f64) -> f64 {
    StudentsT::new(0.0, 1.0, df).map_or(f64::NAN, |t| t.inverse_cdf(0.975))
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
