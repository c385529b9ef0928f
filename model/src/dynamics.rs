//! Thermal dynamics at constant load on a spring network: the paper's time-stepped
//! definition and its exact event-driven form.

use crate::equilibrium::Equilibrium;
use crate::geometry::SpringId;
use crate::normal::{BreakHazard, BreakingCriterion, ln_add_exp};
use crate::observables::young_modulus;
use crate::solver::SolverError;
use crate::thermal::{
    CascadeLog, Dynamics, Fate, Lifetime, NEGLIGIBLE_LN_RATIO, RunObserver, StopRequest,
    ThermalLoad, TraceEvent, steps_to_next, unreachable_before,
};
use rand::Rng;
use rand_distr::{Exp1, StandardNormal};

/// The springs one step breaks, by kind and with their energies, before they are
/// applied; the run's observer, told each step's event.
struct BreakLog<'o> {
    thermal: u64,
    overload: u64,
    energy: f64,
    largest_energy: f64,
    batch: Vec<SpringId>,
    cascades: CascadeLog,
    observer: &'o mut dyn RunObserver,
}

impl<'o> BreakLog<'o> {
    /// An empty log; a listening `observer` is told the state at load first.
    fn new(eq: &Equilibrium, force: f64, observer: &'o mut dyn RunObserver) -> Self {
        let log = Self {
            thermal: 0,
            overload: 0,
            energy: 0.0,
            largest_energy: 0.0,
            batch: Vec::new(),
            cascades: CascadeLog::default(),
            observer,
        };
        if log.observer.listening() {
            log.observer.event(&log.event(eq, force, 0.0), &[]);
        }
        log
    }

    /// A spring of stiffness `stiffness` the step breaks, at static force `static_force`.
    fn record(&mut self, spring: SpringId, static_force: f64, threshold: f64, stiffness: f64) {
        if static_force.abs() < threshold {
            self.thermal += 1;
        } else {
            self.overload += 1;
        }
        let energy = static_force * static_force / (2.0 * stiffness);
        self.energy += energy;
        self.largest_energy = self.largest_energy.max(energy);
        self.batch.push(spring);
    }

    /// The step's event after its breaks at load `force`.
    fn event(&self, eq: &Equilibrium, force: f64, time: f64) -> TraceEvent {
        let modulus = young_modulus(eq);
        let largest_ratio = if modulus > 0.0 {
            crate::largest_ratio(eq.unit_forces(), eq.network().thresholds().values())
                .map_or(0.0, |(_, r)| r * force)
        } else {
            0.0
        };
        TraceEvent {
            time,
            thermal: self.thermal,
            overload: self.overload,
            energy: self.energy,
            largest_energy: self.largest_energy,
            strain: if modulus > 0.0 {
                force / modulus
            } else {
                f64::INFINITY
            },
            modulus,
            largest_ratio,
        }
    }

    /// Breaks the step's springs, at step `time` and load `force`.
    fn apply(&mut self, eq: &mut Equilibrium, time: f64, force: f64) -> Result<(), SolverError> {
        eq.break_springs(&self.batch)?;
        self.cascades.step(time, self.thermal, self.overload);
        if self.observer.listening() {
            let event = self.event(eq, force, time);
            self.observer.event(&event, &self.batch);
        }
        (self.thermal, self.overload) = (0, 0);
        (self.energy, self.largest_energy) = (0.0, 0.0);
        self.batch.clear();
        Ok(())
    }

    fn finish(self, fate: Fate) -> Lifetime {
        self.cascades.finish(fate)
    }
}

