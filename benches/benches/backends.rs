//! Criterion benchmarks, one group per operation, ids `backend/L`:
//! `solve` (load and solve a fresh network), `break_and_resolve` (one break along the
//! real breaking sequence, with its re-solve), `strength` (a whole `F_c` run) and
//! `lifetime` (a whole thermal sample at L = 50, both dynamics), and `bundle` (the
//! fibre bundle's own path: a thermal lifetime of homogeneous fibres and `F_c` with
//! `uniform:0.5` thresholds, by N).

use criterion::{Bencher, BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::{Duration, Instant};
use thermofrac_benches::{
    BUNDLE_LOAD, backends_for, breaking_sequence, bundle, ensemble, equilibrium, spanning_seed,
};
use thermofrac_model::{
    Dynamics, Ensemble, ThermalLoad, ThresholdLaw, critical_force, run_lifetime,
};
use thermofrac_solvers::BackendKind;

const SIDES: [usize; 5] = [16, 32, 64, 128, 256];

/// One benchmark group over every size and the backends benchmarked at it: `prepare`
/// builds per-size inputs once (untimed), `run` benchmarks one backend on them.
fn per_size<T>(
    c: &mut Criterion,
    name: &str,
    prepare: impl Fn(&Ensemble, u64) -> T,
    run: impl Fn(&mut Bencher<'_>, &Ensemble, u64, BackendKind, &T),
) {
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    for side in SIDES {
        let ens = ensemble(side);
        let seed = spanning_seed(&ens);
        let input = prepare(&ens, seed);
        for kind in backends_for(side) {
            group.bench_function(BenchmarkId::new(kind.name(), side), |b| {
                run(b, &ens, seed, kind, &input)
            });
        }
    }
    group.finish();
}

fn solve(c: &mut Criterion) {
    per_size(
        c,
        "solve",
        |_, _| (),
        |b, ens, seed, kind, _| {
            b.iter(|| black_box(equilibrium(ens, seed, kind).unit_top_displacement()))
        },
    );
}

fn break_and_resolve(c: &mut Criterion) {
    per_size(
        c,
        "break_and_resolve",
        breaking_sequence,
        |b, ens, seed, kind, sequence| {
            // The last break ruptures the sample (no re-solve): leave it out.
            let usable = sequence.len() - 1;
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut eq = equilibrium(ens, seed, kind);
                let mut next = 0;
                for _ in 0..iters {
                    if next == usable {
                        eq = equilibrium(ens, seed, kind);
                        next = 0;
                    }
                    let start = Instant::now();
                    eq.break_springs(&[sequence[next]]).expect("solvable");
                    total += start.elapsed();
                    next += 1;
                }
                total
            })
        },
    );
}

fn strength(c: &mut Criterion) {
    per_size(
        c,
        "strength",
        |_, _| (),
        |b, ens, seed, kind, _| {
            b.iter_batched(
                || equilibrium(ens, seed, kind),
                |mut eq| black_box(critical_force(&mut eq).expect("solvable")),
                criterion::BatchSize::PerIteration,
            )
        },
    );
}

fn lifetime(c: &mut Criterion) {
    let mut group = c.benchmark_group("lifetime");
    group.sample_size(10);
    let side = 50;
    let ens = ensemble(side);
    let seed = spanning_seed(&ens);
    // ⟨τ⟩ of a few hundred steps at L = 50, Φ = 0.1.
    let load = ThermalLoad {
        force: 0.3,
        kt: 0.01,
        max_steps: None,
        criterion: Default::default(),
    };
    for dynamics in [Dynamics::Event, Dynamics::Stepped] {
        let label = match dynamics {
            Dynamics::Event => "event",
            Dynamics::Stepped => "stepped",
        };
        for kind in [BackendKind::Cholesky, BackendKind::CholeskyRefactor] {
            group.bench_function(
                BenchmarkId::new(format!("{}-{label}", kind.name()), side),
                |b| {
                    b.iter_batched(
                        || (equilibrium(&ens, seed, kind), ens.noise(seed)),
                        |(mut eq, mut noise)| {
                            black_box(
                                run_lifetime(&mut eq, load, dynamics, &mut noise)
                                    .expect("solvable"),
                            )
                        },
                        criterion::BatchSize::PerIteration,
                    )
                },
            );
        }
    }
    group.finish();
}

fn fibre_bundle(c: &mut Criterion) {
    let mut group = c.benchmark_group("bundle");
    group.sample_size(10);
    for fibres in [10_000, 100_000, 1_000_000] {
        let homogeneous = bundle(fibres, ThresholdLaw::Homogeneous);
        group.bench_function(BenchmarkId::new("lifetime-event", fibres), |b| {
            b.iter_batched(
                || {
                    (
                        equilibrium(&homogeneous, 0, BackendKind::Cholesky),
                        homogeneous.noise(0),
                    )
                },
                |(mut eq, mut noise)| {
                    black_box(
                        run_lifetime(&mut eq, BUNDLE_LOAD, Dynamics::Event, &mut noise)
                            .expect("solvable"),
                    )
                },
                criterion::BatchSize::PerIteration,
            )
        });
        let disordered = bundle(fibres, ThresholdLaw::Uniform(0.5));
        group.bench_function(BenchmarkId::new("strength-uniform-0.5", fibres), |b| {
            b.iter_batched(
                || equilibrium(&disordered, 0, BackendKind::Cholesky),
                |mut eq| black_box(critical_force(&mut eq).expect("solvable")),
                criterion::BatchSize::PerIteration,
            )
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    solve,
    break_and_resolve,
    strength,
    lifetime,
    fibre_bundle
);
criterion_main!(benches);
