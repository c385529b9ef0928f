//! The equal-load-sharing fibre bundle's own load-sharing path (docs/src/model.md, "Equal-load-
//! sharing fibre bundle"). Every intact fibre of a bundle carries the same force
//! `N F0 / n` (`n` intact of `N`), so no linear system is needed:
//!
//! - `F_c` sorts the intact fibres by threshold: the `k`-th weakest breaks at
//!   `F0 = f_(k) (n − k) / N`, and `F_c` is the largest of these (any thresholds);
//! - a thermal lifetime of fibres sharing one threshold is a Markov chain on `n`: each
//!   step every intact fibre breaks independently with the same `p(N F0 / n)`, so the
//!   broken count is binomial. The stepped dynamics draws it step by step; the
//!   event-driven one draws the steps to the next break step (geometric) and the
//!   count given at least one (the first broken fibre's index is a truncated geometric,
//!   the rest binomial). Both are the dynamics of docs/src/model.md, exactly, at a cost per step
//!   (stepped) or per break step (event), not per fibre.
//!
//! Bundles with disordered thresholds run their thermal dynamics on the general path
//! (each fibre its own hazard), which handles any network.

use crate::network::Network;
use crate::normal::{BreakHazard, ln_add_exp};
use crate::observables::{Burst, Strength};
use crate::solver::SolverError;
use crate::thermal::{
    CascadeLog, Dynamics, Fate, Lifetime, RunObserver, StopRequest, ThermalLoad, TraceEvent,
    steps_to_next, unreachable_before,
};
use rand::Rng;
use rand_distr::{Binomial, Distribution};

/// `F_c`, `E`, the breaks to rupture and the bursts of a bundle, by sorting its
/// intact fibres' thresholds (ties broken by the lower id, as the general quasi-static
/// search does). `None` for a network that is not a bundle.
pub fn strength(net: &Network) -> Option<(Strength, Vec<Burst>)> {
    let lattice = net.lattice();
    if !lattice.is_bundle() {
        return None;
    }
    let fibres = lattice.load_columns() as f64;
    let thresholds = net.thresholds();
    let mut intact: Vec<(f64, usize)> = (0..lattice.spring_count())
        .filter(|&s| net.is_intact(s))
        .map(|s| (thresholds.get(s), s))
        .collect();
    intact.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let n = intact.len();
    // The k-th weakest breaks when the share N F0 / (n − k) reaches its threshold.
    let loads: Vec<f64> = intact
        .iter()
        .enumerate()
        .map(|(k, &(f, _))| f * (n - k) as f64 / fibres)
        .collect();
    Some(Strength::from_loads(n as f64 / fibres, &loads))
}

/// The one threshold of a bundle's intact fibres, if they share one.
fn shared_threshold(net: &Network) -> Option<(f64, u64)> {
    let thresholds = net.thresholds();
    let mut intact = (0..net.lattice().spring_count()).filter(|&s| net.is_intact(s));
    let first = thresholds.get(intact.next()?);
    let mut n = 1u64;
    for s in intact {
        if thresholds.get(s) != first {
            return None;
        }
        n += 1;
    }
    Some((first, n))
}

