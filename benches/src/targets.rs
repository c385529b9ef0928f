//! The report's speed targets judged from its own measurements: `strength` under
//! threshold disorder against FuseNetwork, and the thermal break against the floor.
//! Each is met or missed, and for a miss the same measurements say what it would take.

use crate::disorder::{PeerComparison, PeerRow, ProfileRow};
use crate::report::Report;
use crate::timing::median;
use std::fmt::Write as _;

/// How much faster than FuseNetwork a `strength` run should be.
pub const PEER_TARGET: f64 = 5.0;
/// The most a thermal break (the break and the next hazard pass) should cost, in
/// floors …
pub const THERMAL_TARGET_FLOORS: f64 = 0.5;
/// … at these sides of the square lattice.
pub const THERMAL_TARGET_SIDES: [usize; 2] = [256, 512];

/// The targets section (Markdown), from whatever `report` measured.
pub fn targets_markdown(report: &Report, s: &mut String) {
    let _ = writeln!(
        s,
        "\n## Targets\n\nJudged from the measurements above (one thread, the same run):\n"
    );
    if let Some(disorder) = &report.disorder
        && let PeerComparison::Measured { rows, .. } = &disorder.peer
    {
        for row in rows {
            let _ = writeln!(s, "- {}", peer_target(row, &disorder.profile));
        }
    }
    for side in THERMAL_TARGET_SIDES {
        if let Some(line) = thermal_target(report, side) {
            let _ = writeln!(s, "- {line}");
        }
    }
}

/// One side-by-side case against [`PEER_TARGET`], with what a miss would take when
/// the case was profiled with `cholesky-nd`.
fn peer_target(row: &PeerRow, profile: &[ProfileRow]) -> String {
    let peer = median(&row.peer_seconds);
    let (backend, own) = if row.thermofrac_nd_seconds.is_empty() {
        ("cholesky", median(&row.thermofrac_seconds))
    } else {
        ("cholesky-nd", median(&row.thermofrac_nd_seconds))
    };
    let ratio = peer / own;
    let case = format!(
        "`strength` at L = {}, {} thresholds: `{backend}` {ratio:.2}× FuseNetwork's speed",
        row.side,
        row.law.label()
    );
    if ratio >= PEER_TARGET {
        return format!("{case} — **met** (≥ {PEER_TARGET}×).");
    }
    let profiled = profile
        .iter()
        .find(|p| p.backend == backend && p.side == row.side && p.law == row.law);
    let Some(p) = profiled else {
        return format!("{case} — **missed** (≥ {PEER_TARGET}×; this case is not profiled).");
    };
    // The run must take `allowed` of its time; only the search's part shrinks.
    let allowed = ratio / PEER_TARGET;
    let search = p.search_seconds / p.seconds;
    let rest = 1.0 - search;
    let needs = if allowed <= rest {
        "out of reach of the search alone: the rest of the run already exceeds it".to_string()
    } else {
        let faster = search / (allowed - rest);
        let entries = p.entries_share / faster;
        let verdict = if entries < p.least_entries_share {
            "below what an exact search must read, so only cheaper reads of the factor \
             (not a tighter bound) could reach it"
        } else {
            "which needs a tighter bound than the maximum principle's"
        };
        format!(
            "the search {faster:.1}× faster, about {} of the factor per break at today's \
             cost per entry, {verdict}",
            share(entries)
        )
    };
    format!(
        "{case} — **missed** (≥ {PEER_TARGET}×): the run would have to take {} of its \
         time; the search is {} of it and reads {} of the factor per break (the found \
         spring's path: {}), so {PEER_TARGET}× needs {needs}.",
        share(allowed),
        share(search),
        share(p.entries_share),
        share(p.least_entries_share)
    )
}

/// The thermal break at `side` against [`THERMAL_TARGET_FLOORS`], when measured.
fn thermal_target(report: &Report, side: usize) -> Option<String> {
    let row = report.at("square", "cholesky", side)?;
    let (t, floor) = (row.thermal_break?, row.floor_seconds?);
    let (brk, pass) = (t.break_seconds / floor, t.hazard_seconds / floor);
    let case = format!(
        "a thermal break at L = {side}: {:.2} floors (the break {brk:.2}, the next hazard \
         pass {pass:.2})",
        brk + pass
    );
    if brk + pass <= THERMAL_TARGET_FLOORS {
        return Some(format!("{case} — **met** (≤ {THERMAL_TARGET_FLOORS})."));
    }
    let shares = row.hazard_shares.as_deref().unwrap_or_default();
    let over = if brk > THERMAL_TARGET_FLOORS {
        "the break alone (the rank-1 update, the backward solve of its correction over \
         the whole field, the forces) exceeds it"
    } else {
        "the break and the hazard pass together exceed it"
    };
    let warm = shares
        .iter()
        .find(|h| h.kt == 0.01)
        .map_or(String::new(), |h| {
            format!(
                " At k_BT = 0.01 the hazards of {} of the intact springs can matter, so a \
             bound that may only defer work (leaving out springs whose hazard cannot \
             matter) spares at most {} of the field: going below the target there needs \
             a sampler that thins whole subtrees on the event line, exact in law but \
             drawing every thermal run differently from today's, which the bit-identical \
             outputs rule out.",
                share(h.share),
                share(1.0 - h.share)
            )
        });
    let cold = shares
        .last()
        .filter(|h| h.kt < 0.01)
        .map_or(String::new(), |h| {
            format!(
                " At k_BT = {} only {} can: there such a bound could spare most of the field, \
             if each correction a skipped subtree missed were replayed on it when it is \
             next solved, so that every digit stays as today's.",
                h.kt,
                share(h.share)
            )
        });
    Some(format!(
        "{case} — **missed** (≤ {THERMAL_TARGET_FLOORS}): {over}.{warm}{cold}"
    ))
}

