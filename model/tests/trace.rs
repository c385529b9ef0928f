//! A thermal run's trace (`RunObserver`): watching a run does not change it, its events
//! add up to the run's counts and lifetime, the network only softens, and the
//! equal-load-sharing bundle's trace follows its exact columns and its mean-field creep
//! curve (docs/src/failure.md).

mod common;

use common::load;
use std::sync::Arc;
use thermofrac_model::exact::bundle_mean_field_time;
use thermofrac_model::{
    BreakingCriterion, Dynamics, Ensemble, Fate, Lattice, PorosityEnsemble, RunObserver, SpringId,
    ThermalLoad, TraceEvent, run_lifetime_observed, run_lifetime_or_stop,
};
use thermofrac_solvers::BackendKind;

/// Keeps every event and the springs each broke.
#[derive(Default)]
struct Kept(Vec<(TraceEvent, Vec<SpringId>)>);

impl RunObserver for Kept {
    fn event(&mut self, event: &TraceEvent, broken: &[SpringId]) {
        self.0.push((*event, broken.to_vec()));
    }
}

fn ensemble(lattice: Lattice, porosity: f64) -> Ensemble {
    Ensemble::homogeneous(Arc::new(lattice), porosity, 41, PorosityEnsemble::Redrawn).unwrap()
}

/// Runs sample `i` unwatched and watched; both results and the kept trace.
fn both(
    ensemble: &Ensemble,
    i: u64,
    load: ThermalLoad,
    dynamics: Dynamics,
) -> (thermofrac_model::Lifetime, thermofrac_model::Lifetime, Kept) {
    let seed = ensemble.sample_seed(i);
    let run = |observer: Option<&mut Kept>| {
        let backend = BackendKind::Cholesky.create(ensemble.system()).unwrap();
        let mut eq = ensemble.equilibrium(seed, backend).unwrap();
        let rng = &mut ensemble.noise(seed);
        match observer {
            Some(o) => run_lifetime_observed(&mut eq, load, dynamics, rng, &|| false, o),
            None => run_lifetime_or_stop(&mut eq, load, dynamics, rng, &|| false),
        }
        .unwrap()
    };
    let mut kept = Kept::default();
    let plain = run(None);
    let watched = run(Some(&mut kept));
    (plain, watched, kept)
}

#[test]
fn a_watched_run_is_the_same_run_and_its_trace_adds_up() {
    let square = ensemble(Lattice::square(12, 12, Default::default()).unwrap(), 0.1);
    let bundle = ensemble(Lattice::bundle(200).unwrap(), 0.0);
    for (ensemble, force, network) in [(&square, 0.45, true), (&bundle, 0.6, false)] {
        for dynamics in [Dynamics::Event, Dynamics::Stepped] {
            for i in 0..4 {
                let (plain, watched, Kept(trace)) = both(ensemble, i, load(force, 0.01), dynamics);
                assert_eq!(plain, watched, "sample {i}, {dynamics:?}");
                let Fate::Ruptured { lifetime, .. } = watched.fate else {
                    panic!("sample {i} did not rupture");
                };
                let (first, last) = (&trace[0].0, &trace[trace.len() - 1].0);
                assert_eq!((first.time, first.thermal + first.overload), (0.0, 0));
                assert_eq!(last.time, lifetime);
                assert_eq!((last.modulus, last.strain), (0.0, f64::INFINITY));
                let thermal: u64 = trace.iter().map(|(e, _)| e.thermal).sum();
                let overload: u64 = trace.iter().map(|(e, _)| e.overload).sum();
                assert_eq!(
                    (thermal, overload),
                    (watched.thermal_breaks, watched.overload_breaks)
                );
                for pair in trace.windows(2) {
                    let ((a, _), (b, broken)) = (&pair[0], &pair[1]);
                    assert!(b.time > a.time);
                    // Removing springs never stiffens a network (Rayleigh).
                    assert!(b.modulus <= a.modulus * (1.0 + 1e-12));
                    assert!(b.energy >= b.largest_energy && b.largest_energy > 0.0);
                    if network {
                        assert_eq!(broken.len() as u64, b.thermal + b.overload);
                    }
                    if b.modulus > 0.0 {
                        assert!((b.strain * b.modulus - force).abs() < 1e-12 * force);
                    }
                }
            }
        }
    }
}

