//! A thermal run's trace (`lifetime --trace FILE`):
//! one CSV row per [`TraceEvent`] — the state at load, then every step with breaks —
//! with the sample's index and seed, written by one `TraceWriter` as the run reaches
//! each event, so that a long run's trace is streamed, never kept.

use crate::batch::{Batch, BatchError, BatchResults};
use crate::runner::Progress;
use crate::sample::RunListener;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use thermofrac_analysis::files::{OutputError, Partial};
use thermofrac_model::{RunObserver, SpringId, TraceEvent, TracedStep};
use thiserror::Error;

/// The header of a trace file: the columns of [`TraceEvent`] after the sample's.
pub const HEADER: &str =
    "sample,seed,time,thermal,overload,energy,largest_energy,strain,modulus,largest_ratio";

/// Writes one sample's trace events to `out` as CSV rows (no header), each as the run
/// reaches it; numbers in Rust's shortest round-trip form (`inf` after a rupture).
struct TraceWriter<W: Write> {
    /// The output, or the first error opening or writing it (the rest is dropped).
    out: io::Result<W>,
    index: u64,
    seed: u64,
}

impl<W: Write> TraceWriter<W> {
    /// A writer of sample `index` (drawn from `seed`) into `out`, which may have failed
    /// to open.
    fn opened(out: io::Result<W>, index: u64, seed: u64) -> Self {
        Self { out, index, seed }
    }

    /// The output, flushed, or the first error opening or writing it.
    fn finish(self) -> io::Result<W> {
        self.out.and_then(|mut out| out.flush().map(|()| out))
    }
}

impl<W: Write> RunObserver for TraceWriter<W> {
    fn event(&mut self, e: &TraceEvent, _broken: &[SpringId]) {
        let Ok(out) = &mut self.out else {
            return;
        };
        let written = writeln!(
            out,
            "{},{},{:?},{},{},{:?},{:?},{:?},{:?},{:?}",
            self.index,
            self.seed,
            e.time,
            e.thermal,
            e.overload,
            e.energy,
            e.largest_energy,
            e.strain,
            e.modulus,
            e.largest_ratio
        );
        if let Err(e) = written {
            self.out = Err(e);
        }
    }
}

impl<W: Write> RunListener for TraceWriter<W> {}

/// Why a traced batch did not give its trace file.
#[derive(Debug, Error)]
pub enum TraceError {
    /// The batch did not run.
    #[error(transparent)]
    Batch(#[from] BatchError),
    /// The trace file could not be written (an earlier file there is left as it was).
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The samples' part files of a trace being written, in a directory beside the target
/// (removed when dropped).
struct Parts(PathBuf);

impl Parts {
    fn file(&self, index: u64) -> PathBuf {
        self.0.join(format!("{index}.csv"))
    }
}

impl Drop for Parts {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `batch` (a lifetime batch) writing every sample's trace to `path` whole, in
/// sample order whatever the thread count: each sample streams its rows into a part
/// file of its own, which are joined under [`HEADER`] once every sample has finished
/// and renamed into place (never over one of `inputs`). One run of each sample.
pub fn run_traced(
    batch: &Batch,
    progress: &dyn Progress,
    path: &Path,
    inputs: &[&Path],
) -> Result<BatchResults, TraceError> {
    let partial = Partial::new(path, inputs, &[])?;
    let io_error = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let parts = Parts(partial.path().with_extension("parts"));
    let _ = std::fs::remove_dir_all(&parts.0);
    std::fs::create_dir(&parts.0).map_err(io_error)?;
    let opened = |index| File::create(parts.file(index)).map(BufWriter::new);
    let (results, writers) = batch.run_listened(progress, |index, seed| {
        TraceWriter::opened(opened(index), index, seed)
    })?;
    let mut joined = BufWriter::new(File::create(partial.path()).map_err(io_error)?);
    writeln!(joined, "{HEADER}").map_err(io_error)?;
    for (record, writer) in results.records.iter().zip(writers) {
        writer.finish().map_err(io_error)?;
        let mut part = File::open(parts.file(record.index)).map_err(io_error)?;
        io::copy(&mut part, &mut joined).map_err(io_error)?;
    }
    joined.flush().map_err(io_error)?;
    drop(joined);
    partial.commit()?;
    Ok(results)
}

/// Keeps a run's events and the springs each step broke, in memory (a film's run, a
/// trace for Python); when not `listening`, nothing.
pub struct KeptSteps {
    /// Whether to keep this run's events.
    pub listening: bool,
    /// The events so far, with their broken springs.
    pub steps: Vec<TracedStep>,
}

impl RunObserver for KeptSteps {
    fn listening(&self) -> bool {
        self.listening
    }
    fn event(&mut self, e: &TraceEvent, broken: &[SpringId]) {
        self.steps.push((*e, broken.to_vec()));
    }
}

impl RunListener for KeptSteps {}

/// Runs `batch` (a lifetime batch) keeping its first sample's events and broken springs,
/// for a film of that run (`lifetime --film`).
pub fn run_filmed(
    batch: &Batch,
    progress: &dyn Progress,
) -> Result<(BatchResults, Vec<TracedStep>), BatchError> {
    let (results, mut listeners) = batch.run_listened(progress, |index, _| KeptSteps {
        listening: index == 0,
        steps: Vec::new(),
    })?;
    let steps = std::mem::take(&mut listeners[0].steps);
    Ok((results, steps))
}
