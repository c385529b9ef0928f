//! `validate`: the physics validation, its report and figures.

use std::path::PathBuf;
use thermofrac_validation::Profile;

/// Runs the validation of one profile; true when no check fails.
pub fn validate(quick: bool, out: Option<PathBuf>, threads: Option<usize>) -> bool {
    if threads == Some(0) {
        eprintln!("error: --threads must be at least 1");
        return false;
    }
    let profile = if quick {
        Profile::quick()
    } else {
        Profile::full()
    };
    let out = out.unwrap_or_else(|| PathBuf::from("target/validation").join(profile.name));
    eprintln!(
        "validation: {} profile, writing to {}",
        profile.name,
        out.display()
    );
    let report = match thermofrac_validation::run(&profile, threads, &out) {
        Ok(report) => report,
        Err(e) => {
            eprintln!("error: validation could not finish: {e}");
            return false;
        }
    };
    if let Err(e) = report.write(&out) {
        eprintln!("error: {e}");
        return false;
    }
    print!("{}", report.table());
    println!("report: {}", out.join("report.md").display());
    !report.failed()
}
