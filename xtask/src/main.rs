//! Project automation, run as `cargo xtask <task>`.
//!
//! - `validate [--quick] [--out DIR] [--threads N]`: the physics validation — every
//!   claim of the paper checked, every figure drawn, `report.md` and `report.json`
//!   written (default `target/validation/<profile>/`). Exits non-zero iff a check fails.
//! - `ci`: the checks CI runs — `cargo fmt --check`, `cargo clippy -D warnings` on
//!   every target, the test suite (`cargo test --workspace --release`) and
//!   `validate --quick`.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::{Command, ExitCode};
use thermofrac_validation::Profile;

/// The test command of the README; CI runs exactly this.
const TEST_COMMAND: &[&str] = &["test", "--workspace", "--release"];

#[derive(Parser)]
#[command(name = "cargo xtask", about = "thermofrac project automation")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Reproduce the paper: run every validation check and write the report.
    Validate {
        /// Small lattices and ensembles (minutes; what CI runs).
        #[arg(long)]
        quick: bool,
        /// Output directory [default: target/validation/<profile>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads [default: all cores]; results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// fmt check, clippy -D warnings, the test suite and `validate --quick`.
    Ci,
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

fn validate(quick: bool, out: Option<PathBuf>, threads: Option<usize>) -> bool {
    if threads == Some(0) {
        eprintln!("error: --threads must be at least 1");
        return false;
    }
    let profile = if quick {
        Profile::quick()
    } else {
        Profile::full()
    };
    let out = out.unwrap_or_else(|| PathBuf::from("target/validation").join(profile.name));
    eprintln!(
        "validation: {} profile, writing to {}",
        profile.name,
        out.display()
    );
    let report = match thermofrac_validation::run(&profile, threads, &out) {
        Ok(report) => report,
        Err(e) => {
            eprintln!("error: validation could not finish: {e}");
            return false;
        }
    };
    if let Err(e) = report.write(&out) {
        eprintln!("error: {e}");
        return false;
    }
    print!("{}", report.table());
    println!("report: {}", out.join("report.md").display());
    !report.failed()
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let ok = match cli.task {
        Task::Validate {
            quick,
            out,
            threads,
        } => validate(quick, out, threads),
        Task::Ci => {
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
                && validate(true, None, None)
        }
    };
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
