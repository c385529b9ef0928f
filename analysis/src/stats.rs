//! The project's statistics: summaries and moments, Kolmogorov–Smirnov tests and rank
//! correlation (least squares are in [`crate::lsq`]). They are written here rather than
//! taken from a crate: none of the well-kept ones (statrs among them) has the
//! two-sample KS test with its asymptotic p-value, and the rest are a few lines each.

use serde::Serialize;

/// Mean, standard deviation, standard error and count of a set of values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// Arithmetic mean (NaN when empty).
    pub mean: f64,
    /// Sample standard deviation (n − 1 denominator; NaN for n < 2).
    pub std: f64,
    /// Standard error of the mean, `std / √n`.
    pub stderr: f64,
    /// Number of values.
    pub n: usize,
}

impl Summary {
    /// Summary of the values (non-finite values are the caller's to exclude).
    pub fn of(values: &[f64]) -> Self {
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0);
        let std = if n >= 2 { var.sqrt() } else { f64::NAN };
        Self {
            mean,
            std,
            stderr: std / (n as f64).sqrt(),
            n,
        }
    }
}

/// Sample skewness `m3 / m2^{3/2}` (biased moment estimator; NaN for n < 3). Its
/// standard error for normal data is about `√(6/n)`.
pub fn skewness(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    if values.len() < 3 {
        return f64::NAN;
    }
    let mean = values.iter().sum::<f64>() / n;
    let m2 = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let m3 = values.iter().map(|v| (v - mean).powi(3)).sum::<f64>() / n;
    m3 / m2.powf(1.5)
}

/// Coefficient of variation `σ/⟨x⟩` and its large-sample standard error
/// `CV √((1 + 2 CV²) / (2n))` (exact for normal data, a fair guide otherwise).
pub fn coefficient_of_variation(values: &[f64]) -> (f64, f64) {
    let s = Summary::of(values);
    let cv = s.std / s.mean;
    (cv, cv * ((1.0 + 2.0 * cv * cv) / (2.0 * s.n as f64)).sqrt())
}

/// Result of a two-sample Kolmogorov–Smirnov test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KsTest {
    /// `D = sup |F_a − F_b|`.
    pub statistic: f64,
    /// Asymptotic p-value (conservative for discrete data).
    pub p_value: f64,
}

/// Two-sample KS test of `a` against `b`.
pub fn ks_two_sample(a: &[f64], b: &[f64]) -> KsTest {
    let mut a = a.to_vec();
    let mut b = b.to_vec();
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j, mut d) = (0, 0, 0.0f64);
    while i < a.len() && j < b.len() {
        let x = a[i].min(b[j]);
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / na - j as f64 / nb).abs());
    }
    let ne = na * nb / (na + nb);
    let lambda = (ne.sqrt() + 0.12 + 0.11 / ne.sqrt()) * d;
    KsTest {
        statistic: d,
        p_value: kolmogorov_survival(lambda),
    }
}

/// One-sample KS test of `values` against the continuous distribution function `cdf`.
/// When `cdf`'s parameters were estimated from the same values the p-value is
/// conservative (too large; Lilliefors), which callers must say.
pub fn ks_one_sample(values: &[f64], cdf: impl Fn(f64) -> f64) -> KsTest {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    let mut d = 0.0f64;
    for (i, &x) in v.iter().enumerate() {
        let f = cdf(x);
        d = d.max(f - i as f64 / n).max((i + 1) as f64 / n - f);
    }
    let lambda = (n.sqrt() + 0.12 + 0.11 / n.sqrt()) * d;
    KsTest {
        statistic: d,
        p_value: kolmogorov_survival(lambda),
    }
}

/// The standard normal distribution function.
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// The probability that a χ² variable with `dof` degrees of freedom exceeds `chi2`:
/// exact for even `dof` (`e^{−x/2} Σ_{i<dof/2} (x/2)^i / i!`), the Wilson–Hilferty
/// normal approximation for odd `dof` (within 0.01 in p for dof ≥ 3 at p ≥ 1e-3).
pub fn chi_square_p_value(chi2: f64, dof: usize) -> f64 {
    if dof == 0 || !chi2.is_finite() {
        return f64::NAN;
    }
    if chi2 <= 0.0 {
        return 1.0;
    }
    if dof.is_multiple_of(2) {
        let half = 0.5 * chi2;
        let (mut term, mut sum) = (1.0, 1.0);
        for i in 1..dof / 2 {
            term *= half / i as f64;
            sum += term;
        }
        return (-half).exp() * sum;
    }
    let k = dof as f64;
    let z = ((chi2 / k).cbrt() - (1.0 - 2.0 / (9.0 * k))) / (2.0 / (9.0 * k)).sqrt();
    1.0 - normal_cdf(z)
}

