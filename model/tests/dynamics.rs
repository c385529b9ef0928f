//! Thermal dynamics: exact single-column lifetimes, and the stepped and event-driven
//! dynamics agreeing in distribution.

mod common;

use common::lifetimes;

use std::sync::Arc;
use thermofrac_analysis::stats::{Summary, ks_two_sample};
use thermofrac_model::normal::ln_upper_tail;
use thermofrac_model::{
    BreakingCriterion, Dynamics, Ensemble, Fate, LateralBoundary, Lattice, PorosityEnsemble,
    ThermalLoad, run_lifetime,
};
use thermofrac_solvers::BackendKind;

/// Sample 0 of an ensemble, loaded into a Cholesky backend: its equilibrium and noise.
fn first_sample(ensemble: &Ensemble) -> (thermofrac_model::Equilibrium, rand_chacha::ChaCha8Rng) {
    let seed = ensemble.sample_seed(0);
    let backend = BackendKind::Cholesky.create(ensemble.system()).unwrap();
    (
        ensemble.equilibrium(seed, backend).unwrap(),
        ensemble.noise(seed),
    )
}

#[test]
fn single_column_lifetime_is_geometric() {
    // One column of Ly + 1 = 10 springs in series, each carrying F0: the sample dies
    // at the first break, so τ is geometric with per-step survival (1 − p)^10, where
    // p = Q((1 − F0)/σ) + Q((1 + F0)/σ) two-sided (|f + δ| > f_c) and
    // p = Q((1 − F0)/σ) one-sided (|f| + δ > f_c). F0 = 0.75 at k_BT = 0.01 puts the
    // springs 2.5σ from breaking (exact hazards on the event line), F0 = 0.68 3.2σ
    // (bounded, thinned hazards); there Q((1 + F0)/σ) < 1e-60 and the criteria agree.
    // F0 = 0.1 at k_BT = 0.1225 (σ = 0.35) has Q(b)/Q(a) ≈ 0.17, so the two criteria
    // give lifetimes 16% apart — about 10 standard errors of the mean below — and
    // the test tells them apart.
    let height = 9;
    let lattice = Arc::new(Lattice::square(1, height, LateralBoundary::Free).unwrap());
    let ensemble = Ensemble::homogeneous(lattice, 0.0, 11, PorosityEnsemble::Redrawn).unwrap();
    for (force, kt) in [(0.75, 0.01), (0.68, 0.01), (0.1, 0.1225)] {
        let sigma = f64::sqrt(kt);
        let qa = ln_upper_tail((1.0 - force) / sigma).exp();
        let qb = ln_upper_tail((1.0 + force) / sigma).exp();
        for (criterion, p) in [
            (BreakingCriterion::TwoSided, qa + qb),
            (BreakingCriterion::OneSided, qa),
        ] {
            let survival = (1.0 - p).powi(height as i32 + 1);
            let mean = 1.0 / (1.0 - survival);
            let std = survival.sqrt() / (1.0 - survival);
            let load = ThermalLoad {
                force,
                kt,
                max_steps: None,
                criterion,
            };
            let n = 4000;
            for dynamics in [Dynamics::Stepped, Dynamics::Event] {
                let taus = lifetimes(&ensemble, n, load, dynamics);
                let s = Summary::of(&taus);
                // ⟨τ⟩ ≈ 16.6 (σ(τ) ≈ 16.1), 146 (σ ≈ 146) and 17–20: the standard
                // error of the mean over 4000 samples is 1.6% of it; 4 standard errors
                // leave a false-alarm chance of 6e-5 per case. The geometric law's
                // σ(τ) has a standard error of about 2.3% here: 10% is over 4 of them.
                let tolerance = 4.0 * std / (n as f64).sqrt();
                assert!(
                    (s.mean - mean).abs() < tolerance,
                    "F0 = {force} {criterion} {dynamics:?}: ⟨τ⟩ = {} ± {}, exact {mean} \
                     (tolerance {tolerance})",
                    s.mean,
                    s.stderr
                );
                assert!(
                    (s.std - std).abs() < 0.1 * std,
                    "F0 = {force} {criterion} {dynamics:?}: σ(τ) = {}, exact {std}",
                    s.std
                );
                assert!(taus.iter().all(|&t| t >= 1.0 && t.fract() == 0.0));
            }
        }
        if force == 0.1 {
            // The two criteria's exact means differ by more than twice the tolerance.
            let mean = |p: f64| 1.0 / (1.0 - (1.0 - p).powi(height as i32 + 1));
            let (two, one) = (mean(qa + qb), mean(qa));
            assert!((one - two) > 8.0 * one / (4000f64).sqrt(), "{one} vs {two}");
        }
    }
}

