//! End-to-end tests of `thermofrac sweep`: kill and resume, shards and merge through
//! the generated Slurm script, and refusal of bad plans and foreign files.

use rusqlite::Connection;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::{
    BIN, LIFETIME_PLAN, count, limited, ok, refused, results, run_plan, s, thermofrac, workdir,
};

/// Strength samples: each takes milliseconds, so a run of this plan lasts seconds.
const STRENGTH_PLAN: &str = r#"
observable = "strength"
samples = 150
seed = 11
[grid]
size = [40]
porosity = [0.05, 0.15]
"#;

#[test]
fn a_killed_sweep_resumes_to_the_uninterrupted_result() {
    let dir = workdir("sweep-kill");
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, STRENGTH_PLAN).unwrap();
    let db = dir.join("killed.sqlite");
    let mut child = Command::new(BIN)
        .args(["sweep", "run", s(&plan), "--db", s(&db), "--threads", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill it (SIGKILL) once some samples are committed.
    let start = Instant::now();
    let mut seen = 0;
    while seen < 20 {
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before the kill"
        );
        std::thread::sleep(Duration::from_millis(10));
        if db.exists() {
            seen = count(&db);
        }
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let at_kill = count(&db);
    assert!(
        at_kill < 300,
        "the kill came after the end ({at_kill} samples)"
    );
    // The file is whole, and the run log says the run did not finish.
    let status = ok(&["sweep", "status", s(&db)]);
    assert!(status.contains("did not finish"), "{status}");
    assert!(
        status.contains(&format!("stored: {at_kill}/300")),
        "{status}"
    );

    // Resume on two threads; compare with an uninterrupted run.
    let resumed = run_plan(&plan, &db, "2");
    assert!(resumed.contains("300 of 300 samples stored"), "{resumed}");
    let whole = dir.join("whole.sqlite");
    run_plan(&plan, &whole, "2");
    let (a, b) = (results(&db), results(&whole));
    assert_eq!(
        a.len(),
        300,
        "every sample exactly once (the key is unique)"
    );
    assert_eq!(
        a, b,
        "resumed and uninterrupted runs agree sample for sample"
    );
    let status = ok(&["sweep", "status", s(&db)]);
    assert!(status.contains("300/300 (100.0%) — complete"), "{status}");
}

#[test]
fn slurm_shards_merge_to_the_unsharded_run() {
    let dir = workdir("sweep-slurm");
    let plan = dir.join("tiny.toml");
    std::fs::write(&plan, LIFETIME_PLAN).unwrap();
    let script = dir.join("job.sh");
    ok(&[
        "sweep",
        "slurm",
        s(&plan),
        "--array",
        "3",
        "--out",
        s(&script),
    ]);
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(text.contains("#SBATCH --array=1-3"), "{text}");
    // Run the script's commands locally, as the array's three tasks would.
    for task in 1..=3 {
        let out = Command::new("bash")
            .arg(&script)
            .env("SLURM_ARRAY_TASK_ID", task.to_string())
            .env("THERMOFRAC", BIN)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "task {task}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let shards: Vec<PathBuf> = (1..=3)
        .map(|i| dir.join(format!("tiny.shard-{i}-of-3.sqlite")))
        .collect();
    let sizes: Vec<i64> = shards.iter().map(|p| count(p)).collect();
    assert_eq!(sizes.iter().sum::<i64>(), 2 * 2 * 2 * 2 * 7);
    assert!(sizes.iter().all(|&n| n > 0), "{sizes:?}");

    let merged = dir.join("merged.sqlite");
    let mut args = vec!["sweep", "merge", s(&merged)];
    args.extend(shards.iter().map(|p| s(p)));
    ok(&args);
    // Merging a shard again adds nothing: exact duplicates are dropped.
    let again = ok(&["sweep", "merge", s(&merged), s(&shards[0])]);
    assert!(again.contains("0 samples added"), "{again}");

    let whole = dir.join("whole.sqlite");
    run_plan(&plan, &whole, "1");
    assert_eq!(results(&merged), results(&whole));

    // A store of another plan is not merged.
    let other_plan = dir.join("other.toml");
    std::fs::write(&other_plan, LIFETIME_PLAN.replace("seed = 5", "seed = 6")).unwrap();
    let other = dir.join("other.sqlite");
    ok(&["sweep", "run", s(&other_plan), "--db", s(&other)]);
    let out = thermofrac(&["sweep", "merge", s(&merged), s(&other)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("its plan differs"));

    // Export: one tidy row per sample, one summary row per point.
    let csv = ok(&["sweep", "export", s(&merged)]);
    assert_eq!(csv.lines().count(), 1 + 112);
    let summary = ok(&["sweep", "export", s(&merged), "--summary"]);
    assert_eq!(summary.lines().count(), 1 + 16);
    assert!(summary.lines().next().unwrap().contains("lifetime_mean"));
    let json: serde_json::Value =
        serde_json::from_str(&ok(&["sweep", "export", s(&merged), "--format", "json"])).unwrap();
    assert_eq!(json["samples"].as_array().unwrap().len(), 112);
    assert_eq!(json["points"].as_array().unwrap().len(), 16);
    assert_eq!(json["plan"]["name"], "tiny-lifetimes");
}

#[test]
fn bad_plans_name_the_file_the_key_and_the_problem() {
    let dir = workdir("sweep-bad");
    let cases: [(&str, String, &[&str]); 5] = [
        (
            "unknown-key",
            LIFETIME_PLAN.replace("porosity =", "porositty ="),
            &["unknown field `porositty`"],
        ),
        (
            "missing-field",
            LIFETIME_PLAN.replace("seed = 5\n", ""),
            &["missing field `seed`"],
        ),
        (
            "porosity-range",
            LIFETIME_PLAN.replace("[0.0, 0.1]", "[0.0, 1.5]"),
            &["grid.porosity[1]", "1.5 is not allowed", "[0, 1)"],
        ),
        (
            "empty-grid",
            LIFETIME_PLAN.replace("kt = [0.01, 0.03]", "kt = []"),
            &["grid.kt", "empty list"],
        ),
        (
            "broken-relative",
            LIFETIME_PLAN
                .replace("[0.0, 0.1]", "[0.1, 0.9]")
                .replace("target = [0.5, 1.5]", "relative = [0.5]"),
            &["load.relative", "⟨F_c⟩ is 0 at porosity 0.9"],
        ),
    ];
    for (name, text, expected) in cases {
        let plan = dir.join(format!("{name}.toml"));
        std::fs::write(&plan, text).unwrap();
        let err = refused(&["sweep", "run", s(&plan)]);
        assert!(err.contains(s(&plan)), "{name}: {err}");
        for e in expected {
            assert!(err.contains(e), "{name}: expected `{e}` in {err}");
        }
    }
}

/// The messages and exit codes of refused stores (the engine's refusals themselves are
/// tested through the library in `sweep/tests/engine.rs`).
#[test]
fn foreign_files_and_changed_plans_are_refused_untouched() {
    let dir = workdir("sweep-foreign");
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, LIFETIME_PLAN).unwrap();

    let corrupt = dir.join("corrupt.sqlite");
    let garbage = b"this is not a database, but somebody's data\n".repeat(200);
    std::fs::write(&corrupt, &garbage).unwrap();
    let err = refused(&["sweep", "run", s(&plan), "--db", s(&corrupt)]);
    assert!(err.contains("not a thermofrac sweep database"), "{err}");
    assert_eq!(std::fs::read(&corrupt).unwrap(), garbage);
    refused(&["sweep", "status", s(&corrupt)]);

    // A changed plan is refused, unless --replan; unchanged points keep their samples.
    let db = dir.join("plan.sqlite");
    ok(&["sweep", "run", s(&plan)]);
    std::fs::write(
        &plan,
        LIFETIME_PLAN.replace("kt = [0.01, 0.03]", "kt = [0.01]"),
    )
    .unwrap();
    let err = refused(&["sweep", "run", s(&plan)]);
    assert!(
        err.contains("another plan") && err.contains("--replan"),
        "{err}"
    );
    let out = ok(&["sweep", "run", s(&plan), "--replan"]);
    assert!(
        out.contains("56 of 56 samples stored (0 by this run)"),
        "{out}"
    );
    let status = ok(&["sweep", "status", s(&db)]);
    assert!(
        status.contains("also stored: 56 samples of points no longer in the plan"),
        "{status}"
    );
}

/// Plans that must be refused (exit 2) before a store exists, with what the message says.
#[test]
fn hostile_plans_are_refused_before_a_store_exists() {
    let dir = workdir("sweep-hostile");
    let strength =
        "observable = \"strength\"\nsamples = 2\nseed = 1\n[grid]\nsize = [8]\nporosity = [0.1]\n";
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "huge-samples",
            strength.replace("samples = 2", "samples = 9223372036854775807"),
            "more than the 10000000 samples a plan may hold",
        ),
        (
            "repeated-size",
            strength.replace("size = [8]", "size = [8, 8]"),
            "grid.size[1]: repeats grid.size[0]",
        ),
        (
            "dense-lu-too-large",
            strength.replace("size = [8]", "size = [8, 64]") + "backend = [\"dense-lu\"]\n",
            "grid.backend: at size 64: backend dense-lu refuses 4097 unknowns",
        ),
        (
            "calibration-with-force",
            LIFETIME_PLAN.replace("target = [0.5, 1.5]", "force = [0.2]"),
            "load.calibration_samples: only a relative or target load has it",
        ),
    ];
    for (name, text, expected) in cases {
        let plan = dir.join(format!("{name}.toml"));
        std::fs::write(&plan, text).unwrap();
        let err = refused(&["sweep", "run", s(&plan)]);
        assert!(
            err.contains(expected),
            "{name}: expected `{expected}` in {err}"
        );
        assert!(
            !dir.join(format!("{name}.sqlite")).exists(),
            "{name}: a store was created"
        );
        // The job script is refused for the same plan, and no script is written.
        let script = dir.join(format!("{name}.sbatch"));
        let err = refused(&[
            "sweep",
            "slurm",
            s(&plan),
            "--array",
            "2",
            "--out",
            s(&script),
        ]);
        assert!(err.contains(expected), "{name}: {err}");
        assert!(!script.exists());
    }
    // A --db in a directory that does not exist.
    let plan = dir.join("fine.toml");
    std::fs::write(&plan, strength).unwrap();
    let missing = dir.join("no-such-dir/x.sqlite");
    let err = refused(&["sweep", "run", s(&plan), "--db", s(&missing)]);
    assert!(
        err.contains("no such directory to hold the database"),
        "{err}"
    );
    // Job-script values that sbatch would not read, or that would inject shell lines.
    for (flag, value, expected) in [
        ("--time", "bogus", "is not a wall time"),
        ("--time", "01:00:00\nrm -rf ~", "is not a wall time"),
        ("--partition", "gpu\necho owned", "is not a partition name"),
    ] {
        let script = dir.join("bad.sbatch");
        let err = refused(&[
            "sweep",
            "slurm",
            s(&plan),
            "--array",
            "2",
            flag,
            value,
            "--out",
            s(&script),
        ]);
        assert!(err.contains(expected), "{flag} {value:?}: {err}");
        assert!(!script.exists());
    }
    let out = thermofrac(&["sweep", "slurm", s(&plan), "--array", "5"]);
    assert!(out.status.success());
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(
        said.contains("warning: 5 array tasks for 2 samples: 3 tasks will have nothing to run"),
        "{said}"
    );
}

