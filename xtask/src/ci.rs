//! `ci`: the checks CI runs.

use std::process::Command;

/// The test command of the README; CI runs exactly this.
pub const TEST_COMMAND: &[&str] = &["test", "--workspace", "--release"];

/// `cargo fmt --check`, clippy `-D warnings`, the README's test command and the quick
/// validation; true when all pass.
pub fn ci() -> bool {
    cargo(&["fmt", "--all", "--", "--check"])
        && cargo(&[
            "clippy",
            "--workspace",
            "--all-targets",
            "--release",
            "--",
            "-D",
            "warnings",
        ])
        && cargo(TEST_COMMAND)
        && crate::validate::validate(true, None, None)
}

fn cargo(args: &[&str]) -> bool {
    eprintln!("$ cargo {}", args.join(" "));
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    match Command::new(cargo).args(args).status() {
        Ok(status) => status.success(),
        Err(e) => {
            eprintln!("cannot run cargo: {e}");
            false
        }
    }
}