/// The thermal lifetime of a bundle whose intact fibres share one threshold, on the
/// Markov chain of the intact count; `None` for any other network (the general
/// dynamics then runs it). The caller has checked the bundle is not broken at start.
pub fn lifetime<R: Rng + ?Sized>(
    net: &Network,
    load: ThermalLoad,
    dynamics: Dynamics,
    rng: &mut R,
    stop: StopRequest<'_>,
    observer: &mut dyn RunObserver,
) -> Option<Result<Lifetime, SolverError>> {
    if !net.lattice().is_bundle() {
        return None;
    }
    let (threshold, mut n) = shared_threshold(net)?;
    let fibres = net.lattice().load_columns() as f64;
    let sigma = load.kt.sqrt();
    let mut log = CascadeLog::default();
    let mut time = 0.0f64;
    let mut log_time = f64::NEG_INFINITY;
    // The bundle's state with `n` intact fibres of unit stiffness sharing the load.
    let separation = net.lattice().bar_separation() as f64;
    let state = |n: u64, time: f64, thermal: u64, overload: u64| {
        let force = fibres * load.force / n as f64;
        let broken = (thermal + overload) as f64;
        let after = n - thermal - overload;
        let modulus = separation * after as f64 / fibres;
        TraceEvent {
            time,
            thermal,
            overload,
            energy: broken * force * force / 2.0,
            largest_energy: if broken > 0.0 {
                force * force / 2.0
            } else {
                0.0
            },
            strain: if after > 0 {
                load.force / modulus
            } else {
                f64::INFINITY
            },
            modulus,
            largest_ratio: if after > 0 {
                fibres * load.force / after as f64 / threshold
            } else {
                0.0
            },
        }
    };
    if observer.listening() {
        observer.event(&state(n, 0.0, 0, 0), &[]);
    }
    loop {
        let force = fibres * load.force / n as f64;
        let hazard = BreakHazard::new(force, threshold, sigma, load.criterion);
        if hazard.ln_p == f64::NEG_INFINITY {
            return Some(Ok(log.finish(Fate::Stable)));
        }
        if stop() {
            return Some(Err(SolverError::Interrupted));
        }
        let p = hazard.ln_p.exp();
        let broken = match dynamics {
            Dynamics::Stepped => {
                // Asked once per intact count (the hazard is constant in between), not
                // per step.
                if let Some(cap) = load.max_steps
                    && time < cap
                    && unreachable_before((n as f64).ln() + hazard.ln_r, cap - time)
                {
                    return Some(Ok(log.finish(Fate::Censored { after_steps: cap })));
                }
                loop {
                    if load.max_steps.is_some_and(|cap| time >= cap) {
                        return Some(Ok(log.finish(Fate::Censored { after_steps: time })));
                    }
                    if stop() {
                        return Some(Err(SolverError::Interrupted));
                    }
                    time += 1.0;
                    let k = Binomial::new(n, p).expect("p is a probability").sample(rng);
                    if k > 0 {
                        log_time = time.ln();
                        break k;
                    }
                }
            }
            Dynamics::Event => {
                // n fibres, each with log-survival r per step: R = n r.
                let ln_total = (n as f64).ln() + hazard.ln_r;
                let (wait, ln_wait) = if hazard.ln_r == f64::INFINITY {
                    (1.0, 0.0)
                } else {
                    steps_to_next(rng, ln_total)
                };
                if load.max_steps.is_some_and(|cap| time + wait > cap) {
                    let cap = load.max_steps.unwrap_or(f64::INFINITY);
                    return Some(Ok(log.finish(Fate::Censored { after_steps: cap })));
                }
                time += wait;
                log_time = ln_add_exp(log_time, ln_wait);
                at_least_one(n, p, hazard.ln_r, rng)
            }
        };
        let (thermal, overload) = if force < threshold {
            (broken, 0)
        } else {
            (0, broken)
        };
        log.step(time, thermal, overload);
        if observer.listening() {
            observer.event(&state(n, time, thermal, overload), &[]);
        }
        n -= broken;
        if n == 0 {
            return Some(Ok(log.finish(Fate::Ruptured {
                lifetime: time,
                log_lifetime: log_time,
            })));
        }
    }
}

/// How many of `n` independent trials of success probability `p` succeed, given that
/// at least one does: the first success is trial `J` with
/// `P(J = j) ∝ (1 − p)^{j−1} p`, `j ≤ n` (a truncated geometric, drawn by inversion in
/// log space from `ln(1 − p) = −r`, `r = e^{ln_r}`), and the `n − J` trials after it
/// are a free binomial.
fn at_least_one<R: Rng + ?Sized>(n: u64, p: f64, ln_r: f64, rng: &mut R) -> u64 {
    if ln_r == f64::INFINITY || p >= 1.0 {
        return n;
    }
    let ln_q = -ln_r.exp();
    let u: f64 = rng.random();
    let before = ((u * (n as f64 * ln_q).exp_m1()).ln_1p() / ln_q).floor();
    let first = (before as u64).min(n - 1) + 1;
    1 + Binomial::new(n - first, p)
        .expect("p is a probability")
        .sample(rng)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// `P(K = k | K ≥ 1)` of the conditioned draw against the binomial's: 40 000 draws
    /// per case, each frequency within 5 standard errors `√(P(1 − P)/n)` (≤ 0.0125).
    #[test]
    fn at_least_one_is_the_binomial_given_one() {
        for (n, p) in [(5u64, 0.3f64), (12, 0.02), (3, 0.9)] {
            let ln_r = (-(-p).ln_1p()).ln();
            let mut rng = ChaCha8Rng::seed_from_u64(n);
            let draws = 40_000;
            let mut counts = vec![0u32; n as usize + 1];
            for _ in 0..draws {
                counts[at_least_one(n, p, ln_r, &mut rng) as usize] += 1;
            }
            assert_eq!(counts[0], 0);
            let choose =
                |n: u64, k: u64| (0..k).fold(1.0, |c, i| c * (n - i) as f64 / (i + 1) as f64);
            let none = (1.0 - p).powi(n as i32);
            for k in 1..=n {
                let exact =
                    choose(n, k) * p.powi(k as i32) * (1.0 - p).powi((n - k) as i32) / (1.0 - none);
                let seen = f64::from(counts[k as usize]) / f64::from(draws);
                let se = (exact * (1.0 - exact) / f64::from(draws)).sqrt();
                assert!(
                    (seen - exact).abs() < 5.0 * se + 1e-4,
                    "n={n} p={p} k={k}: {seen} vs {exact}"
                );
            }
        }
    }
}