/// An extreme load ends (every spring breaks at once), and the status of a store whose
/// stored plan has an enormous replica count answers at once.
#[test]
fn extreme_plans_end_and_their_status_answers() {
    let dir = workdir("sweep-extreme");
    let plan = dir.join("extreme.toml");
    let text = LIFETIME_PLAN
        .replace("target = [0.5, 1.5]", "force = [1e200]")
        .replace("calibration_samples = 6\n", "");
    std::fs::write(&plan, text).unwrap();
    let db = dir.join("extreme.sqlite");
    let said = run_plan(&plan, &db, "2");
    assert!(said.contains("56 of 56 samples stored"), "{said}");
    // A plan stored by an older thermofrac, before plans were bounded.
    let conn = Connection::open(&db).unwrap();
    conn.execute(
        "UPDATE plan SET source = replace(source, 'samples = 7', 'samples = 9223372036854775807')",
        [],
    )
    .unwrap();
    let start = Instant::now();
    let status = ok(&["sweep", "status", s(&db)]);
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "status took {:?}",
        start.elapsed()
    );
    assert!(status.contains("stored: 56/"), "{status}");
}

/// A strength plan of seconds, and its store.
fn small_store(dir: &std::path::Path) -> (PathBuf, PathBuf) {
    let plan = dir.join("p.toml");
    std::fs::write(
        &plan,
        "observable = \"strength\"\nsamples = 3\nseed = 1\n[grid]\nsize = [8]\nporosity = [0.0, 0.1]\n",
    )
    .unwrap();
    let db = dir.join("p.sqlite");
    ok(&["sweep", "run", s(&plan), "--db", s(&db), "--threads", "1"]);
    (plan, db)
}

