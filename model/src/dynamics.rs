//! Thermal dynamics at constant load: the paper's time-stepped definition and its
//! exact event-driven form.

use crate::equilibrium::Equilibrium;
use crate::geometry::SpringId;
use crate::normal::{BreakHazard, ln_add_exp, ln_one_minus_exp_neg};
use crate::solver::SolverError;
use rand::Rng;
use rand_distr::{Exp1, StandardNormal};
use serde::Serialize;

/// Which dynamics to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Dynamics {
    /// Exact event-driven sampling: a cost per break instead of per step (default).
    #[default]
    Event,
    /// Literal: one Gaussian per intact spring per step.
    Stepped,
}

/// Load, temperature and limits of one thermal run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThermalLoad {
    /// Per-column force `F0`.
    pub force: f64,
    /// Temperature `k_BT` (variance of the force noise).
    pub kt: f64,
    /// Censor a sample still intact after this many steps (`None`: no cap).
    pub max_steps: Option<f64>,
}

/// How a thermal run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Fate {
    /// Ruptured at step `lifetime` (0 for a sample broken from the start).
    Ruptured {
        /// `τ`, exact below 2^53, relative precision 1e-16 above; may be `inf` past
        /// 1.8e308, when only `log_lifetime` is meaningful.
        lifetime: f64,
        /// `ln τ` (`-inf` for τ = 0).
        log_lifetime: f64,
    },
    /// Still intact after the step cap.
    Censored {
        /// The cap that was reached.
        after_steps: f64,
    },
    /// No spring can ever break (`k_BT = 0` below every threshold, or every breaking
    /// probability is exactly 0): the lifetime is infinite.
    Stable,
}

/// Result of one thermal run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Lifetime {
    /// How it ended.
    pub fate: Fate,
    /// Breaks of springs whose static force was below threshold.
    pub thermal_breaks: u64,
    /// Breaks of springs already overloaded statically.
    pub overload_breaks: u64,
}

/// Counts breaks by kind and applies them.
struct BreakLog {
    thermal: u64,
    overload: u64,
    batch: Vec<SpringId>,
}

impl BreakLog {
    fn new() -> Self {
        Self {
            thermal: 0,
            overload: 0,
            batch: Vec::new(),
        }
    }

    fn record(&mut self, spring: SpringId, static_force: f64, threshold: f64) {
        if static_force.abs() < threshold {
            self.thermal += 1;
        } else {
            self.overload += 1;
        }
        self.batch.push(spring);
    }

    fn apply(&mut self, eq: &mut Equilibrium) -> Result<(), SolverError> {
        eq.break_springs(&self.batch)?;
        self.batch.clear();
        Ok(())
    }

    fn finish(self, fate: Fate) -> Lifetime {
        Lifetime {
            fate,
            thermal_breaks: self.thermal,
            overload_breaks: self.overload,
        }
    }
}

/// Runs one sample to rupture (or the cap) with the chosen dynamics, drawing noise
/// from `rng`. Both dynamics give the same lifetime distribution.
pub fn run_lifetime<R: Rng + ?Sized>(
    eq: &mut Equilibrium,
    load: ThermalLoad,
    dynamics: Dynamics,
    rng: &mut R,
) -> Result<Lifetime, SolverError> {
    if !eq.network().is_spanning() {
        return Ok(BreakLog::new().finish(Fate::Ruptured {
            lifetime: 0.0,
            log_lifetime: f64::NEG_INFINITY,
        }));
    }
    match dynamics {
        Dynamics::Stepped => run_stepped(eq, load, rng),
        Dynamics::Event => run_event(eq, load, rng),
    }
}

/// True when no intact spring can break at `k_BT = 0`.
fn nothing_overloaded(eq: &Equilibrium, force: f64) -> bool {
    let net = eq.network();
    eq.unit_forces()
        .iter()
        .enumerate()
        .all(|(s, f)| !net.is_intact(s) || (f * force).abs() <= net.thresholds().get(s))
}

