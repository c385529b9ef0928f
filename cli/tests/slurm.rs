//! The generated job array on a real Slurm: submitted with `sbatch --wait`, its logs
//! beside the plan, its shards merged and equal to a local run of the same plan.
//!
//! It needs a running Slurm, so it is ignored by the plain test command; `.ci/run`
//! starts a one-node Slurm (`scripts/slurm-local.sh start`) and runs it with
//! `cargo test --workspace --release --test slurm -- --ignored`. Without Slurm it
//! fails (sbatch is not found): it never passes without having run the array.

use std::process::Command;

mod common;

use common::{LIFETIME_PLAN, count, ok, results, run_plan, s, workdir};

#[test]
#[ignore = "needs a running Slurm: scripts/slurm-local.sh start"]
fn the_job_array_runs_on_slurm_and_merges_to_the_local_run() {
    // A directory whose name the shell would expand if the script quoted it badly.
    let dir = workdir("slurm").join("plans $HOME `id` dir");
    std::fs::create_dir_all(&dir).unwrap();
    let plan = dir.join("tiny.toml");
    std::fs::write(&plan, LIFETIME_PLAN).unwrap();
    let script = dir.join("tiny.sbatch");
    ok(&[
        "sweep",
        "slurm",
        s(&plan),
        "--array",
        "3",
        "--threads",
        "1",
        "--time",
        "00:10:00",
        "--out",
        s(&script),
    ]);
    let submitted = Command::new("sbatch")
        .args(["--parsable", "--wait"])
        .arg(&script)
        .output()
        .expect("sbatch runs (is Slurm installed and started?)");
    let stdout = String::from_utf8_lossy(&submitted.stdout);
    assert!(
        submitted.status.success(),
        "the array failed: {stdout} {}",
        String::from_utf8_lossy(&submitted.stderr)
    );
    let job: u64 = stdout
        .trim()
        .split(';')
        .next()
        .unwrap()
        .parse()
        .unwrap_or_else(|_| panic!("sbatch --parsable printed {stdout:?}"));
    // One log per task beside the plan, named by job and task.
    for task in 1..=3 {
        let log = dir.join(format!("tiny.{job}_{task}.log"));
        let text =
            std::fs::read_to_string(&log).unwrap_or_else(|e| panic!("{}: {e}", log.display()));
        assert!(text.contains("samples stored"), "{}: {text}", log.display());
    }
    let shards: Vec<_> = (1..=3)
        .map(|i| dir.join(format!("tiny.shard-{i}-of-3.sqlite")))
        .collect();
    assert!(shards.iter().all(|p| count(p) > 0));
    let merged = dir.join("tiny.sqlite");
    let mut args = vec!["sweep", "merge", s(&merged)];
    args.extend(shards.iter().map(|p| s(p)));
    let said = ok(&args);
    assert!(
        said.contains("112 of 112 samples of the plan — complete"),
        "{said}"
    );
    let local = dir.join("local.sqlite");
    run_plan(&plan, &local, "2");
    assert_eq!(results(&merged), results(&local));
}
