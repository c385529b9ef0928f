//! Project automation, run as `cargo xtask <task>`.
//!
//! - `validate [--quick] [--out DIR] [--threads N]`: the physics validation — every
//!   claim of the paper checked, every figure drawn, `report.md` and `report.json`
//!   written (default `target/validation/PROFILE/`). Exits non-zero iff a check fails.
//! - `bench-report [--sizes L,L,…] [--cubic-sizes L,L,…] [--out DIR]`: the self-timed backend comparison
//!   (per-break cost, its ratio to the triangular-solve floor and to refactoring, whole
//!   `F_c` runs, peak memory, the recommended backend per size), as Markdown and JSON
//!   (default `target/bench-report/`).
//! - `study [--small] [--only square|cubic] [--out DIR] [--threads N] [--docs]`: the
//!   fidelity study (g(Φ) against size, under each reading of the paper, Fig. 5's CV,
//!   homogenisation) and the 3D law against size, resumable from the stages it keeps
//!   (default `target/study/PROFILE/`).
//! - `ci`: the checks CI runs — `cargo fmt --check`, `cargo clippy -D warnings` on
//!   every target, the test suite (`cargo test --workspace --release`) and
//!   `validate --quick`.

mod bench;
mod ci;
mod example_data;
mod study;
mod validate;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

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
        /// Output directory [default: target/validation/PROFILE].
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
        /// Sides of the 3D cubic rows [default: 8,12,16,24,32].
        #[arg(long, value_delimiter = ',')]
        cubic_sizes: Option<Vec<usize>>,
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
        /// The lattice: square or cubic.
        #[arg(long, default_value = "square")]
        geometry: String,
    },
    /// The fidelity study: g(Φ) against size and under each reading of the paper, and
    /// the 3D law against size.
    Study {
        /// The small profile (seconds; what the tests recompute).
        #[arg(long)]
        small: bool,
        /// Only one part: `square` (the 2D study) or `cubic` (the 3D size study).
        #[arg(long, value_parser = ["square", "cubic"])]
        only: Option<String>,
        /// Output directory [default: target/study/PROFILE].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads [default: all cores]; results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Also write the committed copies in docs/src/.
        #[arg(long)]
        docs: bool,
    },
    /// Regenerate the synthetic creep dataset `examples/creep-synthetic.csv`.
    ExampleData,
    /// fmt check, clippy -D warnings, the test suite and `validate --quick`.
    Ci,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let ok = match cli.task {
        Task::Validate {
            quick,
            out,
            threads,
        } => validate::validate(quick, out, threads),
        Task::BenchReport {
            sizes,
            cubic_sizes,
            out,
        } => bench::bench_report(sizes, cubic_sizes, out),
        Task::BenchOne {
            backend,
            side,
            geometry,
        } => match geometry.parse() {
            Ok(geometry) => bench::bench_one(&backend, geometry, side),
            Err(e) => {
                eprintln!("error: {e}");
                false
            }
        },
        Task::Study {
            small,
            only,
            out,
            threads,
            docs,
        } => study::study(small, only.as_deref(), out, threads, docs),
        Task::ExampleData => example_data::example_data(),
        Task::Ci => ci::ci(),
    };
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
