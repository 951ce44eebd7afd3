//! The statistics every report uses: means with 95% confidence intervals,
//! nearest-rank percentiles and paired differences. One definition each, so
//! `bench`, `sim`, `solver-bench`, `analyze` and the studies agree.
//!
//! Hand-written rather than `statrs`: its percentiles interpolate (a
//! different definition from the nearest rank the README's tables use) and
//! these three formulas are shorter than the conversions to its types.

/// The mean (0 for no values).
pub fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() { 0.0 } else { xs.iter().sum::<f64>() / xs.len() as f64 }
}

/// Half-width of the 95% confidence interval of the mean (normal
/// approximation, 1.96 sample standard errors; 0 below two values).
pub fn ci95(xs: &[f64]) -> f64 {
    if xs.len() < 2 {
        return 0.0;
    }
    let m = mean(xs);
    let var = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (xs.len() - 1) as f64;
    1.96 * (var / xs.len() as f64).sqrt()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_interval() {
        assert_eq!(mean(&[1.0, 2.0, 3.0]), 2.0);
        assert_eq!(mean(&[]), 0.0);
        // Sample variance 2/3 over 4 values.
        let ci = ci95(&[1.0, 2.0, 1.0, 2.0]);
        assert!((ci - 1.96 * (1.0f64 / 3.0 / 4.0).sqrt()).abs() < 1e-12);
        assert_eq!(ci95(&[5.0]), 0.0);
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
