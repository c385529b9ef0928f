//! `validate`: the physics validation, its report and figures.

use crate::machine::{Machine, copy_figures, workspace_root};
use std::path::PathBuf;
use thermofrac_analysis::files::write_whole;
use thermofrac_validation::{Profile, Report};

/// Runs the validation of one profile; true when no check fails. With `docs`, also
/// writes the guide's page `docs/src/validation.md` and its figures.
pub fn validate(quick: bool, out: Option<PathBuf>, threads: Option<usize>, docs: bool) -> bool {
    if threads == Some(0) {
        eprintln!("error: --threads must be at least 1");
        return false;
    }
    let machine = Machine::start();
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
    if docs && let Err(e) = write_docs(&report, &machine, &out) {
        eprintln!("error: writing the guide's validation page: {e}");
        return false;
    }
    print!("{}", report.table());
    println!("report: {}", out.join("report.md").display());
    !report.failed()
}

/// `docs/src/validation.md` and `docs/src/figures/validation/`.
fn write_docs(report: &Report, machine: &Machine, out: &std::path::Path) -> std::io::Result<()> {
    let src = workspace_root().join("docs/src");
    let figures = src.join("figures/validation");
    copy_figures(out, &figures, &["png", "svg"])?;
    let header = machine.header(&[
        ("profile", report.profile.name.to_string()),
        ("threads", report.threads.to_string()),
    ]);
    let page = src.join("validation.md");
    write_whole(&page, report.markdown_with(&header, "figures/validation/"))?;
    println!("guide page: {}", page.display());
    Ok(())
}
