//! Project automation, run as `cargo xtask <task>`.
//!
//! - `validate [--quick] [--out DIR] [--threads N]`: the physics validation — every
//!   claim of the paper checked, every figure drawn, `report.md` and `report.json`
//!   written (default `target/validation/<profile>/`). Exits non-zero iff a check fails.
//! - `bench-report [--sizes L,L,…] [--out DIR]`: the self-timed backend comparison
//!   (per-break cost, its ratio to the triangular-solve floor and to refactoring, whole
//!   `F_c` runs, peak memory, the recommended backend per size), as Markdown and JSON
//!   (default `target/bench-report/`).
//! - `ci`: the checks CI runs — `cargo fmt --check`, `cargo clippy -D warnings` on
//!   every target, the test suite (`cargo test --workspace --release`) and
//!   `validate --quick`.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::{Command, ExitCode};
use thermofrac_benches::report;
use thermofrac_solvers::BackendKind;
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
    /// Time every backend per size and write the backend report.
    BenchReport {
        /// Lattice sides [default: 16,32,64,100,128,256,512].
        #[arg(long, value_delimiter = ',')]
        sizes: Option<Vec<usize>>,
        /// Output directory [default: target/bench-report].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Measure one backend at one size and print the row as JSON (used by bench-report,
    /// which runs each measurement in its own process).
    #[command(hide = true)]
    BenchOne {
        /// Backend name.
        backend: String,
        /// Lattice side.
        side: usize,
    },
    /// Regenerate the synthetic creep dataset `examples/creep-synthetic.csv`.
    ExampleData,
    /// fmt check, clippy -D warnings, the test suite and `validate --quick`.
    Ci,
}

/// Measures one backend at one size and prints the row as JSON.
fn bench_one(backend: &str, side: usize) -> bool {
    let kind = match backend.parse::<BackendKind>() {
        Ok(kind) if kind != BackendKind::Auto => kind,
        _ => {
            eprintln!("error: unknown backend {backend}");
            return false;
        }
    };
    match serde_json::to_string(&report::measure(kind, side)) {
        Ok(json) => {
            println!("{json}");
            true
        }
        Err(e) => {
            eprintln!("error: {e}");
            false
        }
    }
}

fn bench_report(sizes: Option<Vec<usize>>, out: Option<PathBuf>) -> bool {
    let sizes = sizes.unwrap_or_else(|| report::DEFAULT_SIZES.to_vec());
    if let Some(bad) = sizes.iter().find(|&&s| !(4..=4096).contains(&s)) {
        eprintln!("error: --sizes: {bad} is outside 4..=4096");
        return false;
    }
    let out = out.unwrap_or_else(|| PathBuf::from("target/bench-report"));
    let Ok(exe) = std::env::current_exe() else {
        eprintln!("error: cannot find the xtask executable to measure in child processes");
        return false;
    };
    let mut rows = Vec::new();
    for &side in &sizes {
        for kind in BackendKind::CONCRETE
            .into_iter()
            .filter(|&k| side <= report::size_limit(k))
        {
            eprint!("bench-report: {} at L = {side} … ", kind.name());
            let output = Command::new(&exe)
                .args(["bench-one", kind.name(), &side.to_string()])
                .output();
            let row = output.map_err(|e| e.to_string()).and_then(|o| {
                if o.status.success() {
                    serde_json::from_slice::<report::Row>(&o.stdout).map_err(|e| e.to_string())
                } else {
                    Err(String::from_utf8_lossy(&o.stderr).into_owned())
                }
            });
            match row {
                Ok(row) => {
                    eprintln!("{:.3e} s per break", row.per_break_seconds);
                    rows.push(row);
                }
                Err(e) => {
                    eprintln!("failed: {e}");
                    return false;
                }
            }
        }
    }
    eprintln!("bench-report: event-driven vs stepped dynamics at L = 50 …");
    let report = report::Report::new(rows, report::compare_dynamics(3));
    let markdown = report.markdown();
    let written = std::fs::create_dir_all(&out)
        .and_then(|()| std::fs::write(out.join("report.md"), &markdown))
        .and_then(|()| {
            let json = serde_json::to_string_pretty(&report).map_err(std::io::Error::other)?;
            std::fs::write(out.join("report.json"), json)
        });
    if let Err(e) = written {
        eprintln!("error: writing {}: {e}", out.display());
        return false;
    }
    print!("{markdown}");
    println!("\nreport: {}", out.join("report.md").display());
    true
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

/// Writes the synthetic creep dataset into `examples/`.
fn example_data() -> bool {
    use thermofrac_analysis::synthetic::{EXAMPLE, creep_example};
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/creep-synthetic.csv");
    match std::fs::write(&path, creep_example(&EXAMPLE)) {
        Ok(()) => {
            println!("wrote {}", path.display());
            true
        }
        Err(e) => {
            eprintln!("error: cannot write {}: {e}", path.display());
            false
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let ok = match cli.task {
        Task::Validate {
            quick,
            out,
            threads,
        } => validate(quick, out, threads),
        Task::BenchReport { sizes, out } => bench_report(sizes, out),
        Task::BenchOne { backend, side } => bench_one(&backend, side),
        Task::ExampleData => example_data(),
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