/// Every command that writes a file refuses to write it over one of its inputs, under
/// any path or link, and leaves the input as it was.
#[test]
fn outputs_never_replace_their_inputs() {
    let dir = workdir("sweep-overwrite");
    let (plan, db) = small_store(&dir);
    let plan_text = std::fs::read(&plan).unwrap();
    let db_bytes = std::fs::read(&db).unwrap();
    let hard = dir.join("hard.sqlite");
    std::fs::hard_link(&db, &hard).unwrap();
    let link = dir.join("link.toml");
    std::os::unix::fs::symlink(&plan, &link).unwrap();
    let other_spelling = dir.join(".").join("p.toml");
    let slurm = |out: &std::path::Path| {
        refused(&["sweep", "slurm", s(&plan), "--array", "2", "--out", s(out)])
    };
    for out in [
        &plan,
        &link,
        &other_spelling,
        &db,
        &dir.join("p.shard-2-of-2.sqlite"),
    ] {
        let err = slurm(out);
        assert!(err.contains("refusing to write over"), "{err}");
    }
    for out in [&db, &hard] {
        let err = refused(&["sweep", "export", s(&db), "--out", s(out)]);
        assert!(err.contains("refusing to write over"), "{err}");
    }
    let err = refused(&["sweep", "run", s(&plan), "--db", s(&link)]);
    assert!(err.contains("refusing to write over"), "{err}");
    let err = refused(&["sweep", "merge", s(&hard), s(&db)]);
    assert!(err.contains("into itself"), "{err}");
    assert_eq!(std::fs::read(&plan).unwrap(), plan_text);
    assert_eq!(std::fs::read(&db).unwrap(), db_bytes);
    assert!(!dir.join("p.shard-2-of-2.sqlite").exists());
    // Other outputs are written, with nothing left beside them.
    ok(&["sweep", "export", s(&db), "--out", s(&dir.join("out.csv"))]);
    ok(&[
        "sweep",
        "slurm",
        s(&plan),
        "--array",
        "2",
        "--out",
        s(&dir.join("job.sh")),
    ]);
    ok(&["sweep", "merge", s(&dir.join("merged.sqlite")), s(&db)]);
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "hard.sqlite",
            "job.sh",
            "link.toml",
            "merged.sqlite",
            "out.csv",
            "p.sqlite",
            "p.toml"
        ]
    );
}

