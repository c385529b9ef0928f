//! Spring stiffnesses `k_s`, one per spring (docs/src/model.md, "Quenched disorder").
//!
//! The paper's springs all have `k = 1`; a [`StiffnessLaw`] draws them per spring, once
//! per sample, from the sample's own stream. A spring's force is `k_s (u_a − u_b)`:
//! the matrix stays a grounded symmetric M-matrix for any positive stiffnesses, so the
//! backends, their rank-1 updates (a removed spring's term is `k_s w wᵀ`) and the
//! quasi-static search's maximum-principle bounds hold unchanged.

use rand::Rng;
use std::fmt;

/// Per-spring stiffnesses, indexed by spring id.
#[derive(Debug, Clone, PartialEq)]
pub struct Stiffnesses {
    values: Vec<f64>,
}

impl Stiffnesses {
    /// Stiffnesses from explicit values, one per spring id; each must be finite and
    /// `> 0` (the spring whose value is not is named).
    pub fn from_values(values: Vec<f64>) -> Result<Self, String> {
        match values
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v > 0.0))
        {
            Some((spring, value)) => Err(format!(
                "stiffness of spring {spring} is {value}: stiffnesses must be finite and > 0"
            )),
            None => Ok(Self { values }),
        }
    }

    /// Stiffness of one spring.
    pub fn get(&self, spring: usize) -> f64 {
        self.values[spring]
    }

    /// All stiffnesses, indexed by spring id.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

/// How a sample's stiffnesses are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum StiffnessLaw {
    /// `k = 1` everywhere (the paper's medium; the default).
    #[default]
    Homogeneous,
    /// Stiffness `hard` with probability `fraction`, else 1.
    TwoPhase {
        /// The second phase's stiffness `H`, `10⁻⁶ ≤ H ≤ 10⁶`.
        hard: f64,
        /// Its probability `P`, `0 ≤ P ≤ 1`.
        fraction: f64,
    },
    /// `ln k` uniform on `[−W, W]`, `0 ≤ W ≤ 10`.
    LogUniform(f64),
}

/// The forms a stiffness law is written in, for messages.
pub const STIFFNESS_LAWS: &str =
    "homogeneous, two-phase:H,P (10⁻⁶ ≤ H ≤ 10⁶, 0 ≤ P ≤ 1) or log-uniform:W (0 ≤ W ≤ 10)";

impl StiffnessLaw {
    /// Checks the law's parameters against their ranges.
    pub fn check(self) -> Result<Self, String> {
        self.refusal(&self.to_string()).map_or(Ok(self), Err)
    }

    /// Why the law (written `text`) is not allowed, if it is not. The ranges keep the
    /// stiffness matrix's condition number within what the direct backends factor to
    /// the validation's tolerances (a contrast of at most 10⁶ or e²⁰).
    fn refusal(self, text: &str) -> Option<String> {
        let (ok, range) = match self {
            StiffnessLaw::Homogeneous => (true, ""),
            StiffnessLaw::TwoPhase { hard, fraction } => (
                (1e-6..=1e6).contains(&hard) && (0.0..=1.0).contains(&fraction),
                "10⁻⁶ ≤ H ≤ 10⁶ and 0 ≤ P ≤ 1",
            ),
            StiffnessLaw::LogUniform(w) => ((0.0..=10.0).contains(&w), "0 ≤ W ≤ 10"),
        };
        (!ok).then(|| format!("'{text}' is not allowed: it needs {range}"))
    }

    /// The largest ratio of two stiffnesses the law draws (1 when all are equal): the
    /// factor the stiffness matrix's condition number grows by.
    pub fn contrast(self) -> f64 {
        match self {
            StiffnessLaw::TwoPhase { hard, fraction } if fraction > 0.0 && fraction < 1.0 => {
                hard.max(1.0 / hard)
            }
            StiffnessLaw::LogUniform(w) => (2.0 * w).exp(),
            _ => 1.0,
        }
    }

    /// Whether every stiffness is 1.
    pub fn is_homogeneous(self) -> bool {
        self == StiffnessLaw::Homogeneous
    }

    /// Stiffnesses for `spring_count` springs, in spring order, from `rng`.
    pub fn draw(self, spring_count: usize, rng: &mut impl Rng) -> Stiffnesses {
        let mut one = || match self {
            StiffnessLaw::Homogeneous => 1.0,
            StiffnessLaw::TwoPhase { hard, fraction } => {
                if rng.random::<f64>() < fraction {
                    hard
                } else {
                    1.0
                }
            }
            StiffnessLaw::LogUniform(w) => (w * (2.0 * rng.random::<f64>() - 1.0)).exp(),
        };
        let values = (0..spring_count).map(|_| one()).collect();
        Stiffnesses::from_values(values).expect("every law draws finite positive stiffnesses")
    }
}