#[test]
fn stepped_and_event_dynamics_agree_in_distribution() {
    // A small porous case with several breaks per sample: 8×8 periodic, Φ = 0.1,
    // patterns redrawn per sample; independent master seeds for the two dynamics.
    let lattice = Arc::new(Lattice::square(8, 8, LateralBoundary::Periodic).unwrap());
    let load = ThermalLoad {
        force: 0.45,
        kt: 0.01,
        max_steps: None,
        criterion: Default::default(),
    };
    let n = 500;
    let stepped =
        Ensemble::homogeneous(Arc::clone(&lattice), 0.1, 1, PorosityEnsemble::Redrawn).unwrap();
    let event = Ensemble::homogeneous(lattice, 0.1, 2, PorosityEnsemble::Redrawn).unwrap();
    let a = lifetimes(&stepped, n, load, Dynamics::Stepped);
    let b = lifetimes(&event, n, load, Dynamics::Event);
    let ks = ks_two_sample(&a, &b);
    let (sa, sb) = (Summary::of(&a), Summary::of(&b));
    eprintln!(
        "stepped ⟨τ⟩ = {:.2} ± {:.2}, event ⟨τ⟩ = {:.2} ± {:.2}, KS D = {:.4}, p = {:.3}",
        sa.mean, sa.stderr, sb.mean, sb.stderr, ks.statistic, ks.p_value
    );
    // With 500 + 500 samples the KS critical distance at α = 0.01 is
    // 1.63 √(2/500) = 0.103; same law ⇒ p > 0.01 except by a 1 % chance (the seeds
    // are fixed, so the verdict is reproducible). A real discrepancy (e.g. forgetting
    // the noise on unloaded springs, or a wrong waiting time) moves D well past that.
    assert!(
        ks.p_value > 0.01,
        "KS p = {} (D = {})",
        ks.p_value,
        ks.statistic
    );
    assert!(
        sa.mean > 5.0,
        "the case must take many steps: ⟨τ⟩ = {}",
        sa.mean
    );
}

#[test]
fn zero_temperature_is_deterministic() {
    let lattice = Arc::new(Lattice::square(6, 6, LateralBoundary::Periodic).unwrap());
    let ensemble = Ensemble::homogeneous(lattice, 0.0, 0, PorosityEnsemble::Redrawn).unwrap();
    let below = ThermalLoad {
        force: 0.99,
        kt: 0.0,
        max_steps: None,
        criterion: Default::default(),
    };
    let above = ThermalLoad {
        force: 1.01,
        kt: 0.0,
        max_steps: None,
        criterion: Default::default(),
    };
    for dynamics in [Dynamics::Stepped, Dynamics::Event] {
        let (mut eq, mut noise) = first_sample(&ensemble);
        let out = run_lifetime(&mut eq, below, dynamics, &mut noise).unwrap();
        assert_eq!(out.fate, Fate::Stable);
        let (mut eq, mut noise) = first_sample(&ensemble);
        let out = run_lifetime(&mut eq, above, dynamics, &mut noise).unwrap();
        // Every vertical spring is overloaded: all break in step 1.
        assert!(
            matches!(out.fate, Fate::Ruptured { lifetime, .. } if lifetime == 1.0),
            "{out:?}"
        );
        assert_eq!(out.overload_breaks, 6 * 7);
        assert_eq!(out.thermal_breaks, 0);
    }
}

#[test]
fn event_dynamics_reaches_astronomical_lifetimes() {
    // k_BT = 1e-4 at F0 = 0.5: p per spring ≈ Q(50) ≈ 1e-545, far below f64's range;
    // the event dynamics must give a finite ln τ near −ln(N p) without overflow.
    let lattice = Arc::new(Lattice::square(4, 4, LateralBoundary::Periodic).unwrap());
    let ensemble = Ensemble::homogeneous(lattice, 0.0, 5, PorosityEnsemble::Redrawn).unwrap();
    let (mut eq, mut noise) = first_sample(&ensemble);
    let load = ThermalLoad {
        force: 0.5,
        kt: 1e-4,
        max_steps: None,
        criterion: Default::default(),
    };
    let out = run_lifetime(&mut eq, load, Dynamics::Event, &mut noise).unwrap();
    let Fate::Ruptured { log_lifetime, .. } = out.fate else {
        panic!("{out:?}");
    };
    let ln_first_wait = -(ln_upper_tail(50.0) + (20.0f64).ln());
    assert!(
        log_lifetime.is_finite() && log_lifetime > 0.9 * ln_first_wait,
        "ln τ = {log_lifetime}, first wait ~ {ln_first_wait}"
    );
    assert!(out.thermal_breaks >= 1);
}

