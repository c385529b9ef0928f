//! `thermofrac sweep`: parses the subcommand, calls the sweep library
//! (`thermofrac_sweep`) and prints what it returns.

use crate::args::{SlurmArgs, SweepCommand, SweepRunArgs};
use crate::failure::{Failure, bad_input};
use crate::out;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use thermofrac_analysis::numbers::count;
use thermofrac_sweep::{Plan, ProgressLine, RunOptions, Shard, Store};
use thermofrac_sweep::{export, merge, slurm};

/// The default store of a plan: beside it, with the extension `.sqlite`.
pub fn default_db(plan_file: &Path) -> PathBuf {
    plan_file.with_extension("sqlite")
}

/// Runs one `sweep` subcommand.
pub fn execute(command: SweepCommand) -> Result<(), Failure> {
    match command {
        SweepCommand::Run(args) => run(args),
        SweepCommand::Status { db } => {
            let store = Store::open_read_only(&db)?;
            out::print(&export::status(&store)?)
        }
        SweepCommand::Export {
            db,
            format,
            out,
            summary,
        } => {
            let store = Store::open_read_only(&db)?;
            let text = export::export(&store, format, summary)?;
            out::write(out.as_deref(), &text, &[&db])
        }
        SweepCommand::Slurm(args) => slurm_script(args),
        SweepCommand::Merge { out, shards } => merge_shards(&out, &shards),
    }
}

/// `sweep run`: the plan's samples not yet stored, into its store.
fn run(args: SweepRunArgs) -> Result<(), Failure> {
    let plan = Plan::read(&args.plan).map_err(|e| bad_input(e.to_string()))?;
    let db = args.db.unwrap_or_else(|| default_db(&args.plan));
    let progress = ProgressLine::default();
    let options = RunOptions {
        threads: args.threads.map(|t| t as usize),
        shard: args.shard.unwrap_or(Shard::ALL),
        replan: args.replan,
        progress: &progress,
    };
    let outcome = thermofrac_sweep::run(&plan, &db, &options)?;
    out::print(&format!(
        "{}: {} of {} samples stored ({} by this run)\n",
        db.display(),
        outcome.stored,
        outcome.planned,
        outcome.written
    ))
}

/// `sweep slurm`: the job-array script of a checked plan.
fn slurm_script(args: SlurmArgs) -> Result<(), Failure> {
    let plan = Plan::read(&args.plan).map_err(|e| bad_input(e.to_string()))?;
    let plan_file = std::path::absolute(&args.plan)
        .map_err(|e| bad_input(format!("{}: {e}", args.plan.display())))?;
    let program = std::env::current_exe().map_err(|e| Failure {
        code: 1,
        message: format!("cannot find the thermofrac executable: {e}"),
    })?;
    let job = slurm::JobArray {
        tasks: args.array,
        threads: args.threads,
        time: args.time,
        partition: args.partition,
    };
    thermofrac_sweep::execute::check(&plan).map_err(|e| bad_input(e.to_string()))?;
    let script =
        slurm::script(&plan, &plan_file, &program, &job).map_err(|e| bad_input(e.to_string()))?;
    if let Some(warning) = slurm::warning(&plan, &job) {
        eprintln!("{warning}");
    }
    // The script must not replace the plan or a store it names.
    let stores: Vec<PathBuf> = std::iter::once(default_db(&plan_file))
        .chain((1..=job.tasks).map(|i| slurm::shard_db(&plan_file, i, job.tasks)))
        .collect();
    let inputs: Vec<&Path> = std::iter::once(args.plan.as_path())
        .chain(stores.iter().map(PathBuf::as_path))
        .collect();
    out::write(args.out.as_deref(), &script, &inputs)
}

/// `sweep merge`: shard stores into `out`, with what each added and what is missing.
fn merge_shards(out: &Path, shards: &[PathBuf]) -> Result<(), Failure> {
    let report = merge::merge(out, shards)?;
    let mut added = String::new();
    for input in &report.inputs {
        let shard = input
            .shard
            .map_or_else(String::new, |s| format!(" (shard {s})"));
        let _ = writeln!(
            added,
            "{}{shard}: {} added, {} dropped",
            input.path.display(),
            count(input.count.added as u64, "sample"),
            count(input.count.duplicates as u64, "duplicate")
        );
    }
    out::print(&added)?;
    for input in report.partial() {
        eprintln!(
            "warning: {} holds {} of the {} of {}: rerun that task (its samples \
             merge in later)",
            input.path.display(),
            input.stored.0,
            count(input.stored.1, "sample"),
            input
                .shard
                .map_or_else(|| "the plan".into(), |s| format!("shard {s}"))
        );
    }
    if !report.missing.is_empty() {
        let names: Vec<String> = report.missing.iter().map(|s| s.to_string()).collect();
        eprintln!(
            "warning: no store given for {} {}",
            if names.len() == 1 { "shard" } else { "shards" },
            names.join(", ")
        );
    }
    let (have, want) = report.stored;
    out::print(&format!(
        "{}: {have} of {} of the plan{}\n",
        out.display(),
        count(want, "sample"),
        if have >= want { " — complete" } else { "" }
    ))
}