fn run_stepped<R: Rng + ?Sized>(
    eq: &mut Equilibrium,
    load: ThermalLoad,
    rng: &mut R,
) -> Result<Lifetime, SolverError> {
    let sigma = load.kt.sqrt();
    let mut log = BreakLog::new();
    let mut step: f64 = 0.0;
    loop {
        if sigma == 0.0 && nothing_overloaded(eq, load.force) {
            return Ok(log.finish(Fate::Stable));
        }
        if load.max_steps.is_some_and(|cap| step >= cap) {
            return Ok(log.finish(Fate::Censored { after_steps: step }));
        }
        let net = eq.network();
        let thresholds = net.thresholds();
        for (s, &f) in eq.unit_forces().iter().enumerate() {
            if !net.is_intact(s) {
                continue;
            }
            let static_force = f * load.force;
            let noise: f64 = if sigma > 0.0 {
                sigma * rng.sample::<f64, _>(StandardNormal)
            } else {
                0.0
            };
            if (static_force + noise).abs() > thresholds.get(s) {
                log.record(s, static_force, thresholds.get(s));
            }
        }
        step += 1.0;
        if !log.batch.is_empty() {
            log.apply(eq)?;
            if !eq.network().is_spanning() {
                return Ok(log.finish(Fate::Ruptured {
                    lifetime: step,
                    log_lifetime: step.ln(),
                }));
            }
        }
    }
}

/// `ln` of the largest ratio `p_s / p_max` a skipped spring may have: below
/// `e^{−50} ≈ 2e-22`, so even a million skipped springs change the total hazard by less
/// than its rounding error, and a skipped spring's chance to join a broken set is
/// below the resolution of the uniform draws (2^-53).
const NEGLIGIBLE_LN_RATIO: f64 = 50.0;

/// The margin `z = (f_c − |f|)/σ` beyond which a spring's breaking probability is
/// negligible next to that of the spring with the least margin `least`. For `z ≥ 0`,
/// `p_s ≤ 2Q(z) ≤ e^{−z²/2}`, and `p_max ≥ Q(z_min) ≥ φ(z_min)/(1 + z_min)` (with
/// `z_min` clamped at 0, where `Q = 1/2`), so a margin with
/// `z² ≥ z_min² + 2(50 + ln √(2π) + ln(1 + z_min))` has `p_s/p_max ≤ e^{−50}`. The hazard
/// pass then evaluates only the springs that matter.
fn negligible_margin(least: f64) -> f64 {
    let z = least.max(0.0);
    let ln_sqrt_2pi = 0.5 * (2.0 * std::f64::consts::PI).ln();
    (z * z + 2.0 * (NEGLIGIBLE_LN_RATIO + ln_sqrt_2pi + (1.0 + z).ln())).sqrt()
}

/// Per-candidate data of one event.
struct Candidate {
    spring: SpringId,
    ln_p: f64,
    ln_r: f64,
}

