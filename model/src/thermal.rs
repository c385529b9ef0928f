//! The vocabulary of a thermal run, shared by the network dynamics and the fibre
//! bundle's load-sharing path: which dynamics, the load, how a run ended, its cascades,
//! the caller's stop request, and the waiting-time rules both paths draw from.

use crate::geometry::SpringId;
use crate::normal::BreakingCriterion;
use rand::Rng;
use rand_distr::Exp1;
use serde::Serialize;

/// Which dynamics to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Dynamics {
    /// Exact event-driven sampling: a cost per break instead of per step (default).
    #[default]
    Event,
    /// Literal: one Gaussian per intact spring per step.
    Stepped,
}

crate::named_enum!(Dynamics {
    Event => "event",
    Stepped => "stepped",
});

/// Load, temperature and limits of one thermal run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalLoad {
    /// Per-column force `F0`.
    pub force: f64,
    /// Temperature `k_BT` (variance of the force noise).
    pub kt: f64,
    /// Censor a sample still intact after this many steps (`None`: no cap).
    pub max_steps: Option<f64>,
    /// When the noise breaks a spring.
    pub criterion: BreakingCriterion,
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

impl Fate {
    /// `(τ, ln τ, censored after)`: the lifetime and its log when the sample ruptured,
    /// else the steps it was censored after (`inf` for a stable sample).
    pub fn outcome(&self) -> (Option<f64>, Option<f64>, Option<f64>) {
        match *self {
            Fate::Ruptured {
                lifetime,
                log_lifetime,
            } => (Some(lifetime), Some(log_lifetime), None),
            Fate::Censored { after_steps } => (None, None, Some(after_steps)),
            Fate::Stable => (None, None, Some(f64::INFINITY)),
        }
    }
}

/// One cascade of a thermal run (the paper's precursors; the experiment's acoustic
/// emission): the springs broken by the noise in one step, and every spring that
/// breaks already overloaded after them until the noise breaks another.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cascade {
    /// The step at which its first springs broke.
    pub time: f64,
    /// How many springs it broke.
    pub size: u64,
}

/// Result of one thermal run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Lifetime {
    /// How it ended.
    pub fate: Fate,
    /// Breaks of springs whose static force was below threshold.
    pub thermal_breaks: u64,
    /// Breaks of springs already overloaded statically.
    pub overload_breaks: u64,
    /// Its cascades in order; after a rupture the last is the one that ruptured it.
    pub cascades: Vec<Cascade>,
}

impl Lifetime {
    /// The cascades before the one that ruptured the sample (the precursors), and
    /// that one; every cascade and `None` when it did not rupture.
    pub fn precursors(&self) -> (&[Cascade], Option<&Cascade>) {
        match self.cascades.split_last() {
            Some((last, before)) if matches!(self.fate, Fate::Ruptured { .. }) => {
                (before, Some(last))
            }
            _ => (&self.cascades, None),
        }
    }
}

/// The state of a thermal run after one of its steps, as a [`RunObserver`] sees it: at
/// the start (time 0, no breaks) and after every step in which springs broke. Forces,
/// strain and energies are at the run's load `F0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TraceEvent {
    /// The step (0 for the state at load before any break).
    pub time: f64,
    /// Springs the noise broke in the step (below their threshold statically).
    pub thermal: u64,
    /// Springs the step broke that were overloaded statically.
    pub overload: u64,
    /// The acoustic-emission proxy: the elastic energy `f²/(2k)` the step's broken
    /// springs held just before they broke, summed.
    pub energy: f64,
    /// The largest of those energies.
    pub largest_energy: f64,
    /// The strain after the step, `F0 / E` (the top bar's displacement over the bars'
    /// separation); `inf` once the sample has ruptured.
    pub strain: f64,
    /// The effective Young modulus `E` after the step (`E0 = 1` intact; 0 once ruptured).
    pub modulus: f64,
    /// The largest `|f_s| / f_c,s` of the intact springs after the step (0 once ruptured).
    pub largest_ratio: f64,
}

/// One step of a run as a film keeps it: its event and the springs it broke.
pub type TracedStep = (TraceEvent, Vec<SpringId>);

