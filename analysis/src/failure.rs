//! The approach to failure, read from thermal runs' traces (docs/src/failure.md): the
//! creep curve averaged in `t/τ`, the strain rate against the time to failure and its
//! exponent, the acoustic-emission events (bursts of breaks in consecutive steps) with
//! their sizes, energies and waiting times, the rate of events after a large one
//! (Omori), the energy exponent early and late in the run, and a failure-time
//! prediction from the first half of a run by the inverse strain rate.

use crate::lsq::weighted_least_squares;
use crate::stats::Summary;
use thermofrac_model::TraceEvent;

/// One sample's trace: the state at load, then every step with breaks, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The events; the last ruptured the sample when its modulus is 0.
    pub events: Vec<TraceEvent>,
}

/// An acoustic-emission event: breaks in consecutive steps, from a quiet step to the
/// next (a cascade and the overload breaks it sets off, at the dynamics' resolution of
/// one step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Emission {
    /// The step of its first breaks.
    pub time: f64,
    /// The springs it broke.
    pub size: u64,
    /// The elastic energy those springs held when they broke, summed.
    pub energy: f64,
}

impl Trace {
    /// `τ`, the step that ruptured the sample; `None` for a run that did not rupture.
    pub fn lifetime(&self) -> Option<f64> {
        let last = self.events.last()?;
        (self.events.len() > 1 && last.modulus == 0.0).then_some(last.time)
    }

    /// The strain at the start, `F0 / E0`.
    pub fn initial_strain(&self) -> Option<f64> {
        self.events.first().map(|e| e.strain)
    }

    /// The strain at step `t` (after that step's breaks): piecewise constant between
    /// the events.
    pub fn strain_at(&self, t: f64) -> f64 {
        let after = self.events.partition_point(|e| e.time <= t);
        self.events[after.max(1) - 1].strain
    }

    /// The run's acoustic-emission events (the rupturing step's breaks included in the
    /// last).
    pub fn bursts(&self) -> Vec<Emission> {
        let mut bursts: Vec<Emission> = Vec::new();
        let mut last_time = f64::NEG_INFINITY;
        for e in self.events.iter().skip(1) {
            let size = e.thermal + e.overload;
            if size == 0 {
                continue;
            }
            match bursts.last_mut() {
                Some(b) if e.time == last_time + 1.0 => {
                    b.size += size;
                    b.energy += e.energy;
                }
                _ => bursts.push(Emission {
                    time: e.time,
                    size,
                    energy: e.energy,
                }),
            }
            last_time = e.time;
        }
        bursts
    }
}

/// A value with its standard error.
pub type Estimate = (f64, f64);

/// The creep curve: `ε/ε0` at each `t/τ` of `fractions`, mean ± standard error over
/// the ruptured traces.
pub fn creep_curve(traces: &[Trace], fractions: &[f64]) -> Vec<(f64, Estimate)> {
    fractions
        .iter()
        .map(|&u| {
            let values: Vec<f64> = traces
                .iter()
                .filter_map(|t| {
                    let tau = t.lifetime()?;
                    Some(t.strain_at(u * tau) / t.initial_strain()?)
                })
                .collect();
            let s = Summary::of(&values);
            (u, (s.mean, s.stderr))
        })
        .collect()
}

/// The mean creep rate `d(ε/ε0)/d(t/τ)` between `t/τ = a` and `b`, ± its standard
/// error over the ruptured traces.
pub fn creep_rate(traces: &[Trace], a: f64, b: f64) -> Estimate {
    let rates: Vec<f64> = traces
        .iter()
        .filter_map(|t| {
            let tau = t.lifetime()?;
            let e0 = t.initial_strain()?;
            Some((t.strain_at(b * tau) - t.strain_at(a * tau)) / e0 / (b - a))
        })
        .collect();
    let s = Summary::of(&rates);
    (s.mean, s.stderr)
}

/// A power law `y ∝ x^(−exponent)` fitted to binned means.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerLaw {
    /// The exponent ± its standard error (weighted least squares on `ln y`).
    pub exponent: Estimate,
    /// The binned points `(x, y, standard error of y)`.
    pub points: Vec<(f64, f64, f64)>,
}

/// Fits `ln y = a − p ln x` to binned points with standard errors (bins with a zero or
/// undefined mean or error are left out); `None` below three usable bins.
fn power_law(points: Vec<(f64, f64, f64)>) -> Option<PowerLaw> {
    let usable: Vec<&(f64, f64, f64)> = points
        .iter()
        .filter(|(x, y, e)| *x > 0.0 && *y > 0.0 && e.is_finite() && *e > 0.0)
        .collect();
    if usable.len() < 3 {
        return None;
    }
    let rows: Vec<Vec<f64>> = usable.iter().map(|p| vec![1.0, p.0.ln()]).collect();
    let ys: Vec<f64> = usable.iter().map(|p| p.1.ln()).collect();
    let sigmas: Vec<f64> = usable.iter().map(|p| p.2 / p.1).collect();
    let fit = weighted_least_squares(&rows, &ys, &sigmas)?;
    Some(PowerLaw {
        exponent: (-fit.params[1], fit.covariance[1][1].sqrt()),
        points,
    })
}

