//! `ci`: runs `.ci/run`, the one definition of what CI checks.

use std::process::Command;

/// Runs `bash .ci/run` from the workspace root; true when it passes.
pub fn ci() -> bool {
    let root = crate::machine::workspace_root();
    match Command::new("bash")
        .arg(root.join(".ci/run"))
        .current_dir(&root)
        .status()
    {
        Ok(status) => status.success(),
        Err(e) => {
            eprintln!("error: cannot run .ci/run: {e}");
            false
        }
    }
}