/// Watches a thermal run step by step (`lifetime --trace` and `--film`, the
/// validation's approach to failure): told each [`TraceEvent`] as the run reaches it,
/// in order, so that a long run's trace is streamed rather than kept. A run that is watched is the same run, draw for draw.
pub trait RunObserver {
    /// Whether the observer wants events (the run then measures what they hold: a
    /// pass over the springs per step with breaks). `()` does not.
    fn listening(&self) -> bool {
        true
    }
    /// The next event of the run and the springs its step broke (none at the start;
    /// none either on a bundle's load-sharing path, which breaks fibres by count).
    fn event(&mut self, event: &TraceEvent, broken: &[SpringId]);
}

impl RunObserver for () {
    fn listening(&self) -> bool {
        false
    }
    fn event(&mut self, _event: &TraceEvent, _broken: &[SpringId]) {}
}

/// Counts breaks by kind and groups them into cascades.
#[derive(Debug, Default)]
pub(crate) struct CascadeLog {
    thermal: u64,
    overload: u64,
    cascades: Vec<Cascade>,
}

impl CascadeLog {
    /// Breaks of one step at `time`: `overload` springs that were overloaded before
    /// it (they finish the current cascade, or start one when none has begun — a
    /// sample overloaded from the start) and `thermal` springs the noise broke (they
    /// start the next).
    pub(crate) fn step(&mut self, time: f64, thermal: u64, overload: u64) {
        self.thermal += thermal;
        self.overload += overload;
        if overload > 0 {
            match self.cascades.last_mut() {
                Some(current) => current.size += overload,
                None => self.cascades.push(Cascade {
                    time,
                    size: overload,
                }),
            }
        }
        if thermal > 0 {
            self.cascades.push(Cascade {
                time,
                size: thermal,
            });
        }
    }

    /// The run's result.
    pub(crate) fn finish(self, fate: Fate) -> Lifetime {
        Lifetime {
            fate,
            thermal_breaks: self.thermal,
            overload_breaks: self.overload,
            cascades: self.cascades,
        }
    }
}

/// A caller's request that a long run stop: polled once per step of the stepped
/// dynamics and once per event of the event-driven one (a call each, negligible next to
/// the step or the break it precedes).
pub type StopRequest<'a> = &'a (dyn Fn() -> bool + Sync);

/// Whether a break within the next `steps` steps is negligible, when a step breaks
/// something with probability at most `R = e^{ln_total}` (the event line's total, a
/// bound of `−ln P(no break in a step)`): the chance is at most `R · steps`, and below
/// `e^{−50}` (the event dynamics' threshold for a negligible spring) the run is
/// censored at its cap without stepping through it. A run that can break is stepped
/// as before, drawing the same numbers.
pub(crate) fn unreachable_before(ln_total: f64, steps: f64) -> bool {
    ln_total + steps.ln() < -NEGLIGIBLE_LN_RATIO
}

/// `ln` of the largest ratio `p_s / p_max` a skipped spring may have: below
/// `e^{−50} ≈ 2e-22`, so even a million skipped springs change the total hazard by less
/// than its rounding error, and a skipped spring's chance to join a broken set is
/// below the resolution of the uniform draws (2^-53).
pub(crate) const NEGLIGIBLE_LN_RATIO: f64 = 50.0;

/// Steps to the next step with a break when the steps are independent with total
/// log-survival `R = e^{ln_total}` per step: geometric with `P(K > k) = e^{−R k}`,
/// sampled as `K = ⌈X / R⌉`, `X ~ Exp(1)`. Returns `(K, ln K)`; past 2^53 steps `K` is
/// `X / R` (the rounding is below `f64` precision) and only `ln K` is exact.
pub(crate) fn steps_to_next<R: Rng + ?Sized>(rng: &mut R, ln_total: f64) -> (f64, f64) {
    let x: f64 = rng.sample(Exp1);
    let ln_wait = x.ln() - ln_total;
    if ln_wait < (2f64.powi(53)).ln() {
        let k = ln_wait.exp().ceil().max(1.0);
        (k, k.ln())
    } else {
        (ln_wait.exp(), ln_wait)
    }
}