#[test]
fn extreme_loads_and_temperatures_end() {
    // Forces past 1e154 σ made ln(1 − p) NaN, and a k_BT whose margins' squares overflow
    // left no finite hazard: both used to spin forever. Now the first ruptures in its
    // first step (every loaded spring surely breaks) and the second is stable (no
    // spring can break within f64's range), with either dynamics and any step cap.
    let lattice = Arc::new(Lattice::square(8, 8, LateralBoundary::Periodic).unwrap());
    let ensemble = Ensemble::homogeneous(lattice, 0.1, 3, PorosityEnsemble::Redrawn).unwrap();
    for (force, kt) in [(1e300, 0.01), (1.3e154, 0.01), (1e200, 1e-300)] {
        for max_steps in [None, Some(10.0)] {
            for dynamics in [Dynamics::Stepped, Dynamics::Event] {
                let (mut eq, mut noise) = first_sample(&ensemble);
                let load = ThermalLoad {
                    force,
                    kt,
                    max_steps,
                    criterion: Default::default(),
                };
                let out = run_lifetime(&mut eq, load, dynamics, &mut noise).unwrap();
                assert!(
                    matches!(out.fate, Fate::Ruptured { lifetime, .. } if lifetime == 1.0),
                    "F0 = {force}, k_BT = {kt}, {dynamics:?}: {out:?}"
                );
            }
        }
    }
    for kt in [5e-324, 1e-310, 1e-320] {
        let (mut eq, mut noise) = first_sample(&ensemble);
        let load = ThermalLoad {
            force: 0.3,
            kt,
            max_steps: None,
            criterion: Default::default(),
        };
        let out = run_lifetime(&mut eq, load, Dynamics::Event, &mut noise).unwrap();
        assert_eq!(out.fate, Fate::Stable, "k_BT = {kt}");
    }
}

/// Cascades partition a run's breaks: their sizes add up to every thermal and overload
/// break, they come in time order, and each but an initial overload starts with a
/// thermal break. A bundle of N homogeneous fibres at F0 = 0.95 is overloaded once one
/// fibre has gone (0.95 N/(N − 1) > 1 for N ≤ 19), so its whole life is one cascade of
/// N fibres, the one that ruptures it — on the bundle's own path, under both dynamics;
/// the lattice runs the general path.
#[test]
fn cascades_partition_the_breaks() {
    let check = |ensemble: &Ensemble, load: ThermalLoad, dynamics: Dynamics| {
        let mut shapes = Vec::new();
        for i in 0..20 {
            let seed = ensemble.sample_seed(i);
            let backend = BackendKind::Cholesky.create(ensemble.system()).unwrap();
            let mut eq = ensemble.equilibrium(seed, backend).unwrap();
            let run = run_lifetime(&mut eq, load, dynamics, &mut ensemble.noise(seed)).unwrap();
            assert!(matches!(run.fate, Fate::Ruptured { .. }), "{:?}", run.fate);
            let total: u64 = run.cascades.iter().map(|c| c.size).sum();
            assert_eq!(total, run.thermal_breaks + run.overload_breaks);
            assert!(run.cascades.windows(2).all(|w| w[0].time <= w[1].time));
            assert!(run.cascades.iter().all(|c| c.size > 0));
            assert!(run.cascades.len() as u64 <= run.thermal_breaks.max(1));
            shapes.push(run.cascades.iter().map(|c| c.size).collect::<Vec<_>>());
        }
        shapes
    };
    let fibres = 12;
    let bundle = Arc::new(Lattice::bundle(fibres).unwrap());
    let ensemble = Ensemble::homogeneous(bundle, 0.0, 4, PorosityEnsemble::Redrawn).unwrap();
    let load = ThermalLoad {
        force: 0.95,
        kt: 0.002,
        max_steps: None,
        criterion: BreakingCriterion::TwoSided,
    };
    for dynamics in [Dynamics::Event, Dynamics::Stepped] {
        for shape in check(&ensemble, load, dynamics) {
            assert_eq!(shape, [fibres as u64], "{dynamics}");
        }
    }
    let lattice = Arc::new(Lattice::square(12, 12, LateralBoundary::Periodic).unwrap());
    let ensemble = Ensemble::homogeneous(lattice, 0.1, 4, PorosityEnsemble::Redrawn).unwrap();
    let load = ThermalLoad {
        force: 0.3,
        kt: 0.01,
        ..load
    };
    let shapes = check(&ensemble, load, Dynamics::Event);
    // The lattice's lives have several cascades, not one.
    assert!(shapes.iter().all(|s| s.len() > 1), "{shapes:?}");
}

