//! `thermofrac`: the command-line front end of the simulator.

mod args;
mod failure;
mod fit;
mod out;
mod sweep;

use args::{Cli, Command, Common, Format};
use clap::Parser;
use failure::{Failure, bad_input};
use serde_json::json;
use std::io::Write as _;
use std::path::Path;
use std::process::ExitCode;
use thermofrac_analysis::figure::save_film;
use thermofrac_analysis::files::{Partial, PartialDirectory, refuse_existing};
use thermofrac_model::{Field, Geometry, ParameterError, ThermalParameters};
use thermofrac_solvers::BackendKind;
use thermofrac_sweep::batch::{
    Batch, BatchError, BatchEvents, Input, SampleEvents, Samples, refusal, thermal_parameters,
};
use thermofrac_sweep::{Observable, ProgressLine, output, trace};

fn main() -> ExitCode {
    // A file-size limit (`ulimit -f`) then fails the write that passes it, which is
    // named like any other failed write, instead of killing the process (SIGXFSZ's
    // default) with a half-written temporary file and no message.
    let _ = signal_hook::flag::register(
        signal_hook::consts::SIGXFSZ,
        std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false)),
    );
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        // Standard output closed by its reader: nothing more to say.
        Err(f) if f.code == 0 => ExitCode::SUCCESS,
        Err(f) => {
            // Not `eprintln!`, which panics when standard error cannot be written.
            let _ = writeln!(std::io::stderr(), "error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

fn execute(command: Command) -> Result<(), Failure> {
    match command {
        Command::Sweep { command } => sweep::execute(command),
        Command::Fit(args) => fit::execute(args),
        Command::Completions { shell } => {
            let mut script = Vec::new();
            let mut cli = <Cli as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut cli, "thermofrac", &mut script);
            out::print(&String::from_utf8_lossy(&script))
        }
        Command::Backends => {
            let lines: String = [BackendKind::Auto]
                .into_iter()
                .chain(BackendKind::CONCRETE)
                .map(|kind| format!("{:<10} {}\n", kind.name(), kind.description()))
                .collect();
            out::print(&lines)
        }
        Command::Modulus(common) => simulate(
            "modulus",
            &common,
            Observable::Modulus,
            json!({}),
            Files::None,
        ),
        Command::Strength(args) => {
            let observable = Observable::Strength {
                plastic_bound: args.plastic_bound,
            };
            let extra = json!({"plastic_bound": args.plastic_bound});
            simulate(
                "strength",
                &args.common,
                observable,
                extra,
                args.bursts.as_deref().map_or(Files::None, Files::Events),
            )
        }
        Command::Lifetime(args) => {
            let thermal = ThermalParameters::new(
                args.force,
                args.kt,
                args.dynamics,
                args.max_steps,
                args.criterion,
            )
            .map_err(|e| invalid(&args.common, e))?
            .with_noise_variance(args.noise_variance);
            let extra = thermal_parameters(&thermal, args.with_strength);
            let observable = Observable::Lifetime {
                thermal,
                with_strength: args.with_strength,
            };
            simulate(
                "lifetime",
                &args.common,
                observable,
                extra,
                match (
                    args.cascades.as_deref(),
                    args.trace.as_deref(),
                    args.film.as_deref(),
                    args.film_frames.as_deref(),
                ) {
                    (Some(path), ..) => Files::Events(path),
                    (None, Some(path), ..) => Files::Trace(path),
                    (None, None, None, None) => Files::None,
                    (None, None, gif, frames) => Files::Film { gif, frames },
                },
            )
        }
    }
}

/// Writes an events file after the results were printed: also when standard output
/// was closed by its reader (the file was asked for all the same), not after any other
/// failure.
fn after(
    printed: Result<(), Failure>,
    write: impl FnOnce() -> Result<(), Failure>,
) -> Result<(), Failure> {
    match printed {
        Err(f) if f.code != 0 => Err(f),
        printed => write().and(printed),
    }
}

/// A refused parameter as the command line names it.
fn invalid(common: &Common, e: ParameterError) -> Failure {
    bad_input(refusal(
        &e,
        &common.scenario(),
        &flag(common, Input::Field(e.field)),
    ))
}

/// The flag that sets an input.
fn flag(common: &Common, input: Input) -> String {
    match input {
        Input::Field(Field::Width) => common.width_flag().into(),
        _ => format!("--{}", input.name()),
    }
}

/// The batch a simulation command runs.
fn batch(common: &Common, observable: Observable) -> Batch {
    Batch {
        scenario: common.scenario(),
        seed: common.seed,
        backend: common.backend,
        observable,
        samples: match common.sample_seed {
            Some(seed) => Samples::Replay(seed),
            None => Samples::First(common.samples),
        },
        threads: common.threads.map(|t| t as usize),
    }
}

/// A batch that did not run, as the command line reports it.
fn batch_failure(common: &Common, e: BatchError) -> Failure {
    match e.refusal(&common.scenario(), |input| flag(common, input)) {
        Some(message) => bad_input(message),
        None => Failure {
            code: 1,
            message: e.to_string(),
        },
    }
}

/// Writes every burst (strength) or cascade (lifetime) of the batch's samples as CSV,
/// written whole: a row per event with its sample, `when` (the load of a burst, the step
/// of a cascade), size and whether it ruptured the sample.
fn write_events(events: &BatchEvents, observable: Observable, path: &Path) -> Result<(), Failure> {
    let (header, rows) = match observable {
        Observable::Lifetime { .. } => (
            "sample,seed,cascade,time,size,ruptures",
            event_rows(&events.cascades, |c| (c.time, c.size)),
        ),
        _ => (
            "sample,seed,burst,load,size,ruptures",
            event_rows(&events.bursts, |b| (b.load, b.size as u64)),
        ),
    };
    out::file(path, &format!("{header}\n{rows}"), &[])
}

/// The CSV rows of every sample's events, each given as `(when, size)`.
fn event_rows<E>(samples: &[SampleEvents<E>], row: impl Fn(&E) -> (f64, u64)) -> String {
    let mut text = String::new();
    for s in samples {
        for (k, event) in s.events.iter().enumerate() {
            let ruptures = s.ruptured && k + 1 == s.events.len();
            let (when, size) = row(event);
            text.push_str(&format!(
                "{},{},{k},{when:?},{size},{ruptures}\n",
                s.index, s.seed
            ));
        }
    }
    text
}

/// The files a simulation command writes besides its results.
#[derive(Clone, Copy)]
enum Files<'a> {
    None,
    /// The run's bursts or cascades (`--bursts`, `--cascades`).
    Events(&'a Path),
    /// The thermal runs' traces (`--trace`).
    Trace(&'a Path),
    /// A film of the first sample's run: an animated GIF (`--film`), its frames as
    /// SVG files in a new directory (`--film-frames`), or both.
    Film {
        gif: Option<&'a Path>,
        frames: Option<&'a Path>,
    },
}

/// Runs a simulation command's batch and prints its results; with `Files::Events`, the
/// same run's bursts or cascades are then written there; with `Files::Trace`, its traces
/// are written as it runs.
fn simulate(
    command: &str,
    common: &Common,
    observable: Observable,
    extra: serde_json::Value,
    files: Files<'_>,
) -> Result<(), Failure> {
    let batch = batch(common, observable);
    let progress = ProgressLine::default();
    let failed = |e| batch_failure(common, e);
    let (results, heard) = match files {
        Files::Events(_) => {
            let (results, heard) = batch.run_with_events(&progress).map_err(failed)?;
            (results, Some(heard))
        }
        Files::Trace(path) => {
            let traced = trace::run_traced(&batch, &progress, path, &[]);
            (traced.map_err(|e| trace_failure(common, e))?, None)
        }
        Files::Film { gif, frames } => {
            if common.geometry != Geometry::Square {
                return Err(bad_input(format!(
                    "--film draws the square lattice only, not the {} geometry",
                    common.geometry
                )));
            }
            if let Some(dir) = frames {
                // Before the run: a directory is never replaced.
                refuse_existing(dir).map_err(out::output_failure)?;
            }
            let (results, steps) = trace::run_filmed(&batch, &progress).map_err(failed)?;
            write_film(&batch, &results, &steps, (gif, frames))
                .map_err(|e| invalid(common, e))??;
            (results, None)
        }
        Files::None => (batch.run(&progress).map_err(failed)?, None),
    };
    let parameters = batch.parameters(&results, extra);
    let records = &results.records;
    let document = output::json_document(command, parameters, records);
    let printed = out::print(&match common.format {
        Format::Json => serde_json::to_string_pretty(&document).expect("json") + "\n",
        Format::Csv => output::csv(records),
        Format::Table => output::table(&document),
    });
    match (files, heard) {
        (Files::Events(path), Some(heard)) => {
            after(printed, || write_events(&heard, observable, path))
        }
        _ => printed,
    }
}

/// Frames of a film per run, and how long each is shown (the last held 1 s).
const FILM_FRAMES: usize = 40;
const FILM_FRAME_MS: u32 = 100;
const FILM_HOLD: usize = 10;

/// Writes the film of the batch's first sample (its network redrawn from its seed)
/// whole: as an animated GIF at `gif`, as SVG frames in the new directory `frames`.
fn write_film(
    batch: &Batch,
    results: &thermofrac_sweep::batch::BatchResults,
    steps: &[(
        thermofrac_model::TraceEvent,
        Vec<thermofrac_model::SpringId>,
    )],
    (gif, frames_dir): (Option<&Path>, Option<&Path>),
) -> Result<Result<(), Failure>, ParameterError> {
    let scenario = thermofrac_model::Scenario::new(batch.scenario)?;
    let ensemble = scenario.ensemble(batch.seed);
    let Some(initial) = results
        .records
        .first()
        .and_then(|r| ensemble.network(r.seed).ok())
    else {
        return Ok(Err(Failure {
            code: 1,
            message: "no sample to film".into(),
        }));
    };
    let frames = thermofrac_analysis::film::frames(
        &thermofrac_analysis::film::Run {
            initial: &initial,
            steps,
        },
        FILM_FRAMES,
    );
    let failed = |message| Failure { code: 1, message };
    let written = (|| {
        if let Some(path) = gif {
            let partial = Partial::new(path, &[], &[]).map_err(out::output_failure)?;
            save_film(&frames, partial.path(), FILM_FRAME_MS, FILM_HOLD).map_err(failed)?;
            partial.commit().map_err(out::output_failure)?;
        }
        if let Some(dir) = frames_dir {
            let partial = PartialDirectory::new(dir).map_err(out::output_failure)?;
            for frame in &frames {
                frame.save_svg(partial.path()).map_err(failed)?;
            }
            partial.commit().map_err(out::output_failure)?;
        }
        Ok(())
    })();
    Ok(written)
}

/// A traced batch that did not give its trace, as the command line reports it.
fn trace_failure(common: &Common, e: trace::TraceError) -> Failure {
    match e {
        trace::TraceError::Batch(e) => batch_failure(common, e),
        trace::TraceError::Output(e) => out::output_failure(e),
    }
}