/// The bundle's columns are exact: with `n` fibres intact of `N`, `E = n/N`, the strain
/// is `F0 N/n`, each broken fibre held `f²/2` with `f = F0 N/n` before the step, and
/// the largest ratio after it is `F0 N/n'`.
#[test]
fn the_bundles_trace_has_its_exact_columns() {
    let fibres = 500u64;
    let bundle = ensemble(Lattice::bundle(fibres as usize).unwrap(), 0.0);
    let force = 0.4;
    let (_, _, Kept(trace)) = both(&bundle, 3, load(force, 0.02), Dynamics::Event);
    let mut n = fibres;
    for (e, _) in &trace {
        let f = fibres as f64 * force / n as f64;
        let broken = e.thermal + e.overload;
        assert!((e.energy - broken as f64 * f * f / 2.0).abs() < 1e-12 * e.energy.max(1.0));
        n -= broken;
        if n > 0 {
            let after = fibres as f64 * force / n as f64;
            assert!((e.modulus - n as f64 / fibres as f64).abs() < 1e-15);
            assert!((e.strain - after).abs() < 1e-12 * after);
            assert!((e.largest_ratio - after).abs() < 1e-12 * after);
        }
    }
    assert_eq!(n, 0);
}

/// The mean-field creep curve of the equal-load-sharing bundle: each of `n` intact
/// fibres survives a step with probability `e^{−r(f)}`, `f = F0 N/n`, so in the limit
/// of many fibres `dn/dt = −n r(F0 N/n)` and the bundle is down to `c N` fibres at
/// `t(c) = ∫ d ln n / r(F0 N/n)` from `ln cN` to `ln N`. With `N = 10⁶`, `F0 = 0.3`,
/// `k_BT = 0.01` the first 10⁵ breaks already take ~10¹⁰ steps one at a time; the
/// hitting time is a sum of ≥ 10⁵ independent exponential waits of comparable means,
/// so its relative standard deviation is ≲ 1/√10⁵ = 0.3%, and the finite-N bias is of
/// order 1/N: 1.5% is 5 standard deviations. The trace is watched, not kept (bounded
/// memory over ~10⁶ events).
#[test]
fn the_bundles_creep_follows_its_mean_field_curve() {
    let fibres = 1_000_000usize;
    let (force, kt) = (0.3, 0.01);
    let levels = [0.9, 0.7, 0.5];
    struct Hitting {
        levels: Vec<f64>,
        times: Vec<f64>,
        events: u64,
    }
    impl RunObserver for Hitting {
        fn event(&mut self, e: &TraceEvent, _broken: &[SpringId]) {
            self.events += 1;
            while let Some(&c) = self.levels.get(self.times.len())
                && e.modulus <= c
            {
                self.times.push(e.time);
            }
        }
    }
    let bundle = ensemble(Lattice::bundle(fibres).unwrap(), 0.0);
    let seed = bundle.sample_seed(0);
    let backend = BackendKind::Cholesky.create(bundle.system()).unwrap();
    let mut eq = bundle.equilibrium(seed, backend).unwrap();
    let mut hitting = Hitting {
        levels: levels.to_vec(),
        times: Vec::new(),
        events: 0,
    };
    run_lifetime_observed(
        &mut eq,
        load(force, kt),
        Dynamics::Event,
        &mut bundle.noise(seed),
        &|| false,
        &mut hitting,
    )
    .unwrap();
    assert!(hitting.events > 100_000, "{} events", hitting.events);
    for (&c, &seen) in levels.iter().zip(&hitting.times) {
        let expected = bundle_mean_field_time(c, force, kt, BreakingCriterion::TwoSided);
        assert!(
            (seen - expected).abs() < 0.015 * expected,
            "down to {c} N: at step {seen:.4e}, mean field {expected:.4e}"
        );
    }
}
