//! The figure of a lifetime fit, like the paper's Fig. 6: lifetimes against
//! `x = (F_c − F0)²/(2E k_BT)` per porosity with both fitted laws, and `g(Φ)` (the
//! paper's inset) as a second panel.

use crate::figure::{Axis, Figure, Panel, Series};
use crate::lifetime::{LifetimeFits, Observation, Units, porosities};

fn percent(phi: f64) -> String {
    format!("Φ = {}%", (1000.0 * phi).round() / 10.0)
}

/// Lifetimes, the fitted eq. (3) lines and Pomeau's curves; `g(Φ)` with eq. (3)'s line.
pub fn lifetime_figure(name: &str, obs: &[Observation], fits: &LifetimeFits) -> Figure {
    let (x_unit, tau_unit, g_unit) = match fits.units {
        Units::Si => (" (m⁻³)", "s", " (m³)"),
        Units::Model => ("", "steps", ""),
    };
    let lifetimes = lifetimes_panel(obs, fits, x_unit, tau_unit);
    let inset = inset_panel(fits, g_unit);
    Figure {
        name: name.into(),
        caption: "Lifetime against (F_c − F0)²/(2E k_BT) per porosity with the fitted eq. (3) and Pomeau's eq. (2); right: g(Φ)".into(),
        panels: vec![lifetimes, inset],
        columns: 2,
    }
}

/// Lifetimes against `x` per porosity with eq. (3)'s line and Pomeau's curve (`x_unit`,
/// `tau_unit`: the units in the axis labels).
fn lifetimes_panel(
    obs: &[Observation],
    fits: &LifetimeFits,
    x_unit: &str,
    tau_unit: &str,
) -> Panel {
    let ln_tau0 = fits.activated.parameters[0].value;
    let pomeau_ln_tau0 = fits.pomeau.parameters[0].value;
    let gamma = fits.pomeau.parameters[1].value;
    let mut series = Vec::new();
    for (i, &phi) in porosities(obs).iter().enumerate() {
        let mut at: Vec<&Observation> = obs.iter().filter(|o| o.porosity == phi).collect();
        at.sort_by(|a, b| a.x().total_cmp(&b.x()));
        series.push(Series::points(
            &percent(phi),
            at.iter().map(|o| (o.x(), o.lifetime)).collect(),
            None,
            i,
        ));
        let g = fits
            .activation
            .iter()
            .find(|a| a.porosity == phi)
            .map_or(f64::NAN, |a| a.volume);
        let (lo, hi) = (at[0].x(), at[at.len() - 1].x());
        let line: Vec<(f64, f64)> = (0..=20)
            .map(|k| {
                let x = lo + (hi - lo) * k as f64 / 20.0;
                (x, (ln_tau0 + g * x).exp())
            })
            .collect();
        series.push(Series::line("", line, i));
        let mut pomeau = Series::line(
            if i == 0 { "Pomeau eq. (2)" } else { "" },
            at.iter()
                .map(|o| (o.x(), (pomeau_ln_tau0 + gamma.powi(3) * o.z()).exp()))
                .collect(),
            0,
        );
        pomeau.colour = None;
        series.push(pomeau);
    }
    Panel {
        title: format!(
            "lifetimes and fits: {} (lines) against eq. (2) (grey), ΔAIC = {:.1}",
            fits.activated.model, fits.delta_aic
        ),
        x: Axis::linear(&format!("(F_c − F0)²/(2E k_BT){x_unit}")),
        y: Axis::log(&format!("lifetime τ ({tau_unit})")),
        series,
    }
}

/// `g` fitted per porosity with eq. (3)'s `γ(χΦ + 1)` (`g_unit`: the unit in the axis
/// label for model units; SI volumes get a power of ten of their own).
fn inset_panel(fits: &LifetimeFits, g_unit: &str) -> Panel {
    // SI volumes (~1e-23 m³) are drawn in units of a power of ten, for readable ticks.
    let largest = fits.slopes.iter().map(|s| s.g.abs()).fold(0.0, f64::max);
    let exponent = if fits.units == Units::Si && largest > 0.0 {
        largest.log10().floor() as i32
    } else {
        0
    };
    let unit = 10f64.powi(exponent);
    let g_unit = if exponent == 0 {
        g_unit.to_string()
    } else {
        format!(" (10^{exponent} m³)")
    };
    let slopes: Vec<(f64, f64)> = fits
        .slopes
        .iter()
        .map(|s| (s.porosity, s.g / unit))
        .collect();
    let errors: Vec<f64> = fits
        .slopes
        .iter()
        .map(|s| {
            if s.stderr.is_finite() {
                s.stderr / unit
            } else {
                0.0
            }
        })
        .collect();
    let law: Vec<(f64, f64)> = fits
        .activation
        .iter()
        .map(|a| (a.porosity, a.volume / unit))
        .collect();
    Panel {
        title: "activation volume g(Φ)".into(),
        x: Axis::linear("porosity Φ"),
        y: Axis::linear(&format!("g(Φ){g_unit}")),
        series: vec![
            Series::points("g fitted per porosity", slopes, Some(errors), 0),
            Series::line(&format!("{}: γ(χΦ + 1)", fits.activated.model), law, 1),
        ],
    }
}