/// The thermal run of a network that is not a load-sharing bundle (or one the bundle's
/// path does not take), with the chosen dynamics; the caller has checked that it spans.
pub(crate) fn run_on_network<R: Rng + ?Sized>(
    eq: &mut Equilibrium,
    load: ThermalLoad,
    dynamics: Dynamics,
    rng: &mut R,
    stop: StopRequest<'_>,
    observer: &mut dyn RunObserver,
) -> Result<Lifetime, SolverError> {
    let log = BreakLog::new(eq, load.force, observer);
    match dynamics {
        Dynamics::Stepped => run_stepped(eq, load, rng, stop, log),
        Dynamics::Event => run_event(eq, load, rng, stop, log),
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
    stop: StopRequest<'_>,
    mut log: BreakLog<'_>,
) -> Result<Lifetime, SolverError> {
    let sigma = load.kt.sqrt();
    let mut step: f64 = 0.0;
    let mut events = EventCandidates::new();
    // The forces change only when springs break: whether anything can break before
    // the cap is asked again after each break.
    let mut changed = true;
    loop {
        if sigma == 0.0 && nothing_overloaded(eq, load.force) {
            return Ok(log.finish(Fate::Stable));
        }
        if load.max_steps.is_some_and(|cap| step >= cap) {
            return Ok(log.finish(Fate::Censored { after_steps: step }));
        }
        if sigma > 0.0 && changed {
            changed = false;
            // The event dynamics' test: every breaking probability underflows.
            if !events.lay_out(eq, &load) {
                return Ok(log.finish(Fate::Stable));
            }
            if let Some(cap) = load.max_steps
                && unreachable_before(events.line.ln_total(), cap - step)
            {
                return Ok(log.finish(Fate::Censored { after_steps: cap }));
            }
        }
        if stop() {
            return Err(SolverError::Interrupted);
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
            let strained = match load.criterion {
                BreakingCriterion::TwoSided => (static_force + noise).abs(),
                BreakingCriterion::OneSided => static_force.abs() + noise,
            };
            if strained > thresholds.get(s) {
                log.record(s, static_force, thresholds.get(s), net.stiffness(s));
            }
        }
        step += 1.0;
        if !log.batch.is_empty() {
            log.apply(eq, step, load.force)?;
            changed = true;
            if !eq.network().is_spanning() {
                return Ok(log.finish(Fate::Ruptured {
                    lifetime: step,
                    log_lifetime: step.ln(),
                }));
            }
        }
    }
}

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

/// The candidates of one event on a line: candidate `i` owns an interval of length
/// `r_i = −ln(1 − p_i)` (or a bound of it), scaled by `e^{−M}` with `M` the largest
/// finite `ln r` (so the lengths neither overflow nor underflow); an infinite `r_i` (a
/// spring that breaks surely) has length 0 here and is kept apart.
#[derive(Default)]
struct EventLine {
    /// `M`.
    ln_scale: f64,
    /// `prefix[i]` = scaled length before candidate `i`; `prefix[n]` the total.
    prefix: Vec<f64>,
    /// Candidates that break surely (`p = 1`).
    sure: Vec<usize>,
}

impl EventLine {
    /// Lays out the candidates by their lengths `r_i e^{−ln_scale}` (`+∞`: a sure
    /// break).
    fn lay_out(&mut self, ln_scale: f64, scaled: impl Iterator<Item = f64>) {
        self.sure.clear();
        self.ln_scale = ln_scale;
        self.prefix.clear();
        self.prefix.push(0.0);
        let mut total = 0.0;
        for (i, v) in scaled.enumerate() {
            if v == f64::INFINITY {
                self.sure.push(i);
            } else {
                total += v;
            }
            self.prefix.push(total);
        }
    }

    /// `ln R`, the log of the total hazard per step (`+∞` with a sure break).
    fn ln_total(&self) -> f64 {
        if !self.sure.is_empty() {
            return f64::INFINITY;
        }
        self.ln_scale + self.prefix[self.prefix.len() - 1].ln()
    }

    /// The candidate whose interval holds the scaled position `t` (`t < total`).
    fn holder(&self, t: f64) -> usize {
        let n = self.prefix.len() - 1;
        // The first prefix above t closes the interval holding t (never an empty one).
        let k = self.prefix.partition_point(|&p| p <= t);
        if k == 0 || k > n {
            // Rounding put t at the very end: the last candidate of positive length.
            return (0..n)
                .rev()
                .find(|&i| self.prefix[i + 1] > self.prefix[i])
                .unwrap_or(n - 1);
        }
        k - 1
    }

    /// The candidates that break in a step with an event, ascending. Candidate `i`
    /// breaks, independently, with `p_i = 1 − e^{−r_i}`: exactly when a unit-rate
    /// Poisson process along the line has a point in its interval. Conditioned on at
    /// least one break, the first point falls at `T = −ln(1 − v(1 − e^{−R}))`, `v`
    /// uniform (a truncated exponential); after a point in interval `i` the next one
    /// is sought from the interval's end, `Exp(1)` further (memorylessness). Cost: one
    /// binary search and two draws per break.
    fn draw<R: Rng + ?Sized>(&self, rng: &mut R, broken: &mut Vec<usize>) {
        broken.clear();
        broken.extend_from_slice(&self.sure);
        let total = self.prefix[self.prefix.len() - 1];
        if total == 0.0 {
            return;
        }
        // Unit rate on the unscaled line is rate e^{M} on the scaled one.
        let unscale = (-self.ln_scale).exp();
        let mut t = if self.sure.is_empty() {
            let v: f64 = rng.random();
            let ln_total = self.ln_total();
            if ln_total < -30.0 {
                // R < 1e-13: T = vR (1 + (v − 1) R/2 + O(R²)), exact in double.
                v * total * (1.0 + 0.5 * (v - 1.0) * ln_total.exp())
            } else {
                -(v * (-ln_total.exp()).exp_m1()).ln_1p() * unscale
            }
        } else {
            rng.sample::<f64, _>(Exp1) * unscale
        };
        while t < total {
            let i = self.holder(t);
            broken.push(i);
            t = self.prefix[i + 1] + rng.sample::<f64, _>(Exp1) * unscale;
        }
        // Sure breaks (length 0 on the line) are never found again, only out of order.
        broken.sort_unstable();
    }
}

/// From this margin `a = (f_c − |f|)/σ` on, a candidate enters the event line with an
/// upper bound of its hazard instead of the hazard itself (see [`bound_ln_r`]).
const BOUND_FROM: f64 = 3.0;

/// `ln r̄ ≥ ln r` for a spring with margin `a ≥ BOUND_FROM`, where `r = −ln(1 − p)`:
/// `p = Q(a) + Q(b) ≤ 2Q(a) ≤ 2φ(a)/a =: p̂` (`b ≥ a`, Mills' ratio), `p̂ ≤ 0.003` at
/// `a ≥ 3`, and `−ln(1 − p̂) ≤ p̂/(1 − p̂) ≤ 1.003 p̂`. So `r̄ = 1.003 √(2/π) e^{−a²/2}/a`:
/// no normal tail, and within a factor 2.2 of `r` (one tail: `Q(a) ≈ φ(a)/a`; about
/// half that with two equal tails).
fn bound_ln_r(a: f64) -> f64 {
    BOUND_LN_SCALE - 0.5 * a * a - a.ln()
}

/// `ln(1.003 √(2/π))`, the constant of [`bound_ln_r`].
const BOUND_LN_SCALE: f64 = -0.222_795_843_664_929;

/// One candidate of the event line: a spring and how its length is known.
#[derive(Clone, Copy)]
struct Candidate {
    spring: SpringId,
    length: Length,
}

/// A candidate's length on the event line.
#[derive(Clone, Copy)]
enum Length {
    /// Its exact `ln r`.
    Exact(f64),
    /// The bound [`bound_ln_r`] of its margin `a`: a point in its interval breaks it
    /// only with probability `p / p̄`.
    Bounded(f64),
}

/// The per-break hazard pass of the event-driven dynamics: every intact spring that
/// can break (none negligible next to the most loaded, see `negligible_margin`) on
/// an event line, with its exact hazard when it is within `BOUND_FROM` σ of its
/// threshold and the bound `bound_ln_r` otherwise (an exponential and a division:
/// the bounds' lengths `e^{ln r̄ − M}` are formed without their logarithms).
#[derive(Default)]
pub struct EventCandidates {
    candidates: Vec<Candidate>,
    margins: Vec<f64>,
    line: EventLine,
}

impl EventCandidates {
    /// An empty pass (buffers reused across breaks).
    pub fn new() -> Self {
        Self::default()
    }

    /// The springs on the event line after the last [`Self::lay_out`]: every intact
    /// spring whose hazard is not negligible next to the largest (or, with none finite,
    /// the sure breaks).
    pub fn candidate_count(&self) -> usize {
        self.candidates.len()
    }

    /// Lays out the candidates of `eq` under `load`; false when no spring can break.
    pub fn lay_out(&mut self, eq: &Equilibrium, load: &ThermalLoad) -> bool {
        let sigma = load.kt.sqrt();
        let net = eq.network();
        let thresholds = net.thresholds();
        self.margins.clear();
        self.margins.extend(
            eq.unit_forces()
                .iter()
                .zip(thresholds.values())
                .map(|(&f, &t)| (t - (f * load.force).abs()) / sigma),
        );
        let cutoff = if sigma > 0.0 {
            let least = self
                .margins
                .iter()
                .zip(net.intact_mask())
                .filter(|&(_, &intact)| intact)
                .map(|(&a, _)| a)
                .fold(f64::INFINITY, f64::min);
            negligible_margin(least)
        } else {
            f64::INFINITY
        };
        self.candidates.clear();
        // M: the largest finite ln r, or bound (the bound falls with the margin).
        let mut ln_scale = f64::NEG_INFINITY;
        let mut least_bounded = f64::INFINITY;
        for (s, (&a, &f)) in self.margins.iter().zip(eq.unit_forces()).enumerate() {
            if !net.is_intact(s) || a > cutoff {
                continue;
            }
            let length = if sigma > 0.0 && a >= BOUND_FROM {
                least_bounded = least_bounded.min(a);
                Length::Bounded(a)
            } else {
                let hazard =
                    BreakHazard::new(f * load.force, thresholds.get(s), sigma, load.criterion);
                if hazard.ln_p == f64::NEG_INFINITY {
                    continue;
                }
                if hazard.ln_r.is_finite() {
                    ln_scale = ln_scale.max(hazard.ln_r);
                }
                Length::Exact(hazard.ln_r)
            };
            self.candidates.push(Candidate { spring: s, length });
        }
        if least_bounded.is_finite() {
            ln_scale = ln_scale.max(bound_ln_r(least_bounded));
        }
        if ln_scale == f64::NEG_INFINITY {
            // No finite hazard: every margin's tail underflows (k_BT down to 5e-324), so
            // only sure breaks remain; with none, nothing can ever break.
            self.candidates
                .retain(|c| matches!(c.length, Length::Exact(r) if r == f64::INFINITY));
            ln_scale = 0.0;
        }
        let scaled = self.candidates.iter().map(|c| match c.length {
            Length::Exact(ln_r) if ln_r == f64::INFINITY => f64::INFINITY,
            Length::Exact(ln_r) => (ln_r - ln_scale).exp(),
            Length::Bounded(a) => (BOUND_LN_SCALE - 0.5 * a * a - ln_scale).exp() / a,
        });
        self.line.lay_out(ln_scale, scaled);
        !self.candidates.is_empty()
    }
}

/// The event-driven dynamics, with the candidates far from breaking thinned: the line
/// gives spring `s` the length `r̄_s ≥ r_s` (a cheap bound), so a step holds a point in
/// its interval with probability `p̄_s = 1 − e^{−r̄_s} ≥ p_s`, and such a point breaks it
/// with probability `p_s / p̄_s` (its exact hazard, evaluated for it alone): per step,
/// spring `s` still breaks independently with probability `p_s` — the same process.
/// Steps whose points all fail to break anything pass (their waits add up); the next
/// such step is again geometric. Each break costs one bound per spring (an exponential
/// and a division, [`EventCandidates`]) and exact hazards only for the few springs
/// drawn.
fn run_event<R: Rng + ?Sized>(
    eq: &mut Equilibrium,
    load: ThermalLoad,
    rng: &mut R,
    stop: StopRequest<'_>,
    mut log: BreakLog<'_>,
) -> Result<Lifetime, SolverError> {
    let sigma = load.kt.sqrt();
    // Elapsed steps, both as a number and as its logarithm (which never overflows).
    let mut time = 0.0f64;
    let mut log_time = f64::NEG_INFINITY;
    let mut events = EventCandidates::new();
    let mut drawn = Vec::new();
    loop {
        if !events.lay_out(eq, &load) {
            return Ok(log.finish(Fate::Stable));
        }
        let thresholds = eq.network().thresholds();
        // Steps to the next step with a point on the line: geometric with
        // P(K > k) = e^{−R̄ k}, sampled as K = ceil(X / R̄) with X ~ Exp(1).
        let ln_total = events.line.ln_total();
        while log.batch.is_empty() {
            if stop() {
                return Err(SolverError::Interrupted);
            }
            let (wait, ln_wait) = steps_to_next(rng, ln_total);
            if load.max_steps.is_some_and(|cap| time + wait > cap) {
                let cap = load.max_steps.unwrap_or(f64::INFINITY);
                return Ok(log.finish(Fate::Censored { after_steps: cap }));
            }
            time += wait;
            log_time = ln_add_exp(log_time, ln_wait);
            events.line.draw(rng, &mut drawn);
            for &i in &drawn {
                let Candidate { spring, length } = events.candidates[i];
                let static_force = eq.unit_forces()[spring] * load.force;
                if let Length::Bounded(a) = length {
                    let ln_r_bound = bound_ln_r(a);
                    let ln_p = BreakHazard::new(
                        static_force,
                        thresholds.get(spring),
                        sigma,
                        load.criterion,
                    )
                    .ln_p;
                    // p̄ = 1 − e^{−r̄}: ln p̄ = ln r̄ + ln((1 − e^{−r̄})/r̄), r̄ < 0.003.
                    let r_bound = ln_r_bound.exp();
                    let ln_p_bound = if r_bound > 0.0 {
                        ln_r_bound + (-(-r_bound).exp_m1() / r_bound).ln()
                    } else {
                        ln_r_bound
                    };
                    if rng.random::<f64>() >= (ln_p - ln_p_bound).exp() {
                        continue;
                    }
                }
                let stiffness = eq.network().stiffness(spring);
                log.record(spring, static_force, thresholds.get(spring), stiffness);
            }
        }
        log.apply(eq, time, load.force)?;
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
    use rand::SeedableRng;

    /// Subsets drawn for three candidates match independent Bernoulli(p_i) conditioned
    /// on a non-empty set. 200 000 draws: each subset's frequency has a standard error
    /// below 0.0012, so 5 standard errors (0.006) is a bound a correct sampler passes
    /// with probability 1 − 4e-6 per subset.
    #[test]
    fn event_sets_are_conditioned_bernoulli() {
        for p in [
            [0.3, 0.05, 0.6],
            [1e-9, 2e-9, 5e-10],
            [1e-20, 3e-20, 1e-20],
            [1.0, 0.2, 0.5],
        ] {
            let r = p.map(|p: f64| -(-p).ln_1p());
            let mut line = EventLine::default();
            line.lay_out(0.0, r.into_iter());
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
            let mut counts = [0usize; 8];
            let mut broken = Vec::new();
            let draws = 200_000;
            for _ in 0..draws {
                line.draw(&mut rng, &mut broken);
                assert!(!broken.is_empty());
                counts[broken.iter().map(|&i| 1 << i).sum::<usize>()] += 1;
            }
            // P(at least one) = 1 − Π(1 − p_i), without cancellation for tiny p.
            let some = -p.iter().map(|&q: &f64| (-q).ln_1p()).sum::<f64>().exp_m1();
            for (mask, &count) in counts.iter().enumerate().skip(1) {
                let exact: f64 = (0..3)
                    .map(|i| {
                        if mask & (1 << i) != 0 {
                            p[i]
                        } else {
                            1.0 - p[i]
                        }
                    })
                    .product::<f64>()
                    / some;
                let seen = count as f64 / draws as f64;
                assert!(
                    (seen - exact).abs() < 0.006,
                    "{p:?} subset {mask}: {seen} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn hazard_bound_is_above_the_hazard_and_within_a_factor_of_two() {
        // Margins from BOUND_FROM to 35 σ, forces from 0 (two equal tails) to large
        // (one tail), three temperatures: r ≤ r̄ always, and r̄ < 2.2 r (one tail:
        // r̄/r = 2.006 φ(a)/(a Q(a)), 2.195 at a = 3, falling to 2.006; two equal
        // tails: half of that).
        for sigma in [0.03, 0.1, 0.3] {
            for i in 0..=320 {
                let a = BOUND_FROM + 32.0 * i as f64 / 320.0;
                for force_share in [0.0f64, 0.01, 0.1, 0.5, 1.0] {
                    // threshold − |f| = aσ with |f| = share · threshold.
                    let threshold = a * sigma / (1.0 - force_share).max(1e-3);
                    let force = threshold - a * sigma;
                    let exact =
                        BreakHazard::new(force, threshold, sigma, BreakingCriterion::TwoSided).ln_r;
                    let bound = bound_ln_r(a);
                    assert!(bound >= exact, "σ = {sigma}, a = {a}, f = {force}");
                    assert!(
                        bound - exact < 2.2f64.ln(),
                        "σ = {sigma}, a = {a}, f = {force}: ratio {}",
                        (bound - exact).exp()
                    );
                }
            }
        }
    }

    #[test]
    fn skipped_springs_are_negligible_next_to_the_weakest() {
        // σ = 0.01, threshold 1: a spring with margin z carries f = 1 − 0.01 z > 0.
        let sigma = 0.01;
        let hazard = |z: f64| {
            BreakHazard::new(1.0 - sigma * z, 1.0, sigma, BreakingCriterion::TwoSided).ln_p
        };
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
