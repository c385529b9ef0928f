//! Summary statistics and the two-sample Kolmogorov–Smirnov test.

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
}