impl fmt::Display for StiffnessLaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StiffnessLaw::Homogeneous => write!(f, "homogeneous"),
            StiffnessLaw::TwoPhase { hard, fraction } => write!(f, "two-phase:{hard},{fraction}"),
            StiffnessLaw::LogUniform(w) => write!(f, "log-uniform:{w}"),
        }
    }
}

impl std::str::FromStr for StiffnessLaw {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        let bad = || format!("'{text}' is not a stiffness law: write {STIFFNESS_LAWS}");
        let text = text.trim();
        if text == "homogeneous" {
            return Ok(StiffnessLaw::Homogeneous);
        }
        let (name, numbers) = crate::laws::split(text).ok_or_else(bad)?;
        let law = match (name, numbers.as_slice()) {
            ("two-phase", &[hard, fraction]) => StiffnessLaw::TwoPhase { hard, fraction },
            ("log-uniform", &[w]) => StiffnessLaw::LogUniform(w),
            _ => return Err(bad()),
        };
        match law.refusal(text) {
            Some(problem) => Err(format!("{problem} (write {STIFFNESS_LAWS})")),
            None => Ok(law),
        }
    }
}

crate::laws::serde_as_text!(StiffnessLaw);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Stream, stream_rng};

    #[test]
    fn laws_read_and_write_their_names_and_refuse_bad_ranges() {
        for text in ["homogeneous", "two-phase:0.1,0.5", "log-uniform:2"] {
            assert_eq!(text.parse::<StiffnessLaw>().unwrap().to_string(), text);
        }
        for (text, needs) in [
            ("two-phase:0,0.5", "10⁻⁶ ≤ H ≤ 10⁶ and 0 ≤ P ≤ 1"),
            ("two-phase:0.1,1.5", "10⁻⁶ ≤ H ≤ 10⁶ and 0 ≤ P ≤ 1"),
            ("two-phase:nan,0.5", "10⁻⁶ ≤ H ≤ 10⁶ and 0 ≤ P ≤ 1"),
            ("log-uniform:-1", "0 ≤ W ≤ 10"),
            ("log-uniform:11", "0 ≤ W ≤ 10"),
        ] {
            let e = text.parse::<StiffnessLaw>().unwrap_err();
            assert!(
                e.contains(&format!("'{text}' is not allowed: it needs {needs}")),
                "{e}"
            );
        }
        for text in ["foo:1", "two-phase:0.1", "log-uniform:1,2", "two-phase", ""] {
            let e = text.parse::<StiffnessLaw>().unwrap_err();
            assert!(e.contains("is not a stiffness law"), "{e}");
        }
    }

    /// With n = 20 000 draws, the fraction of the second phase has a standard error
    /// √(P(1−P)/n) = 0.0035 at P = 0.5, so 0.018 is 5 standard errors; `ln k` uniform
    /// on [−W, W] has sd W/√3, so its mean's standard error is 2/√3/141 = 0.008 at
    /// W = 2, and 0.04 is 5 of them.
    #[test]
    fn draws_follow_their_law() {
        let n = 20_000;
        let draw = |law: StiffnessLaw| law.draw(n, &mut stream_rng(4, Stream::Stiffness));
        let k = draw(StiffnessLaw::TwoPhase {
            hard: 0.1,
            fraction: 0.5,
        });
        let hard = k.values().iter().filter(|&&v| v == 0.1).count();
        assert_eq!(hard + k.values().iter().filter(|&&v| v == 1.0).count(), n);
        assert!((hard as f64 / n as f64 - 0.5).abs() < 0.018);
        let k = draw(StiffnessLaw::LogUniform(2.0));
        let logs: Vec<f64> = k.values().iter().map(|v| v.ln()).collect();
        let mean = logs.iter().sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.04, "{mean}");
        assert!(logs.iter().all(|l| l.abs() <= 2.0 + 1e-12));
        assert!(
            draw(StiffnessLaw::Homogeneous)
                .values()
                .iter()
                .all(|&v| v == 1.0)
        );
        assert!(Stiffnesses::from_values(vec![1.0, 0.0]).is_err());
    }
}