fn run_event<R: Rng + ?Sized>(
    eq: &mut Equilibrium,
    load: ThermalLoad,
    rng: &mut R,
) -> Result<Lifetime, SolverError> {
    let sigma = load.kt.sqrt();
    let mut log = BreakLog::new();
    // Elapsed steps, both as a number and as its logarithm (which never overflows).
    let mut time = 0.0f64;
    let mut log_time = f64::NEG_INFINITY;
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut suffix_ln_r: Vec<f64> = Vec::new();
    loop {
        let net = eq.network();
        let thresholds = net.thresholds();
        let margin = |s: SpringId, f: f64| (thresholds.get(s) - (f * load.force).abs()) / sigma;
        let cutoff = if sigma > 0.0 {
            let least = eq
                .unit_forces()
                .iter()
                .enumerate()
                .filter(|&(s, _)| net.is_intact(s))
                .map(|(s, &f)| margin(s, f))
                .fold(f64::INFINITY, f64::min);
            negligible_margin(least)
        } else {
            f64::INFINITY
        };
        candidates.clear();
        for (s, &f) in eq.unit_forces().iter().enumerate() {
            if !net.is_intact(s) || margin(s, f) > cutoff {
                continue;
            }
            let hazard = BreakHazard::new(f * load.force, thresholds.get(s), sigma);
            if hazard.ln_p > f64::NEG_INFINITY {
                candidates.push(Candidate {
                    spring: s,
                    ln_p: hazard.ln_p,
                    ln_r: hazard.ln_r,
                });
            }
        }
        if candidates.is_empty() {
            return Ok(log.finish(Fate::Stable));
        }
        // ln R_i = ln Σ_{j ≥ i} r_j: the log-survival of candidates i.. per step.
        suffix_ln_r.clear();
        suffix_ln_r.resize(candidates.len(), f64::NEG_INFINITY);
        let mut acc = f64::NEG_INFINITY;
        for (i, c) in candidates.iter().enumerate().rev() {
            acc = ln_add_exp(acc, c.ln_r);
            suffix_ln_r[i] = acc;
        }
        // Steps to the next step with a break: geometric with P(K > k) = e^{−R k},
        // sampled as K = ceil(X / R) with X ~ Exp(1).
        let ln_total = suffix_ln_r[0];
        let x: f64 = rng.sample(Exp1);
        let ln_wait = x.ln() - ln_total;
        let (wait, ln_wait) = if ln_wait < (2f64.powi(53)).ln() {
            let k = ln_wait.exp().ceil().max(1.0);
            (k, k.ln())
        } else {
            (ln_wait.exp(), ln_wait)
        };
        if load.max_steps.is_some_and(|cap| time + wait > cap) {
            let cap = load.max_steps.unwrap_or(f64::INFINITY);
            return Ok(log.finish(Fate::Censored { after_steps: cap }));
        }
        time += wait;
        log_time = ln_add_exp(log_time, ln_wait);
        // The broken set: independent Bernoulli(p_s) conditioned on being non-empty,
        // drawn in order: until the first break, candidate i breaks with probability
        // p_i / P(at least one of i.. breaks); after it, with p_i.
        let mut first_found = false;
        let last = candidates.len() - 1;
        for (i, c) in candidates.iter().enumerate() {
            let ln_prob = if first_found {
                c.ln_p
            } else if i == last {
                0.0
            } else {
                (c.ln_p - ln_one_minus_exp_neg(suffix_ln_r[i])).min(0.0)
            };
            let u: f64 = rng.random();
            if u < ln_prob.exp() {
                first_found = true;
                let f = eq.unit_forces()[c.spring] * load.force;
                log.record(c.spring, f, thresholds.get(c.spring));
            }
        }
        log.apply(eq)?;
        if !eq.network().is_spanning() {
            return Ok(log.finish(Fate::Ruptured {
                lifetime: time,
                log_lifetime: log_time,
            }));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skipped_springs_are_negligible_next_to_the_weakest() {
        // σ = 0.01, threshold 1: a spring with margin z carries f = 1 − 0.01 z > 0.
        let sigma = 0.01;
        let hazard = |z: f64| BreakHazard::new(1.0 - sigma * z, 1.0, sigma).ln_p;
        for least in [-3.0, 0.0, 0.5, 2.0, 5.0, 10.0, 30.0] {
            let cut = negligible_margin(least);
            assert!(cut > least.max(0.0));
            let ratio = hazard(cut) - hazard(least);
            assert!(
                ratio <= -NEGLIGIBLE_LN_RATIO,
                "z_min = {least}: ln ratio {ratio}"
            );
            // …and the cut is not wasteful: within a few units of the bound.
            assert!(
                ratio > -NEGLIGIBLE_LN_RATIO - 8.0,
                "z_min = {least}: ln ratio {ratio}"
            );
        }
    }
}
