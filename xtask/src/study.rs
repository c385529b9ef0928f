//! `study`: the fidelity study, its report and figures; with `--docs`, the committed
//! copies (`docs/fidelity.md` and its figures from the full profile,
//! `docs/fidelity-small.json` from the small one, which a test recomputes).

use std::path::{Path, PathBuf};
use thermofrac_validation::study::{self, StudyProfile};

fn write(path: &Path, text: &str) -> Result<(), String> {
    thermofrac_analysis::files::write_whole(path, text)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs the study; true when it finished and was written.
pub fn study(small: bool, out: Option<PathBuf>, threads: Option<usize>, docs: bool) -> bool {
    let profile = if small {
        StudyProfile::small()
    } else {
        StudyProfile::full()
    };
    let out = out.unwrap_or_else(|| PathBuf::from("target/study").join(profile.name));
    eprintln!(
        "study: {} profile, writing to {}",
        profile.name,
        out.display()
    );
    let result = study::run(&profile, threads, &out).map_err(|e| e.to_string());
    let written = result.and_then(|s| {
        let figures = out.join("fidelity");
        std::fs::create_dir_all(&figures).map_err(|e| format!("{}: {e}", figures.display()))?;
        for f in s.figures() {
            f.save(&figures)?;
        }
        let markdown = s.markdown(&profile);
        let json = serde_json::to_string_pretty(&s).map_err(|e| e.to_string())? + "\n";
        write(&out.join("fidelity.md"), &markdown)?;
        write(&out.join("fidelity.json"), &json)?;
        if docs {
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs");
            std::fs::create_dir_all(dir.join("fidelity")).map_err(|e| e.to_string())?;
            if small {
                write(&dir.join("fidelity-small.json"), &json)?;
            } else {
                write(&dir.join("fidelity.md"), &markdown)?;
                write(&dir.join("fidelity.json"), &json)?;
                for f in s.figures() {
                    f.save(&dir.join("fidelity"))?;
                }
            }
            eprintln!("study: docs/ updated");
        }
        print!("{markdown}");
        Ok(())
    });
    match written {
        Ok(()) => {
            println!("\nreport: {}", out.join("fidelity.md").display());
            true
        }
        Err(e) => {
            eprintln!("error: the study could not finish: {e}");
            false
        }
    }
}
