//! Project automation, run as `cargo xtask <task>`.
//!
//! - `ci`: the checks CI runs — `cargo fmt --check`, `cargo clippy -D warnings` on
//!   every target, and the test suite (`cargo test --workspace --release`).

use std::process::{Command, ExitCode};

/// The test command of the README; CI runs exactly this.
const TEST_COMMAND: &[&str] = &["test", "--workspace", "--release"];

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

fn ci() -> bool {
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
}

fn main() -> ExitCode {
    let task = std::env::args().nth(1);
    let ok = match task.as_deref() {
        Some("ci") => ci(),
        _ => {
            eprintln!("usage: cargo xtask ci");
            eprintln!("  ci   fmt check, clippy -D warnings, cargo test --workspace --release");
            return ExitCode::from(2);
        }
    };
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
