//! Slurm job arrays: one task per shard, each into its own store, merged afterwards.

use crate::plan::Plan;
use std::path::{Path, PathBuf};

/// Options of the generated `sbatch` script.
#[derive(Debug, Clone)]
pub struct JobArray {
    /// Tasks (= shards).
    pub tasks: u64,
    /// CPUs (worker threads) per task.
    pub threads: u64,
    /// Wall-time limit per task (`HH:MM:SS`), if any.
    pub time: Option<String>,
    /// Partition, if any.
    pub partition: Option<String>,
}

/// The store of shard `index` of `count` for `plan`: beside the plan file.
pub fn shard_db(plan_file: &Path, index: u64, count: u64) -> PathBuf {
    shard_path(plan_file, &index.to_string(), count)
}

fn shard_path(plan_file: &Path, index: &str, count: u64) -> PathBuf {
    let stem = plan_file
        .file_stem()
        .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned());
    plan_file.with_file_name(format!("{stem}.shard-{index}-of-{count}.sqlite"))
}

/// Quotes a word for the shell.
fn quote(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// The `sbatch` script. `plan_file` and `program` should be absolute, since tasks
/// start in the submission directory of the cluster's nodes.
pub fn script(plan: &Plan, plan_file: &Path, program: &Path, job: &JobArray) -> String {
    let n = job.tasks;
    let mut s = String::new();
    s.push_str("#!/bin/bash\n");
    s.push_str(&format!(
        "# thermofrac sweep `{}`: {} samples in {n} shards, one per array task.\n",
        plan.spec.name,
        plan.sample_count()
    ));
    s.push_str(&format!(
        "#SBATCH --job-name=thermofrac-{}\n",
        plan.spec.name.replace(char::is_whitespace, "_")
    ));
    s.push_str(&format!("#SBATCH --array=1-{n}\n"));
    s.push_str("#SBATCH --ntasks=1\n");
    s.push_str(&format!("#SBATCH --cpus-per-task={}\n", job.threads));
    if let Some(t) = &job.time {
        s.push_str(&format!("#SBATCH --time={t}\n"));
    }
    if let Some(p) = &job.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    s.push_str("#SBATCH --output=thermofrac-%x-%a.log\n");
    s.push_str("set -euo pipefail\n");
    s.push_str(&format!(
        "THERMOFRAC=\"${{THERMOFRAC:-{}}}\"\n",
        program.display()
    ));
    s.push_str(&format!(
        "PLAN={}\n",
        quote(&plan_file.display().to_string())
    ));
    s.push_str("TASK=\"${SLURM_ARRAY_TASK_ID:?run this script with sbatch}\"\n");
    s.push_str(&format!(
        "DB=\"{}\"\n",
        shard_path(plan_file, "${TASK}", n).display()
    ));
    s.push_str(&format!(
        "\"$THERMOFRAC\" sweep run \"$PLAN\" --db \"$DB\" --shard \"$TASK/{n}\" \
         --threads \"${{SLURM_CPUS_PER_TASK:-{}}}\"\n",
        job.threads
    ));
    let shards: Vec<String> = (1..=n)
        .map(|i| quote(&shard_db(plan_file, i, n).display().to_string()))
        .collect();
    let merged = plan_file.with_extension("sqlite");
    s.push_str(&format!(
        "# When every task has finished, merge the shards:\n#   {} sweep merge {} {}\n",
        program.display(),
        quote(&merged.display().to_string()),
        shards.join(" ")
    ));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_stores_sit_beside_the_plan() {
        assert_eq!(
            shard_db(Path::new("/a/fig3.toml"), 2, 8),
            PathBuf::from("/a/fig3.shard-2-of-8.sqlite")
        );
        assert_eq!(quote("it's"), r"'it'\''s'");
    }
}
