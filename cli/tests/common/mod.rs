//! Helpers shared by the command-line tests.

#![allow(dead_code)] // each test binary uses its own subset

use rusqlite::types::Value;
use rusqlite::{Connection, OpenFlags};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_thermofrac");

/// Runs `thermofrac` with `args`.
pub fn thermofrac(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("thermofrac runs")
}

/// Runs `thermofrac` with `args` under an address-space limit of `kib` KiB (`ulimit -v`).
pub fn limited(kib: u64, args: &[&str]) -> Output {
    under_ulimit(&format!("-v {kib}"), args)
}

/// Runs `thermofrac` with `args` under the shell limit `ulimit LIMIT` (`-f 0`: no file
/// may grow).
pub fn under_ulimit(limit: &str, args: &[&str]) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit {limit} && exec \"$0\" \"$@\""))
        .arg(BIN)
        .args(args)
        .output()
        .expect("sh runs")
}

/// Runs `thermofrac` with `args`, which must succeed; returns stdout.
pub fn ok(args: &[&str]) -> String {
    let out = thermofrac(args);
    assert!(
        out.status.success(),
        "thermofrac {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs `thermofrac` with `args`, which must be refused as bad input (exit 2); returns
/// stderr.
pub fn refused(args: &[&str]) -> String {
    let out = thermofrac(args);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stderr).unwrap()
}

/// A fresh directory for one test.
pub fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("thermofrac-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A path as a `&str` argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A lifetime plan with a target load (so calibration runs too): 16 points × 7.
pub const LIFETIME_PLAN: &str = include_str!("../../../sweep/tests/fixtures/tiny-lifetimes.toml");

/// Columns that hold timings, which differ between runs of the same sample.
pub const TIMING: [&str; 3] = ["factor_seconds", "solve_seconds", "wall_seconds"];

/// Runs `plan` into `db` on `threads` threads.
pub fn run_plan(plan: &Path, db: &Path, threads: &str) -> String {
    ok(&["sweep", "run", s(plan), "--db", s(db), "--threads", threads])
}

/// The samples of a store without timing columns, sorted by key: what must be equal
/// between two runs of one plan.
pub fn results(db: &Path) -> Vec<Vec<Value>> {
    let conn = Connection::open_with_flags(db, OpenFlags::SQLITE_OPEN_READ_ONLY).unwrap();
    let mut stmt = conn
        .prepare("SELECT * FROM samples ORDER BY point_key, replica")
        .unwrap();
    let keep: Vec<usize> = stmt
        .column_names()
        .iter()
        .enumerate()
        .filter(|(_, c)| !TIMING.contains(c))
        .map(|(i, _)| i)
        .collect();
    stmt.query_map([], |r| keep.iter().map(|&i| r.get::<_, Value>(i)).collect())
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap()
}

/// Samples in a store (0 if it cannot be read).
pub fn count(db: &Path) -> i64 {
    let conn = Connection::open_with_flags(db, OpenFlags::SQLITE_OPEN_READ_ONLY).unwrap();
    conn.query_row("SELECT count(*) FROM samples", [], |r| r.get(0))
        .unwrap_or(0)
}
