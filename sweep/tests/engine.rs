//! The sweep engine through its library interface: shards and merges equal the whole
//! run whatever the thread count, resume skips what is stored, and foreign files and
//! changed plans are refused and left untouched. (`cli/tests/sweep.rs` tests the same
//! engine through the binary: kills, the Slurm script, messages and exit codes.)

use rusqlite::Connection;
use rusqlite::types::Value;
use std::path::{Path, PathBuf};
use thermofrac_sweep::export::{ExportFormat, export};
use thermofrac_sweep::store::sample_columns;
use thermofrac_sweep::{Plan, RunOptions, Shard, Store, StoreError, SweepError, run};

/// A lifetime plan with a target load (so calibration runs too): 16 points × 7.
const LIFETIME_PLAN: &str = include_str!("fixtures/tiny-lifetimes.toml");

fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("thermofrac-engine-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn plan(text: &str) -> Plan {
    Plan::parse(Path::new("tiny.toml"), text).unwrap()
}

fn options(threads: usize, shard: Shard) -> RunOptions<'static> {
    RunOptions {
        threads: Some(threads),
        shard,
        ..RunOptions::default()
    }
}

/// Every stored sample without its timings, ordered by point and replica.
fn results(db: &Path) -> Vec<Vec<Value>> {
    let table = Store::open(db).unwrap().samples().unwrap();
    let keep: Vec<usize> = table
        .columns
        .iter()
        .enumerate()
        .filter(|(_, c)| !sample_columns().any(|f| f.name == c.as_str() && f.timing()))
        .map(|(i, _)| i)
        .collect();
    assert!(keep.len() < table.columns.len(), "timings are left out");
    table
        .rows
        .iter()
        .map(|r| keep.iter().map(|&i| r[i].clone()).collect())
        .collect()
}

#[test]
fn shards_merge_to_the_whole_run_whatever_the_threads() {
    let dir = workdir("shards");
    let plan = plan(LIFETIME_PLAN);
    let whole = dir.join("whole.sqlite");
    let outcome = run(&plan, &whole, &options(1, Shard::ALL)).unwrap();
    assert_eq!((outcome.planned, outcome.written), (112, 112));
    // Running again stores nothing new.
    let again = run(&plan, &whole, &options(2, Shard::ALL)).unwrap();
    assert_eq!((again.already, again.written), (112, 0));

    let merged = dir.join("merged.sqlite");
    let mut store = Store::for_plan(&merged, &plan, false).unwrap();
    for (i, threads) in [(1, 2), (2, 1), (3, 3)] {
        let shard = Shard { index: i, count: 3 };
        let db = dir.join(format!("shard-{i}.sqlite"));
        let outcome = run(&plan, &db, &options(threads, shard)).unwrap();
        assert!(outcome.written > 0 && outcome.written < 112);
        let count = store.merge(&db).unwrap();
        assert_eq!(count.added as u64, outcome.written);
    }
    // A shard merged again adds nothing: exact duplicates are dropped.
    let count = store.merge(&dir.join("shard-1.sqlite")).unwrap();
    assert_eq!(count.added, 0);
    drop(store);
    assert_eq!(results(&merged), results(&whole));

    let store = Store::open(&merged).unwrap();
    let samples = export(&store, ExportFormat::Csv, false).unwrap();
    assert_eq!(samples.lines().count(), 1 + 112);
    let points = export(&store, ExportFormat::Csv, true).unwrap();
    assert_eq!(points.lines().count(), 1 + 16);
    assert!(points.lines().next().unwrap().contains("lifetime_mean"));
}

