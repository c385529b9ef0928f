//! The fits the lifetime checks share: the law `g = a + bΦ` (`γ = a`, `χ = b/a`) fitted
//! through slopes, and the test that slopes are "the same".

use super::paper::{PAPER_CHI, PAPER_GAMMA};
use thermofrac_analysis::lsq::{LinearFit, weighted_least_squares};
use thermofrac_analysis::stats::chi_square_p_value;

/// Relative tolerance for "the same g": L = 50 networks and the finite set of targets
/// leave prefactor effects of this order in a slope (stated before measuring).
pub(crate) const SAME_G: f64 = 0.10;

/// Weighted mean of values with errors and whether each lies within 3σ or `SAME_G` of it.
pub(crate) fn consistent(values: &[(f64, f64)]) -> (f64, f64, bool) {
    let w: f64 = values.iter().map(|(_, e)| 1.0 / (e * e)).sum();
    let mean = values.iter().map(|(v, e)| v / (e * e)).sum::<f64>() / w;
    let ok = values
        .iter()
        .all(|(v, e)| (v - mean).abs() <= (3.0 * e).max(SAME_G * mean.abs()));
    (mean, w.sqrt().recip(), ok)
}

/// `γ = a` and `χ = b/a` of a fit `g = a + bΦ`, each with its standard error (χ's
/// by the delta method, with the covariance of `a` and `b`).
pub(crate) fn gamma_chi(f: &LinearFit) -> ((f64, f64), (f64, f64)) {
    let (a, b) = (f.params[0], f.params[1]);
    let (sa, sb, cab) = (f.error(0), f.error(1), f.covariance[0][1]);
    let chi = b / a;
    let chi_err = ((sb / a).powi(2) + (b * sa / (a * a)).powi(2) - 2.0 * b * cab / a.powi(3))
        .max(0.0)
        .sqrt();
    ((a, sa), (chi, chi_err))
}

/// The fitted law `g = a + bΦ` (`γ = a`, `χ = b/a`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Law {
    pub(crate) a: f64,
    pub(crate) b: f64,
}

impl Law {
    pub(crate) fn g(&self, porosity: f64) -> f64 {
        self.a + self.b * porosity
    }

    /// `(Φ, g(Φ))` at Φ = 0, 0.01, …, 0.30, to draw the law.
    pub(crate) fn grid(&self) -> Vec<(f64, f64)> {
        (0..=30)
            .map(|k| k as f64 / 100.0)
            .map(|p| (p, self.g(p)))
            .collect::<Vec<_>>()
    }
}

/// The one-pattern-per-porosity fit of `g(Φ) = a + bΦ` over every temperature (the
/// law `fig3-law` measured before its quenched average; kept beside it).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SinglePatternLaw {
    /// The fitted law.
    pub(crate) law: Law,
    /// `γ ± σ`.
    pub(crate) gamma: (f64, f64),
    /// `χ ± σ`.
    pub(crate) chi: (f64, f64),
    /// `χ²/dof`.
    pub(crate) reduced_chi2: f64,
}

/// The law `g = γ(χΦ + 1)` fitted through `(Φ, g, σ)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FittedLaw {
    /// `γ ±` its error from the stated `σ` alone.
    pub(crate) gamma: (f64, f64),
    /// `χ ±` its error from the stated `σ` alone.
    pub(crate) chi: (f64, f64),
    /// `χ²/dof` of the straight line.
    pub(crate) reduced_chi2: f64,
    /// The probability of a `χ²` at least this large were the law linear.
    pub(crate) p_linear: f64,
    pub(crate) law: Law,
}

impl FittedLaw {
    /// The criterion of both checks: the law is linear (`p ≥ 0.01`) and γ and χ are
    /// each within 3 standard errors of the paper's.
    pub(crate) fn agrees(&self) -> bool {
        self.p_linear >= 0.01
            && (self.gamma.0 - PAPER_GAMMA).abs() <= 3.0 * self.gamma.1
            && (self.chi.0 - PAPER_CHI).abs() <= 3.0 * self.chi.1
    }

    /// The verdict's reasons in words.
    pub(crate) fn verdict_text(&self) -> String {
        if self.agrees() {
            return "consistent with the paper's γ = 0.75, χ = 27.6.".into();
        }
        format!(
            "γ is {:.1} and χ {:.1} standard errors from the paper's values, and a straight \
             line {} (p = {:.2e}).",
            (self.gamma.0 - PAPER_GAMMA).abs() / self.gamma.1,
            (self.chi.0 - PAPER_CHI).abs() / self.chi.1,
            if self.p_linear >= 0.01 {
                "describes the means"
            } else {
                "does not describe the means within their errors"
            },
            self.p_linear
        )
    }
}

/// `g = a + bΦ` fitted to `(Φ, g, σ)`, with errors from the `σ` alone (not widened by
/// the fit's `χ²/dof`: curvature is tested, not absorbed); `None` with fewer than
/// three points.
pub(crate) fn law_of(points: &[(f64, f64, f64)]) -> Option<FittedLaw> {
    if points.len() < 3 {
        return None;
    }
    let design: Vec<Vec<f64>> = points.iter().map(|p| vec![1.0, p.0]).collect();
    let ys: Vec<f64> = points.iter().map(|p| p.1).collect();
    let es: Vec<f64> = points.iter().map(|p| p.2).collect();
    let mut fit = weighted_least_squares(&design, &ys, &es)?;
    let widened = fit.reduced_chi2().max(1.0);
    for row in &mut fit.covariance {
        for c in row {
            *c /= widened;
        }
    }
    let (gamma, chi) = gamma_chi(&fit);
    Some(FittedLaw {
        gamma,
        chi,
        reduced_chi2: fit.reduced_chi2(),
        p_linear: chi_square_p_value(fit.chi2, fit.dof),
        law: Law {
            a: fit.params[0],
            b: fit.params[1],
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consistency_uses_three_sigma_or_ten_percent() {
        // Weighted mean of equal-error values is their mean.
        let (mean, err, ok) = consistent(&[(1.0, 0.1), (1.2, 0.1)]);
        assert!((mean - 1.1).abs() < 1e-12 && (err - 0.1 / 2f64.sqrt()).abs() < 1e-12);
        assert!(ok);
        // 10% apart with tiny errors: within the 10% tolerance of the mean.
        assert!(consistent(&[(1.0, 1e-3), (1.09, 1e-3)]).2);
        // 30% apart with tiny errors: inconsistent.
        assert!(!consistent(&[(1.0, 1e-3), (1.3, 1e-3)]).2);
    }
}
