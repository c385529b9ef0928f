//! Log-space Gaussian tail probabilities for the thermal hazard.
//!
//! Breaking probabilities per step fall below `1e-300` at the paper's low loads and
//! temperatures, so everything here works with logarithms and never forms a
//! probability that could underflow.

use std::f64::consts::{FRAC_1_SQRT_2, PI};
use std::sync::LazyLock;

/// The tail table covers `x` in `[TABLE_FROM, TABLE_TO)`, in intervals of width 1/2.
const TABLE_FROM: f64 = 2.5;
const TABLE_TO: f64 = 30.0;
/// Polynomial degree on each interval.
const TABLE_DEGREE: usize = 12;

/// `g(x) = ln Q(x) + x²/2` (smooth and of order `−ln x`) as one polynomial per
/// interval `[k/2, (k+1)/2)`, in `t = 4x − 2k − 1 ∈ [−1, 1)`: the Chebyshev
/// interpolant of libm's `erfc` at 13 nodes, in monomial form. `ln Q(x) = g(x) − x²/2`
/// then costs a dozen multiply-adds instead of `erfc` and a logarithm (4.5× less), to
/// within 3.5 ulps of the exact value (measured against 30-digit values at 40 000
/// points of the range; the tests check 40-digit values and libm). Built on first use
/// from pure-Rust libm functions, so it is the same on every machine.
struct TailTable {
    coefficients: Vec<[f64; TABLE_DEGREE + 1]>,
}

static TAIL_TABLE: LazyLock<TailTable> = LazyLock::new(TailTable::build);

impl TailTable {
    fn build() -> Self {
        const NODES: usize = TABLE_DEGREE + 1;
        let g = |x: f64| libm::log(0.5 * libm::erfc(x * FRAC_1_SQRT_2)) + 0.5 * x * x;
        let angle = |m: usize, j: usize| m as f64 * (j as f64 + 0.5) * PI / NODES as f64;
        let first = (2.0 * TABLE_FROM) as usize;
        let last = (2.0 * TABLE_TO) as usize;
        let coefficients = (first..last)
            .map(|k| {
                let values: Vec<f64> = (0..NODES)
                    .map(|j| g(0.5 * k as f64 + 0.25 * (libm::cos(angle(1, j)) + 1.0)))
                    .collect();
                // Chebyshev coefficients of the interpolant …
                let chebyshev: Vec<f64> = (0..NODES)
                    .map(|m| {
                        let sum: f64 = (0..NODES).map(|j| values[j] * libm::cos(angle(m, j))).sum();
                        sum * if m == 0 { 1.0 } else { 2.0 } / NODES as f64
                    })
                    .collect();
                // … summed as monomials: T_{m+1} = 2t T_m − T_{m−1}.
                let mut monomial = [0.0; NODES];
                let (mut previous, mut current) = ([0.0; NODES], [0.0; NODES]);
                previous[0] = 1.0;
                current[1] = 1.0;
                for (m, &c) in chebyshev.iter().enumerate() {
                    if m >= 2 {
                        let mut next = [0.0; NODES];
                        for i in 0..NODES {
                            next[i] = if i > 0 { 2.0 * current[i - 1] } else { 0.0 } - previous[i];
                        }
                        previous = current;
                        current = next;
                    }
                    let basis = if m == 0 { &previous } else { &current };
                    for (out, &b) in monomial.iter_mut().zip(basis) {
                        *out += c * b;
                    }
                }
                monomial
            })
            .collect();
        Self { coefficients }
    }

    /// `ln Q(x)` for `x` in `[TABLE_FROM, TABLE_TO)` (Estrin's scheme: short chains).
    fn ln_upper_tail(&self, x: f64) -> f64 {
        let k = (2.0 * x) as usize;
        let c = &self.coefficients[k - (2.0 * TABLE_FROM) as usize];
        let t = 4.0 * x - (2 * k + 1) as f64;
        let (t2, t4) = (t * t, t * t * t * t);
        let low = (c[0] + c[1] * t) + (c[2] + c[3] * t) * t2;
        let mid = (c[4] + c[5] * t) + (c[6] + c[7] * t) * t2;
        let high = (c[8] + c[9] * t) + (c[10] + c[11] * t) * t2 + c[12] * t4;
        let g = (low + mid * t4) + high * (t4 * t4);
        g - 0.5 * x * x
    }
}

