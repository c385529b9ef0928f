//! Helpers shared by the command-line tests.

#![allow(dead_code)] // each test binary uses its own subset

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