/// Spearman rank correlation of paired values (no tie correction; NaN for n < 2).
pub fn spearman(x: &[f64], y: &[f64]) -> f64 {
    let rank = |v: &[f64]| {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
        let mut r = vec![0.0; v.len()];
        for (k, &i) in idx.iter().enumerate() {
            r[i] = k as f64;
        }
        r
    };
    let (rx, ry) = (rank(x), rank(y));
    let n = x.len() as f64;
    let d2: f64 = rx.iter().zip(&ry).map(|(a, b)| (a - b).powi(2)).sum();
    1.0 - 6.0 * d2 / (n * (n * n - 1.0))
}

/// `Q_KS(λ) = 2 Σ_{k≥1} (−1)^{k−1} e^{−2k²λ²}`, the Kolmogorov distribution's tail.
fn kolmogorov_survival(lambda: f64) -> f64 {
    if lambda < 0.2 {
        return 1.0;
    }
    let mut sum = 0.0;
    for k in 1..=100 {
        let k = k as f64;
        let term = (-2.0 * k * k * lambda * lambda).exp();
        sum += if k as u32 % 2 == 1 { term } else { -term };
        if term < 1e-17 {
            break;
        }
    }
    (2.0 * sum).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_known_values() {
        let s = Summary::of(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.mean, 2.5);
        assert!((s.std - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((s.stderr - s.std / 2.0).abs() < 1e-15);
    }

    #[test]
    fn ks_separates_shifted_samples() {
        let a: Vec<f64> = (0..200).map(|i| i as f64).collect();
        let same: Vec<f64> = (0..200).map(|i| i as f64 + 0.5).collect();
        let shifted: Vec<f64> = (0..200).map(|i| i as f64 + 60.0).collect();
        let close = ks_two_sample(&a, &same);
        assert!(close.statistic <= 0.01 && close.p_value > 0.99);
        let far = ks_two_sample(&a, &shifted);
        assert!((far.statistic - 0.3).abs() < 1e-12);
        assert!(far.p_value < 1e-6);
    }

    #[test]
    fn chi_square_tails_of_known_values() {
        // dof 2: p = e^{−x/2}; dof 4 at x = 9.4877: p = 0.05 (tables).
        assert!((chi_square_p_value(2.0, 2) - (-1.0f64).exp()).abs() < 1e-15);
        assert!((chi_square_p_value(9.4877, 4) - 0.05).abs() < 1e-4);
        // dof 3 at x = 7.8147: 0.05; dof 5 at x = 15.086: 0.01 (approximation).
        assert!((chi_square_p_value(7.8147, 3) - 0.05).abs() < 0.002);
        assert!((chi_square_p_value(15.086, 5) - 0.01).abs() < 0.001);
        assert_eq!(chi_square_p_value(0.0, 2), 1.0);
    }

    #[test]
    fn moments_and_one_sample_ks_of_known_samples() {
        // Midpoint quantiles of the uniform distribution: D = 1/(2n), skewness 0.
        let n = 400;
        let u: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
        let ks = ks_one_sample(&u, |x| x.clamp(0.0, 1.0));
        assert!((ks.statistic - 0.5 / n as f64).abs() < 1e-12 && ks.p_value > 0.99);
        assert!(skewness(&u).abs() < 1e-12);
        // Exponential quantiles: skewness near 2, rejected as uniform.
        let e: Vec<f64> = u.iter().map(|p| -(1.0 - p).ln()).collect();
        assert!((skewness(&e) - 2.0).abs() < 0.3);
        assert!(ks_one_sample(&e, |x| x.clamp(0.0, 1.0)).p_value < 1e-6);
        assert!((normal_cdf(0.0) - 0.5).abs() < 1e-16 && (normal_cdf(1.96) - 0.975).abs() < 1e-4);
        assert_eq!(spearman(&[1.0, 2.0, 3.0], &[10.0, 5.0, 1.0]), -1.0);
    }
}