/// What the event dynamics concludes from the hazards, the stepped dynamics concludes
/// too, at once: when every breaking probability underflows (`k_BT = 5e-324`) the
/// sample is stable, and when a break before the cap has a probability below e⁻⁵⁰
/// (`k_BT = 1e-30`, or `1e-4` with a cap of 2⁶⁴ − 1 steps) it is censored at the cap
/// without stepping through it. The grid of `--kt`, `--force` and caps is the one that
/// ran for minutes or without end.
#[test]
fn stepped_dynamics_does_not_step_through_what_cannot_break() {
    let lattice = Arc::new(Lattice::square(8, 8, LateralBoundary::Periodic).unwrap());
    let ensemble = Ensemble::homogeneous(lattice, 0.0, 5, PorosityEnsemble::Redrawn).unwrap();
    let load = |force, kt, max_steps: f64| ThermalLoad {
        force,
        kt,
        max_steps: Some(max_steps),
        criterion: Default::default(),
    };
    let cap = u64::MAX as f64;
    for (l, expected) in [
        (load(0.3, 5e-324, 1e6), Fate::Stable),
        (load(0.3, 5e-324, cap), Fate::Stable),
        (load(0.3, 1e-30, 1e6), Fate::Censored { after_steps: 1e6 }),
        (load(0.3, 1e-30, cap), Fate::Censored { after_steps: cap }),
        (load(0.3, 1e-4, cap), Fate::Censored { after_steps: cap }),
        (load(0.6, 1e-12, cap), Fate::Censored { after_steps: cap }),
    ] {
        for dynamics in [Dynamics::Stepped, Dynamics::Event] {
            let (mut eq, mut noise) = first_sample(&ensemble);
            let out = run_lifetime(&mut eq, l, dynamics, &mut noise).unwrap();
            // The event dynamics reaches the cap in one wait, so it censors at the cap;
            // stepped and event agree on the fate.
            assert_eq!(out.fate, expected, "{dynamics} at {l:?}");
        }
    }
}

/// A long run stops at its caller's request between steps (stepped) or events
/// (event-driven and the bundle's own path), and a run never asked to stop is the
/// same run as without the request.
#[test]
fn a_thermal_run_stops_when_asked() {
    use std::sync::atomic::{AtomicU64, Ordering};
    use thermofrac_model::{SolverError, run_lifetime_or_stop};
    let square = Arc::new(Lattice::square(8, 8, LateralBoundary::Periodic).unwrap());
    let bundle = Arc::new(Lattice::bundle(50).unwrap());
    // Breaks ~10⁻³⁴ per spring and step: no run ends by itself before its fourth poll
    // (a step each, stepped; an event each, event-driven).
    let load = ThermalLoad {
        force: 0.2,
        kt: 0.004,
        max_steps: None,
        criterion: Default::default(),
    };
    for lattice in [square, bundle] {
        let ensemble = Ensemble::homogeneous(lattice, 0.0, 5, PorosityEnsemble::Redrawn).unwrap();
        for dynamics in [Dynamics::Stepped, Dynamics::Event] {
            let polls = AtomicU64::new(0);
            let stop = || polls.fetch_add(1, Ordering::Relaxed) >= 3;
            let (mut eq, mut noise) = first_sample(&ensemble);
            let out = run_lifetime_or_stop(&mut eq, load, dynamics, &mut noise, &stop);
            assert!(
                matches!(out, Err(SolverError::Interrupted)),
                "{dynamics}: {out:?}"
            );
            assert_eq!(polls.load(Ordering::Relaxed), 4, "{dynamics}");
        }
    }
    // Not asked: bit for bit the run without a request.
    let lattice = Arc::new(Lattice::square(6, 6, LateralBoundary::Periodic).unwrap());
    let ensemble = Ensemble::homogeneous(lattice, 0.1, 5, PorosityEnsemble::Redrawn).unwrap();
    let quick = ThermalLoad {
        force: 0.3,
        kt: 0.02,
        max_steps: Some(1e6),
        criterion: Default::default(),
    };
    for dynamics in [Dynamics::Stepped, Dynamics::Event] {
        let (mut eq, mut noise) = first_sample(&ensemble);
        let plain = run_lifetime(&mut eq, quick, dynamics, &mut noise).unwrap();
        let (mut eq, mut noise) = first_sample(&ensemble);
        let asked = run_lifetime_or_stop(&mut eq, quick, dynamics, &mut noise, &|| false).unwrap();
        assert_eq!(plain.fate, asked.fate);
        assert_eq!(plain.thermal_breaks, asked.thermal_breaks);
        assert_eq!(plain.overload_breaks, asked.overload_breaks);
    }
}
