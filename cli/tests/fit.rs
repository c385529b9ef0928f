//! End-to-end tests of `thermofrac fit` and `thermofrac strength --plastic-bound`.

use serde_json::Value;

mod common;

use common::{refused, thermofrac, workdir};

const EXAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../examples/creep-synthetic.csv"
);
const LAW: [&str; 4] = [
    "--solid-modulus",
    "2e10",
    "--strength-law",
    "log:-5e7,-7.9e7",
];

#[test]
fn the_example_fit_recovers_its_generating_parameters() {
    let dir = workdir("fit-example");
    let mut args = vec![
        "fit",
        EXAMPLE,
        "--format",
        "json",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend(LAW);
    let out = thermofrac(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let parameters = doc["fits"]["activated"]["parameters"].as_array().unwrap();
    // The generating values (examples/creep-synthetic.csv's header): ln τ0 = 0,
    // γ_e = 1.5e-23 m³, χ_e = 3; each within 3 reported standard errors.
    for (name, truth) in [("ln_tau0", 0.0), ("gamma", 1.5e-23), ("chi", 3.0)] {
        let p = parameters.iter().find(|p| p["name"] == name).unwrap();
        let (value, err) = (p["value"].as_f64().unwrap(), p["stderr"].as_f64().unwrap());
        assert!((value - truth).abs() < 3.0 * err, "{name}: {value} ± {err}");
    }
    assert!(doc["fits"]["delta_aic"].as_f64().unwrap() > 2.0);
    for file in ["fit.json", "lifetime-fit.svg", "lifetime-fit.png"] {
        assert!(dir.join(file).is_file(), "{file}");
    }
}

#[test]
fn bad_data_is_refused_with_row_and_column() {
    let dir = workdir("fit-bad");
    let good = std::fs::read_to_string(EXAMPLE).unwrap();
    let cases = [
        (
            "missing",
            good.replace(",lifetime", ",tau"),
            "column `lifetime`: missing column",
        ),
        (
            "negative",
            good.replace(",8.079e0", ",-8.079e0"),
            "row 1 (line 9), column `lifetime`",
        ),
        (
            "cold",
            good.replacen(",298.15,", ",0,", 2),
            "row 1 (line 9), column `temperature`",
        ),
        (
            "nan",
            good.replace(",2.570e1", ",NaN"),
            "row 2 (line 10), column `lifetime`: NaN",
        ),
        (
            "porous",
            good.replacen("0.47,", "0.52,", 1),
            "row 17 (line 25), column `porosity`",
        ),
    ];
    let fit_refused = |path: &std::path::Path| {
        let mut args = vec!["fit", path.to_str().unwrap()];
        args.extend(LAW);
        refused(&args)
    };
    for (name, text, expected) in cases {
        let path = dir.join(format!("{name}.csv"));
        std::fs::write(&path, text).unwrap();
        let err = fit_refused(&path);
        assert!(
            err.contains(path.to_str().unwrap()) && err.contains(expected),
            "{name}: {err}"
        );
    }
    // Two rows (one porosity) for eq. (1)'s two parameters and the residual variance.
    let few: String = good.lines().take(10).map(|l| format!("{l}\n")).collect();
    let path = dir.join("few.csv");
    std::fs::write(&path, few).unwrap();
    let err = fit_refused(&path);
    assert!(
        err.contains("2 data rows for 2 parameters: at least 3 are needed"),
        "{err}"
    );
}

#[test]
fn a_sweep_database_is_fitted_in_model_units() {
    let dir = workdir("fit-sweep");
    let plan = dir.join("plan.toml");
    std::fs::write(
        &plan,
        r#"
observable = "lifetime"
samples = 12
seed = 9
[grid]
size = [12]
porosity = [0.05, 0.2]
kt = [0.01]
ensemble = ["fixed"]
[load]
target = [0.5, 1.0, 1.5, 2.0]
"#,
    )
    .unwrap();
    let db = dir.join("plan.sqlite");
    assert!(
        thermofrac(&["sweep", "run", plan.to_str().unwrap()])
            .status
            .success()
    );
    let out = thermofrac(&["fit", "--db", db.to_str().unwrap(), "--format", "json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["units"], "model");
    assert_eq!(doc["observations"].as_array().unwrap().len(), 96);
    // Lifetimes grow with x: γ is positive and not held at its bound.
    let gamma = &doc["fits"]["activated"]["parameters"][1];
    assert_eq!(gamma["name"], "gamma");
    assert!(gamma["value"].as_f64().unwrap() > 0.0 && gamma["at_bound"] == false);
    assert!(dir.join("plan-fit/lifetime-fit.svg").is_file());

    // A lifetime too long for an f64 is fitted on its logarithm; censored samples are
    // left out and counted; an unfit sample is named by point and replica.
    let conn = rusqlite::Connection::open(&db).unwrap();
    conn.execute_batch(
        "UPDATE samples SET lifetime = NULL, log_lifetime = 800.0 WHERE rowid = 1;
         UPDATE samples SET lifetime = NULL, log_lifetime = NULL, censored = 1,
             censored_after = 1000.0 WHERE rowid IN (2, 3);",
    )
    .unwrap();
    let out = thermofrac(&["fit", "--db", db.to_str().unwrap(), "--format", "json"]);
    assert!(out.status.success());
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let observations = doc["observations"].as_array().unwrap();
    assert_eq!(observations.len(), 94);
    assert!(observations.iter().any(|o| o["log_lifetime"] == 800.0));
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(
        said.contains("fitting 94 ruptured samples; left out: 2 samples censored"),
        "{said}"
    );
    conn.execute_batch("UPDATE samples SET force = -1.0 WHERE rowid = 4")
        .unwrap();
    let out = thermofrac(&["fit", "--db", db.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(
        said.contains("replica")
            && said.contains("of point `seed=9;")
            && said.contains(", force: -1 is not allowed"),
        "{said}"
    );
}

#[test]
fn the_plastic_bound_is_one_intact_and_above_f_c_porous() {
    let out = thermofrac(&[
        "strength",
        "--size",
        "10",
        "--plastic-bound",
        "--format",
        "json",
    ]);
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let bound = doc["samples"][0]["plastic_bound"].as_f64().unwrap();
    assert!((bound - 1.0).abs() < 1e-8, "{bound}");
    let out = thermofrac(&[
        "strength",
        "--size",
        "16",
        "--porosity",
        "0.25",
        "--samples",
        "8",
        "--plastic-bound",
        "--format",
        "json",
    ]);
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    for s in doc["samples"].as_array().unwrap() {
        let (fc, bound) = (
            s["critical_force"].as_f64().unwrap(),
            s["plastic_bound"].as_f64().unwrap(),
        );
        assert!(fc <= bound * (1.0 + 1e-9), "{fc} > {bound}");
    }
}

/// A model-units file of six lifetimes at two porosities, `kt` and `modulus` given.
const MODEL_ROWS: &str = "porosity,stress,kt,lifetime,strength,modulus\n\
0.1,0.30,0.01,120,0.60,0.80\n\
0.1,0.35,0.01,40,0.60,0.80\n\
0.1,0.40,0.01,12,0.60,0.80\n\
0.2,0.25,0.01,300,0.50,0.60\n\
0.2,0.30,0.01,60,0.50,0.60\n\
0.2,0.35,0.01,15,0.50,0.60\n";

#[test]
fn extreme_cells_are_named_before_the_fit_is_solved() {
    // Each of these used to reach the solver and come back as `clarabel:
    // NumericalError` or `regressors are collinear`, naming no row or flag.
    let dir = workdir("fit-extreme");
    let fit = |name: &str, text: &str, flags: &[&str]| {
        let path = dir.join(format!("{name}.csv"));
        std::fs::write(&path, text).unwrap();
        let mut args = vec!["fit", path.to_str().unwrap()];
        args.extend(flags);
        refused(&args)
    };
    assert!(
        thermofrac(&[
            "fit",
            &{
                let p = dir.join("good.csv");
                std::fs::write(&p, MODEL_ROWS).unwrap();
                p.to_str().unwrap().to_string()
            },
            "--out",
            dir.join("good").to_str().unwrap()
        ])
        .status
        .success(),
        "the unaltered rows fit"
    );
    for (name, text, flags, says) in [
        (
            "cold",
            MODEL_ROWS.replacen("0.35,0.01,", "0.35,1e-300,", 1),
            &[][..],
            "row 2 (line 3), column `kt`: k_BT = 1e-300",
        ),
        (
            "soft",
            MODEL_ROWS.replacen(",0.60,0.80\n0.1,0.40", ",0.60,1e-300\n0.1,0.40", 1),
            &[][..],
            "row 2 (line 3), column `modulus`: E = 1e-300",
        ),
        (
            "stiff",
            MODEL_ROWS.replacen("0.60,0.80\n", "0.60,1e300\n", 1),
            &[][..],
            "row 1 (line 2), column `modulus`",
        ),
    ] {
        let err = fit(name, &text, flags);
        assert!(err.contains(says), "{name}: {err}");
    }
    // Cells filled in by a flag name the flag.
    let without: String = MODEL_ROWS
        .lines()
        .map(|l| l.rsplitn(3, ',').nth(2).unwrap().to_string() + "\n")
        .collect();
    for (modulus, says) in [
        ("1e-320", "--solid-modulus 1e-320"),
        ("1e308", "--solid-modulus 1e308"),
    ] {
        let err = fit(
            "solid",
            &without,
            &["--solid-modulus", modulus, "--strength-law", "exp:1,1"],
        );
        assert!(
            err.contains(says) && err.contains("row 1"),
            "{modulus}: {err}"
        );
    }
    // Porosity 0 under a logarithmic strength law: F_c = ∞.
    let err = fit(
        "dense",
        &without.replacen("0.1,", "0,", 1),
        &["--strength-law", "log:0.1,-0.2"],
    );
    assert!(
        err.contains("row 1 (line 2), column `porosity`") && err.contains("--strength-law"),
        "{err}"
    );
}
