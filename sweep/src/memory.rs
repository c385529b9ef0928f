//! The memory estimate that every entry point asks before it allocates (the command
//! line's batches, plans, Python's functions and its `Network`): what a scenario's
//! factors and networks and a batch's results would take, against what this process
//! may still use — the least of the machine's available memory, the process's
//! address-space limit (`ulimit -v`) and its control group's memory limit.

use thermofrac_model::{Geometry, ScenarioSpec};
use thermofrac_solvers::{BackendKind, SystemSize};
use thiserror::Error;

/// Bytes of the `cholesky` factor and its workspace per unknown at L = 1024 (2.6 GB peak
/// for 1.05e6 unknowns, docs/src/cli.md), growing with `ln n` (nested-dissection fill).
const FACTOR_BYTES_PER_UNKNOWN: f64 = 2480.0;
/// The cubic lattice's factor and workspace in bytes per `n^{4/3}` (3D nested-dissection
/// fill grows as `n^{4/3}`): 650 MB peak at 32³ (the bench report).
const CUBIC_FACTOR_BYTES: f64 = 620.0;
/// Bytes an iterative backend (`multigrid`, `cg`) keeps per unknown: the fine matrix,
/// the hierarchy and the work vectors, measured generously (`multigrid`'s peak resident
/// size less the network's at 32³ and 48³ is under 1 KB an unknown).
const ITERATIVE_BYTES_PER_UNKNOWN: f64 = 1500.0;
/// Bytes a sample's network keeps per spring (its masks, thresholds, stiffnesses, forces
/// and the system's entries), measured generously.
const BYTES_PER_SPRING: f64 = 200.0;

/// Bytes a batch's results hold per sample until they are returned, whatever the
/// fields: its record and its job, the JSON document's object and the text written
/// from it, or Python's objects. With [`RESULT_BYTES_PER_FIELD`], an upper bound of the
/// growth of the peak resident size between 10⁵ and 4·10⁵ samples at size 3, one
/// thread (`/usr/bin/time -f %M thermofrac modulus|strength|lifetime [--with-strength]
/// --size 3 --samples N --threads 1 --format json|csv`, and Python's
/// `thermofrac.modulus(size=3, samples=N, threads=1)` … under
/// `resource.getrusage`): 4.6, 7.2, 7.7 and 8.7 KiB a sample for the 13, 18, 21 and 27
/// fields of modulus, strength, lifetime and lifetime with strength, CSV being the
/// largest (Python's 4.4, 6.2 and 8.3 KiB); the bound is 15–40% above each.
const RESULT_BYTES_PER_SAMPLE: f64 = 1536.0;
/// Bytes a batch's results hold per sample and reported field (its JSON value, its
/// text, Python's key and value objects); see [`RESULT_BYTES_PER_SAMPLE`].
const RESULT_BYTES_PER_FIELD: f64 = 384.0;

/// What an estimate is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Need {
    /// The results of the samples, held until they are returned.
    Samples,
    /// The lattices, factors and networks (one per worker and scenario).
    Size,
}

impl Need {
    /// The quantity in words, as the refusal names it.
    pub fn name(self) -> &'static str {
        match self {
            Need::Samples => "samples",
            Need::Size => "size",
        }
    }
}

/// Which limit bounds the memory this process may still use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// The machine's available memory (Linux's `MemAvailable`).
    Machine,
    /// The process's address-space limit (`ulimit -v`, `RLIMIT_AS`), less what it
    /// has mapped.
    AddressSpace,
    /// Its control group's memory limit, less what the group uses.
    ControlGroup,
}

/// The memory this process may still use, and the limit that sets it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Available {
    /// Bytes.
    pub bytes: f64,
    /// The limit.
    pub limit: Limit,
}

/// A run that would need more memory than this process may use: bad input.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[error("the {} would need about {needed_gib:.1} GiB of memory; {}", what.name(), available_words(*limit, *available_gib))]
pub struct TooLarge {
    /// What would need it.
    pub what: Need,
    /// The estimate.
    pub needed_gib: f64,
    /// What this process may use.
    pub available_gib: f64,
    /// The limit that sets it.
    pub limit: Limit,
}