/// Results written into a closed pipe end the command quietly; a full disk is named.
#[test]
fn a_closed_pipe_ends_quietly_and_a_full_disk_is_named() {
    let dir = workdir("sweep-pipe");
    let (_, db) = small_store(&dir);
    let commands: [&[&str]; 3] = [
        &["sweep", "export", s(&db)],
        &["sweep", "status", s(&db)],
        // More than a pipe holds, so that writing fails whenever the reader leaves.
        &[
            "modulus",
            "--size",
            "4",
            "--samples",
            "2000",
            "--format",
            "csv",
            "--threads",
            "1",
        ],
    ];
    for args in commands {
        let mut child = Command::new(BIN)
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let said = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {said}");
        assert!(
            !said.contains("panicked") && !said.contains("error"),
            "{args:?}: {said}"
        );

        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = Command::new(BIN).args(args).stdout(full).output().unwrap();
        let said = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {said}");
        assert!(
            said.starts_with("error: cannot write to standard output: No space left on device")
                && said.lines().count() == 1,
            "{args:?}: {said}"
        );
    }
}

/// A flipped byte in a stored key: status does not call the store complete and names
/// the damage, export and run refuse it.
#[test]
fn a_damaged_key_is_named_by_status_and_refused_by_export() {
    let dir = workdir("sweep-damaged");
    let (plan, db) = small_store(&dir);
    let clean = ok(&["sweep", "export", s(&db)]);
    // A byte of a key in the samples table (not its index) flipped on disk.
    let mut bytes = std::fs::read(&db).unwrap();
    let page = u32::from_be_bytes([0, 0, bytes[16], bytes[17]]) as usize;
    let key = b"seed=1;size=8;lateral=periodic;porosity=0.1";
    let at = (0..bytes.len() - key.len())
        .find(|&i| {
            let header = if i / page == 0 {
                100
            } else {
                (i / page) * page
            };
            &bytes[i..i + key.len()] == key && bytes[header] == 0x0D
        })
        .expect("a key in a table page");
    bytes[at + key.len() - 1] ^= 0x02;
    let damaged = dir.join("damaged.sqlite");
    std::fs::write(&damaged, &bytes).unwrap();
    let status = ok(&["sweep", "status", s(&damaged)]);
    assert!(!status.contains("— complete"), "{status}");
    assert!(status.contains("stored: 5/6"), "{status}");
    assert!(
        status.contains("damaged: 1 stored sample whose key"),
        "{status}"
    );
    let err = refused(&["sweep", "export", s(&damaged)]);
    assert!(err.contains("a damaged sweep database"), "{err}");
    let err = refused(&["sweep", "run", s(&plan), "--db", s(&damaged)]);
    assert!(err.contains("a damaged sweep database"), "{err}");

    // The same key changed through SQL (table and index agree): still damaged.
    let conn = Connection::open(&db).unwrap();
    conn.execute(
        "UPDATE samples SET point_key = replace(point_key, 'porosity=0.1', 'porosity=0.3')
         WHERE replica = 2 AND porosity = 0.1",
        [],
    )
    .unwrap();
    drop(conn);
    let status = ok(&["sweep", "status", s(&db)]);
    assert!(status.contains("stored: 5/6"), "{status}");
    assert!(
        status.contains("replica 2 of point `seed=1;size=8;lateral=periodic;porosity=0.3"),
        "{status}"
    );
    refused(&["sweep", "export", s(&db)]);
    assert!(clean.lines().count() == 7, "{clean}");
}

