//! Where a command's results go: standard output, or a file written whole (through a
//! temporary file renamed into place) and never over one of the command's inputs.
//! Every result the command line prints or writes goes through here.

use crate::failure::{Failure, bad_input, closed_output};
use std::io::Write as _;
use std::path::Path;
use thermofrac_analysis::files::{OutputError, write_output};

/// Writes `text` to standard output. A reader that closed the pipe (`| head`) ends the
/// command quietly, with success; any other failure (a full disk) is named.
pub fn print(text: &str) -> Result<(), Failure> {
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::BrokenPipe => closed_output(),
            _ => Failure {
                code: 1,
                message: format!("cannot write to standard output: {e}"),
            },
        })
}

/// Writes `text` to the file `path` (see the module), refusing a `path` that is one of
/// `inputs` (exit 2).
pub fn file(path: &Path, text: &str, inputs: &[&Path]) -> Result<(), Failure> {
    write_output(path, text, inputs).map_err(output_failure)
}

/// An output file not written, as the command line reports it: a refused name is bad
/// input, a failed write an error.
pub fn output_failure(e: OutputError) -> Failure {
    match e {
        OutputError::Input { .. } | OutputError::Name(_) | OutputError::Exists(_) => {
            bad_input(e.to_string())
        }
        OutputError::Io { .. } => Failure {
            code: 1,
            message: e.to_string(),
        },
    }
}

/// Writes `text` to `out`, or to standard output when there is none.
pub fn write(out: Option<&Path>, text: &str, inputs: &[&Path]) -> Result<(), Failure> {
    match out {
        Some(path) => file(path, text, inputs),
        None => print(text),
    }
}