fn available_words(limit: Limit, gib: f64) -> String {
    match limit {
        Limit::Machine => format!("this machine has {gib:.1} GiB available"),
        Limit::AddressSpace => {
            format!("this process's address-space limit (ulimit -v) leaves {gib:.1} GiB")
        }
        Limit::ControlGroup => {
            format!("this process's control group's memory limit leaves {gib:.1} GiB")
        }
    }
}

/// One worker's share of a scenario on `backend`: its solver's storage (a factor and
/// its workspace, or an iterative backend's matrices and vectors) and a sample's
/// network.
pub fn worker_bytes(scenario: &ScenarioSpec, backend: BackendKind) -> f64 {
    let n = scenario.unknowns();
    let solver = match backend.concrete(SystemSize::of_scenario(scenario)) {
        BackendKind::Multigrid | BackendKind::Cg => ITERATIVE_BYTES_PER_UNKNOWN * n,
        _ => match scenario.geometry {
            Geometry::Cubic => CUBIC_FACTOR_BYTES * n.powf(4.0 / 3.0),
            Geometry::Square | Geometry::Bundle => {
                FACTOR_BYTES_PER_UNKNOWN * n * (n.max(2.0).ln() / (1.05e6f64).ln())
            }
        },
    };
    solver + BYTES_PER_SPRING * scenario.springs()
}

/// The results of `samples` samples of `fields` reported fields each, as a batch holds
/// them until they are returned (printed, or handed to Python).
pub fn results_bytes(samples: u64, fields: usize) -> f64 {
    samples as f64 * (RESULT_BYTES_PER_SAMPLE + RESULT_BYTES_PER_FIELD * fields as f64)
}

/// Refuses the first need above what this process may use; accepts everything when
/// no limit can be read (not Linux).
pub fn check(needs: &[(Need, f64)]) -> Result<(), TooLarge> {
    let Some(available) = available() else {
        return Ok(());
    };
    let gib = f64::from(1u32 << 30);
    for &(what, bytes) in needs {
        if bytes > available.bytes {
            return Err(TooLarge {
                what,
                needed_gib: bytes / gib,
                available_gib: available.bytes / gib,
                limit: available.limit,
            });
        }
    }
    Ok(())
}

/// What this process may still use: the least of the machine's available memory, its
/// address-space headroom and its control group's headroom (those that can be read).
pub fn available() -> Option<Available> {
    let read = |path: &str| std::fs::read_to_string(path).ok();
    let machine = read("/proc/meminfo")
        .and_then(|t| kib_field(&t, "MemAvailable:"))
        .map(|bytes| (bytes, Limit::Machine));
    let address_space = read("/proc/self/limits")
        .and_then(|t| address_space_limit(&t))
        .and_then(|limit| {
            let mapped = kib_field(&read("/proc/self/status")?, "VmSize:")?;
            Some(((limit - mapped).max(0.0), Limit::AddressSpace))
        });
    let group = read("/proc/self/cgroup")
        .and_then(|t| control_group_headroom(&t, &|path| read(path)))
        .map(|bytes| (bytes, Limit::ControlGroup));
    [machine, address_space, group]
        .into_iter()
        .flatten()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(bytes, limit)| Available { bytes, limit })
}

/// A `NAME: N kB` line of `/proc/meminfo` or `/proc/self/status`, in bytes.
fn kib_field(text: &str, name: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kib: f64 = line[name.len()..].split_whitespace().next()?.parse().ok()?;
    Some(kib * 1024.0)
}

