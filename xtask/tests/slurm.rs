//! The fidelity study's 2D sides as a job array on a real Slurm: each task computes one
//! side's stages (`study --side L`) into a shared directory, and a last run collects
//! them into the committed small study without computing those sides again.
//!
//! It needs a running Slurm, so it is ignored by the plain test command; `.ci/run`
//! starts a one-node Slurm (`scripts/slurm-local.sh start`) and runs it with
//! `cargo test --workspace --release --test slurm -- --ignored`. Without Slurm it
//! fails (sbatch is not found): it never passes without having run the array.

use std::path::Path;
use std::process::Command;

#[test]
#[ignore = "needs a running Slurm: scripts/slurm-local.sh start"]
fn the_study_sides_run_as_a_job_array_and_a_last_run_collects_them() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("slurm-study");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("study");
    let xtask = env!("CARGO_BIN_EXE_xtask");
    // The small profile's large sides: 14 (every porosity) and 20 (Φ = 10% and the
    // strength-only prediction).
    let script = dir.join("sides.sbatch");
    std::fs::write(
        &script,
        format!(
            "#!/bin/bash\n#SBATCH --array=0-1\n#SBATCH --time=00:10:00\n#SBATCH --output={}/side.%A_%a.log\n\
             SIDES=(14 20)\n\
             exec '{xtask}' study --small --side \"${{SIDES[$SLURM_ARRAY_TASK_ID]}}\" --threads 1 --out '{}'\n",
            dir.display(),
            out.display()
        ),
    )
    .unwrap();
    let submitted = Command::new("sbatch")
        .args(["--parsable", "--wait"])
        .arg(&script)
        .output()
        .expect("sbatch runs (is Slurm installed and started?)");
    assert!(
        submitted.status.success(),
        "the array failed: {} {}",
        String::from_utf8_lossy(&submitted.stdout),
        String::from_utf8_lossy(&submitted.stderr)
    );
    let stages = out.join("stages");
    for key in ["small-size-14", "small-size-20-phi10", "small-strength-20"] {
        assert!(
            stages.join(format!("{key}.json")).exists(),
            "{key} not kept by the array"
        );
    }
    // The other sides are the last run's.
    assert!(!stages.join("small-size-8.json").exists());
    let collected = Command::new(xtask)
        .args([
            "study",
            "--small",
            "--only",
            "square",
            "--threads",
            "2",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&collected.stderr);
    assert!(collected.status.success(), "{said}");
    for key in ["small-size-14", "small-size-20-phi10", "small-strength-20"] {
        assert!(
            said.contains(&format!("{key}: kept from an earlier run")),
            "{key} computed again: {said}"
        );
    }
    let read = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/src/fidelity-small.json");
    assert_eq!(read(&out.join("fidelity.json")), read(&committed));
}
