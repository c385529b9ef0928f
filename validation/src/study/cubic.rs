//! The 3D lifetime law against size (`cargo xtask study`, `docs/src/fidelity-cubic.md`):
//! at each side `L` of the cubic lattice, fixed patterns per porosity with their own
//! `F_c` and `E` (the default reading, `ln⟨τ⟩`, as the 2D size study), `⟨g₃⟩(Φ)` and
//! the law `g₃ = γ₃(χ₃Φ + 1)` fitted through it, beside the experiment's `χ_e = 3`.

use super::{
    Average, KT, LawRow, POROSITIES, READINGS, SideDesign, StudyProfile, law_row, quenched, stage,
    stages_and_runner,
};
use crate::error::ValidationError;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;
use thermofrac_analysis::figure::{Axis, Figure, Panel, Series};
use thermofrac_model::Geometry;

/// The experiment's fitted `χ_e` (the paper's Section 5).
const EXPERIMENT_CHI: f64 = 3.0;

/// The 3D law at one side.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CubicSide {
    /// Lattice side `L` (`L³` free nodes).
    pub side: usize,
    /// What was sampled at this side.
    pub design: SideDesign,
    /// The law over the fixed patterns (own `F_c`, `E`; `ln⟨τ⟩`).
    pub law: LawRow,
}

/// The 3D size study.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CubicStudy {
    /// The profile's name.
    pub profile: String,
    /// One law per side, in increasing side.
    pub sides: Vec<CubicSide>,
}

/// Runs the 3D size study, keeping each side's stage in `out/stages/` (shared with the
/// 2D study's directory; the keys differ).
pub fn run(
    profile: &StudyProfile,
    threads: Option<usize>,
    out: &Path,
) -> Result<CubicStudy, ValidationError> {
    let (stages, runner) = stages_and_runner(out, threads)?;
    let mut sides = Vec::new();
    for design in &profile.cubic {
        let side = design.side;
        let patterns = stage(
            &stages,
            &format!("{}-cubic-size-{side}", profile.name),
            || quenched(&runner, Geometry::Cubic, &READINGS[0], design),
        )?;
        let slopes: Vec<Vec<(f64, f64, f64)>> = patterns
            .iter()
            .map(|p| p.iter().filter_map(|l| l.slope(Average::MeanTau)).collect())
            .collect();
        let law = law_row(
            READINGS[0].name,
            "own F_c, E (fixed patterns)",
            Average::MeanTau,
            &slopes,
            true,
        )
        .ok_or_else(|| {
            ValidationError::Unexpected(format!(
                "cubic L = {side}: too few usable lifetimes to fit g₃(Φ)"
            ))
        })?;
        sides.push(CubicSide {
            side,
            design: design.clone(),
            law,
        });
    }
    Ok(CubicStudy {
        profile: profile.name.into(),
        sides,
    })
}

impl CubicStudy {
    /// `⟨g₃⟩` against `L` per porosity, and `χ₃`, `γ₃` against `L`.
    pub fn figures(&self) -> Vec<Figure> {
        let sides: Vec<f64> = self.sides.iter().map(|s| s.side as f64).collect();
        let by_porosity: Vec<Series> = POROSITIES
            .iter()
            .enumerate()
            .map(|(k, &phi)| {
                Series::points(
                    &format!("Φ = {:.0}%", 100.0 * phi),
                    self.sides
                        .iter()
                        .map(|s| (s.side as f64, s.law.g[k].1))
                        .collect(),
                    Some(self.sides.iter().map(|s| s.law.g[k].2).collect()),
                    k,
                )
            })
            .collect();
        let parameter = |label: &str, f: fn(&LawRow) -> (f64, f64), colour| {
            Series::points(
                label,
                self.sides
                    .iter()
                    .map(|s| (s.side as f64, f(&s.law).0))
                    .collect(),
                Some(self.sides.iter().map(|s| f(&s.law).1).collect()),
                colour,
            )
        };
        let (lo, hi) = (
            sides.first().copied().unwrap_or(1.0),
            sides.last().copied().unwrap_or(1.0),
        );
        vec![Figure {
            name: "fidelity_cubic_against_size".into(),
            caption: format!(
                "The 3D law against the side L of the cubic lattice (L³ free nodes; fixed patterns \
                 with their own F_c and E, ln⟨τ⟩, k_BT = {KT}): ⟨g₃⟩ per porosity, and γ₃ and \
                 χ₃ of g₃ = γ₃(χ₃Φ + 1), with the experiment's χ_e = 3."
            ),
            panels: vec![
                Panel {
                    title: "⟨g₃⟩ against L".into(),
                    x: Axis::linear("lattice side L"),
                    y: Axis::linear("⟨g₃⟩"),
                    series: by_porosity,
                },
                Panel {
                    title: "γ₃ and χ₃ against L".into(),
                    x: Axis::linear("lattice side L"),
                    y: Axis::linear("γ₃, χ₃"),
                    series: vec![
                        parameter("χ₃", |l| l.chi, 0),
                        parameter("γ₃", |l| l.gamma, 1),
                        Series::line(
                            "experiment χ_e = 3",
                            vec![(lo, EXPERIMENT_CHI), (hi, EXPERIMENT_CHI)],
                            6,
                        ),
                    ],
                },
            ],
            columns: 2,
        }]
    }

