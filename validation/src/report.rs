//! The validation report: a table on the terminal, `report.md` (paper and measurement
//! side by side, figures embedded) and `report.json`.

use crate::check::{CheckResult, Verdict};
use crate::error::ValidationError;
use crate::profile::Profile;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Duration;
use thermofrac_analysis::figure::Figure;
use thermofrac_analysis::files::write_whole;
use thermofrac_analysis::numbers::NumberStyle;

/// A figure's file stem and caption.
#[derive(Debug, Clone, Serialize)]
pub struct FigureEntry {
    /// File stem (`.svg` and `.png` beside the report).
    pub name: String,
    /// Caption.
    pub caption: String,
}

/// Everything one validation run found.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The profile run.
    pub profile: Profile,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of the whole run.
    pub elapsed_seconds: f64,
    /// Every check, in order.
    pub checks: Vec<CheckResult>,
    /// Every figure.
    pub figures: Vec<FigureEntry>,
}

/// How the report writes numbers.
const NUMBERS: NumberStyle = NumberStyle {
    decimals: 4,
    exponent_decimals: 3,
    low: 1e-3,
    high: 1e5,
    zero: Some("0"),
    undefined: Some("undefined"),
};

fn number(v: f64) -> String {
    NUMBERS.format(v)
}

/// One Markdown table row, each cell's `|` escaped so that it stays one cell.
fn row(cells: &[&str]) -> String {
    let cells: Vec<String> = cells.iter().map(|c| c.replace('|', "\\|")).collect();
    format!("| {} |", cells.join(" | "))
}

fn value(v: f64, err: Option<f64>) -> String {
    match err {
        Some(e) if e.is_finite() => format!("{} ± {}", number(v), number(e)),
        _ => number(v),
    }
}

impl Report {
    /// Assembles the report.
    pub fn new(
        profile: &Profile,
        threads: usize,
        elapsed: Duration,
        checks: Vec<CheckResult>,
        figures: &[Figure],
    ) -> Self {
        Self {
            profile: profile.clone(),
            threads,
            elapsed_seconds: elapsed.as_secs_f64(),
            checks,
            figures: figures
                .iter()
                .map(|f| FigureEntry {
                    name: f.name.clone(),
                    caption: f.caption.clone(),
                })
                .collect(),
        }
    }

    /// True when any check failed (the run's exit status).
    pub fn failed(&self) -> bool {
        self.checks.iter().any(|c| c.verdict == Verdict::Fail)
    }