#[test]
fn foreign_files_and_changed_plans_are_refused_untouched() {
    let dir = workdir("foreign");
    let plan = plan(LIFETIME_PLAN);

    let corrupt = dir.join("corrupt.sqlite");
    let garbage = b"this is not a database, but somebody's data\n".repeat(200);
    std::fs::write(&corrupt, &garbage).unwrap();
    let e = run(&plan, &corrupt, &options(1, Shard::ALL)).unwrap_err();
    assert!(
        matches!(e, SweepError::Store(StoreError::Foreign { .. })),
        "{e}"
    );
    assert_eq!(std::fs::read(&corrupt).unwrap(), garbage);

    let foreign = dir.join("foreign.sqlite");
    Connection::open(&foreign)
        .unwrap()
        .execute_batch("CREATE TABLE t (x); INSERT INTO t VALUES (1);")
        .unwrap();
    let before = std::fs::read(&foreign).unwrap();
    let e = run(&plan, &foreign, &options(1, Shard::ALL)).unwrap_err();
    assert!(e.to_string().contains("application id"), "{e}");
    assert_eq!(std::fs::read(&foreign).unwrap(), before);

    // An SQLite file with nothing in it (what a kill during creation leaves) is taken.
    let blank = dir.join("blank.sqlite");
    Connection::open(&blank)
        .unwrap()
        .execute_batch("PRAGMA journal_mode = WAL;")
        .unwrap();
    assert_eq!(
        run(&plan, &blank, &options(2, Shard::ALL)).unwrap().written,
        112
    );

    // A changed plan is refused, unless replanned; unchanged points keep their samples.
    let changed = self::plan(&LIFETIME_PLAN.replace("kt = [0.01, 0.03]", "kt = [0.01]"));
    let e = run(&changed, &blank, &options(1, Shard::ALL)).unwrap_err();
    assert!(
        matches!(e, SweepError::Store(StoreError::PlanChanged { .. })),
        "{e}"
    );
    let replan = RunOptions {
        replan: true,
        ..options(1, Shard::ALL)
    };
    let outcome = run(&changed, &blank, &replan).unwrap();
    assert_eq!((outcome.planned, outcome.written), (56, 0));
    let status = thermofrac_sweep::export::status(&Store::open(&blank).unwrap()).unwrap();
    assert!(
        status.contains("also stored: 56 samples of points no longer in the plan"),
        "{status}"
    );
}

#[test]
fn readings_are_plan_axes_stored_with_each_sample() {
    let dir = workdir("readings");
    let text = r#"
observable = "lifetime"
samples = 3
seed = 2
[grid]
size = [6]
porosity = [0.2]
kt = [0.05]
pore_sites = ["all", "interior"]
criterion = ["two-sided", "one-sided"]
[load]
force = [0.3]
"#;
    let plan = plan(text);
    assert_eq!(plan.points().len(), 4);
    let db = dir.join("readings.sqlite");
    assert_eq!(
        run(&plan, &db, &options(2, Shard::ALL)).unwrap().written,
        12
    );
    let summary = export(&Store::open(&db).unwrap(), ExportFormat::Csv, true).unwrap();
    let mut rows = csv::Reader::from_reader(summary.as_bytes());
    let header = rows.headers().unwrap().clone();
    let at = |name: &str| header.iter().position(|h| h == name).unwrap();
    let seen: Vec<(String, String)> = rows
        .records()
        .map(|r| {
            let r = r.unwrap();
            (
                r[at("pore_sites")].to_string(),
                r[at("criterion")].to_string(),
            )
        })
        .collect();
    assert_eq!(
        seen,
        [
            ("all", "two-sided"),
            ("all", "one-sided"),
            ("interior", "two-sided"),
            ("interior", "one-sided")
        ]
        .map(|(a, b)| (a.to_string(), b.to_string()))
    );
    // The default readings add nothing to a point's key: plans written before the
    // readings existed keep their keys, seeds and stored samples.
    let points = plan.points();
    assert!(!points[0].key.contains("criterion") && !points[0].key.contains("pore_sites"));
    assert!(points[1].key.contains(";criterion=one-sided"));
    assert!(points[2].ensemble_key().contains(";pore_sites=interior"));
    // A criterion is a lifetime setting.
    let e = Plan::parse(
        Path::new("s.toml"),
        "observable = \"strength\"\nsamples = 1\nseed = 1\n[grid]\nsize = [4]\n\
         porosity = [0.0]\ncriterion = [\"one-sided\"]\n",
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("grid.criterion: only a lifetime plan"),
        "{e}"
    );
}

#[test]
fn a_version_1_store_is_brought_up_to_date_with_its_samples_kept() {
    let dir = workdir("migrate");
    let plan = plan(LIFETIME_PLAN);
    let db = dir.join("v1.sqlite");
    run(&plan, &db, &options(2, Shard::ALL)).unwrap();
    let before = results(&db);
    // Make it what an older thermofrac wrote: no readings' columns, version 1.
    Connection::open(&db)
        .unwrap()
        .execute_batch(
            "ALTER TABLE samples DROP COLUMN pore_sites;
             ALTER TABLE samples DROP COLUMN criterion;
             PRAGMA user_version = 1;",
        )
        .unwrap();
    let after = results(&db);
    assert_eq!(after, before, "the defaults fill the new columns");
    let version: i64 = Connection::open(&db)
        .unwrap()
        .query_row("PRAGMA user_version", [], |r| r.get(0))
        .unwrap();
    assert_eq!(version, 2);
    // A resumed run finds every sample stored.
    let outcome = run(&plan, &db, &options(1, Shard::ALL)).unwrap();
    assert_eq!((outcome.already, outcome.written), (112, 0));
}
