//! The one parallel runner of the project: a thread pool whose workers each keep a
//! backend per ensemble ([`Backends`]), with a [`Progress`] observer. Command-line
//! runs, sweeps, calibrations and the validation all run their samples through it.
//!
//! [`Runner::run`] returns results in job order (identical whatever the thread count);
//! [`Runner::stream`] hands batches of finished results to a sink on the calling
//! thread as they complete (how a sweep stores them), and stops at the first error.

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use thermofrac_model::{Ensemble, LinearBackend, SolverError, SparsityPattern};
use thermofrac_solvers::{BackendKind, SystemSize};

/// Most results handed to a stream's sink at once.
pub const BATCH: usize = 256;

/// Watches a run's progress.
pub trait Progress: Sync {
    /// A run of `total` jobs, called `label`, starts.
    fn start(&self, label: &str, total: u64);
    /// `done` more jobs have finished.
    fn advance(&self, done: u64);
    /// The run has ended.
    fn finish(&self);
    /// A line for the person watching (what a run will do, what it did).
    fn message(&self, _text: &str) {}
    /// Whether the person watching asked the run to stop (Ctrl-C in a notebook): no
    /// job starts after it says so, and the run ends with [`Interrupted`].
    fn cancelled(&self) -> bool {
        false
    }
}

/// A run stopped because its [`Progress`] asked it to; the jobs already finished are
/// kept where the run keeps them (a sweep's store), the others were not started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("interrupted")]
pub struct Interrupted;

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _: &str, _: u64) {}
    fn advance(&self, _: u64) {}
    fn finish(&self) {}
}

/// A progress bar on stderr (drawn only when stderr is a terminal): jobs done, rate,
/// ETA; messages go to stderr.
#[derive(Debug)]
pub struct ProgressLine {
    bar: ProgressBar,
}

impl Default for ProgressLine {
    fn default() -> Self {
        Self {
            bar: ProgressBar::hidden(),
        }
    }
}

impl Progress for ProgressLine {
    fn start(&self, label: &str, total: u64) {
        self.bar
            .set_draw_target(indicatif::ProgressDrawTarget::stderr());
        self.bar.set_length(total);
        self.bar.set_position(0);
        self.bar.set_style(
            ProgressStyle::with_template(
                "{prefix:>24} [{elapsed_precise}] {bar:40} {pos}/{len} ({per_sec}, ETA {eta})",
            )
            .expect("static template"),
        );
        self.bar.set_prefix(label.to_string());
        self.bar.reset_elapsed();
    }

    fn advance(&self, done: u64) {
        self.bar.inc(done);
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }

    fn message(&self, text: &str) {
        eprintln!("{text}");
    }
}

/// A worker's backends, one per (ensemble, backend kind), reloaded sample after
/// sample so the symbolic analysis (and, for a fixed pattern, the factor) is not
/// repeated per sample.
#[derive(Default)]
pub struct Backends {
    kept: Vec<(Arc<SparsityPattern>, BackendKind, Box<dyn LinearBackend>)>,
}

impl Backends {
    /// A backend of `kind` (resolved for the ensemble's size) for `ensemble`: the one
    /// kept for it, or a new one.
    pub fn take(
        &mut self,
        kind: BackendKind,
        ensemble: &Ensemble,
    ) -> Result<Box<dyn LinearBackend>, SolverError> {
        let system = ensemble.system();
        let kind = kind.concrete(SystemSize::of(system));
        match self
            .kept
            .iter()
            .position(|(p, k, _)| Arc::ptr_eq(p, system) && *k == kind)
        {
            Some(i) => Ok(self.kept.swap_remove(i).2),
            None => kind.create(system),
        }
    }

    /// Keeps `backend` (of `kind`, last used on `ensemble`) for the next sample.
    pub fn keep(
        &mut self,
        kind: BackendKind,
        ensemble: &Ensemble,
        backend: Box<dyn LinearBackend>,
    ) {
        let system = ensemble.system();
        let kind = kind.concrete(SystemSize::of(system));
        self.kept.push((Arc::clone(system), kind, backend));
    }

