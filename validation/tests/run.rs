//! A whole validation run on a tiny profile: it finishes, writes every file, and its
//! results do not depend on the thread count.

use std::path::PathBuf;
use thermofrac_validation::checks::registry::CHECKS;
use thermofrac_validation::{Profile, Verdict, run};

fn tiny() -> Profile {
    Profile {
        name: "tiny",
        elastic_side: 10,
        elastic_runs: 6,
        lifetime_side: 10,
        plastic_runs: 4,
        lifetime_runs: 8,
        lifetime_stderr: Some(0.2),
        targets: vec![0.5, 1.0, 1.5, 2.0],
        distribution_runs: 12,
        precursor_runs: 3,
        defect_sides: vec![8, 16],
        dynamics_runs: 30,
        quenched_patterns: 3,
        quenched_runs: 6,
        bundle_runs: 200,
        daniels_fibres: vec![1_000, 10_000],
        dual_sides: vec![8, 16],
        dual_runs: 8,
        disorder_patterns: 2,
        disorder_runs: 6,
        cubic_side: 8,
        cubic_runs: 3,
        cubic_defect_sides: vec![4, 8],
        cubic_law_side: 4,
        cubic_patterns: 2,
        cubic_law_runs: 4,
        failure_side: 16,
        failure_runs: 4,
    }
}

fn out_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "thermofrac-validation-{tag}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn tiny_run_writes_report_and_figures_and_ignores_thread_count() {
    let (one, two) = (out_dir("one"), out_dir("two"));
    let a = run(&tiny(), Some(1), &one).unwrap();
    let b = run(&tiny(), Some(2), &two).unwrap();
    a.write(&one).unwrap();
    // Exact anchors hold at any size.
    for id in [
        "anchor-intact",
        "anchor-defect",
        "bundle-exact",
        "cubic-anchors",
    ] {
        let check = a.checks.iter().find(|c| c.id == id).unwrap();
        assert_eq!(check.verdict, Verdict::Pass, "{id}: {}", check.finding);
    }
    // Every check and figure is there, and the numbers agree bit for bit across threads.
    assert_eq!(a.checks.len(), 28);
    // The registry names every result, in report order.
    let ids: Vec<&str> = CHECKS
        .iter()
        .flat_map(|c| c.ids().iter().copied())
        .collect();
    let reported: Vec<&str> = a.checks.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(ids, reported);
    for (x, y) in a.checks.iter().zip(&b.checks) {
        assert_eq!(x.id, y.id);
        assert_eq!(x.verdict, y.verdict, "{}", x.id);
        for (m, n) in x.measurements.iter().zip(&y.measurements) {
            assert_eq!(
                m.value.to_bits(),
                n.value.to_bits(),
                "{}: {}",
                x.id,
                m.quantity
            );
        }
    }
    let report = std::fs::read_to_string(one.join("report.md")).unwrap();
    for check in &a.checks {
        assert!(report.contains(&format!("## {}", check.id)));
    }
    for figure in &a.figures {
        for ext in ["svg", "png"] {
            let path = one.join(format!("{}.{ext}", figure.name));
            let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
            assert!(size > 1000, "{} is missing or empty", path.display());
        }
        assert!(
            report.contains(&format!("({}.png)", figure.name)),
            "{} not embedded",
            figure.name
        );
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(one.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["checks"].as_array().unwrap().len(), 28);
    // fig3-law carries, per porosity, every pattern's g and their mean, standard error
    // and spread.
    let law = json["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == "fig3-law")
        .unwrap();
    let per_porosity = law["data"]["per_porosity"].as_array().unwrap();
    assert_eq!(per_porosity.len(), 4);
    for p in per_porosity {
        let g: Vec<f64> = p["g"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(g.len(), 3, "quenched_patterns of the tiny profile");
        let mean = g.iter().sum::<f64>() / 3.0;
        let spread = (g.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
        assert!((p["mean_g"].as_f64().unwrap() - mean).abs() < 1e-12);
        assert!((p["spread_g"].as_f64().unwrap() - spread).abs() < 1e-12);
        assert!((p["stderr_g"].as_f64().unwrap() - spread / 3f64.sqrt()).abs() < 1e-12);
    }
    let _ = std::fs::remove_dir_all(&one);
    let _ = std::fs::remove_dir_all(&two);
}
