//! How a command fails: a message and an exit code (2 for bad input, 1 for a failed
//! computation), with the conversions from the libraries' errors.

use thermofrac_sweep::{StoreError, SweepError};

/// A failure with its exit code: 2 for bad input, 1 for a failed computation.
pub struct Failure {
    /// The exit code.
    pub code: u8,
    /// What went wrong, in one line.
    pub message: String,
}

/// Bad input: exit code 2.
pub fn bad_input(message: String) -> Failure {
    Failure { code: 2, message }
}

impl From<StoreError> for Failure {
    fn from(e: StoreError) -> Self {
        let code = match e {
            StoreError::Sqlite { .. } => 1,
            _ => 2,
        };
        Failure {
            code,
            message: e.to_string(),
        }
    }
}

impl From<SweepError> for Failure {
    fn from(e: SweepError) -> Self {
        match e {
            SweepError::Plan(e) => bad_input(e.to_string()),
            SweepError::Store(e) => e.into(),
            other => Failure {
                code: 1,
                message: other.to_string(),
            },
        }
    }
}
