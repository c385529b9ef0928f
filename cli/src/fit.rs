//! `thermofrac fit`: eq. (3) (or eq. (1)) against Pomeau's eq. (2) on lifetimes from a
//! CSV file or a sweep database, with a table or JSON on stdout, and `fit.json` and the
//! figure written to a directory.

use crate::args::{FitArgs, FitFormat};
use crate::failure::{Failure, bad_input};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use thermofrac_analysis::creep_figure::lifetime_figure;
use thermofrac_analysis::data::{Dataset, Defaults, read_csv};
use thermofrac_analysis::lifetime::{LifetimeFits, ModelFit, Units, fit_lifetimes, porosities};
use thermofrac_analysis::numbers::NumberStyle;
use thermofrac_analysis::numbers::count;
use thermofrac_sweep::export::{LifetimeDataError, lifetime_dataset};

/// How the fit summary writes numbers.
const NUMBERS: NumberStyle = NumberStyle {
    decimals: 4,
    exponent_decimals: 4,
    low: 1e-2,
    high: 1e4,
    zero: None,
    undefined: None,
};

fn number(v: f64) -> String {
    NUMBERS.format(v)
}

fn model_lines(out: &mut String, m: &ModelFit) {
    let _ = writeln!(out, "{}  {}", m.model, m.law);
    for p in &m.parameters {
        let bound = if p.at_bound {
            "  (held at its bound)"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "  {:<8} = {:>12} ± {:<11} {}{bound}",
            p.name,
            number(p.value),
            number(p.stderr),
            p.unit
        );
    }
    let _ = writeln!(
        out,
        "  residual rms {:.3} (ln τ), n = {}, k = {}, AIC = {:.2}, BIC = {:.2}",
        (m.rss / m.n as f64).sqrt(),
        m.n,
        m.k,
        m.aic,
        m.bic
    );
}

/// The readable summary.
fn table(source: &Path, data: &Dataset, fits: &LifetimeFits) -> String {
    let mut out = String::new();
    let units = match data.units {
        Units::Si => "SI units (Pa, K, s)",
        Units::Model => "model units",
    };
    let _ = writeln!(
        out,
        "thermofrac fit — {}: {} lifetimes at {} porosities, {units}\n",
        source.display(),
        data.observations.len(),
        porosities(&data.observations).len()
    );
    model_lines(&mut out, &fits.activated);
    out.push('\n');
    model_lines(&mut out, &fits.pomeau);
    let verdict = if fits.delta_aic.abs() < 2.0 {
        "the two laws fit equally well (|ΔAIC| < 2)".to_string()
    } else if fits.delta_aic > 0.0 {
        format!("{} preferred", fits.activated.model)
    } else {
        "eq. (2) preferred".to_string()
    };
    let _ = writeln!(
        out,
        "\nAIC(eq. (2)) − AIC({}) = {:.2}, BIC difference {:.2}: {verdict}",
        fits.activated.model, fits.delta_aic, fits.delta_bic
    );
    let (v, l) = match data.units {
        Units::Si => ("m³", "m"),
        Units::Model => ("", ""),
    };
    let _ = writeln!(out, "\nactivation volume V = g(Φ) and length V^(1/3):");
    for a in &fits.activation {
        let alone = fits.slopes.iter().find(|s| s.porosity == a.porosity);
        let _ = writeln!(
            out,
            "  Φ = {:<6} g = {} ± {} {v}   V^(1/3) = {} {l}   (fitted alone: {})",
            a.porosity,
            number(a.volume),
            number(a.volume_stderr),
            number(a.length),
            alone.map_or("—".into(), |s| format!(
                "{} ± {}",
                number(s.g),
                number(s.stderr)
            ))
        );
    }
    let e = &fits.pomeau_energy;
    let _ = writeln!(
        out,
        "Pomeau's activation energy U = Γ³E²/F0⁴: {} … {}{} = {} … {} k_BT",
        number(e.min),
        number(e.max),
        if data.units == Units::Si { " J" } else { "" },
        number(e.min_over_kt),
        number(e.max_over_kt)
    );
    out
}

/// Runs `thermofrac fit`.
pub fn execute(args: FitArgs) -> Result<(), Failure> {
    let defaults = Defaults {
        solid_modulus: args.solid_modulus,
        strength_law: args.strength_law,
    };
    let (source, data) = match (&args.data, &args.db) {
        (Some(path), None) => (
            path.clone(),
            read_csv(path, defaults).map_err(|e| bad_input(e.to_string()))?,
        ),
        (None, Some(db)) => {
            let lifetimes = lifetime_dataset(db, defaults).map_err(|e| match e {
                LifetimeDataError::Store(e) => Failure::from(e),
                other => bad_input(other.to_string()),
            })?;
            let left_out = lifetimes.left_out();
            if !left_out.is_empty() {
                eprintln!(
                    "{}: fitting {}; left out: {left_out}",
                    db.display(),
                    count(
                        lifetimes.dataset.observations.len() as u64,
                        "ruptured sample"
                    )
                );
            }
            (db.clone(), lifetimes.dataset)
        }
        _ => return Err(bad_input("give a CSV file or --db, not both".into())),
    };
    let fits = fit_lifetimes(&data.observations, data.units)
        .map_err(|e| bad_input(format!("{}: {e}", source.display())))?;
    let out_dir = args.out.clone().unwrap_or_else(|| {
        let stem = source
            .file_stem()
            .map_or_else(|| "data".into(), |s| s.to_string_lossy().into_owned());
        source.with_file_name(format!("{stem}-fit"))
    });
    let fail = |e: String| Failure {
        code: 1,
        message: e,
    };
    std::fs::create_dir_all(&out_dir)
        .map_err(|e| fail(format!("cannot create {}: {e}", out_dir.display())))?;
    let document = json!({
        "source": source.display().to_string(),
        "units": data.units,
        "defaults": {
            "solid_modulus": defaults.solid_modulus,
            "strength_law": defaults.strength_law,
        },
        "observations": data.observations,
        "fits": fits,
    });
    let text = serde_json::to_string_pretty(&document).expect("json") + "\n";
    let json_path: PathBuf = out_dir.join("fit.json");
    crate::out::file(&json_path, &text, &[source.as_path()])?;
    let figure = lifetime_figure("lifetime-fit", &data.observations, &fits)
        .save(&out_dir)
        .map_err(fail)?;
    match args.format {
        FitFormat::Json => crate::out::print(&text),
        FitFormat::Table => crate::out::print(&format!(
            "{}\nwrote {} and {} (and .png)\n",
            table(&source, &data, &fits),
            json_path.display(),
            figure.display()
        )),
    }
}
