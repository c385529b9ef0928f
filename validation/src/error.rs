//! Why a validation run could not finish (distinct from a check that fails).

use thermofrac_model::{SampleError, SolverError};
use thiserror::Error;

/// Why a validation run could not finish (distinct from a check that fails).
#[derive(Debug, Error)]
pub enum ValidationError {
    /// A lattice, ensemble or thread pool could not be set up.
    #[error("setup: {0}")]
    Setup(String),
    /// A sample could not be built or solved.
    #[error(transparent)]
    Sample(#[from] SampleError),
    /// Something the checks rely on did not happen.
    #[error("unexpected: {0}")]
    Unexpected(String),
    /// Writing the report or a figure failed.
    #[error("writing {0}")]
    Output(String),
}

impl From<thermofrac_sweep::Interrupted> for ValidationError {
    fn from(e: thermofrac_sweep::Interrupted) -> Self {
        ValidationError::Unexpected(e.to_string())
    }
}

impl From<SolverError> for ValidationError {
    fn from(e: SolverError) -> Self {
        ValidationError::Sample(e.into())
    }
}
