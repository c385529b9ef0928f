//! The `thermofrac` command-line contract: output formats, reproducibility and the
//! handling of bad input.

mod common;

use common::{limited, refused, thermofrac};
use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let out = thermofrac(&[args, &["--format", "json"]].concat());
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

#[test]
fn bad_inputs_exit_2_with_a_message_naming_the_flag() {
    let base = ["lifetime", "--size", "8", "--force", "0.3", "--kt", "0.01"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--porosity", "-0.1"], "--porosity"),
        (vec!["--porosity", "1.0"], "--porosity"),
        (vec!["--porosity", "NaN"], "--porosity"),
        (vec!["--kt", "-1"], "--kt"),
        (vec!["--samples", "0"], "--samples"),
        (vec!["--backend", "lapack"], "--backend"),
        (vec!["--ensemble", "frozen"], "--ensemble"),
        (vec!["--lateral", "open"], "--lateral"),
        (vec!["--dynamics", "langevin"], "--dynamics"),
        (vec!["--criterion", "sideways"], "--criterion"),
        (vec!["--pore-sites", "bars"], "--pore-sites"),
        (vec!["--force", "0"], "--force"),
        (vec!["--force", "-1"], "--force"),
        (vec!["--force", "NaN"], "--force"),
        // Values clap would take for flags, and sizes out of range either way.
        (vec!["--porosity", "-inf"], "--porosity"),
        (vec!["--force", "-inf"], "--force"),
        (vec!["--kt", "-inf"], "--kt"),
        (vec!["--size", "-5"], "positive whole number"),
        (
            vec!["--size", "99999999999999999999999"],
            "at most 100000000",
        ),
        (vec!["--size", "8193"], "--size"),
        (vec!["--size", "ten"], "not a whole number"),
    ];
    for (extra, flag) in cases {
        let mut args: Vec<&str> = base.to_vec();
        // A later occurrence would be a duplicate: replace the base value instead.
        if let Some(pos) = args.iter().position(|a| *a == extra[0]) {
            args.remove(pos + 1);
            args.remove(pos);
        }
        args.extend(&extra);
        let out = thermofrac(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(
            stderr.contains(flag),
            "{extra:?}: message must name {flag}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{extra:?}: {stderr}");
    }
    for size in ["0", "1"] {
        let out = thermofrac(&["modulus", "--size", size]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--size {size}: {stderr}");
        assert!(
            stderr.contains("--size") && !stderr.contains("panicked"),
            "{stderr}"
        );
    }
    // A reading that means nothing for the geometry is refused, naming both.
    let bundle = [
        "--geometry",
        "bundle",
        "--size",
        "50",
        "--porosity",
        "0.5",
        "--pore-sites",
        "interior",
    ];
    for command in [
        &["strength"][..],
        &["lifetime", "--force", "0.3", "--kt", "0.01"],
    ] {
        let stderr = refused(&[command, &bundle[..]].concat());
        assert!(
            stderr.contains("--pore-sites") && stderr.contains("bundle"),
            "{stderr}"
        );
    }
    let out = thermofrac(&["strength", "--size", "64", "--backend", "dense-lu"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--backend") && stderr.contains("4000"),
        "{stderr}"
    );
}

#[test]
fn json_document_has_the_documented_shape() {
    let doc = json(&[
        "lifetime",
        "--size",
        "8",
        "--porosity",
        "0.1",
        "--force",
        "0.3",
        "--kt",
        "0.01",
        "--samples",
        "3",
        "--with-strength",
    ]);
    assert_eq!(doc["command"], "lifetime");
    assert_eq!(doc["parameters"]["absent_springs"], 14); // round(0.1 · 136)
    let samples = doc["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 3);
    for (i, s) in samples.iter().enumerate() {
        assert_eq!(s["index"], i as u64);
        for key in [
            "seed",
            "broken_at_start",
            "lifetime",
            "censored",
            "thermal_breaks",
            "overload_breaks",
            "backend",
            "wall_seconds",
            "critical_force",
            "modulus",
        ] {
            assert!(s.get(key).is_some(), "sample lacks {key}: {s}");
        }
    }
    let summary = &doc["summary"]["lifetime"];
    assert_eq!(summary["n"], 3);
    let mean = samples
        .iter()
        .map(|s| s["lifetime"].as_f64().unwrap())
        .sum::<f64>()
        / 3.0;
    assert!((summary["mean"].as_f64().unwrap() - mean).abs() < 1e-9 * mean);
}

#[test]
fn sample_i_does_not_depend_on_samples_or_threads() {
    let run = |samples: &str, threads: &str| {
        json(&[
            "strength",
            "--size",
            "12",
            "--porosity",
            "0.2",
            "--samples",
            samples,
            "--threads",
            threads,
            "--seed",
            "9",
        ])
    };
    let strip = |doc: &Value| -> Vec<(u64, f64, f64)> {
        doc["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                (
                    s["seed"].as_u64().unwrap(),
                    s["critical_force"].as_f64().unwrap(),
                    s["modulus"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    let a = strip(&run("6", "1"));
    let b = strip(&run("3", "2"));
    let c = strip(&run("6", "3"));
    assert_eq!(&a[..3], &b[..]);
    assert_eq!(a, c);
    // A reported seed re-runs its sample alone.
    let alone = json(&[
        "strength",
        "--size",
        "12",
        "--porosity",
        "0.2",
        "--sample-seed",
        &a[4].0.to_string(),
    ]);
    assert_eq!(strip(&alone)[0], a[4]);
    // Different patterns: the samples are not all the same.
    assert!(a.windows(2).any(|w| w[0].1 != w[1].1));
}

#[test]
fn fixed_network_shares_the_pattern() {
    let strength = |ensemble: &[&str]| {
        let mut args = vec![
            "strength",
            "--size",
            "10",
            "--porosity",
            "0.2",
            "--samples",
            "3",
        ];
        args.extend(ensemble);
        json(&args)
    };
    let doc = strength(&["--fixed-network"]);
    let fc: Vec<f64> = doc["samples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["critical_force"].as_f64().unwrap())
        .collect();
    assert!(fc.iter().all(|&f| f == fc[0]), "{fc:?}");
    assert_eq!(doc["parameters"]["ensemble"], "fixed");
    // `--ensemble fixed`, the name plans use, is the same run; the two spellings
    // cannot be combined.
    let named = strength(&["--ensemble", "fixed"]);
    assert_eq!(named["parameters"], doc["parameters"]);
    let fc_named: Vec<f64> = named["samples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["critical_force"].as_f64().unwrap())
        .collect();
    assert_eq!(fc_named, fc);
    let out = thermofrac(&["strength", "--ensemble", "fixed", "--fixed-network"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn runs_that_would_not_fit_in_memory_are_refused_up_front() {
    // These used to panic (capacity overflow) or abort on a failed allocation; now
    // the estimate refuses them before the lattice is built.
    for (args, flag) in [
        (
            vec![
                "modulus",
                "--size",
                "3",
                "--samples",
                "18446744073709551615",
            ],
            "--samples",
        ),
        (
            vec!["modulus", "--size", "8", "--samples", "1099511627776"],
            "--samples",
        ),
        (vec!["strength", "--size", "8192"], "--size"),
        (
            vec!["strength", "--width", "8192", "--height", "8192"],
            "--width",
        ),
    ] {
        let out = thermofrac(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(flag) && stderr.contains("GiB"),
            "{args:?}: the message names {flag} and the estimate: {stderr}"
        );
    }
}

#[test]
fn the_memory_estimate_counts_what_results_cost_and_the_process_limits() {
    // Results hold several KB a sample (the estimate used to assume 2 KiB): 10⁷
    // lifetimes need tens of GB and used to abort after minutes.
    let out = thermofrac(&[
        "lifetime",
        "--size",
        "3",
        "--samples",
        "10000000",
        "--force",
        "0.1",
        "--kt",
        "0.01",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("invalid value for --samples") && err.contains("GiB"),
        "{err}"
    );
    // An address-space limit (ulimit -v) bounds what the process may use, whatever the
    // machine has: refused up front instead of failing an allocation.
    for args in [
        &[
            "lifetime",
            "--size",
            "3",
            "--samples",
            "400000",
            "--force",
            "0.1",
            "--kt",
            "0.01",
        ][..],
        &["strength", "--size", "1024", "--threads", "1"][..],
    ] {
        let out = limited(1_500_000, args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("ulimit -v") && err.contains("GiB"),
            "{args:?}: {err}"
        );
    }
    // What fits is run as before.
    let out = limited(1_500_000, &["modulus", "--size", "8", "--samples", "20"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn every_row_of_a_run_has_the_same_columns() {
    // Sample 0 ruptures, sample 1 is censored at the cap: the header still has
    // censored_after, and the censored row carries its value.
    let out = thermofrac(&[
        "lifetime",
        "--size",
        "8",
        "--force",
        "0.5",
        "--kt",
        "0.01",
        "--format",
        "csv",
        "--samples",
        "2",
        "--max-steps",
        "30000",
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    let mut rows = csv::Reader::from_reader(text.as_bytes());
    let header = rows.headers().unwrap().clone();
    let at = |name: &str| header.iter().position(|h| h == name).unwrap();
    let records: Vec<csv::StringRecord> = rows.records().map(Result::unwrap).collect();
    assert_eq!(records.len(), 2);
    assert_eq!(&records[0][at("censored")], "false");
    assert_eq!(&records[0][at("censored_after")], "");
    assert_eq!(&records[1][at("censored")], "true");
    assert_eq!(&records[1][at("censored_after")], "30000.0");
}

#[test]
fn readings_are_options_reported_with_the_parameters() {
    let base = [
        "lifetime",
        "--size",
        "8",
        "--porosity",
        "0.1",
        "--force",
        "0.3",
        "--kt",
        "0.05",
        "--samples",
        "4",
    ];
    let default = json(&base);
    assert_eq!(default["parameters"]["criterion"], "two-sided");
    assert_eq!(default["parameters"]["pore_sites"], "all");
    let mut args = base.to_vec();
    args.extend(["--criterion", "one-sided", "--pore-sites", "interior"]);
    let read = json(&args);
    assert_eq!(read["parameters"]["criterion"], "one-sided");
    assert_eq!(read["parameters"]["pore_sites"], "interior");
    // Another reading, other lifetimes (same seeds).
    let lifetimes = |doc: &Value| -> Vec<Value> {
        doc["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["lifetime"].clone())
            .collect()
    };
    assert_ne!(lifetimes(&read), lifetimes(&default));
}

#[test]
fn csv_has_a_header_and_a_row_per_sample() {
    let out = thermofrac(&[
        "modulus",
        "--size",
        "6",
        "--samples",
        "4",
        "--porosity",
        "0.1",
        "--format",
        "csv",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 5);
    assert!(lines[0].starts_with("index,seed,broken_at_start,modulus"));
    assert!(
        lines[1..]
            .iter()
            .all(|l| l.split(',').count() == lines[0].split(',').count())
    );
}

#[test]
fn samples_broken_from_the_start_are_reported() {
    // Φ = 0.9 on 4×4 leaves no path between the bars.
    let doc = json(&[
        "lifetime",
        "--size",
        "4",
        "--porosity",
        "0.9",
        "--force",
        "0.1",
        "--kt",
        "0.01",
        "--samples",
        "2",
    ]);
    for s in doc["samples"].as_array().unwrap() {
        assert_eq!(s["broken_at_start"], true);
        assert_eq!(s["lifetime"], 0.0);
    }
    assert_eq!(doc["summary"]["broken_at_start"], 2);
}

#[test]
fn stepped_dynamics_is_censored_at_the_cap() {
    let doc = json(&[
        "lifetime",
        "--size",
        "6",
        "--force",
        "0.2",
        "--kt",
        "0.001",
        "--dynamics",
        "stepped",
        "--max-steps",
        "50",
    ]);
    let s = &doc["samples"][0];
    assert_eq!(s["censored"], true);
    assert!(s["lifetime"].is_null());
    assert_eq!(s["censored_after"], 50.0);
    assert_eq!(doc["summary"]["censored"], 1);
}

#[test]
fn threshold_disorder_is_an_option_of_every_command() {
    let strength = |extra: &[&str]| {
        let mut args = vec![
            "strength",
            "--size",
            "12",
            "--porosity",
            "0.05",
            "--samples",
            "6",
        ];
        args.extend(extra);
        json(&args)
    };
    let values = |doc: &Value, q: &str| -> Vec<f64> {
        doc["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s[q].as_f64().unwrap())
            .collect()
    };
    // The default is the paper's medium, bit for bit.
    let plain = strength(&[]);
    let homogeneous = strength(&["--thresholds", "homogeneous"]);
    assert_eq!(plain["parameters"]["thresholds"], "homogeneous");
    assert_eq!(
        values(&plain, "critical_force"),
        values(&homogeneous, "critical_force")
    );
    // Disorder changes every sample's F_c but not its modulus (thresholds do not enter
    // the elastic problem), and a sample replays from its seed.
    let disordered = strength(&["--thresholds", "uniform:0.5"]);
    assert_eq!(disordered["parameters"]["thresholds"], "uniform:0.5");
    assert_eq!(values(&plain, "modulus"), values(&disordered, "modulus"));
    let (a, b) = (
        values(&plain, "critical_force"),
        values(&disordered, "critical_force"),
    );
    assert!(a.iter().zip(&b).all(|(x, y)| x != y), "{a:?} {b:?}");
    law_replays_and_reaches_lifetimes("--thresholds", "uniform:0.5", "weibull:4");
    // Bad laws are refused with the allowed range.
    for (law, says) in [
        ("uniform:1.2", "0 ≤ D < 1"),
        ("gaussian:-1", "S ≥ 0"),
        ("weibull:0", "0.1 ≤ K ≤ 1000"),
        ("foo:1", "is not a threshold law"),
    ] {
        let out = thermofrac(&["modulus", "--size", "8", "--thresholds", law]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{law}: {err}");
        assert!(
            err.contains("--thresholds") && err.contains(says),
            "{law}: {err}"
        );
    }
}

/// A disordered strength sample replays alone from its seed (its law drawn from its own
/// stream), and a lifetime run takes the law and names it.
fn law_replays_and_reaches_lifetimes(flag: &str, strength_law: &str, lifetime_law: &str) {
    let common = ["--size", "12", "--porosity", "0.05", flag, strength_law];
    let runs = json(&[&["strength"][..], &common, &["--samples", "3"]].concat());
    let seed = runs["samples"][1]["seed"].as_u64().unwrap().to_string();
    let replay = json(&[&["strength"][..], &common, &["--sample-seed", &seed]].concat());
    assert_eq!(
        replay["samples"][0]["critical_force"],
        runs["samples"][1]["critical_force"]
    );
    let life = json(&[
        "lifetime",
        "--size",
        "8",
        "--force",
        "0.3",
        "--kt",
        "0.02",
        flag,
        lifetime_law,
        "--samples",
        "2",
    ]);
    assert_eq!(life["parameters"][&flag[2..]], lifetime_law);
}

#[test]
fn stiffness_laws_reach_every_command() {
    let moduli = |doc: &Value| -> Vec<f64> {
        doc["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["modulus"].as_f64().unwrap())
            .collect()
    };
    let modulus = |extra: &[&str]| {
        let mut args = vec!["modulus", "--size", "16", "--samples", "4"];
        args.extend(extra);
        json(&args)
    };
    // The default is the paper's unit springs, bit for bit.
    let plain = modulus(&[]);
    assert_eq!(plain["parameters"]["stiffness"], "homogeneous");
    assert_eq!(
        moduli(&plain),
        moduli(&modulus(&["--stiffness", "homogeneous"]))
    );
    // Every spring at k = 2: E doubles exactly, on every backend.
    for backend in [
        "dense-lu",
        "cg",
        "cholesky",
        "cholesky-refactor",
        "multigrid",
    ] {
        let doubled = modulus(&["--stiffness", "two-phase:2,1", "--backend", backend]);
        assert_eq!(doubled["parameters"]["stiffness"], "two-phase:2,1");
        for (e, e2) in moduli(&plain).iter().zip(moduli(&doubled)) {
            assert!((e2 / e - 2.0).abs() < 1e-9, "{backend}: {e2} vs 2 × {e}");
        }
    }
    law_replays_and_reaches_lifetimes("--stiffness", "log-uniform:1", "two-phase:0.5,0.3");
    // Bad laws are refused with the allowed range, and a bundle refuses any disorder
    // of its stiffnesses.
    for (args, says) in [
        (
            vec!["--stiffness", "two-phase:0,0.5"],
            "10⁻⁶ ≤ H ≤ 10⁶ and 0 ≤ P ≤ 1",
        ),
        (
            vec!["--stiffness", "two-phase:0.1,2"],
            "10⁻⁶ ≤ H ≤ 10⁶ and 0 ≤ P ≤ 1",
        ),
        (vec!["--stiffness", "log-uniform:-1"], "0 ≤ W ≤ 10"),
        (
            vec!["--stiffness", "two-phase:0.1"],
            "is not a stiffness law",
        ),
        (
            vec!["--stiffness", "log-uniform:1", "--geometry", "bundle"],
            "stiffness disorder is for the lattice",
        ),
    ] {
        let out = thermofrac(&[&["modulus", "--size", "8"][..], &args].concat());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("--stiffness") && err.contains(says),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn the_fibre_bundle_runs_every_command() {
    let value = |doc: &Value, i: usize, q: &str| doc["samples"][i][q].as_f64().unwrap();
    // E is the intact fraction: exactly 0.8 with 20% of 100 fibres absent.
    let doc = json(&[
        "modulus",
        "--geometry",
        "bundle",
        "--size",
        "100",
        "--porosity",
        "0.2",
    ]);
    assert_eq!(doc["parameters"]["geometry"], "bundle");
    assert_eq!(
        doc["parameters"]["lattice"],
        "bundle of 100 fibres (equal load sharing)"
    );
    assert!((value(&doc, 0, "modulus") - 0.8).abs() < 1e-15);
    // Homogeneous fibres all break at F0 = 1; uniform:0.5 thresholds near Daniels'
    // (1 + D)²/(8D) = 0.5625 (N = 10⁴: finite-size shift and spread ~ 1%).
    let doc = json(&["strength", "--geometry", "bundle", "--size", "10000"]);
    assert!((value(&doc, 0, "critical_force") - 1.0).abs() < 1e-12);
    let doc = json(&[
        "strength",
        "--geometry",
        "bundle",
        "--size",
        "10000",
        "--thresholds",
        "uniform:0.5",
    ]);
    assert!(
        (value(&doc, 0, "critical_force") - 0.5625).abs() < 0.02,
        "{doc}"
    );
    for dynamics in ["event", "stepped"] {
        let doc = json(&[
            "lifetime",
            "--geometry",
            "bundle",
            "--size",
            "50",
            "--force",
            "0.5",
            "--kt",
            "0.05",
            "--dynamics",
            dynamics,
            "--samples",
            "3",
        ]);
        for i in 0..3 {
            assert!(value(&doc, i, "lifetime") >= 1.0);
            let breaks = value(&doc, i, "thermal_breaks") + value(&doc, i, "overload_breaks");
            assert_eq!(breaks, 50.0, "every fibre breaks once");
        }
    }
    // A bundle has only a size; a square lattice keeps its own limit.
    for (args, says) in [
        (
            vec![
                "modulus",
                "--geometry",
                "bundle",
                "--width",
                "5",
                "--height",
                "6",
            ],
            "a bundle has no height",
        ),
        (vec!["modulus", "--size", "9000"], "8192"),
        (vec!["modulus", "--geometry", "tree"], "--geometry"),
        // Disordered thermal bundles follow every fibre: bounded in size.
        (
            vec![
                "lifetime",
                "--geometry",
                "bundle",
                "--size",
                "200000",
                "--force",
                "0.3",
                "--kt",
                "0.01",
                "--thresholds",
                "uniform:0.5",
            ],
            "takes at most 100000 fibres",
        ),
    ] {
        let out = thermofrac(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// The rows of an events file (`--bursts`, `--cascades`) with its header checked,
/// grouped by the run's samples.
fn events_per_sample(
    file: &std::path::Path,
    event: &str,
    when: &str,
    doc: &Value,
) -> Vec<Vec<csv::StringRecord>> {
    let mut reader = csv::Reader::from_path(file).unwrap();
    assert_eq!(
        reader.headers().unwrap().iter().collect::<Vec<_>>(),
        ["sample", "seed", event, when, "size", "ruptures"]
    );
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    (0..doc["samples"].as_array().unwrap().len())
        .map(|i| {
            rows.iter()
                .filter(|r| r[0] == *i.to_string())
                .cloned()
                .collect()
        })
        .collect()
}

#[test]
fn strength_writes_every_burst_on_request() {
    let dir = common::workdir("bursts");
    let file = dir.join("bursts.csv");
    let doc = json(&[
        "strength",
        "--geometry",
        "bundle",
        "--size",
        "500",
        "--thresholds",
        "uniform:0.6",
        "--samples",
        "3",
        "--bursts",
        file.to_str().unwrap(),
    ]);
    let per_sample = events_per_sample(&file, "burst", "load", &doc);
    for (sample, mine) in doc["samples"].as_array().unwrap().iter().zip(&per_sample) {
        // One row per burst, the rupturing one last; sizes add up to every break, and
        // the record loads rise.
        assert_eq!(mine.len() as u64, sample["bursts"].as_u64().unwrap() + 1);
        let sizes: u64 = mine.iter().map(|r| r[4].parse::<u64>().unwrap()).sum();
        assert_eq!(sizes, sample["breaks_to_rupture"].as_u64().unwrap());
        let last = mine.last().unwrap();
        assert_eq!(&last[5], "true");
        assert_eq!(
            last[4].parse::<u64>().unwrap(),
            sample["rupture_burst"].as_u64().unwrap()
        );
        assert_eq!(last[1], sample["seed"].as_u64().unwrap().to_string());
        let loads: Vec<f64> = mine.iter().map(|r| r[3].parse().unwrap()).collect();
        assert!(loads.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(
            *loads.last().unwrap(),
            sample["critical_force"].as_f64().unwrap()
        );
    }
}

/// `lifetime` on a porous square network of side `size` (Φ = 0.1, F0 = 0.3,
/// k_BT = 0.01), with `extra` flags after.
fn porous_lifetime<'a>(size: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "lifetime",
        "--size",
        size,
        "--porosity",
        "0.1",
        "--force",
        "0.3",
        "--kt",
        "0.01",
    ];
    args.extend_from_slice(extra);
    args
}

#[test]
fn lifetime_writes_every_cascade_on_request() {
    let dir = common::workdir("cascades");
    let file = dir.join("cascades.csv");
    let doc = json(&porous_lifetime(
        "12",
        &["--samples", "4", "--cascades", file.to_str().unwrap()],
    ));
    let per_sample = events_per_sample(&file, "cascade", "time", &doc);
    for (sample, mine) in doc["samples"].as_array().unwrap().iter().zip(&per_sample) {
        // One row per cascade, the rupturing one last at the lifetime; sizes add up to
        // every break; the record's counts are the file's.
        assert_eq!(mine.len() as u64, sample["cascades"].as_u64().unwrap() + 1);
        let sizes: Vec<u64> = mine.iter().map(|r| r[4].parse().unwrap()).collect();
        let breaks = sample["thermal_breaks"].as_u64().unwrap()
            + sample["overload_breaks"].as_u64().unwrap();
        assert_eq!(sizes.iter().sum::<u64>(), breaks);
        let last = mine.last().unwrap();
        assert_eq!(&last[5], "true");
        assert!(mine[..mine.len() - 1].iter().all(|r| &r[5] == "false"));
        assert_eq!(
            sizes[sizes.len() - 1],
            sample["rupture_cascade"].as_u64().unwrap()
        );
        let before = &sizes[..sizes.len() - 1];
        assert_eq!(
            before.iter().max().copied().unwrap_or(0),
            sample["largest_cascade"].as_u64().unwrap()
        );
        let times: Vec<f64> = mine.iter().map(|r| r[3].parse().unwrap()).collect();
        assert!(times.windows(2).all(|w| w[1] >= w[0]));
        assert!(*times.last().unwrap() <= sample["lifetime"].as_f64().unwrap());
    }
}

#[test]
fn the_cubic_lattice_runs_every_command() {
    let value = |doc: &Value, q: &str| doc["samples"][0][q].as_f64().unwrap();
    // Intact: E0 = 1 and F_c = 1 on L × L × L, named in the parameters.
    let doc = json(&["strength", "--geometry", "cubic", "--size", "5"]);
    assert!((value(&doc, "modulus") - 1.0).abs() < 1e-12);
    assert!((value(&doc, "critical_force") - 1.0).abs() < 1e-12);
    assert_eq!(doc["parameters"]["geometry"], "cubic");
    assert_eq!(doc["parameters"]["depth"], 5);
    assert_eq!(doc["parameters"]["springs"], 5 * 5 * 6 + 2 * 125);
    // A non-cubic box, free lateral edges; a lifetime.
    let doc = json(&[
        "modulus",
        "--geometry",
        "cubic",
        "--width",
        "4",
        "--depth",
        "3",
        "--height",
        "6",
        "--lateral",
        "free",
        "--porosity",
        "0.1",
        "--samples",
        "2",
    ]);
    assert_eq!(
        doc["parameters"]["lattice"],
        "cubic 4x3x6, free lateral boundary"
    );
    let life = json(&[
        "lifetime",
        "--geometry",
        "cubic",
        "--size",
        "4",
        "--force",
        "0.3",
        "--kt",
        "0.02",
        "--samples",
        "2",
    ]);
    assert!(value(&life, "lifetime") > 0.0);
    // 2D outputs carry no depth.
    let flat = json(&["modulus", "--size", "4"]);
    assert!(flat["parameters"].get("depth").is_none());
    // Bad sizes name their flag and range.
    for (args, says) in [
        (
            vec!["--geometry", "cubic", "--size", "2"],
            "--size: 2 is not allowed",
        ),
        (
            vec!["--geometry", "cubic", "--size", "2000"],
            "must be in [3, 1024]",
        ),
        (
            vec![
                "--geometry",
                "cubic",
                "--width",
                "4",
                "--height",
                "4",
                "--depth",
                "2",
            ],
            "--depth: 2 is not allowed",
        ),
        (
            vec!["--width", "4", "--height", "4", "--depth", "4"],
            "--depth: only a cubic lattice has a depth",
        ),
        // A depth goes with --width and --height; with --size it used to be ignored.
        (
            vec!["--geometry", "cubic", "--size", "6", "--depth", "3"],
            "'--size <L>' cannot be used with '--depth <LY>'",
        ),
        // 400³ needs more than a hundred GiB even on multigrid (a factor: terabytes):
        // refused before anything is built.
        (
            vec!["--geometry", "cubic", "--size", "400"],
            "GiB of memory",
        ),
    ] {
        let out = thermofrac(&[&["modulus"][..], &args].concat());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// A file-size limit (`ulimit -f 0`, as a batch system may set) fails the write that
/// passes it: one line naming the file and the limit, exit 1, and no file (not even a
/// partial one) left behind — not a kill by SIGXFSZ.
#[test]
fn a_file_size_limit_is_named_and_leaves_no_partial_file() {
    let dir = common::workdir("file-size-limit");
    let bursts = dir.join("bursts.csv");
    let out = common::under_ulimit(
        "-f 0",
        &[
            "strength",
            "--size",
            "8",
            "--samples",
            "2",
            "--bursts",
            bursts.to_str().unwrap(),
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("bursts.csv") && stderr.contains("File too large"),
        "{stderr}"
    );
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn version_names_the_package_version_and_the_commit() {
    let out = thermofrac(&["--version"]);
    assert!(out.status.success());
    let line = String::from_utf8(out.stdout).expect("UTF-8");
    let prefix = format!("thermofrac {} (", env!("CARGO_PKG_VERSION"));
    let commit = line
        .trim_end()
        .strip_prefix(&prefix)
        .and_then(|rest| rest.strip_suffix(')'))
        .unwrap_or_else(|| panic!("unexpected --version output {line:?}"));
    let head = std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned());
    match head {
        Some(head) => assert_eq!(commit, head),
        None => assert_eq!(commit, "unknown"),
    }
}

#[test]
fn completions_are_printed_for_each_shell() {
    for shell in ["bash", "zsh", "fish"] {
        let out = thermofrac(&["completions", shell]);
        assert!(out.status.success(), "{shell}: {:?}", out.stderr);
        let script = String::from_utf8(out.stdout).expect("UTF-8");
        assert!(script.contains("thermofrac"), "{shell}: {script}");
        assert!(
            script.contains("sweep"),
            "{shell} completes the subcommands"
        );
    }
    assert_eq!(thermofrac(&["completions", "tcsh"]).status.code(), Some(2));
}

#[test]
fn lifetime_writes_every_samples_trace_whatever_the_threads() {
    let dir = common::workdir("trace");
    let run = |threads: &str| {
        let file = dir.join(format!("trace-{threads}.csv"));
        let doc = json(&porous_lifetime(
            "12",
            &[
                "--samples",
                "5",
                "--threads",
                threads,
                "--trace",
                file.to_str().unwrap(),
            ],
        ));
        (doc, std::fs::read_to_string(&file).unwrap())
    };
    let (doc, one) = run("1");
    let (_, two) = run("2");
    assert_eq!(one, two, "the trace depends on the thread count");
    let mut reader = csv::Reader::from_reader(one.as_bytes());
    assert_eq!(
        reader.headers().unwrap().iter().collect::<Vec<_>>(),
        [
            "sample",
            "seed",
            "time",
            "thermal",
            "overload",
            "energy",
            "largest_energy",
            "strain",
            "modulus",
            "largest_ratio"
        ]
    );
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    for (i, sample) in doc["samples"].as_array().unwrap().iter().enumerate() {
        let mine: Vec<&csv::StringRecord> =
            rows.iter().filter(|r| r[0] == *i.to_string()).collect();
        // The state at load, then the steps with breaks: their counts are the record's,
        // the last at the lifetime with the sample ruptured.
        assert_eq!((&mine[0][2], &mine[0][3], &mine[0][4]), ("0.0", "0", "0"));
        let sum = |k: usize| {
            mine.iter()
                .map(|r| r[k].parse::<u64>().unwrap())
                .sum::<u64>()
        };
        assert_eq!(sum(3), sample["thermal_breaks"].as_u64().unwrap());
        assert_eq!(sum(4), sample["overload_breaks"].as_u64().unwrap());
        let last = mine.last().unwrap();
        assert_eq!(
            last[2].parse::<f64>().unwrap(),
            sample["lifetime"].as_f64().unwrap()
        );
        assert_eq!((&last[7], &last[8]), ("inf", "0.0"));
        assert_eq!(last[1], sample["seed"].as_u64().unwrap().to_string());
    }
    // A trace that cannot be written leaves nothing behind and exits 1.
    let out = common::thermofrac(&[
        "lifetime",
        "--size",
        "8",
        "--force",
        "0.3",
        "--kt",
        "0.01",
        "--trace",
        dir.join("missing/trace.csv").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(!dir.join("missing").exists());
}

#[test]
fn lifetime_films_its_first_sample_on_request() {
    let dir = common::workdir("film");
    let file = dir.join("run.gif");
    common::ok(&porous_lifetime("16", &["--film", file.to_str().unwrap()]));
    let bytes = std::fs::read(&file).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    let err = common::refused(&[
        "lifetime",
        "--geometry",
        "cubic",
        "--size",
        "4",
        "--force",
        "0.3",
        "--kt",
        "0.01",
        "--film",
        file.to_str().unwrap(),
    ]);
    assert!(
        err.contains("--film draws the square lattice only"),
        "{err}"
    );
}

#[test]
fn lifetime_writes_the_films_frames_as_svg_into_a_new_directory() {
    let dir = common::workdir("film-frames");
    let frames = dir.join("frames");
    let args = porous_lifetime("16", &["--film-frames", frames.to_str().unwrap()]);
    common::ok(&args);
    let mut names: Vec<String> = std::fs::read_dir(&frames)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert!(names.len() >= 2, "{names:?}");
    assert_eq!(names[0], "frame_000.svg");
    let first = std::fs::read_to_string(frames.join(&names[0])).unwrap();
    assert!(first.starts_with("<svg"), "{}", &first[..40]);
    // The directory exists now: a second run is refused before it runs, and the
    // frames written are kept as they were.
    let err = common::refused(&args);
    assert!(err.contains("already exists"), "{err}");
    assert_eq!(
        std::fs::read_to_string(frames.join(&names[0])).unwrap(),
        first
    );
}

#[test]
fn twice_the_noise_variance_is_the_run_at_twice_the_temperature() {
    // `--noise-variance 2kt` at k_BT draws the noise of the default reading at 2k_BT:
    // the same lifetimes, bit for bit, with the temperature reported as given.
    let lifetimes = |doc: &Value| -> Vec<u64> {
        doc["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["lifetime"].as_f64().unwrap().to_bits())
            .collect()
    };
    let samples = ["--size", "12", "--samples", "6"];
    let base = [
        "lifetime",
        "--porosity",
        "0.1",
        "--force",
        "0.3",
        "--threads",
        "1",
    ];
    let twice = json(
        &[
            &base[..],
            &samples,
            &["--kt", "0.01", "--noise-variance", "2kt"],
        ]
        .concat(),
    );
    let hot = json(&[&base[..], &samples, &["--kt", "0.02"]].concat());
    let plain = json(&[&base[..], &samples, &["--kt", "0.01"]].concat());
    assert_eq!(lifetimes(&twice), lifetimes(&hot));
    assert_ne!(lifetimes(&twice), lifetimes(&plain));
    assert_eq!(twice["parameters"]["kt"], 0.01);
    assert_eq!(twice["parameters"]["noise_variance"], "2kt");
    assert_eq!(plain["parameters"]["noise_variance"], "kt");
    let out = thermofrac(
        &[
            &base[..],
            &samples,
            &["--kt", "0.01", "--noise-variance", "3kt"],
        ]
        .concat(),
    );
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("possible values: kt, 2kt"));
}
