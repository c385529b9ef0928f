//! `study`: the fidelity study and the 3D size study, their reports and figures; with
//! `--docs`, the committed copies (`docs/src/fidelity.md`, `docs/src/fidelity-cubic.md` and
//! their figures from the full profile; `docs/src/fidelity-small.json` and
//! `docs/src/fidelity-cubic-small.json` from the small one, which tests recompute).

use std::path::{Path, PathBuf};
use thermofrac_analysis::figure::Figure;
use thermofrac_validation::study::{self, StudyProfile, cubic};

fn write(path: &Path, text: &str) -> Result<(), String> {
    thermofrac_analysis::files::write_whole(path, text)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// One finished part: its Markdown, JSON and figures, written as `stem.md`,
/// `stem.json` and `fidelity/*` in `out` (and in `docs/src/` with `docs`).
struct Part {
    stem: &'static str,
    markdown: String,
    json: String,
    figures: Vec<Figure>,
}

impl Part {
    fn new(
        stem: &'static str,
        json: Result<String, serde_json::Error>,
        markdown: String,
        figures: Vec<Figure>,
    ) -> Result<Self, String> {
        Ok(Self {
            stem,
            markdown,
            json: json.map_err(|e| e.to_string())? + "\n",
            figures,
        })
    }

    fn write(&self, out: &Path, docs: Option<(&Path, bool)>) -> Result<(), String> {
        let figures = out.join("fidelity");
        std::fs::create_dir_all(&figures).map_err(|e| format!("{}: {e}", figures.display()))?;
        for f in &self.figures {
            f.save(&figures)?;
        }
        write(&out.join(format!("{}.md", self.stem)), &self.markdown)?;
        write(&out.join(format!("{}.json", self.stem)), &self.json)?;
        if let Some((dir, small)) = docs {
            std::fs::create_dir_all(dir.join("fidelity")).map_err(|e| e.to_string())?;
            if small {
                write(&dir.join(format!("{}-small.json", self.stem)), &self.json)?;
            } else {
                write(&dir.join(format!("{}.md", self.stem)), &self.markdown)?;
                write(&dir.join(format!("{}.json", self.stem)), &self.json)?;
                for f in &self.figures {
                    f.save(&dir.join("fidelity"))?;
                }
            }
        }
        print!("{}", self.markdown);
        println!(
            "\nreport: {}",
            out.join(format!("{}.md", self.stem)).display()
        );
        Ok(())
    }
}

/// The profile and output directory of a study run.
fn profile_and_out(small: bool, out: Option<PathBuf>) -> (StudyProfile, PathBuf) {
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
    (profile, out)
}

/// Computes the 2D stages at one side only (a job array's task); true when they are
/// kept.
pub fn study_side(small: bool, side: usize, out: Option<PathBuf>, threads: Option<usize>) -> bool {
    let (profile, out) = profile_and_out(small, out);
    match study::run_side(&profile, side, threads, &out) {
        Ok(_) => {
            eprintln!(
                "study: the stages at L = {side} are kept in {}; a run without --side \
                 collects them",
                out.join("stages").display()
            );
            true
        }
        Err(e) => {
            eprintln!("error: {e}");
            false
        }
    }
}

/// Runs the study (both parts, or `only` one); true when it finished and was written.
pub fn study(
    small: bool,
    only: Option<&str>,
    out: Option<PathBuf>,
    threads: Option<usize>,
    docs: bool,
) -> bool {
    let (profile, out) = profile_and_out(small, out);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/src");
    let docs = docs.then_some((dir.as_path(), small));
    let square = || -> Result<Part, String> {
        let s = study::run(&profile, threads, &out).map_err(|e| e.to_string())?;
        let json = serde_json::to_string_pretty(&s);
        Part::new("fidelity", json, s.markdown(&profile), s.figures())
    };
    let cubic = || -> Result<Part, String> {
        let s = cubic::run(&profile, threads, &out).map_err(|e| e.to_string())?;
        let json = serde_json::to_string_pretty(&s);
        Part::new("fidelity-cubic", json, s.markdown(&profile), s.figures())
    };
    let mut parts: Vec<&dyn Fn() -> Result<Part, String>> = Vec::new();
    if only != Some("cubic") {
        parts.push(&square);
    }
    if only != Some("square") {
        parts.push(&cubic);
    }
    for part in parts {
        if let Err(e) = part().and_then(|p| p.write(&out, docs)) {
            eprintln!("error: the study could not finish: {e}");
            return false;
        }
    }
    if docs.is_some() {
        eprintln!("study: docs/src/ updated");
    }
    true
}