/// The soft `Max address space` of `/proc/self/limits` in bytes; `None` when unlimited.
fn address_space_limit(limits: &str) -> Option<f64> {
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    line["Max address space".len()..]
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Bytes a control-group limit counts as unlimited (cgroup v1 writes 2⁶³ rounded down to
/// a page).
const UNLIMITED: f64 = (1u64 << 60) as f64;

/// The least headroom (limit less usage, reclaimable file cache not counted as used)
/// over this process's memory control group and its ancestors, cgroup v2
/// (`memory.max`, `memory.current`) or v1 (`memory.limit_in_bytes`,
/// `memory.usage_in_bytes`), from `/proc/self/cgroup`'s text; `read` reads a file.
fn control_group_headroom(cgroup: &str, read: &dyn Fn(&str) -> Option<String>) -> Option<f64> {
    let mut least: Option<f64> = None;
    for line in cgroup.lines() {
        let mut parts = line.splitn(3, ':');
        let (Some(id), Some(controllers), Some(path)) = (parts.next(), parts.next(), parts.next())
        else {
            continue;
        };
        let (root, limit, usage, inactive) = if id == "0" && controllers.is_empty() {
            (
                "/sys/fs/cgroup",
                "memory.max",
                "memory.current",
                "inactive_file",
            )
        } else if controllers.split(',').any(|c| c == "memory") {
            (
                "/sys/fs/cgroup/memory",
                "memory.limit_in_bytes",
                "memory.usage_in_bytes",
                "total_inactive_file",
            )
        } else {
            continue;
        };
        // The group and each ancestor up to the hierarchy's root.
        let mut dir = path.trim_end_matches('/').to_string();
        loop {
            let at = |file: &str| read(&format!("{root}{dir}/{file}"));
            let number = |file: &str| at(file)?.trim().parse::<f64>().ok();
            if let (Some(max), Some(used)) = (number(limit), number(usage))
                && max < UNLIMITED
            {
                let cache = at("memory.stat").and_then(|stat| {
                    stat.lines()
                        .find_map(|l| l.strip_prefix(inactive)?.strip_prefix(' '))
                        .and_then(|v| v.trim().parse::<f64>().ok())
                });
                let headroom = (max - (used - cache.unwrap_or(0.0)).max(0.0)).max(0.0);
                least = Some(least.map_or(headroom, |l: f64| l.min(headroom)));
            }
            match dir.rfind('/') {
                Some(i) => dir.truncate(i),
                None => break,
            }
        }
    }
    least
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    #[test]
    fn reads_the_limits_of_proc() {
        let meminfo = "MemTotal:       24000000 kB\nMemAvailable:    2000000 kB\n";
        assert_eq!(kib_field(meminfo, "MemAvailable:"), Some(2_048_000_000.0));
        let status = "Name:\tthermofrac\nVmSize:\t  100000 kB\n";
        assert_eq!(kib_field(status, "VmSize:"), Some(102_400_000.0));
        let limits = "Limit                     Soft Limit           Hard Limit           Units\n\
                      Max address space         2048000000           unlimited            bytes\n";
        assert_eq!(address_space_limit(limits), Some(2_048_000_000.0));
        let unlimited =
            "Max address space         unlimited            unlimited            bytes\n";
        assert_eq!(address_space_limit(unlimited), None);
    }

    fn files(entries: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let map: HashMap<String, String> = entries
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |path| map.get(path).cloned()
    }

    #[test]
    fn a_control_group_limit_counts_its_usage_and_its_ancestors() {
        // cgroup v2: the group's own limit, and a tighter one above it.
        let read = files(&[
            ("/sys/fs/cgroup/job/task/memory.max", "4000\n"),
            ("/sys/fs/cgroup/job/task/memory.current", "1500\n"),
            (
                "/sys/fs/cgroup/job/task/memory.stat",
                "anon 1000\ninactive_file 500\n",
            ),
            ("/sys/fs/cgroup/job/memory.max", "max\n"),
            ("/sys/fs/cgroup/job/memory.current", "1500\n"),
        ]);
        assert_eq!(
            control_group_headroom("0::/job/task\n", &read),
            Some(3000.0)
        );
        let read = files(&[
            ("/sys/fs/cgroup/job/task/memory.max", "4000\n"),
            ("/sys/fs/cgroup/job/task/memory.current", "1000\n"),
            ("/sys/fs/cgroup/job/memory.max", "2000\n"),
            ("/sys/fs/cgroup/job/memory.current", "1800\n"),
        ]);
        assert_eq!(control_group_headroom("0::/job/task\n", &read), Some(200.0));
        // cgroup v1, with the unlimited value v1 writes.
        let read = files(&[
            (
                "/sys/fs/cgroup/memory/a/memory.limit_in_bytes",
                "9223372036854771712\n",
            ),
            ("/sys/fs/cgroup/memory/a/memory.usage_in_bytes", "1000\n"),
            ("/sys/fs/cgroup/memory/memory.limit_in_bytes", "5000\n"),
            ("/sys/fs/cgroup/memory/memory.usage_in_bytes", "1000\n"),
        ]);
        assert_eq!(
            control_group_headroom("4:memory:/a\n0::/\n", &read),
            Some(4000.0)
        );
        assert_eq!(control_group_headroom("0::/\n", &files(&[])), None);
    }
}