/// A store whose plan row is gone says so, whatever the command.
#[test]
fn a_store_without_its_plan_says_so() {
    let dir = workdir("sweep-noplan");
    let (plan, db) = small_store(&dir);
    Connection::open(&db)
        .unwrap()
        .execute("DELETE FROM plan", [])
        .unwrap();
    for args in [
        vec!["sweep", "status", s(&db)],
        vec!["sweep", "export", s(&db)],
        vec!["sweep", "run", s(&plan), "--db", s(&db)],
    ] {
        let err = refused(&args);
        assert!(err.contains("holds no plan"), "{args:?}: {err}");
        assert!(!err.contains("no rows"), "{args:?}: {err}");
    }
}

/// A plan refused after its calibration (a target no load reaches) leaves a store with
/// no samples, which the corrected plan then takes.
#[test]
fn a_plan_refused_after_calibration_can_be_corrected() {
    let dir = workdir("sweep-correct");
    let plan = dir.join("plan.toml");
    std::fs::write(
        &plan,
        LIFETIME_PLAN.replace("target = [0.5, 1.5]", "target = [1e6]"),
    )
    .unwrap();
    let err = refused(&["sweep", "run", s(&plan)]);
    assert!(err.contains("load.target") && err.contains("≤ 0"), "{err}");
    let db = dir.join("plan.sqlite");
    assert!(!db.exists(), "refused before its store was created");
    // Into an existing (empty) file, the refusal comes after the store holds the plan.
    std::fs::write(&db, b"").unwrap();
    let err = refused(&["sweep", "run", s(&plan)]);
    assert!(err.contains("load.target") && err.contains("≤ 0"), "{err}");
    std::fs::write(&plan, LIFETIME_PLAN).unwrap();
    let out = ok(&["sweep", "run", s(&plan)]);
    assert!(out.contains("112 of 112 samples stored"), "{out}");
    // A store with samples still refuses another plan.
    std::fs::write(
        &plan,
        LIFETIME_PLAN.replace("target = [0.5, 1.5]", "target = [0.5]"),
    )
    .unwrap();
    let err = refused(&["sweep", "run", s(&plan)]);
    assert!(err.contains("another plan"), "{err}");
}

