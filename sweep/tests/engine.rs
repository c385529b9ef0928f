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
