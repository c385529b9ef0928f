//! Records the git commit the binary is built from, for `thermofrac --version`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    let commit = git(&["rev-parse", "--short", "HEAD"]).unwrap_or_else(|| "unknown".to_owned());
    println!(
        "cargo:rustc-env=THERMOFRAC_VERSION={} ({commit})",
        env!("CARGO_PKG_VERSION")
    );
    // In a worktree `.git` is a file: ask git where HEAD and the refs live.
    if let Some(dir) = git(&["rev-parse", "--git-dir"]).map(PathBuf::from) {
        let head = dir.join("HEAD");
        println!("cargo:rerun-if-changed={}", head.display());
        let text = std::fs::read_to_string(&head).unwrap_or_default();
        if let Some(name) = text.trim().strip_prefix("ref: ") {
            let common = git(&["rev-parse", "--git-common-dir"])
                .map(PathBuf::from)
                .unwrap_or_else(|| dir.clone());
            for base in [dir.as_path(), common.as_path()] {
                rerun_if_exists(&base.join(name));
            }
            rerun_if_exists(&common.join("packed-refs"));
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}

fn rerun_if_exists(path: &Path) {
    if path.exists() {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

/// The trimmed output of a successful git command, `None` when git is missing or fails.
fn git(args: &[&str]) -> Option<String> {
    let dir = std::env::var_os("CARGO_MANIFEST_DIR")?;
    let out = Command::new("git")
        .args(args)
        .current_dir(&dir)
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8(out.stdout).ok()?;
    let text = text.trim();
    if text.is_empty() && args[0] == "rev-parse" {
        return None;
    }
    // `--git-dir` may be relative to the manifest directory.
    if args.get(1) == Some(&"--git-dir") || args.get(1) == Some(&"--git-common-dir") {
        let path = Path::new(text);
        if path.is_relative() {
            return Some(Path::new(&dir).join(path).display().to_string());
        }
    }
    Some(text.to_owned())
}
