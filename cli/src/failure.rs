//! How a command fails: a message and an exit code (2 for bad input, 1 for a failed
//! computation), with the conversions from the libraries' errors.

use thermofrac_analysis::files::OutputError;
use thermofrac_sweep::{StoreError, SweepError};

/// A failure with its exit code: 2 for bad input, 1 for a failed computation.
pub struct Failure {
    /// The exit code.
    pub code: u8,
    /// What went wrong, in one line.
    pub message: String,
}

/// Standard output closed by its reader (`| head`): the command ends quietly with
/// success, as Unix tools do (code 0, no message).
pub fn closed_output() -> Failure {
    Failure {
        code: 0,
        message: String::new(),
    }
}

/// Bad input: exit code 2.
pub fn bad_input(message: String) -> Failure {
    Failure { code: 2, message }
}

impl From<StoreError> for Failure {
    fn from(e: StoreError) -> Self {
        // The environment failed (SQLite, permissions, the disk): 1; the input is at
        // fault: 2.
        let code = match e {
            StoreError::Sqlite { .. }
            | StoreError::Unavailable { .. }
            | StoreError::Output(OutputError::Io { .. }) => 1,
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