/// A share as a percentage, with two decimals below 1%.
fn share(v: f64) -> String {
    if v < 0.01 {
        format!("{:.2}%", 100.0 * v)
    } else {
        format!("{:.1}%", 100.0 * v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::disorder::{Disorder, PeerLaw};
    use crate::report::{DynamicsComparison, HazardShare, Row, ThermalBreak};

    fn cholesky_row(side: usize, thermal: ThermalBreak, share: f64) -> Row {
        Row {
            backend: "cholesky".into(),
            geometry: "square".into(),
            side,
            unknowns: side * side + 1,
            breaks: 3,
            per_break_seconds: 1e-3,
            backend_per_break_seconds: 1e-3,
            floor_seconds: Some(1e-3),
            strength_seconds: None,
            full_field_strength_seconds: None,
            peak_memory_bytes: None,
            hazard_pass_seconds: Some(thermal.hazard_seconds),
            thermal_break: Some(thermal),
            hazard_shares: Some(vec![
                HazardShare { kt: 0.01, share },
                HazardShare {
                    kt: 0.001,
                    share: share / 100.0,
                },
            ]),
            lifetime_seconds: None,
            lifetime_breaks: None,
        }
    }

    fn peer_row(side: usize, peer: f64, nd: f64) -> PeerRow {
        PeerRow {
            side,
            law: PeerLaw::Uniform,
            peer_seconds: vec![peer],
            thermofrac_seconds: vec![2.0 * nd],
            thermofrac_nd_seconds: vec![nd],
            peer_breaks: 100,
            thermofrac_breaks: 100,
        }
    }

    #[test]
    fn each_target_is_met_or_missed_with_what_a_miss_would_take() {
        let rows = vec![
            cholesky_row(
                256,
                ThermalBreak {
                    break_seconds: 0.9e-3,
                    hazard_seconds: 0.4e-3,
                },
                1.0,
            ),
            cholesky_row(
                512,
                ThermalBreak {
                    break_seconds: 0.3e-3,
                    hazard_seconds: 0.1e-3,
                },
                0.5,
            ),
        ];
        let dynamics = DynamicsComparison::example();
        // 2.9× with the search 96% of the run reading 58.4%: the run must take 58% of its
        // time, so the search 0.96 / (0.58 − 0.04) = 1.78× faster, reading 32.8%.
        let profile = ProfileRow {
            backend: "cholesky-nd".into(),
            side: 256,
            law: PeerLaw::Uniform,
            unknowns: 65537,
            factor_entries: 1_000_000,
            breaks: 100,
            seconds: 1.0,
            factor_seconds: 0.01,
            update_seconds: 0.03,
            search_seconds: 0.96,
            columns_share: 0.14,
            entries_share: 0.584,
            least_entries_share: 0.098,
        };
        let report = Report::new(rows, Vec::new(), dynamics).with_disorder(Disorder {
            profile: vec![profile],
            peer: PeerComparison::Measured {
                rows: vec![
                    peer_row(512, 7.0, 1.0),
                    peer_row(256, 2.9, 1.0),
                    peer_row(128, 2.0, 1.0),
                ],
                statistics: Vec::new(),
            },
        });
        let mut md = String::new();
        targets_markdown(&report, &mut md);
        let line = |needle: &str| {
            md.lines()
                .find(|l| l.contains(needle))
                .unwrap_or_else(|| panic!("no line with {needle:?} in {md}"))
                .to_string()
        };
        assert!(line("L = 512, uniform").contains("7.00× FuseNetwork's speed — **met**"));
        let missed = line("L = 256, uniform");
        assert!(
            missed.contains("2.90×") && missed.contains("**missed**"),
            "{missed}"
        );
        assert!(missed.contains("take 58.0% of its time"), "{missed}");
        assert!(
            missed.contains("1.8× faster, about 32.8% of the factor"),
            "{missed}"
        );
        assert!(missed.contains("needs a tighter bound"), "{missed}");
        assert!(line("L = 128, uniform").contains("not profiled"));
        let thermal = line("thermal break at L = 256");
        assert!(
            thermal.contains("1.30 floors") && thermal.contains("**missed**"),
            "{thermal}"
        );
        assert!(
            thermal.contains("100.0% of the intact springs"),
            "{thermal}"
        );
        assert!(
            line("thermal break at L = 512")
                .contains("0.40 floors (the break 0.30, the next hazard pass 0.10) — **met**")
        );
    }
}
