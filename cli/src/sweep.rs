//! `thermofrac sweep`: parses the subcommand, calls the sweep library
//! (`thermofrac_sweep`) and prints what it returns.

use crate::args::SweepCommand;
use crate::failure::{Failure, bad_input};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use thermofrac_analysis::files::write_whole;
use thermofrac_analysis::numbers::count;
use thermofrac_sweep::{Plan, ProgressLine, RunOptions, Shard, Store};
use thermofrac_sweep::{export, merge, slurm};

/// The default store of a plan: beside it, with the extension `.sqlite`.
pub fn default_db(plan_file: &Path) -> PathBuf {
    plan_file.with_extension("sqlite")
}

/// Writes `text` to `out` (through a temporary file renamed into place, so a failure
/// leaves any earlier file whole), or to stdout.
fn write_out(out: Option<&Path>, text: &str) -> Result<(), Failure> {
    let Some(path) = out else {
        let mut stdout = std::io::stdout().lock();
        return stdout
            .write_all(text.as_bytes())
            .and_then(|()| stdout.flush())
            .map_err(|e| Failure {
                code: 1,
                message: format!("cannot write to stdout: {e}"),
            });
    };
    let fail = |e: std::io::Error| Failure {
        code: 1,
        message: format!("cannot write {}: {e}", path.display()),
    };
    if path.file_name().is_none() {
        return Err(bad_input(format!("{}: not a file name", path.display())));
    }
    write_whole(path, text).map_err(fail)
}

/// Runs one `sweep` subcommand.
pub fn execute(command: SweepCommand) -> Result<(), Failure> {
    match command {
        SweepCommand::Run(args) => {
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
            println!(
                "{}: {} of {} samples stored ({} by this run)",
                db.display(),
                outcome.stored,
                outcome.planned,
                outcome.written
            );
            Ok(())
        }
        SweepCommand::Status { db } => {
            let store = Store::open(&db)?;
            print!("{}", export::status(&store)?);
            Ok(())
        }
        SweepCommand::Export {
            db,
            format,
            out,
            summary,
        } => {
            let store = Store::open(&db)?;
            let text = export::export(&store, format, summary)?;
            write_out(out.as_deref(), &text)
        }
        SweepCommand::Slurm(args) => {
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
            let script = slurm::script(&plan, &plan_file, &program, &job)
                .map_err(|e| bad_input(e.to_string()))?;
            if let Some(warning) = slurm::warning(&plan, &job) {
                eprintln!("{warning}");
            }
            write_out(args.out.as_deref(), &script)
        }
        SweepCommand::Merge { out, shards } => {
            let report = merge::merge(&out, &shards)?;
            for input in &report.inputs {
                let shard = input
                    .shard
                    .map_or_else(String::new, |s| format!(" (shard {s})"));
                println!(
                    "{}{shard}: {} added, {} dropped",
                    input.path.display(),
                    count(input.count.added as u64, "sample"),
                    count(input.count.duplicates as u64, "duplicate")
                );
            }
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
            println!(
                "{}: {have} of {} of the plan{}",
                out.display(),
                count(want, "sample"),
                if have >= want { " — complete" } else { "" }
            );
            Ok(())
        }
    }
}
