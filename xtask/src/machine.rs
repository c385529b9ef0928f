//! The machine, commit and command a generated documentation page was measured with.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The workspace root (the parent of `xtask/`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// What is known of the machine when a run starts; [`Machine::header`] adds the end.
pub struct Machine {
    load_start: String,
    date: String,
    /// Read at the start: the run's own pages and figures, written before the header,
    /// must not make the commit read `-dirty`.
    commit: String,
}

fn read(path: &str) -> String {
    std::fs::read_to_string(path).unwrap_or_default()
}

/// The value of the first `key: value` line of `text` whose key is `key`.
fn field(text: &str, key: &str) -> Option<String> {
    text.lines().find_map(|line| {
        let (k, v) = line.split_once(':')?;
        (k.trim() == key).then(|| v.trim().to_string())
    })
}

/// The 1, 5 and 15 minute load averages of `/proc/loadavg`.
fn load_average() -> String {
    let text = read("/proc/loadavg");
    let parts: Vec<&str> = text.split_whitespace().take(3).collect();
    if parts.len() == 3 {
        parts.join(" ")
    } else {
        "unknown".into()
    }
}

fn output(program: &str, args: &[&str]) -> Option<String> {
    let out = Command::new(program)
        .args(args)
        .current_dir(workspace_root())
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// `git rev-parse --short HEAD`, with `-dirty` when the tree has uncommitted changes.
fn commit() -> String {
    let Some(hash) = output("git", &["rev-parse", "--short", "HEAD"]) else {
        return "unknown".into();
    };
    let dirty = output("git", &["status", "--porcelain", "--untracked-files=no"])
        .is_some_and(|s| !s.is_empty());
    if dirty { format!("{hash}-dirty") } else { hash }
}

/// The exact command: `cargo xtask` and the arguments given.
fn command() -> String {
    let args: Vec<String> = std::env::args().skip(1).collect();
    format!("cargo xtask {}", args.join(" "))
}

impl Machine {
    /// Records the load average, date and commit at the start of a run.
    pub fn start() -> Self {
        Self {
            load_start: load_average(),
            date: output("date", &["-u", "+%Y-%m-%d %H:%M UTC"]).unwrap_or_default(),
            commit: commit(),
        }
    }

    /// The Markdown header of a generated page, read at the end of the run; `extra`
    /// rows (name, value) follow the machine's.
    pub fn header(&self, extra: &[(&str, String)]) -> String {
        let cpuinfo = read("/proc/cpuinfo");
        let meminfo = read("/proc/meminfo");
        let cpu = field(&cpuinfo, "model name").unwrap_or_else(|| "unknown".into());
        let cores = std::thread::available_parallelism().map_or(0, std::num::NonZero::get);
        let memory = field(&meminfo, "MemTotal")
            .and_then(|v| v.trim_end_matches("kB").trim().parse::<f64>().ok())
            .map_or_else(
                || "unknown".into(),
                |kb| format!("{:.1} GiB", kb / (1024.0 * 1024.0)),
            );
        let mut s = String::new();
        let _ = writeln!(
            s,
            "This page is generated; do not edit it. Regenerate it with the command below.\n"
        );
        let _ = writeln!(s, "| | |\n|---|---|");
        let _ = writeln!(s, "| command | `{}` |", command());
        let _ = writeln!(s, "| commit | `{}` |", self.commit);
        let _ = writeln!(s, "| date | {} |", self.date);
        let _ = writeln!(s, "| CPU | {cpu} |");
        let _ = writeln!(s, "| cores | {cores} |");
        let _ = writeln!(s, "| memory | {memory} |");
        let _ = writeln!(
            s,
            "| load average (1, 5, 15 min) | {} at the start, {} at the end |",
            self.load_start,
            load_average()
        );
        for (name, value) in extra {
            let _ = writeln!(s, "| {name} | {value} |");
        }
        s
    }
}

/// Copies every file of `from` whose extension is in `extensions` into `to` (created;
/// files of those extensions already in `to` are removed first, so the copy is exact).
pub fn copy_figures(from: &Path, to: &Path, extensions: &[&str]) -> std::io::Result<()> {
    let wanted = |p: &Path| {
        p.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| extensions.contains(&e))
    };
    std::fs::create_dir_all(to)?;
    for entry in std::fs::read_dir(to)? {
        let path = entry?.path();
        if path.is_file() && wanted(&path) {
            std::fs::remove_file(&path)?;
        }
    }
    for entry in std::fs::read_dir(from)? {
        let path = entry?.path();
        if path.is_file()
            && wanted(&path)
            && let Some(name) = path.file_name()
        {
            std::fs::copy(&path, to.join(name))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_reads_the_first_matching_key() {
        let text = "processor\t: 0\nmodel name\t: Some CPU @ 2.0GHz\nmodel name\t: other\n";
        assert_eq!(
            field(text, "model name").as_deref(),
            Some("Some CPU @ 2.0GHz")
        );
        assert_eq!(field(text, "absent"), None);
    }

    #[test]
    fn header_names_command_commit_and_machine() {
        let h = Machine::start().header(&[("profile", "quick".into())]);
        for key in [
            "| command |",
            "| commit |",
            "| CPU |",
            "| cores |",
            "| memory |",
        ] {
            assert!(h.contains(key), "{key} missing from {h}");
        }
        assert!(h.contains("| profile | quick |"));
    }
}
