//! Slurm job arrays: one task per shard, each into its own store, merged afterwards.
//!
//! The script is safe whatever the paths hold: every path and value reaches the shell
//! single-quoted, the `#SBATCH` values are checked (a wall time as sbatch reads it, a
//! partition name), and each task logs to `STEM.JOBID_TASK.log` beside the plan, so a
//! rerun of a task never overwrites the log of the run that failed.

use crate::plan::Plan;
use std::path::{Path, PathBuf};
use thermofrac_analysis::numbers::count;
use thiserror::Error;

/// Options of the generated `sbatch` script.
#[derive(Debug, Clone)]
pub struct JobArray {
    /// Tasks (= shards).
    pub tasks: u64,
    /// CPUs (worker threads) per task.
    pub threads: u64,
    /// Wall-time limit per task, as sbatch reads it (`MM`, `HH:MM:SS`, `D-HH`, …).
    pub time: Option<String>,
    /// Partition (or comma-separated partitions), if any.
    pub partition: Option<String>,
}

/// A job array that cannot be written.
#[derive(Debug, Error, PartialEq)]
pub enum SlurmError {
    /// `--time` is not a wall time.
    #[error(
        "--time '{0}' is not a wall time sbatch reads: write MM, MM:SS, HH:MM:SS, D-HH, \
         D-HH:MM or D-HH:MM:SS (digits only)"
    )]
    Time(String),
    /// `--partition` is not a partition name.
    #[error(
        "--partition '{0}' is not a partition name: letters, digits, '_', '-' and '.', \
         several separated by commas"
    )]
    Partition(String),
    /// The plan's path cannot be written in an `#SBATCH` line.
    #[error(
        "{0}: the plan's path holds a character that an #SBATCH line cannot carry \
         (a quote, a backslash, '%' or a control character); move the plan"
    )]
    Path(PathBuf),
}

/// Checks a wall time in one of the forms sbatch accepts.
fn check_time(time: &str) -> Result<(), SlurmError> {
    let digits = |s: &str| !s.is_empty() && s.len() <= 6 && s.bytes().all(|b| b.is_ascii_digit());
    let clock = |s: &str, most: usize| {
        let parts: Vec<&str> = s.split(':').collect();
        parts.len() <= most && parts.iter().all(|p| digits(p))
    };
    let ok = match time.split_once('-') {
        Some((days, rest)) => digits(days) && clock(rest, 3),
        None => clock(time, 3),
    };
    if ok {
        Ok(())
    } else {
        Err(SlurmError::Time(time.to_string()))
    }
}

fn check_partition(name: &str) -> Result<(), SlurmError> {
    let word = |w: &str| {
        !w.is_empty()
            && w.bytes()
                .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'.'))
    };
    if name.split(',').all(word) {
        Ok(())
    } else {
        Err(SlurmError::Partition(name.to_string()))
    }
}

/// The store of shard `index` of `count` for `plan`: beside the plan file.
pub fn shard_db(plan_file: &Path, index: u64, count: u64) -> PathBuf {
    let (prefix, suffix) = shard_name(plan_file, count);
    PathBuf::from(format!("{prefix}{index}{suffix}"))
}

/// The path of a shard store around its index: `(DIR/STEM.shard-, -of-N.sqlite)`.
fn shard_name(plan_file: &Path, count: u64) -> (String, String) {
    (
        plan_file
            .with_file_name(format!("{}.shard-", stem(plan_file)))
            .display()
            .to_string(),
        format!("-of-{count}.sqlite"),
    )
}

fn stem(plan_file: &Path) -> String {
    plan_file
        .file_stem()
        .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned())
}

/// The log of array task `%a` of job `%A`, beside the plan (an sbatch file pattern).
pub fn log_pattern(plan_file: &Path) -> PathBuf {
    plan_file.with_file_name(format!("{}.%A_%a.log", stem(plan_file)))
}

