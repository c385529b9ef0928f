//! Project automation, run as `cargo xtask <task>`.
//!
//! - `validate [--quick] [--out DIR] [--threads N] [--docs]`: the physics validation —
//!   every claim of the paper checked, every figure drawn, `report.md` and `report.json`
//!   written (default `target/validation/PROFILE/`); with `--docs` also the guide's
//!   page `docs/src/validation.md` and its figures. Exits non-zero iff a check fails.
//! - `bench-report [--sizes L,L,…] [--cubic-sizes L,L,…] [--out DIR] [--docs]`: the
//!   self-timed backend comparison (per-break cost, its ratio to the triangular-solve
//!   floor and to refactoring, whole `F_c` runs, peak memory, the recommended backend
//!   per size), as Markdown and JSON (default `target/bench-report/`); with `--docs`
//!   also the guide's page `docs/src/benchmarks.md`.
//! - `study [--small] [--only square|cubic] [--out DIR] [--threads N] [--docs]`: the
//!   fidelity study (g(Φ) against size, under each reading of the paper, Fig. 5's CV,
//!   homogenisation) and the 3D law against size, resumable from the stages it keeps
//!   (default `target/study/PROFILE/`); `--side L` computes only the 2D stages at one
//!   side (a job array's task) for a later run to collect.
//! - `docs-check`: every relative link and image of `README.md` and `docs/src/*.md`
//!   points at a file that exists (and, with `#anchor`, at a heading of it).
//! - `module-cycles [--root DIR]`: the import graph of each crate's modules has no circle.
//! - `ci`: runs `.ci/run`, the one definition of what CI checks.

mod bench;
mod ci;
mod docs_check;
mod example_data;
mod machine;
mod modules;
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
        /// Also write the guide's page docs/src/validation.md and its figures.
        #[arg(long)]
        docs: bool,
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
        /// Also write the guide's page docs/src/benchmarks.md.
        #[arg(long)]
        docs: bool,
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
        /// Only the 2D stages at this side, kept in OUT/stages/ for a later run to
        /// collect (one task of a job array); writes no report.
        #[arg(long, conflicts_with_all = ["only", "docs"])]
        side: Option<usize>,
        /// Also write the committed copies in docs/src/.
        #[arg(long)]
        docs: bool,
    },
    /// Regenerate the synthetic creep dataset `examples/creep-synthetic.csv`.
    ExampleData,
    /// Check the relative links and images of README.md and docs/src/*.md.
    DocsCheck,
    /// Check that no crate's modules import each other in a circle.
    ModuleCycles {
        /// The checkout to read [default: this workspace].
        #[arg(long, value_name = "DIR")]
        root: Option<PathBuf>,
    },
    /// Run `.ci/run`, the one definition of CI.
    Ci,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let ok = match cli.task {
        Task::Validate {
            quick,
            out,
            threads,
            docs,
        } => validate::validate(quick, out, threads, docs),
        Task::BenchReport {
            sizes,
            cubic_sizes,
            out,
            docs,
        } => bench::bench_report(sizes, cubic_sizes, out, docs),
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
            side,
            docs,
        } => match side {
            Some(side) => study::study_side(small, side, out, threads),
            None => study::study(small, only.as_deref(), out, threads, docs),
        },
        Task::ExampleData => example_data::example_data(),
        Task::DocsCheck => docs_check::docs_check(),
        Task::ModuleCycles { root } => {
            match modules::check(&root.unwrap_or_else(machine::workspace_root)) {
                Ok(()) => true,
                Err(e) => {
                    eprintln!("error: {e}");
                    false
                }
            }
        }
        Task::Ci => ci::ci(),
    };
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