/// `count` points spaced evenly in `ln` from `lo` to `hi`.
fn log_edges(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    let (a, b) = (lo.ln(), hi.ln());
    (0..count)
        .map(|k| (a + (b - a) * k as f64 / (count - 1) as f64).exp())
        .collect()
}

/// The strain rate against the time to failure, both in units of `τ`: the mean of
/// `Δ(ε/ε0)/Δ(t/τ)` over log-spaced windows of `(τ − t)/τ` from `closest` to `farthest`
/// (the rupturing step itself left out), and `p` of `ε̇ ∝ (τ − t)^(−p)` fitted to them.
pub fn strain_rate_exponent(
    traces: &[Trace],
    closest: f64,
    farthest: f64,
    bins: usize,
) -> Option<PowerLaw> {
    let edges = log_edges(closest, farthest, bins + 1);
    let points = edges
        .windows(2)
        .map(|w| {
            let rates: Vec<f64> = traces
                .iter()
                .filter_map(|t| {
                    let tau = t.lifetime()?;
                    let e0 = t.initial_strain()?;
                    // Strictly before the rupturing step, whose strain is infinite.
                    let late = (tau * (1.0 - w[0])).min(tau - 1.0);
                    let early = tau * (1.0 - w[1]);
                    (late > early).then(|| {
                        (t.strain_at(late) - t.strain_at(early)) / e0 / ((late - early) / tau)
                    })
                })
                .collect();
            let s = Summary::of(&rates);
            ((w[0] * w[1]).sqrt(), s.mean, s.stderr)
        })
        .collect();
    power_law(points)
}

/// The exponent `α` of `P(s) ∝ s^(−α)` for the sizes at least `least` (the discrete
/// maximum-likelihood estimate `1 + n / Σ ln(s / (least − ½))`, Clauset, Shalizi and
/// Newman 2009), ± `(α − 1)/√n`; `None` below 10 sizes.
pub fn size_exponent(sizes: &[u64], least: u64) -> Option<Estimate> {
    let tail: Vec<f64> = sizes
        .iter()
        .filter(|&&s| s >= least)
        .map(|&s| s as f64)
        .collect();
    let lower = least as f64 - 0.5;
    tail_exponent(&tail, lower)
}

/// The exponent `α` of a density `p(E) ∝ E^(−α)` for the values at least `least` (the
/// continuous maximum-likelihood estimate), ± `(α − 1)/√n`; `None` below 10 values.
pub fn energy_exponent(values: &[f64], least: f64) -> Option<Estimate> {
    let tail: Vec<f64> = values.iter().copied().filter(|&e| e >= least).collect();
    tail_exponent(&tail, least)
}

fn tail_exponent(tail: &[f64], lower: f64) -> Option<Estimate> {
    if tail.len() < 10 || lower <= 0.0 {
        return None;
    }
    let n = tail.len() as f64;
    let sum: f64 = tail.iter().map(|&x| (x / lower).ln()).sum();
    if sum <= 0.0 {
        return None;
    }
    let alpha = 1.0 + n / sum;
    Some((alpha, (alpha - 1.0) / n.sqrt()))
}

/// The rate of events after a large one (a burst of at least `large` springs), against
/// the steps since it: events per step in log-spaced windows from 1 to `longest` steps,
/// counted after every large burst up to the next large one or the rupture and divided
/// by the steps those aftershock sequences cover, with Omori's `p` fitted to them.
/// Standard errors are Poisson's, `√count / exposure`.
pub fn omori(traces: &[Trace], large: u64, longest: f64, bins: usize) -> Option<PowerLaw> {
    let edges = log_edges(1.0, longest, bins + 1);
    let mut counts = vec![0.0f64; bins];
    let mut exposure = vec![0.0f64; bins];
    for trace in traces {
        let Some(tau) = trace.lifetime() else {
            continue;
        };
        let bursts = trace.bursts();
        // The rupturing burst neither starts nor joins a sequence.
        let before = &bursts[..bursts.len().saturating_sub(1)];
        for (k, main) in before.iter().enumerate() {
            if main.size < large {
                continue;
            }
            let end = before[k + 1..]
                .iter()
                .find(|b| b.size >= large)
                .map_or(tau, |b| b.time);
            for (bin, w) in edges.windows(2).enumerate() {
                let (from, to) = (main.time + w[0], (main.time + w[1]).min(end));
                if to > from {
                    exposure[bin] += to - from;
                }
            }
            for after in &before[k + 1..] {
                if after.time >= end {
                    break;
                }
                let since = after.time - main.time;
                if let Some(bin) = edges.windows(2).position(|w| since >= w[0] && since < w[1]) {
                    counts[bin] += 1.0;
                }
            }
        }
    }
    let points = edges
        .windows(2)
        .zip(counts.iter().zip(&exposure))
        .map(|(w, (&c, &t))| {
            let x = (w[0] * w[1]).sqrt();
            if t > 0.0 {
                (x, c / t, c.sqrt().max(1.0) / t)
            } else {
                (x, 0.0, f64::NAN)
            }
        })
        .collect();
    power_law(points)
}

