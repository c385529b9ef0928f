//! The report as a page: the Markdown of every table in order, the disorder sections
//! and the targets (the measurements are [`crate::report`]'s).

use crate::report::{
    HAZARD_TEMPERATURES, HazardShare, MAX_BREAKS, Report, Row, SCIPY_REFERENCE, STRENGTH_REPEATS,
    THERMAL_BREAKS,
};
use crate::timing::seconds;
use std::fmt::Write as _;

impl Report {
    /// The Markdown report.
    pub fn markdown(&self) -> String {
        self.markdown_with("")
    }

    /// The Markdown report with `preamble` after the title (the guide's page).
    pub fn markdown_with(&self, preamble: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# thermofrac backend report\n");
        if !preamble.is_empty() {
            let _ = writeln!(s, "{preamble}");
        }
        let _ = writeln!(
            s,
            "Periodic L × L networks at Φ = 0.1 (master seed 2026, first spanning sample), one \
             thread, each (backend, L) in its own process. Per break: wall time of one \
             quasi-static break (choose the spring, update connectivity and the backend, \
             re-solve), mean over up to {MAX_BREAKS} breaks from the start of the sequence. \
             Floor: one forward + backward triangular solve with the Cholesky factor of the \
             same network. All ratios come from this run.\n"
        );
        self.square_markdown(&mut s);
        self.floor_markdown(&mut s);
        let _ = writeln!(
            s,
            "\nRecommended backend (fastest F_c run, else cheapest break):\n"
        );
        for (side, backend) in &self.recommended {
            let _ = writeln!(s, "- L = {side}: `{backend}`");
        }
        self.cubic_markdown(&mut s);
        self.dynamics_markdown(&mut s);
        self.bundle_markdown(&mut s);
        self.scipy_markdown(&mut s);
        if let Some(disorder) = &self.disorder {
            crate::disorder::profile_markdown(&disorder.profile, &mut s);
            crate::disorder::peer_markdown(&disorder.peer, &mut s);
        }
        crate::targets::targets_markdown(self, &mut s);
        s
    }