/// Quotes a word for the shell.
fn quote(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// A warning to show with the script: array tasks beyond the plan's samples get none.
pub fn warning(plan: &Plan, job: &JobArray) -> Option<String> {
    let samples = plan.sample_count();
    (job.tasks > samples).then(|| {
        format!(
            "warning: {} for {}: {} will have nothing to run",
            count(job.tasks, "array task"),
            count(samples, "sample"),
            count(job.tasks - samples, "task")
        )
    })
}

/// The job's checked time and partition, and the log pattern of a plan file whose
/// path the script can hold (no control characters or quotes, no `%`).
fn checked_log(plan_file: &Path, job: &JobArray) -> Result<String, SlurmError> {
    if let Some(t) = &job.time {
        check_time(t)?;
    }
    if let Some(p) = &job.partition {
        check_partition(p)?;
    }
    let log = log_pattern(plan_file).display().to_string();
    if log
        .chars()
        .any(|c| c.is_control() || matches!(c, '"' | '\\' | '\''))
        || plan_file.display().to_string().contains('%')
    {
        return Err(SlurmError::Path(plan_file.to_path_buf()));
    }
    Ok(log)
}

/// A plan's name as a job name: letters, digits, `_`, `-` and `.`, anything else `_`.
fn job_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The `sbatch` script. `plan_file` and `program` should be absolute, since tasks
/// start in the submission directory of the cluster's nodes.
pub fn script(
    plan: &Plan,
    plan_file: &Path,
    program: &Path,
    job: &JobArray,
) -> Result<String, SlurmError> {
    let log = checked_log(plan_file, job)?;
    let n = job.tasks;
    let safe_name = job_name(&plan.spec.name);
    let (prefix, suffix) = shard_name(plan_file, n);
    let mut s = String::new();
    s.push_str("#!/bin/bash\n");
    s.push_str(&format!(
        "# thermofrac sweep `{safe_name}`: {} in {}, one per array task.\n",
        count(plan.sample_count(), "sample"),
        count(n, "shard")
    ));
    s.push_str("# Submit with `sbatch THIS_FILE`; task I writes shard I into its own database,\n");
    s.push_str("# and logs to the plan's directory as STEM.JOBID_I.log.\n");
    s.push_str(&format!("#SBATCH --job-name=thermofrac-{safe_name}\n"));
    s.push_str(&format!("#SBATCH --array=1-{n}\n"));
    s.push_str("#SBATCH --ntasks=1\n");
    s.push_str(&format!("#SBATCH --cpus-per-task={}\n", job.threads));
    if let Some(t) = &job.time {
        s.push_str(&format!("#SBATCH --time={t}\n"));
    }
    if let Some(p) = &job.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    s.push_str(&format!("#SBATCH --output=\"{log}\"\n"));
    s.push_str("set -euo pipefail\n");
    s.push_str(&format!(
        "PROGRAM={}\n",
        quote(&program.display().to_string())
    ));
    s.push_str("THERMOFRAC=\"${THERMOFRAC:-$PROGRAM}\"\n");
    s.push_str(&format!(
        "PLAN={}\n",
        quote(&plan_file.display().to_string())
    ));
    s.push_str("TASK=\"${SLURM_ARRAY_TASK_ID:?run this script with sbatch}\"\n");
    s.push_str(&format!(
        "DB={}\"$TASK\"{}\n",
        quote(&prefix),
        quote(&suffix)
    ));
    s.push_str(&format!(
        "\"$THERMOFRAC\" sweep run \"$PLAN\" --db \"$DB\" --shard \"$TASK/{n}\" \
         --threads \"${{SLURM_CPUS_PER_TASK:-{}}}\"\n",
        job.threads
    ));
    let merged = plan_file.with_extension("sqlite");
    s.push_str(&format!(
        "# When every task has finished, merge the shards (it names any missing or partial):\n\
         #   {} sweep merge {} {}\n",
        quote(&program.display().to_string()),
        quote(&merged.display().to_string()),
        quote(&format!("{prefix}*{suffix}")).replace('*', "'*'")
    ));
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_stores_and_logs_sit_beside_the_plan() {
        assert_eq!(
            shard_db(Path::new("/a/fig3.toml"), 2, 8),
            PathBuf::from("/a/fig3.shard-2-of-8.sqlite")
        );
        assert_eq!(
            log_pattern(Path::new("/a/fig3.toml")),
            PathBuf::from("/a/fig3.%A_%a.log")
        );
        assert_eq!(quote("it's"), r"'it'\''s'");
    }

    #[test]
    fn wall_times_take_the_forms_sbatch_reads() {
        for good in ["30", "30:00", "04:00:00", "2-12", "2-12:30", "2-12:30:00"] {
            assert_eq!(check_time(good), Ok(()), "{good}");
        }
        for bad in [
            "",
            "bogus",
            "1h",
            "01:00:00\nrm -rf ~",
            "1-",
            "-5",
            "1:2:3:4",
            "1-2-3",
        ] {
            assert!(check_time(bad).is_err(), "{bad:?}");
        }
        assert_eq!(check_partition("gpu,long-q.2"), Ok(()));
        for bad in ["", "a b", "x\necho", "a,,b", "$(id)"] {
            assert!(check_partition(bad).is_err(), "{bad:?}");
        }
    }
}