/// Read-only commands open the store read-only: a store in a directory nobody may
/// write is read, and a store that cannot be written is called that.
#[test]
fn read_only_stores_are_read() {
    use std::os::unix::fs::PermissionsExt;
    let dir = workdir("sweep-readonly");
    let (_, db) = small_store(&dir);
    let set = |p: &std::path::Path, mode| {
        std::fs::set_permissions(p, std::fs::Permissions::from_mode(mode)).unwrap()
    };
    set(&db, 0o444);
    set(&dir, 0o555);
    let status = ok(&["sweep", "status", s(&db)]);
    let export = ok(&["sweep", "export", s(&db)]);
    set(&dir, 0o755);
    set(&db, 0o644);
    assert!(
        status.contains("stored: 6/6 (100.0%) — complete"),
        "{status}"
    );
    assert_eq!(export.lines().count(), 7);
}

#[test]
fn plans_too_large_for_memory_are_refused_before_any_lattice_is_built() {
    // These built every lattice (gigabytes, 20–100 s) before any memory check, and
    // aborted on a failed allocation; `sweep slurm` built them only to write a script.
    let dir = workdir("sweep-memory");
    let strength =
        "observable = \"strength\"\nsamples = 2\nseed = 1\n[grid]\nsize = [8]\nporosity = [0.1]\n";
    for (name, text) in [
        ("wide", strength.replace("size = [8]", "size = [8192]")),
        ("tall", strength.replace("size = [8]", "size = [4096]")),
        (
            "cubic",
            strength.replace("size = [8]", "size = [400]\ngeometry = [\"cubic\"]"),
        ),
    ] {
        let plan = dir.join(format!("{name}.toml"));
        std::fs::write(&plan, &text).unwrap();
        let db = dir.join(format!("{name}.sqlite"));
        // Under 1.5 GB of address space: a lattice built before the check would abort.
        let out = limited(1_500_000, &["sweep", "run", s(&plan), "--db", s(&db)]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains("grid.size: the size would need about") && err.contains("GiB"),
            "{name}: {err}"
        );
        assert!(!db.exists(), "{name}: no store is made for a refused plan");
        // The job script is written without building anything.
        let script = dir.join(format!("{name}.sbatch"));
        let out = limited(
            300_000,
            &[
                "sweep",
                "slurm",
                s(&plan),
                "--array",
                "2",
                "--out",
                s(&script),
            ],
        );
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            std::fs::read_to_string(&script)
                .unwrap()
                .contains("#SBATCH")
        );
    }
}
