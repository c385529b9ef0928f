//! The structured result of one validation check.

use serde::Serialize;

/// Outcome of a check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The criterion holds.
    Pass,
    /// The criterion fails for something the model must satisfy: a regression.
    Fail,
    /// The model as specified does not reproduce the paper's number or claim; the
    /// report says why. Not a regression.
    DiffersFromPaper,
    /// A question the field asks of experiments (not a claim of the paper nor a
    /// property the specification requires) that the stated criterion does not answer
    /// yes; the finding says whether the data say no or cannot tell. Not a regression.
    NotShown,
}

impl Verdict {
    /// The word used in tables.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "FAIL",
            Verdict::DiffersFromPaper => "differs from paper",
            Verdict::NotShown => "not shown",
        }
    }

    /// `pass` when `holds`, else `miss`.
    pub fn from(holds: bool, miss: Verdict) -> Self {
        if holds { Verdict::Pass } else { miss }
    }
}

/// One measured quantity beside the paper's value.
#[derive(Debug, Clone, Serialize)]
pub struct Measurement {
    /// What was measured.
    pub quantity: String,
    /// The paper's value or claim (`None`: the paper gives none).
    pub paper: Option<String>,
    /// Measured value.
    pub value: f64,
    /// Its standard uncertainty, when it has one.
    pub uncertainty: Option<f64>,
}

impl Measurement {
    /// A measurement with an uncertainty.
    pub fn new(
        quantity: impl Into<String>,
        paper: Option<&str>,
        value: f64,
        uncertainty: f64,
    ) -> Self {
        Self {
            quantity: quantity.into(),
            paper: paper.map(str::to_string),
            value,
            uncertainty: Some(uncertainty),
        }
    }

    /// A measurement without an uncertainty (exact, or a count).
    pub fn exact(quantity: impl Into<String>, paper: Option<&str>, value: f64) -> Self {
        Self {
            quantity: quantity.into(),
            paper: paper.map(str::to_string),
            value,
            uncertainty: None,
        }
    }
}

/// The result of one check.
#[derive(Debug, Clone, Serialize)]
pub struct CheckResult {
    /// Short id, e.g. `fig1a`.
    pub id: String,
    /// The paper's claim in words.
    pub claim: String,
    /// Which ensemble and averages the measurement uses.
    pub ensemble: String,
    /// The criterion, with its justification.
    pub criterion: String,
    /// Measured quantities beside the paper's.
    pub measurements: Vec<Measurement>,
    /// The verdict.
    pub verdict: Verdict,
    /// What the numbers say, in words (why it differs, when it does).
    pub finding: String,
    /// Figure file stems.
    pub figures: Vec<String>,
    /// Values behind the measurements that a table would not hold (per-pattern
    /// values, for instance); absent for most checks.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub data: Option<serde_json::Value>,
}