/// The bursts of every ruptured trace (the rupturing burst left out) whose start lies
/// in `[a, b)` of `t/τ`.
pub fn bursts_within(traces: &[Trace], a: f64, b: f64) -> Vec<Emission> {
    traces
        .iter()
        .filter_map(|t| Some((t.lifetime()?, t.bursts())))
        .flat_map(|(tau, bursts)| {
            let n = bursts.len().saturating_sub(1);
            bursts
                .into_iter()
                .take(n)
                .filter(move |burst| burst.time >= a * tau && burst.time < b * tau)
        })
        .collect()
}

/// The failure time predicted from a run observed up to `observed` steps by the
/// inverse strain rate (Voight's method): `1/ε̇` between consecutive events of the
/// second half of what was observed (the mean rate since the event before), a straight
/// line through them against time, extrapolated to `1/ε̇ = 0`. `None` below three such
/// rates or where the line does not fall (the rate does not rise).
pub fn inverse_rate_prediction(trace: &Trace, observed: f64) -> Option<f64> {
    let seen: Vec<&TraceEvent> = trace.events.iter().filter(|e| e.time <= observed).collect();
    let mut rows = Vec::new();
    let mut inverse = Vec::new();
    for pair in seen.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let rise = b.strain - a.strain;
        if b.time > observed / 2.0 && rise > 0.0 && rise.is_finite() {
            rows.push(vec![1.0, b.time]);
            inverse.push((b.time - a.time) / rise);
        }
    }
    if rows.len() < 3 {
        return None;
    }
    let sigmas = vec![1.0; rows.len()];
    let fit = weighted_least_squares(&rows, &inverse, &sigmas)?;
    let (intercept, slope) = (fit.params[0], fit.params[1]);
    (slope < 0.0).then(|| (-intercept / slope).max(observed))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn event(time: f64, breaks: u64, strain: f64) -> TraceEvent {
        TraceEvent {
            time,
            thermal: breaks.min(1),
            overload: breaks.saturating_sub(1),
            energy: breaks as f64,
            largest_energy: 1.0,
            strain,
            modulus: if strain.is_finite() {
                1.0 / strain
            } else {
                0.0
            },
            largest_ratio: 0.5,
        }
    }

    /// A hand-made trace: bursts group consecutive steps, the strain is a step
    /// function, and the inverse rate of a strain rising as `1/(τ − t)` points at `τ`.
    #[test]
    fn bursts_strain_and_the_inverse_rate_of_a_known_trace() {
        let trace = Trace {
            events: vec![
                event(0.0, 0, 1.0),
                event(10.0, 1, 1.1),
                event(11.0, 3, 1.2),
                event(20.0, 1, 1.3),
                event(30.0, 5, f64::INFINITY),
            ],
        };
        assert_eq!(trace.lifetime(), Some(30.0));
        assert_eq!(trace.strain_at(10.5), 1.1);
        assert_eq!(trace.strain_at(5.0), 1.0);
        let sizes: Vec<u64> = trace.bursts().iter().map(|b| b.size).collect();
        assert_eq!(sizes, [4, 1, 5]);
        // ε = 1/(τ − t) sampled every step: 1/ε̇ = (τ − t)² … a falling curve whose
        // straight-line fit over the second quarter meets 0 past the last observed step.
        let tau = 1000.0;
        let events: Vec<TraceEvent> = (0..500)
            .map(|k| event(k as f64, u64::from(k > 0), 1.0 / (tau - k as f64)))
            .collect();
        let predicted = inverse_rate_prediction(&Trace { events }, 499.0).unwrap();
        assert!(predicted > 499.0 && predicted < 2.0 * tau, "{predicted}");
    }

    /// The maximum-likelihood exponent of sizes drawn from a known power law: 20 000
    /// continuous Pareto draws with α = 2.5 (inverse transform on a fixed grid of
    /// quantiles) give α within 3 standard errors, (α − 1)/√n ≈ 0.011.
    #[test]
    fn the_tail_exponent_of_a_pareto_sample() {
        let n = 20_000;
        let values: Vec<f64> = (0..n)
            .map(|k| {
                let u = (k as f64 + 0.5) / n as f64;
                (1.0 - u).powf(-1.0 / 1.5)
            })
            .collect();
        let (alpha, error) = energy_exponent(&values, 1.0).unwrap();
        assert!((alpha - 2.5).abs() < 3.0 * error, "{alpha} ± {error}");
    }
}
