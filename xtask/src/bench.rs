//! `bench-report`: the self-timed backend comparison, each measurement in its own
//! process (`bench-one`), written as Markdown and JSON.

use crate::machine::{Machine, workspace_root};
use std::path::{Path, PathBuf};
use std::process::Command;
use thermofrac_analysis::files::write_whole;
use thermofrac_benches::{disorder, report};
use thermofrac_model::Geometry;
use thermofrac_solvers::BackendKind;

/// Measures one backend at one size of one geometry and prints the row as JSON.
pub fn bench_one(backend: &str, geometry: Geometry, side: usize) -> bool {
    let kind = match backend.parse::<BackendKind>() {
        Ok(kind) if kind != BackendKind::Auto => kind,
        _ => {
            eprintln!("error: unknown backend {backend}");
            return false;
        }
    };
    match serde_json::to_string(&report::measure(kind, geometry, side)) {
        Ok(json) => {
            println!("{json}");
            true
        }
        Err(e) => {
            eprintln!("error: {e}");
            false
        }
    }
}

/// Runs `bench-report`: the square lattice at `sizes`, the cubic at `cubic_sizes`.
pub fn bench_report(
    sizes: Option<Vec<usize>>,
    cubic_sizes: Option<Vec<usize>>,
    out: Option<PathBuf>,
    docs: bool,
) -> bool {
    let machine = Machine::start();
    let sizes = sizes.unwrap_or_else(|| report::DEFAULT_SIZES.to_vec());
    let cubic_sizes = cubic_sizes.unwrap_or_else(|| report::DEFAULT_CUBIC_SIZES.to_vec());
    if let Some(bad) = sizes.iter().find(|&&s| !(4..=4096).contains(&s)) {
        eprintln!("error: --sizes: {bad} is outside 4..=4096");
        return false;
    }
    if let Some(bad) = cubic_sizes.iter().find(|&&s| !(4..=128).contains(&s)) {
        eprintln!("error: --cubic-sizes: {bad} is outside 4..=128");
        return false;
    }
    let out = out.unwrap_or_else(|| PathBuf::from("target/bench-report"));
    let Ok(exe) = std::env::current_exe() else {
        eprintln!("error: cannot find the xtask executable to measure in child processes");
        return false;
    };
    let Some(rows) = measure_rows(&exe, &sizes, &cubic_sizes) else {
        return false;
    };
    let bundle = report::BUNDLE_SIZES
        .iter()
        .map(|&n| {
            eprintln!("bench-report: fibre bundle, N = {n} …");
            report::measure_bundle(n)
        })
        .collect();
    eprintln!("bench-report: event-driven vs stepped dynamics at L = 50 …");
    let report = report::Report::new(rows, bundle, report::compare_dynamics(3));
    let Some(disorder) = measure_disorder(&exe, &out) else {
        return false;
    };
    let report = report.with_disorder(disorder);
    let Some(markdown) = write_report(&report, &out, docs.then_some(&machine)) else {
        return false;
    };
    print!("{markdown}");
    println!("\nreport: {}", out.join("report.md").display());
    true
}

/// Where the peer's executable is looked for when `FUSENETWORK` names none (where
/// `scripts/fusenetwork.sh` puts it by default).
const PEER_DEFAULT: &str = "/tmp/fusenetwork/build/dia1P";

