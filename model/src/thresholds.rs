//! Breaking thresholds `f_c,s`, one per spring.
//!
//! The paper's medium is homogeneous (`f_c = 1` everywhere); any per-spring law
//! (disordered thresholds, the homogenised network with `f_c = F_c(Φ)`) is a
//! [`Thresholds`] built from its values. [`ThresholdLaw`] is the quenched disorder of
//! docs/src/model.md ("Extensions"): thresholds drawn per spring, once per sample, from the
//! sample's own stream.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use std::fmt;
use thiserror::Error;

/// A threshold list that is not usable.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ThresholdError {
    /// A threshold is zero, negative or not finite.
    #[error("threshold of spring {spring} is {value}: thresholds must be finite and > 0")]
    NotPositive {
        /// The spring.
        spring: usize,
        /// Its threshold.
        value: f64,
    },
}

/// Per-spring breaking thresholds.
#[derive(Debug, Clone, PartialEq)]
pub struct Thresholds {
    values: Vec<f64>,
}

impl Thresholds {
    /// The same threshold `value` for `spring_count` springs.
    pub fn homogeneous(spring_count: usize, value: f64) -> Result<Self, ThresholdError> {
        Self::from_values(vec![value; spring_count])
    }

    /// Thresholds from explicit values, one per spring id.
    pub fn from_values(values: Vec<f64>) -> Result<Self, ThresholdError> {
        if let Some((spring, &value)) = values
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v > 0.0))
        {
            return Err(ThresholdError::NotPositive { spring, value });
        }
        Ok(Self { values })
    }

    /// Threshold of one spring.
    pub fn get(&self, spring: usize) -> f64 {
        self.values[spring]
    }

    /// All thresholds, indexed by spring id.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

/// How a sample's thresholds are drawn (docs/src/model.md, "Quenched disorder").
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ThresholdLaw {
    /// `f_c = 1` everywhere (the paper's medium; the default).
    #[default]
    Homogeneous,
    /// Uniform on `[1 − D, 1 + D]`, `0 ≤ D < 1`.
    Uniform(f64),
    /// Normal with mean 1 and standard deviation `S ≥ 0`, redrawn until `> 0`.
    Gaussian(f64),
    /// Weibull with shape `K` and scale 1: `P(f_c ≤ x) = 1 − e^{−x^K}`, `0.1 ≤ K ≤ 1000`.
    Weibull(f64),
    /// Log-normal with mean 1: `f_c = e^{S Z − S²/2}`, `Z` standard normal, `0 ≤ S ≤ 3`
    /// (so `E[f_c] = 1` exactly and `sd = √(e^{S²} − 1)`).
    LogNormal(f64),
}

/// The forms a threshold law is written in, for messages.
pub const THRESHOLD_LAWS: &str = "homogeneous, uniform:D (0 ≤ D < 1), gaussian:S (S ≥ 0), weibull:K (0.1 ≤ K ≤ 1000) or lognormal:S (0 ≤ S ≤ 3)";

impl ThresholdLaw {
    /// Checks the law's parameter against its range.
    pub fn check(self) -> Result<Self, String> {
        self.refusal(&self.to_string()).map_or(Ok(self), Err)
    }

    /// Why the law (written `text`) is not allowed, if it is not.
    fn refusal(self, text: &str) -> Option<String> {
        let (ok, range) = match self {
            ThresholdLaw::Homogeneous => (true, ""),
            ThresholdLaw::Uniform(d) => ((0.0..1.0).contains(&d), "0 ≤ D < 1"),
            ThresholdLaw::Gaussian(s) => (s >= 0.0 && s.is_finite(), "S ≥ 0"),
            // Below K = 0.1 a draw can overflow an f64; above 1000 it is homogeneous.
            ThresholdLaw::Weibull(k) => ((0.1..=1000.0).contains(&k), "0.1 ≤ K ≤ 1000"),
            // Beyond S = 3 the spread (sd ≈ 90) leaves a few springs holding the load.
            ThresholdLaw::LogNormal(s) => ((0.0..=3.0).contains(&s), "0 ≤ S ≤ 3"),
        };
        (!ok).then(|| format!("'{text}' is not allowed: it needs {range}"))
    }

    /// Whether every threshold is 1.
    pub fn is_homogeneous(self) -> bool {
        self == ThresholdLaw::Homogeneous
    }

    /// One threshold.
    fn draw_one(self, rng: &mut impl Rng) -> f64 {
        match self {
            ThresholdLaw::Homogeneous => 1.0,
            ThresholdLaw::Uniform(d) => 1.0 - d + 2.0 * d * rng.random::<f64>(),
            ThresholdLaw::Gaussian(s) => loop {
                let z: f64 = StandardNormal.sample(rng);
                let x = 1.0 + s * z;
                if x > 0.0 {
                    break x;
                }
            },
            ThresholdLaw::Weibull(k) => loop {
                // Inverse transform: x = (−ln(1 − u))^{1/K}, u in [0, 1).
                let u: f64 = rng.random();
                let x = (-(-u).ln_1p()).powf(1.0 / k);
                if x > 0.0 && x.is_finite() {
                    break x;
                }
            },
            ThresholdLaw::LogNormal(s) => {
                let z: f64 = StandardNormal.sample(rng);
                (s * z - 0.5 * s * s).exp()
            }
        }
    }