    /// Runs `f` on a backend of `kind` for `ensemble` and keeps the backend it hands
    /// back.
    pub fn with<R, E: From<SolverError>>(
        &mut self,
        kind: BackendKind,
        ensemble: &Ensemble,
        f: impl FnOnce(Box<dyn LinearBackend>) -> Result<(R, Box<dyn LinearBackend>), E>,
    ) -> Result<R, E> {
        let backend = self.take(kind, ensemble)?;
        let (result, backend) = f(backend)?;
        self.keep(kind, ensemble, backend);
        Ok(result)
    }
}

/// Why a runner could not start.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot start {threads} worker threads: {reason}")]
pub struct RunnerError {
    /// Threads requested.
    pub threads: usize,
    /// Why.
    pub reason: String,
}

/// A thread pool for samples.
pub struct Runner {
    pool: rayon::ThreadPool,
}

impl Runner {
    /// A runner with `threads` workers (`None`: one per core).
    pub fn new(threads: Option<usize>) -> Result<Self, RunnerError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .map_err(|e| RunnerError {
                threads: threads.unwrap_or(0),
                reason: e.to_string(),
            })?;
        Ok(Self { pool })
    }

    /// Worker threads.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// `f` on every job in parallel, each worker with its own [`Backends`]; results in
    /// job order; an error (or [`Interrupted`], once `progress` is cancelled) stops
    /// the run and is returned.
    pub fn run<J, R, E>(
        &self,
        label: &str,
        jobs: &[J],
        progress: &dyn Progress,
        f: impl Fn(&J, &mut Backends) -> Result<R, E> + Sync,
    ) -> Result<Vec<R>, E>
    where
        J: Sync,
        R: Send,
        E: Send + From<Interrupted>,
    {
        progress.start(label, jobs.len() as u64);
        let out = self.pool.install(|| {
            jobs.par_iter()
                .map_init(Backends::default, |backends, job| {
                    if progress.cancelled() {
                        return Err(Interrupted.into());
                    }
                    let r = f(job, backends);
                    progress.advance(1);
                    r
                })
                .collect::<Result<Vec<R>, E>>()
        });
        progress.finish();
        out
    }

    /// `f` on every job in parallel; finished results reach `sink`, on the calling
    /// thread, in batches of at most [`BATCH`] in the order they complete. The first
    /// error of a job or of the sink stops the run (jobs not yet started are skipped)
    /// and is returned, after every batch already finished has reached the sink; so
    /// does a cancelled `progress`, with [`Interrupted`].
    pub fn stream<J, R, E>(
        &self,
        label: &str,
        jobs: &[J],
        progress: &dyn Progress,
        f: impl Fn(&J, &mut Backends) -> Result<R, E> + Sync,
        mut sink: impl FnMut(&[R]) -> Result<(), E>,
    ) -> Result<(), E>
    where
        J: Sync,
        R: Send,
        E: Send + From<Interrupted>,
    {
        progress.start(label, jobs.len() as u64);
        let abort = AtomicBool::new(false);
        let (sender, receiver) = mpsc::sync_channel::<Result<R, E>>(4 * BATCH);
        let mut failure: Option<E> = None;
        std::thread::scope(|scope| {
            let (abort, f, pool) = (&abort, &f, &self.pool);
            let worker = scope.spawn(move || {
                pool.install(|| {
                    jobs.par_iter().for_each_init(
                        || (sender.clone(), Backends::default()),
                        |(sender, backends), job| {
                            if abort.load(Ordering::Relaxed) {
                                return;
                            }
                            let result = if progress.cancelled() {
                                Err(Interrupted.into())
                            } else {
                                f(job, backends)
                            };
                            if sender.send(result).is_err() {
                                abort.store(true, Ordering::Relaxed);
                            }
                        },
                    );
                });
            });
            let mut batch = Vec::with_capacity(BATCH);
            while let Ok(first) = receiver.recv() {
                batch.clear();
                for result in std::iter::once(first).chain(receiver.try_iter().take(BATCH - 1)) {
                    match result {
                        Ok(r) => batch.push(r),
                        Err(e) => {
                            abort.store(true, Ordering::Relaxed);
                            failure.get_or_insert(e);
                        }
                    }
                }
                if let Err(e) = sink(&batch) {
                    abort.store(true, Ordering::Relaxed);
                    failure.get_or_insert(e);
                    break;
                }
                progress.advance(batch.len() as u64);
            }
            drop(receiver);
            worker.join().expect("sample workers do not panic");
        });
        progress.finish();
        failure.map_or(Ok(()), Err)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_job_order_whatever_the_threads() {
        let jobs: Vec<u64> = (0..200).collect();
        for threads in [1, 2, 3] {
            let runner = Runner::new(Some(threads)).unwrap();
            let out: Vec<u64> = runner
                .run("squares", &jobs, &Silent, |&j, _| {
                    Ok::<_, Interrupted>(j * j)
                })
                .unwrap();
            assert_eq!(out, jobs.iter().map(|j| j * j).collect::<Vec<_>>());
        }
    }

    #[test]
    fn a_stream_delivers_every_result_once_and_stops_at_an_error() {
        let runner = Runner::new(Some(2)).unwrap();
        let jobs: Vec<u64> = (0..1000).collect();
        let mut seen = Vec::new();
        runner
            .stream(
                "all",
                &jobs,
                &Silent,
                |&j, _| Ok::<_, Failed>(j),
                |b| {
                    assert!(b.len() <= BATCH);
                    seen.extend_from_slice(b);
                    Ok(())
                },
            )
            .unwrap();
        seen.sort_unstable();
        assert_eq!(seen, jobs);
        let e = runner.stream(
            "fails",
            &jobs,
            &Silent,
            |&j, _| {
                if j == 10 { Err(Failed::Job(j)) } else { Ok(j) }
            },
            |_| Ok(()),
        );
        assert_eq!(e, Err(Failed::Job(10)));
    }

    /// A test run's error: a job failed, or the run was interrupted.
    #[derive(Debug, PartialEq)]
    enum Failed {
        Job(u64),
        Interrupted,
    }

    impl From<Interrupted> for Failed {
        fn from(_: Interrupted) -> Self {
            Failed::Interrupted
        }
    }

    /// Cancels once `after` jobs have been reported done.
    struct CancelAfter {
        after: u64,
        done: std::sync::atomic::AtomicU64,
    }

    impl Progress for CancelAfter {
        fn start(&self, _: &str, _: u64) {}
        fn advance(&self, n: u64) {
            self.done.fetch_add(n, Ordering::SeqCst);
        }
        fn finish(&self) {}
        fn cancelled(&self) -> bool {
            self.done.load(Ordering::SeqCst) >= self.after
        }
    }

    #[test]
    fn a_cancelled_run_stops_starting_jobs_and_says_it_was_interrupted() {
        let runner = Runner::new(Some(2)).unwrap();
        let jobs: Vec<u64> = (0..10_000).collect();
        let started = std::sync::atomic::AtomicU64::new(0);
        let progress = CancelAfter {
            after: 50,
            done: Default::default(),
        };
        let out = runner.run("cancelled", &jobs, &progress, |&j, _| {
            started.fetch_add(1, Ordering::SeqCst);
            Ok::<_, Failed>(j)
        });
        assert_eq!(out, Err(Failed::Interrupted));
        // At most the jobs in flight on the two workers start after the 50th ends.
        assert!(started.load(Ordering::SeqCst) < 60);
        let mut kept = Vec::new();
        let progress = CancelAfter {
            after: 300,
            done: Default::default(),
        };
        let out = runner.stream(
            "cancelled",
            &jobs,
            &progress,
            |&j, _| Ok::<_, Failed>(j),
            |b| {
                kept.extend_from_slice(b);
                Ok(())
            },
        );
        assert_eq!(out, Err(Failed::Interrupted));
        // Every finished batch reached the sink; most jobs never ran.
        assert!(kept.len() >= 300 && kept.len() < jobs.len() / 2);
    }
}
