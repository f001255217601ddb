//! Descriptive statistics over draws, used by the figures and the summary.
//!
//! All functions take a slice of values that must not contain `NaN`
//! (callers filter non-finite values first) and return `None` when the
//! statistic is undefined for that many values.

/// Arithmetic mean, `None` for an empty slice.
pub fn mean(values: &[f64]) -> Option<f64> {
    if values.is_empty() { None } else { Some(values.iter().sum::<f64>() / values.len() as f64) }
}

/// Sample standard deviation (normalised by `n - 1`), `None` for fewer than
/// two values.
///
/// $$ s = \sqrt{\frac{1}{n-1} \sum_i (x_i - \bar x)^2} $$
pub fn std_dev(values: &[f64]) -> Option<f64> {
    if values.len() < 2 {
        return None;
    }
    let m = mean(values)?;
    let ss: f64 = values.iter().map(|x| (x - m) * (x - m)).sum();
    Some((ss / (values.len() - 1) as f64).sqrt())
}

/// The `p`-th percentile (`p` in `[0, 100]`, clamped), `None` for an empty
/// slice.
///
/// Uses linear interpolation between the order statistics at ranks
/// `p/100 * (n - 1)` (NumPy's default `linear` method), so the 0th and
/// 100th percentiles are the minimum and the maximum.
pub fn percentile(values: &[f64], p: f64) -> Option<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    percentile_of_sorted(&sorted, p)
}

/// [`percentile`] of values already sorted ascending.
pub fn percentile_of_sorted(sorted: &[f64], p: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let rank = p.clamp(0.0, 100.0) / 100.0 * (n - 1) as f64;
    let below = rank.floor() as usize;
    let above = (below + 1).min(n - 1);
    let weight = rank - below as f64;
    Some(sorted[below] + weight * (sorted[above] - sorted[below]))
}

/// The summary drawn for one point of a figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Number of values.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for a single value).
    pub std: f64,
    /// Minimum.
    pub min: f64,
    /// 10th percentile.
    pub p10: f64,
    /// Median.
    pub median: f64,
    /// 90th percentile.
    pub p90: f64,
    /// Maximum.
    pub max: f64,
}

impl Summary {
    /// The summary of an empty sample: every field zero.
    pub const EMPTY: Summary =
        Summary { n: 0, mean: 0.0, std: 0.0, min: 0.0, p10: 0.0, median: 0.0, p90: 0.0, max: 0.0 };
}

/// Summarises `values`, `None` for an empty slice.
pub fn summarize(values: &[f64]) -> Option<Summary> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let q = |p| percentile_of_sorted(&sorted, p);
    Some(Summary {
        n: sorted.len(),
        mean: mean(&sorted)?,
        std: std_dev(&sorted).unwrap_or(0.0),
        min: q(0.0)?,
        p10: q(10.0)?,
        median: q(50.0)?,
        p90: q(90.0)?,
        max: q(100.0)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(actual: Option<f64>, expected: Option<f64>) {
        match (actual, expected) {
            (Some(a), Some(e)) => assert!((a - e).abs() <= 1e-12 * e.abs().max(1.0), "{a} != {e}"),
            (a, e) => assert_eq!(a, e),
        }
    }

    #[test]
    fn mean_and_std() {
        check(mean(&[]), None);
        check(mean(&[3.0]), Some(3.0));
        check(mean(&[1.0, 2.0, 3.0, 4.0]), Some(2.5));
        check(std_dev(&[5.0]), None);
        // Sample variance of 2, 4, 4, 4, 5, 5, 7, 9 is 32 / 7.
        check(std_dev(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]), Some((32.0f64 / 7.0).sqrt()));
        check(std_dev(&[1.0, 1.0, 1.0]), Some(0.0));
    }

    #[test]
    fn percentiles_interpolate_linearly() {
        let values = [4.0, 1.0, 3.0, 2.0, 5.0]; // unsorted on purpose
        check(percentile(&values, 0.0), Some(1.0));
        check(percentile(&values, 100.0), Some(5.0));
        check(percentile(&values, 50.0), Some(3.0));
        check(percentile(&values, 10.0), Some(1.4));
        check(percentile(&values, 90.0), Some(4.6));
        check(percentile(&values, 62.5), Some(3.5));
        check(percentile(&values, 150.0), Some(5.0));
        check(percentile(&[7.0], 10.0), Some(7.0));
        check(percentile(&[], 10.0), None);
        // numpy.percentile(range(1, 11), [10, 90]) == [1.9, 9.1]
        let ten: Vec<f64> = (1..=10).map(f64::from).collect();
        check(percentile(&ten, 10.0), Some(1.9));
        check(percentile(&ten, 90.0), Some(9.1));
    }

    #[test]
    fn summary_fields() {
        assert_eq!(summarize(&[]), None);
        let s = summarize(&[3.0]).unwrap();
        assert_eq!((s.n, s.mean, s.std, s.p10, s.p90), (1, 3.0, 0.0, 3.0, 3.0));
        let ten: Vec<f64> = (1..=10).rev().map(f64::from).collect();
        let s = summarize(&ten).unwrap();
        assert_eq!(s.n, 10);
        check(Some(s.mean), Some(5.5));
        check(Some(s.median), Some(5.5));
        check(Some(s.p10), Some(1.9));
        check(Some(s.p90), Some(9.1));
        assert_eq!((s.min, s.max), (1.0, 10.0));
    }
}