    /// Thresholds for `spring_count` springs, in spring order, from `rng`.
    pub fn draw(self, spring_count: usize, rng: &mut impl Rng) -> Thresholds {
        let values = (0..spring_count).map(|_| self.draw_one(rng)).collect();
        Thresholds::from_values(values).expect("every law draws finite positive thresholds")
    }
}

impl fmt::Display for ThresholdLaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ThresholdLaw::Homogeneous => write!(f, "homogeneous"),
            ThresholdLaw::Uniform(d) => write!(f, "uniform:{d}"),
            ThresholdLaw::Gaussian(s) => write!(f, "gaussian:{s}"),
            ThresholdLaw::Weibull(k) => write!(f, "weibull:{k}"),
            ThresholdLaw::LogNormal(s) => write!(f, "lognormal:{s}"),
        }
    }
}

impl std::str::FromStr for ThresholdLaw {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        let bad = || format!("'{text}' is not a threshold law: write {THRESHOLD_LAWS}");
        let text = text.trim();
        if text == "homogeneous" {
            return Ok(ThresholdLaw::Homogeneous);
        }
        let (name, numbers) = crate::laws::split(text).ok_or_else(bad)?;
        let law = match (name, numbers.as_slice()) {
            ("uniform", &[d]) => ThresholdLaw::Uniform(d),
            ("gaussian", &[s]) => ThresholdLaw::Gaussian(s),
            ("weibull", &[k]) => ThresholdLaw::Weibull(k),
            ("lognormal", &[s]) => ThresholdLaw::LogNormal(s),
            _ => return Err(bad()),
        };
        match law.refusal(text) {
            Some(problem) => Err(format!("{problem} (write {THRESHOLD_LAWS})")),
            None => Ok(law),
        }
    }
}

crate::laws::serde_as_text!(ThresholdLaw);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Stream, stream_rng};

    #[test]
    fn laws_read_and_write_their_names_and_refuse_bad_ranges() {
        for text in [
            "homogeneous",
            "uniform:0.5",
            "gaussian:0.1",
            "weibull:2",
            "lognormal:0.3",
        ] {
            assert_eq!(text.parse::<ThresholdLaw>().unwrap().to_string(), text);
        }
        for (text, needs) in [
            ("uniform:1.2", "0 ≤ D < 1"),
            ("uniform:1", "0 ≤ D < 1"),
            ("gaussian:-1", "S ≥ 0"),
            ("weibull:0", "0.1 ≤ K ≤ 1000"),
            ("lognormal:3.5", "0 ≤ S ≤ 3"),
            ("gaussian:nan", "S ≥ 0"),
        ] {
            let e = text.parse::<ThresholdLaw>().unwrap_err();
            assert!(
                e.contains(&format!("'{text}' is not allowed: it needs {needs}")),
                "{e}"
            );
        }
        for text in ["foo:1", "uniform", "uniform:x", ""] {
            let e = text.parse::<ThresholdLaw>().unwrap_err();
            assert!(e.contains("is not a threshold law"), "{e}");
        }
    }

    /// The draws have the law's mean and spread: with n = 20 000 draws the sample mean
    /// has a standard error σ/√n ≤ 0.3/141 = 0.002, so 5 standard errors is 0.011.
    #[test]
    fn draws_follow_their_law() {
        let n = 20_000;
        let moments = |law: ThresholdLaw| {
            let t = law.draw(n, &mut stream_rng(3, Stream::Thresholds));
            let v = t.values();
            let mean = v.iter().sum::<f64>() / n as f64;
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            (
                mean,
                var.sqrt(),
                v.iter().cloned().fold(f64::INFINITY, f64::min),
            )
        };
        let (m, s, lo) = moments(ThresholdLaw::Uniform(0.5));
        assert!((m - 1.0).abs() < 0.011 && (s - 0.5 / 3f64.sqrt()).abs() < 0.01 && lo >= 0.5);
        let (m, s, lo) = moments(ThresholdLaw::Gaussian(0.1));
        assert!((m - 1.0).abs() < 0.011 && (s - 0.1).abs() < 0.005 && lo > 0.0);
        // Weibull K = 2, scale 1: mean Γ(1.5) = √π/2, sd √(1 − π/4).
        let (m, s, lo) = moments(ThresholdLaw::Weibull(2.0));
        let pi = std::f64::consts::PI;
        assert!((m - pi.sqrt() / 2.0).abs() < 0.011, "{m}");
        assert!(
            (s - (1.0 - pi / 4.0).sqrt()).abs() < 0.01 && lo > 0.0,
            "{s}"
        );
        // Log-normal S = 0.3: mean exactly 1, sd √(e^{0.09} − 1) = 0.3069 (the mean's
        // standard error 0.0022, so 0.011 is 5 of them).
        let (m, s, lo) = moments(ThresholdLaw::LogNormal(0.3));
        assert!((m - 1.0).abs() < 0.011, "{m}");
        assert!(
            (s - (0.09f64.exp() - 1.0).sqrt()).abs() < 0.01 && lo > 0.0,
            "{s}"
        );
        let (m, s, _) = moments(ThresholdLaw::Homogeneous);
        assert_eq!((m, s), (1.0, 0.0));
    }
}