    /// The plain conclusion: how `χ₃` moves with `L` against `χ_e`.
    pub fn conclusion(&self) -> String {
        let (Some(first), Some(last)) = (self.sides.first(), self.sides.last()) else {
            return "No side was measured.".into();
        };
        let chi = |s: &CubicSide| s.law.chi;
        let (c0, c1) = (chi(first), chi(last));
        let change = c1.0 - c0.0;
        let sigma = (c0.1.powi(2) + c1.1.powi(2)).sqrt();
        let trend = if change.abs() <= 2.0 * sigma {
            "does not change beyond 2σ".to_string()
        } else if change > 0.0 {
            format!("rises by {change:.1} ± {sigma:.1}")
        } else {
            format!("falls by {:.1} ± {sigma:.1}", -change)
        };
        let from_experiment = (c1.0 - EXPERIMENT_CHI) / c1.1.max(1e-12);
        let rising = self.sides.iter().filter(|s| s.law.rises).count();
        format!(
            "From L = {} to L = {}, χ₃ {trend} ({:.1} ± {:.1} → {:.1} ± {:.1}); at the largest side it \
             is {:.1} standard errors from the experiment's χ_e = 3, and γ₃ = {:.2} ± {:.2}. \
             g₃ rises with Φ at {rising} of {} sides; ln τ is linear in x for {:.0}% of the \
             slopes at the largest side.",
            first.side,
            last.side,
            c0.0,
            c0.1,
            c1.0,
            c1.1,
            from_experiment,
            last.law.gamma.0,
            last.law.gamma.1,
            self.sides.len(),
            100.0 * last.law.arrhenius
        )
    }

    /// The 3D size study as Markdown, figures embedded as PNG.
    pub fn markdown(&self, profile: &StudyProfile) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# Fidelity in 3D: the cubic lattice's law against size\n"
        );
        let _ = writeln!(
            s,
            "Generated by `cargo xtask study` ({} profile: cubic sides {:?}, L³ free nodes, \
             periodic in both lateral directions; k_BT = {KT}; event-driven dynamics; the default \
             reading; at each side the fixed patterns per porosity, runs per pattern and target, \
             and targets x of the table below, up to half the x of F0 = 0 of each pattern; \
             the full profile takes about 75 minutes on two cores, 50 of them at 24³ and 32³, \
             and resumes from its stages when interrupted). Each pattern's g₃ is the \
             slope of ln⟨τ⟩ against x = (F_c − F0)²/(2E k_BT) with its own F_c and E; ⟨g₃⟩ is \
             the mean over the patterns of a porosity ± its standard error, and γ₃, χ₃ come \
             from the straight line through ⟨g₃⟩(Φ) (errors from the stated errors).\n",
            profile.name,
            profile.cubic.iter().map(|d| d.side).collect::<Vec<_>>(),
        );
        let _ = writeln!(s, "## Conclusion\n\n{}\n", self.conclusion());
        let _ = writeln!(
            s,
            "## The design\n\n| L | patterns per Φ | runs per pattern and target | targets x | lifetimes |\n|---|---|---|---|---|"
        );
        for side in &self.sides {
            let d = &side.design;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:?} | {} |",
                d.side,
                d.patterns,
                d.runs,
                d.targets,
                POROSITIES.len() * d.patterns * d.runs * d.targets.len()
            );
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "## ⟨g₃⟩ against L\n");
        let _ = write!(s, "| Φ |");
        for side in &self.sides {
            let _ = write!(s, " L = {} |", side.side);
        }
        let _ = writeln!(s, "\n|---|{}", "---|".repeat(self.sides.len()));
        for (k, &phi) in POROSITIES.iter().enumerate() {
            let _ = write!(s, "| {:.0}% |", 100.0 * phi);
            for side in &self.sides {
                let g = side.law.g[k];
                let _ = write!(s, " {:.2} ± {:.2} |", g.1, g.2);
            }
            let _ = writeln!(s);
        }
        let _ = writeln!(
            s,
            "\n## The law per side\n\n| L | γ₃ | χ₃ | χ²/dof | p (linear) | g₃ rises | Arrhenius |\n|---|---|---|---|---|---|---|"
        );
        for side in &self.sides {
            let l = &side.law;
            let _ = writeln!(
                s,
                "| {} | {:.2} ± {:.2} | {:.1} ± {:.1} | {:.2} | {:.3} | {} | {:.0}% |",
                side.side,
                l.gamma.0,
                l.gamma.1,
                l.chi.0,
                l.chi.1,
                l.reduced_chi2,
                l.p_linear,
                if l.rises { "yes" } else { "no" },
                100.0 * l.arrhenius
            );
        }
        let _ = writeln!(
            s,
            "\n![the 3D law against L](fidelity/fidelity_cubic_against_size.png)"
        );
        s
    }
}