/// `ln Q(x)`, the log of the standard normal upper tail `Q(x) = P(Z > x)`, accurate to
/// a few ulps of relative precision for every finite `x` (no underflow: at `x = 1e3`
/// it returns about `−5e5`).
pub fn ln_upper_tail(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < -5.0 {
        // Q(x) = 1 − Q(−x) with Q(−x) < 3e-7: log1p keeps the precision.
        return (-0.5 * libm::erfc(-x * FRAC_1_SQRT_2)).ln_1p();
    }
    if x < TABLE_FROM {
        return (0.5 * libm::erfc(x * FRAC_1_SQRT_2)).ln();
    }
    if x < TABLE_TO {
        return TAIL_TABLE.ln_upper_tail(x);
    }
    if x == f64::INFINITY {
        return f64::NEG_INFINITY;
    }
    // Asymptotic series Q(x) = φ(x)/x · (1 − 1/x² + 3/x⁴ − 15/x⁶ + …); at x ≥ 30 the
    // terms fall below 1e-17 within nine terms.
    let inv_x2 = 1.0 / (x * x);
    let mut term = 1.0;
    let mut series = 1.0;
    for k in 1..=9 {
        term *= -((2 * k - 1) as f64) * inv_x2;
        series += term;
    }
    -0.5 * x * x - x.ln() - 0.5 * (2.0 * PI).ln() + series.ln()
}

/// `ln(eᵃ + eᵇ)` without overflow; `−∞` is the neutral element.
pub fn ln_add_exp(a: f64, b: f64) -> f64 {
    let (hi, lo) = if a >= b { (a, b) } else { (b, a) };
    if lo == f64::NEG_INFINITY {
        return hi;
    }
    if hi == f64::INFINITY {
        return hi;
    }
    hi + (lo - hi).exp().ln_1p()
}

/// Below this `ln p` (p < 1e-8), `ln r = ln p + p/2` to double precision.
const TINY_LN_P: f64 = -18.420_680_743_952_367;

/// Below this `ln p` (p < 1e-4), `ln r` comes from the series of `−ln(1 − p)/p`.
const SERIES_LN_P: f64 = -9.210_340_371_976_184;

/// When the noise breaks a spring — a reading of the paper, which writes
/// `f + δ > f_c` once and means the magnitude elsewhere (docs/src/model.md, "Readings of the
/// paper").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum BreakingCriterion {
    /// `|f + δ| > f_c`: the noise can break a spring in either direction,
    /// `p = Q((f_c − |f|)/σ) + Q((f_c + |f|)/σ)` (the default, docs/src/model.md).
    #[default]
    TwoSided,
    /// `|f| + δ > f_c`: the noise breaks a spring only by adding to its force,
    /// `p = Q((f_c − |f|)/σ)`.
    OneSided,
}

crate::named_enum!(BreakingCriterion {
    TwoSided => "two-sided",
    OneSided => "one-sided",
});

/// What the temperature is the variance of — a reading of the paper, which writes the
/// noise's variance as `k_BT` where some authors mean `⟨δ²⟩ = 2k_BT` (docs/src/model.md,
/// "Readings of the paper"). A factor on the variance is a factor on the temperature:
/// it rescales `g` and `γ` of the lifetime law by its inverse and leaves `χ` alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum NoiseVariance {
    /// `⟨δ²⟩ = k_BT` (the default, the paper's formula).
    #[default]
    Kt,
    /// `⟨δ²⟩ = 2k_BT`.
    TwoKt,
}

crate::named_enum!(NoiseVariance {
    Kt => "kt",
    TwoKt => "2kt",
});

impl NoiseVariance {
    /// The noise's variance at temperature `kt`.
    pub fn of(self, kt: f64) -> f64 {
        match self {
            NoiseVariance::Kt => kt,
            NoiseVariance::TwoKt => 2.0 * kt,
        }
    }
}

/// Per-step breaking statistics of one spring with static force `force`, threshold
/// `threshold` and noise standard deviation `sigma`:
/// `p = Q((f_c − |f|)/σ) + Q((f_c + |f|)/σ)`, the probability that `|f + δ| > f_c`
/// (two-sided), or `p = Q((f_c − |f|)/σ)` (one-sided).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BreakHazard {
    /// `ln p`.
    pub ln_p: f64,
    /// `ln r` with `r = −ln(1 − p)`, the spring's share of the log-survival per step.
    pub ln_r: f64,
}