    /// The square rows: every backend per side, with its ratios to the floor and to
    /// refactoring.
    fn square_markdown(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "| backend | L | unknowns | per break | backend share | ÷ floor | refactor ÷ this | F_c run | peak memory |\n|---|---|---|---|---|---|---|---|---|"
        );
        for r in self.rows.iter().filter(|r| r.geometry == "square") {
            let floor = self
                .at("square", "cholesky", r.side)
                .and_then(|c| c.floor_seconds);
            let refactor = self
                .at("square", "cholesky-refactor", r.side)
                .map(|c| c.per_break_seconds);
            let ratio = |x: Option<f64>| x.map_or("—".into(), |v| format!("{v:.2}"));
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.backend,
                r.side,
                r.unknowns,
                seconds(r.per_break_seconds),
                seconds(r.backend_per_break_seconds),
                ratio(floor.map(|f| r.per_break_seconds / f)),
                ratio(refactor.map(|f| f / r.per_break_seconds)),
                r.strength_seconds.map_or("—".into(), seconds),
                r.peak_memory_bytes
                    .map_or("—".into(), |b| format!("{:.0} MB", b as f64 / 1e6)),
            );
        }
    }

    /// The floor, the hazard pass and cholesky's `F_c` run against a full solve per
    /// break, per side.
    fn floor_markdown(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "\nFloor (one triangular solve pair, cholesky factor) and one hazard pass of the \
             event-driven dynamics over every intact spring (F0 = 0.3, k_BT = 0.01, where \
             no spring is negligible); one thermal break as the event-driven dynamics makes \
             it (breaking the most loaded spring and re-solving, then the next event's \
             hazard pass; medians of {THERMAL_BREAKS} breaks) and its ratio to the floor; \
             the cholesky per-break cost; cholesky's F_c run (its own search for each next \
             break) against the same run with a full solve and a scan after each break:\n"
        );
        let _ = writeln!(
            s,
            "| L | floor | hazard pass | thermal break (break + pass) | ÷ floor | cholesky per break | cholesky F_c run | with a full solve per break | ratio |\n|---|---|---|---|---|---|---|---|---|"
        );
        for r in self
            .rows
            .iter()
            .filter(|r| r.geometry == "square" && r.floor_seconds.is_some())
        {
            let full = r.full_field_strength_seconds;
            let floor = r.floor_seconds.unwrap_or(0.0);
            let thermal = r.thermal_break.map_or("—".into(), |t| {
                format!(
                    "{} ({} + {})",
                    seconds(t.break_seconds + t.hazard_seconds),
                    seconds(t.break_seconds),
                    seconds(t.hazard_seconds)
                )
            });
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.side,
                seconds(floor),
                r.hazard_pass_seconds.map_or("—".into(), seconds),
                thermal,
                r.thermal_break.map_or("—".into(), |t| format!(
                    "{:.2}",
                    (t.break_seconds + t.hazard_seconds) / floor
                )),
                seconds(r.per_break_seconds),
                r.strength_seconds.map_or("—".into(), seconds),
                full.map_or("—".into(), seconds),
                full.zip(r.strength_seconds)
                    .map_or("—".into(), |(f, t)| format!("{:.2}", f / t)),
            );
        }
        self.hazard_share_markdown(s);
    }

    /// The share of springs whose hazard can matter, per side and temperature.
    fn hazard_share_markdown(&self, s: &mut String) {
        let rows: Vec<(usize, &[HazardShare])> = self
            .rows
            .iter()
            .filter(|r| r.geometry == "square")
            .filter_map(|r| Some((r.side, r.hazard_shares.as_deref()?)))
            .collect();
        if rows.is_empty() {
            return;
        }
        let _ = writeln!(
            s,
            "\nThe share of intact springs whose hazard can matter — those on the event line, \
             none below e^−50 of the largest — on the unbroken sample at F0 = 0.3: an exact \
             bound that leaves out only springs whose hazard cannot matter can spare no more \
             than the rest of the field.\n"
        );
        let header: Vec<String> = HAZARD_TEMPERATURES
            .iter()
            .map(|kt| format!("k_BT = {kt}"))
            .collect();
        let _ = writeln!(
            s,
            "| L | {} |\n|---|{}",
            header.join(" | "),
            "---|".repeat(header.len())
        );
        for (side, shares) in rows {
            let cells: Vec<String> = shares
                .iter()
                .map(|h| format!("{:.1}%", 100.0 * h.share))
                .collect();
            let _ = writeln!(s, "| {side} | {} |", cells.join(" | "));
        }
    }

    /// Event-driven against stepped dynamics.
    fn dynamics_markdown(&self, s: &mut String) {
        let d = &self.dynamics;
        let _ = writeln!(
            s,
            "\nEvent-driven vs stepped dynamics, L = 50, k_BT = 0.005, F0 = {:.4} (⟨τ⟩ ≈ 10⁵ \
             steps; timed samples' mean τ = {:.3e}): {} per sample event-driven, {} stepped — \
             {:.0}× faster.",
            d.force,
            d.mean_lifetime,
            seconds(d.event_seconds),
            seconds(d.stepped_seconds),
            d.stepped_seconds / d.event_seconds
        );
    }

    /// The fibre bundle's own path by `N`.
    fn bundle_markdown(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "\nThe fibre bundle's own path (no linear system; one thread; the median of up to \
             {STRENGTH_REPEATS} runs, network set-up included): a thermal lifetime of homogeneous \
             fibres at F0 = 0.3, k_BT = 0.01 (event-driven, the Markov chain of the intact \
             count), and F_c with uniform:0.5 thresholds (sorted; Daniels' limit 0.5625):\n"
        );
        let _ = writeln!(s, "| N | lifetime | F_c run | F_c |\n|---|---|---|---|");
        for b in &self.bundle {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.4} |",
                b.fibres,
                seconds(b.lifetime_seconds),
                seconds(b.strength_seconds),
                b.critical_force
            );
        }
    }

    /// cholesky's `F_c` runs against the SciPy + CHOLMOD reference times.
    fn scipy_markdown(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "\nAgainst SciPy + CHOLMOD refactoring per break (reference times given for this machine, not measured here):\n"
        );
        for (side, reference) in SCIPY_REFERENCE {
            if let Some(t) = self
                .at("square", "cholesky", side)
                .and_then(|r| r.strength_seconds)
            {
                let _ = writeln!(
                    s,
                    "- L = {side}: cholesky F_c run {} vs {reference} s — {:.1}× faster",
                    seconds(t),
                    reference / t
                );
            }
        }
    }

    /// The 3D rows: every backend per side, with the floor of the same network and the
    /// recommendation.
    fn cubic_markdown(&self, s: &mut String) {
        let rows: Vec<&Row> = self.rows.iter().filter(|r| r.geometry == "cubic").collect();
        if rows.is_empty() {
            return;
        }
        let _ = writeln!(
            s,
            "\n## The 3D cubic lattice\n\nPeriodic L³ networks at Φ = 0.1, measured as above \
             (F_c runs timed where the backend takes at most a few minutes; the thermal \
             sample: a whole event-driven lifetime of the same network at F0 = 0.3, \
             k_BT = 0.01, with its breaks):\n"
        );
        let _ = writeln!(
            s,
            "| backend | L | unknowns | per break | ÷ floor | F_c run | thermal sample | peak memory |\n|---|---|---|---|---|---|---|---|"
        );
        for r in rows {
            let floor = self
                .at("cubic", "cholesky", r.side)
                .and_then(|c| c.floor_seconds);
            let thermal = match (r.lifetime_seconds, r.lifetime_breaks) {
                (Some(t), Some(b)) => format!("{} ({b} breaks)", seconds(t)),
                _ => "—".into(),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                r.backend,
                r.side,
                r.unknowns,
                seconds(r.per_break_seconds),
                floor.map_or("—".into(), |f| format!("{:.2}", r.per_break_seconds / f)),
                r.strength_seconds.map_or("—".into(), seconds),
                thermal,
                r.peak_memory_bytes
                    .map_or("—".into(), |b| format!("{:.0} MB", b as f64 / 1e6)),
            );
        }
        let _ = writeln!(s, "\nRecommended backend in 3D:\n");
        for (side, backend) in &self.recommended_cubic {
            let _ = writeln!(s, "- L = {side}: `{backend}`");
        }
    }
}