    /// The verdict table printed on the terminal.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{:<16} {:<20} claim", "check", "verdict");
        for c in &self.checks {
            let claim: String = c.claim.chars().take(80).collect();
            let _ = writeln!(s, "{:<16} {:<20} {claim}", c.id, c.verdict.word());
        }
        let count = |v: Verdict| self.checks.iter().filter(|c| c.verdict == v).count();
        let _ = writeln!(
            s,
            "{} pass, {} differ from the paper, {} not shown, {} fail — {} profile, {} threads, \
             {:.0} s",
            count(Verdict::Pass),
            count(Verdict::DiffersFromPaper),
            count(Verdict::NotShown),
            count(Verdict::Fail),
            self.profile.name,
            self.threads,
            self.elapsed_seconds
        );
        s
    }

    /// The Markdown report (`report.md`, the figures beside it).
    pub fn markdown(&self) -> String {
        self.markdown_with("", "")
    }

    /// The Markdown report with `preamble` after the title and every figure linked as
    /// `{figures}{name}.png` (`figures` empty, or a relative folder ending in `/`): the
    /// one writer of the verdict table, for `report.md` and the guide's page alike.
    pub fn markdown_with(&self, preamble: &str, figures: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# thermofrac validation report ({} profile)\n",
            self.profile.name
        );
        if !preamble.is_empty() {
            let _ = writeln!(s, "{preamble}");
        }
        let _ = writeln!(
            s,
            "Reproduction of Guarino & Ciliberto, \"Thermally Activated Fracture of Porous \
             Media\". {} checks in {:.0} s on {} threads. Lattices: {}×{} for Fig. 1 ({} runs \
             per porosity), {}×{} for the lifetime figures ({} runs per point). Verdicts: \
             `pass`; `FAIL` — a regression of something the model must satisfy (the run exits \
             non-zero); `differs from paper` — the model as specified does not give the \
             paper's number or claim, and the finding says how; `not shown` — a question the \
             field asks of experiments that the criterion does not answer yes (the finding \
             says whether the data say no or cannot tell).\n",
            self.checks.len(),
            self.elapsed_seconds,
            self.threads,
            self.profile.elastic_side,
            self.profile.elastic_side,
            self.profile.elastic_runs,
            self.profile.lifetime_side,
            self.profile.lifetime_side,
            self.profile.lifetime_runs
        );
        let _ = writeln!(s, "| check | verdict | claim |\n|---|---|---|");
        for c in &self.checks {
            let link = format!("[{}](#{})", c.id, c.id);
            let _ = writeln!(s, "{}", row(&[&link, c.verdict.word(), &c.claim]));
        }
        for c in &self.checks {
            let _ = writeln!(s, "\n## {}\n", c.id);
            let _ = writeln!(s, "**Claim.** {}\n", c.claim);
            let _ = writeln!(s, "**Ensemble.** {}\n", c.ensemble);
            let _ = writeln!(s, "**Criterion.** {}\n", c.criterion);
            let _ = writeln!(s, "**Verdict: {}.** {}\n", c.verdict.word(), c.finding);
            if !c.measurements.is_empty() {
                let _ = writeln!(s, "| quantity | paper | measured |\n|---|---|---|");
                for m in &c.measurements {
                    let measured = value(m.value, m.uncertainty);
                    let paper = m.paper.as_deref().unwrap_or("—");
                    let _ = writeln!(s, "{}", row(&[&m.quantity, paper, &measured]));
                }
            }
            for name in &c.figures {
                self.embed(&mut s, name, figures);
            }
        }
        let cracks: Vec<&FigureEntry> = self
            .figures
            .iter()
            .filter(|f| f.name.starts_with("crack_"))
            .collect();
        if !cracks.is_empty() {
            let _ = writeln!(s, "\n## Broken networks\n");
            for f in cracks {
                self.embed(&mut s, &f.name, figures);
            }
        }
        s
    }

    fn embed(&self, s: &mut String, name: &str, dir: &str) {
        if let Some(f) = self.figures.iter().find(|f| f.name == name) {
            let _ = writeln!(
                s,
                "\n![{name}]({dir}{name}.png)\n\n*{}* ([SVG]({dir}{name}.svg))\n",
                f.caption
            );
        }
    }

    /// Writes `report.md` and `report.json` into `dir` (the figures are already there).
    pub fn write(&self, dir: &Path) -> Result<(), ValidationError> {
        let io = |path: &Path, e: std::io::Error| {
            ValidationError::Output(format!("{}: {e}", path.display()))
        };
        let md = dir.join("report.md");
        write_whole(&md, self.markdown()).map_err(|e| io(&md, e))?;
        let json = dir.join("report.json");
        let text = serde_json::to_string_pretty(self)
            .map_err(|e| ValidationError::Output(e.to_string()))?;
        write_whole(&json, text).map_err(|e| io(&json, e))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::Measurement;

    /// How many cells a Markdown table row has: its `|`s not escaped, less one.
    fn cells(line: &str) -> usize {
        let mut bars = 0;
        let mut chars = line.trim().chars();
        while let Some(c) = chars.next() {
            match c {
                '\\' => drop(chars.next()),
                '|' => bars += 1,
                _ => {}
            }
        }
        bars - 1
    }

    #[test]
    fn every_table_row_has_as_many_cells_as_its_header() {
        let check = CheckResult {
            id: "fig2a".into(),
            claim: "E | stays | near 1".into(),
            ensemble: "tiny".into(),
            criterion: "max |E − 1| < 0.1".into(),
            measurements: vec![
                Measurement::new("max |E − 1|", Some("|x| < 1"), 0.05, 0.01),
                Measurement::exact("count", None, 3.0),
            ],
            verdict: Verdict::Pass,
            finding: "fine".into(),
            figures: vec![],
            data: None,
        };
        let report = Report::new(&Profile::quick(), 1, Duration::ZERO, vec![check], &[]);
        let markdown = report.markdown();
        let mut header = None;
        let mut rows = 0;
        for line in markdown.lines() {
            if !line.starts_with('|') {
                header = None;
                continue;
            }
            match header {
                None => header = Some(cells(line)),
                Some(n) => {
                    assert_eq!(cells(line), n, "{line}");
                    rows += 1;
                }
            }
        }
        assert_eq!(rows, 2 + 1 + 2, "separators and rows of both tables");
        assert!(markdown.contains("max \\|E − 1\\|"));
    }
}