impl BreakHazard {
    /// The hazard of one spring. `sigma = 0` gives the deterministic limit: `p = 1`
    /// when `|f| > f_c`, else `p = 0`.
    pub fn new(force: f64, threshold: f64, sigma: f64, criterion: BreakingCriterion) -> Self {
        let f = force.abs();
        if sigma == 0.0 {
            return if f > threshold {
                Self {
                    ln_p: 0.0,
                    ln_r: f64::INFINITY,
                }
            } else {
                Self {
                    ln_p: f64::NEG_INFINITY,
                    ln_r: f64::NEG_INFINITY,
                }
            };
        }
        let a = (threshold - f) / sigma;
        let b = (threshold + f) / sigma;
        let ln_qa = ln_upper_tail(a);
        // Q(b)/Q(a) ≤ exp(−(b² − a²)/2 + ln(1 + max(a, 0)) + ln √(π/2)) (from
        // Q(b) ≤ e^{−b²/2}/2 and Q(a) ≥ φ(a)/(1 + a)); below e^{−40} it cannot change
        // ln p, whose half-ulp exceeds 4e-18 once |ln p| ≥ 1/16. Skipping it halves the
        // cost of the hazard pass for loaded springs.
        // ln(1 + a) ≤ a settles most springs without the logarithm.
        let gap = 0.5 * (b - a) * (b + a) - 0.23 - 40.0;
        let negligible_b = criterion == BreakingCriterion::OneSided
            || ln_qa < -0.0625 && (gap > a.max(0.0) || gap > (1.0 + a.max(0.0)).ln());
        let ln_qb = if negligible_b {
            f64::NEG_INFINITY
        } else {
            ln_upper_tail(b)
        };
        let ln_p = ln_add_exp(ln_qa, ln_qb);
        let ln_r = if ln_p < -40.0 {
            // −ln(1 − p) = p (1 + p/2 + …) and p < 5e-18: equal in double precision.
            ln_p
        } else if ln_p < TINY_LN_P {
            // p < 1e-8: ln(1 + p/2 + p²/3 + …) = p/2 + O(p²) with O(p²) < 1e-17, below
            // the rounding of ln_p (|ln p| > 18 has an ulp of 3.6e-15).
            ln_p + 0.5 * ln_p.exp()
        } else if ln_p < SERIES_LN_P {
            // −ln(1 − p)/p = 1 + p/2 + p²/3 + p³/4 + p⁴/5 + …; with p < 1e-4 the
            // omitted terms are below 1e-20.
            let p = ln_p.exp();
            ln_p + (p * (0.5 + p * (1.0 / 3.0 + p * (0.25 + p * 0.2)))).ln_1p()
        } else {
            // 1 − p = Q(−a) − Q(b) (Q(b) = 0 one-sided), and Q(b) < Q(−a) because
            // b + a = 2 f_c/σ > 0.
            let ln_q_neg_a = ln_upper_tail(-a);
            if ln_q_neg_a == f64::NEG_INFINITY {
                // Q(−a) underflows (a force ~1e154 σ beyond its threshold): the spring
                // surely breaks, r = ∞.
                return Self {
                    ln_p,
                    ln_r: f64::INFINITY,
                };
            }
            let ln_survive = ln_q_neg_a + (-(ln_qb - ln_q_neg_a).exp()).ln_1p();
            (-ln_survive).ln()
        };
        Self { ln_p, ln_r }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn tail_matches_known_values() {
        assert_relative_eq!(ln_upper_tail(0.0), 0.5f64.ln(), max_relative = 1e-15);
        // Q(1) = 0.15865525393145705, Q(5) = 2.866515718791939e-7.
        assert_relative_eq!(
            ln_upper_tail(1.0).exp(),
            0.158_655_253_931_457_05,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            ln_upper_tail(5.0).exp(),
            2.866_515_718_791_939e-7,
            max_relative = 1e-13
        );
        // Q(−3) = 1 − Q(3), Q(3) = 1.3498980316300946e-3.
        assert_relative_eq!(
            ln_upper_tail(-3.0).exp(),
            1.0 - 1.349_898_031_630_094_6e-3,
            max_relative = 1e-15
        );
        assert_relative_eq!(ln_upper_tail(-40.0), 0.0, epsilon = 1e-300);
    }

    #[test]
    fn tail_table_is_exact_to_a_few_ulps() {
        // ln Q(x) = ln(erfc(x/√2)/2) from 40-digit arithmetic (mpmath), rounded to
        // double, across the table; it is within 3.5 ulps of such values (4 allowed).
        let exact = [
            (2.5, -5.081_648_277_278_69),
            (2.75, -5.815_911_432_945_222),
            (3.7, -9.135_235_371_872_875),
            (7.3, -29.569_769_922_011_265),
            (12.9, -86.687_087_388_242_9),
            (17.5, -156.909_378_484_346_4),
            (29.9, -451.322_912_458_528_66),
        ];
        for (x, value) in exact {
            assert_relative_eq!(ln_upper_tail(x), value, max_relative = 4.0 * f64::EPSILON);
        }
        // Against libm's erfc (itself within 2 ulps) on a dense grid: 6 ulps together.
        for i in 0..=200_000 {
            let x = TABLE_FROM + (TABLE_TO - TABLE_FROM) * (i as f64 + 0.5) / 200_001.0;
            let direct = (0.5 * libm::erfc(x * FRAC_1_SQRT_2)).ln();
            assert_relative_eq!(ln_upper_tail(x), direct, max_relative = 6.0 * f64::EPSILON);
        }
    }

    #[test]
    fn tail_is_continuous_across_branches() {
        for x in [-5.0f64, TABLE_FROM, 30.0] {
            let below = ln_upper_tail(x - 1e-9);
            let above = ln_upper_tail(x + 1e-9);
            assert_relative_eq!(below, above, max_relative = 1e-7);
        }
        // Far tail: ln Q(x) = −x²/2 − ln(x √(2π)) + ln(1 − 1/x² + 3/x⁴ − …).
        let x = 1000.0f64;
        let lead = -0.5 * x * x - (x * (2.0 * PI).sqrt()).ln();
        let expected = lead + (-1.0 / (x * x) + 3.0 / x.powi(4)).ln_1p();
        assert_relative_eq!(ln_upper_tail(x), expected, max_relative = 1e-15);
    }

    #[test]
    fn hazard_of_unloaded_and_overloaded_springs() {
        let sigma = 0.1;
        let idle = BreakHazard::new(0.0, 1.0, sigma, BreakingCriterion::TwoSided);
        assert_relative_eq!(
            idle.ln_p,
            (2.0f64).ln() + ln_upper_tail(10.0),
            max_relative = 1e-14
        );
        assert_eq!(idle.ln_r, idle.ln_p);
        let over = BreakHazard::new(1.2, 1.0, sigma, BreakingCriterion::TwoSided);
        // p = Q(−2) + Q(22) ≈ 0.97725; r = −ln(1 − p).
        let p = 1.0 - 0.022_750_131_948_179_195;
        assert_relative_eq!(over.ln_p.exp(), p, max_relative = 1e-12);
        assert_relative_eq!(over.ln_r.exp(), -(1.0 - p).ln(), max_relative = 1e-9);
        assert_eq!(
            BreakHazard::new(1.0, 1.0, 0.0, BreakingCriterion::TwoSided).ln_p,
            f64::NEG_INFINITY
        );
        assert_eq!(
            BreakHazard::new(1.0 + 1e-12, 1.0, 0.0, BreakingCriterion::TwoSided).ln_p,
            0.0
        );
    }

    #[test]
    fn hazard_shortcuts_match_the_full_formulas() {
        // Reference: both tails always, and r = −ln(1 − p) as −log1p(−p), accurate for
        // p well below 1 (where the series is used).
        for sigma in [0.03, 0.1, 0.2] {
            for k in 0..=120 {
                let force = 1.2 * k as f64 / 120.0;
                let (a, b) = ((1.0 - force) / sigma, (1.0 + force) / sigma);
                let (ln_qa, ln_qb) = (ln_upper_tail(a), ln_upper_tail(b));
                let ln_p = ln_add_exp(ln_qa, ln_qb);
                let ln_r = (-(-ln_p.exp()).ln_1p()).ln();
                let h = BreakHazard::new(force, 1.0, sigma, BreakingCriterion::TwoSided);
                assert_eq!(h.ln_p, ln_p, "σ = {sigma}, f = {force}");
                if (-40.0..SERIES_LN_P).contains(&ln_p) {
                    assert_relative_eq!(h.ln_r, ln_r, max_relative = 1e-15);
                }
            }
        }
    }

    #[test]
    fn log_helpers() {
        assert_relative_eq!(
            ln_add_exp(1.0, 2.0),
            (1f64.exp() + 2f64.exp()).ln(),
            max_relative = 1e-15
        );
        assert_eq!(ln_add_exp(f64::NEG_INFINITY, -3.0), -3.0);
    }
}
