//! Breaking thresholds `f_c,s`, one per spring.
//!
//! The paper's medium is homogeneous (`f_c = 1` everywhere); any per-spring law
//! (disordered thresholds, the homogenised network with `f_c = F_c(Φ)`) is a
//! [`Thresholds`] built from its values.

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