/// The disorder sections: the profile of disordered quasi-static runs, and the runs side
/// by side with FuseNetwork when its executable is at `$FUSENETWORK` (default
/// [`PEER_DEFAULT`]), against the command line built beside `exe`; `None` (said on
/// stderr) when a run fails.
fn measure_disorder(exe: &Path, out: &Path) -> Option<disorder::Disorder> {
    let profile = disorder::PROFILE_CASES
        .iter()
        .flat_map(|&(side, law)| disorder::UPDATING.map(|kind| (kind, side, law)))
        .map(|(kind, side, law)| {
            eprintln!(
                "bench-report: profile of a {kind} strength run, L = {side}, {} …",
                law.label()
            );
            disorder::profile(kind, side, law)
        })
        .collect();
    let peer =
        std::env::var_os("FUSENETWORK").map_or_else(|| PathBuf::from(PEER_DEFAULT), PathBuf::from);
    let thermofrac = exe.with_file_name("thermofrac");
    if peer.is_file() {
        // The command line of this same build, which the peer is timed against.
        let built = Command::new(env!("CARGO"))
            .args(["build", "--release", "--quiet", "-p", "thermofrac"])
            .current_dir(workspace_root())
            .status();
        if !built.is_ok_and(|s| s.success()) {
            eprintln!("error: cannot build the command line to time against FuseNetwork");
            return None;
        }
    }
    match disorder::compare(&peer, &thermofrac, &out.join("peer")) {
        Ok(peer) => Some(disorder::Disorder { profile, peer }),
        Err(e) => {
            eprintln!("error: the runs against FuseNetwork: {e}");
            None
        }
    }
}

/// Every row: each concrete backend within its measured limit at each side, the square
/// lattice's `sizes` then the cubic's `cubic_sizes`, each in a child process of `exe`;
/// `None` (said on stderr) when one fails.
fn measure_rows(exe: &Path, sizes: &[usize], cubic_sizes: &[usize]) -> Option<Vec<report::Row>> {
    let mut rows = Vec::new();
    let cases = sizes
        .iter()
        .map(|&s| (Geometry::Square, s))
        .chain(cubic_sizes.iter().map(|&s| (Geometry::Cubic, s)));
    for (geometry, side) in cases {
        for kind in BackendKind::CONCRETE
            .into_iter()
            .filter(|&k| side <= thermofrac_benches::limits(k, geometry).measured)
        {
            eprint!(
                "bench-report: {} at L = {side} ({geometry}) … ",
                kind.name()
            );
            match measure_one(exe, kind, geometry, side) {
                Ok(row) => {
                    eprintln!("{:.3e} s per break", row.per_break_seconds);
                    rows.push(row);
                }
                Err(e) => {
                    eprintln!("failed: {e}");
                    return None;
                }
            }
        }
    }
    Some(rows)
}

/// One row, measured by `exe bench-one` in a child process; the child's error otherwise.
fn measure_one(
    exe: &Path,
    kind: BackendKind,
    geometry: Geometry,
    side: usize,
) -> Result<report::Row, String> {
    let output = Command::new(exe)
        .args([
            "bench-one",
            kind.name(),
            &side.to_string(),
            "--geometry",
            geometry.name(),
        ])
        .output();
    output.map_err(|e| e.to_string()).and_then(|o| {
        if o.status.success() {
            serde_json::from_slice::<report::Row>(&o.stdout).map_err(|e| e.to_string())
        } else {
            Err(String::from_utf8_lossy(&o.stderr).into_owned())
        }
    })
}

/// Writes `report.md` and `report.json` under `out` and, given the `machine` (`--docs`),
/// the guide's page; the Markdown, or `None` (said on stderr) when a write fails.
fn write_report(report: &report::Report, out: &Path, machine: Option<&Machine>) -> Option<String> {
    let markdown = report.markdown();
    let written = std::fs::create_dir_all(out)
        .and_then(|()| write_whole(&out.join("report.md"), &markdown))
        .and_then(|()| {
            let json = serde_json::to_string_pretty(&report).map_err(std::io::Error::other)?;
            write_whole(&out.join("report.json"), json)
        });
    if let Err(e) = written {
        eprintln!("error: writing {}: {e}", out.display());
        return None;
    }
    if let Some(machine) = machine {
        let page = workspace_root().join("docs/src/benchmarks.md");
        let header = machine.header(&[]);
        if let Err(e) = write_whole(&page, report.markdown_with(&header)) {
            eprintln!("error: writing {}: {e}", page.display());
            return None;
        }
        println!("guide page: {}", page.display());
    }
    Some(markdown)
}
