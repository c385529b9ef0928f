//! `thermofrac`: the command-line front end of the simulator.

mod args;
mod fit;
mod output;
mod run;
mod sweep;

use args::{Cli, Command, Common, Format, STEPPED_DEFAULT_MAX_STEPS};
use clap::Parser;
use serde_json::json;
use std::process::ExitCode;
use std::sync::Arc;
use thermofrac_model::{Dynamics, Ensemble, Lattice, Pattern, ThermalLoad};
use thermofrac_solvers::BackendKind;

/// A failure with its exit code: 2 for bad input, 1 for a failed computation.
struct Failure {
    code: u8,
    message: String,
}

fn bad_input(message: String) -> Failure {
    Failure { code: 2, message }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

fn execute(command: Command) -> Result<(), Failure> {
    match command {
        Command::Sweep { command } => sweep::execute(command),
        Command::Fit(args) => fit::execute(args),
        Command::Backends => {
            for kind in [BackendKind::Auto].into_iter().chain(BackendKind::CONCRETE) {
                println!("{:<10} {}", kind.name(), kind.description());
            }
            Ok(())
        }
        Command::Modulus(common) => {
            simulate("modulus", &common, run::Observable::Modulus, json!({}))
        }
        Command::Strength(args) => simulate(
            "strength",
            &args.common,
            run::Observable::Strength {
                plastic_bound: args.plastic_bound,
            },
            json!({"plastic_bound": args.plastic_bound}),
        ),
        Command::Lifetime(args) => {
            let dynamics: Dynamics = args.dynamics.into();
            let max_steps = args.max_steps.or(match dynamics {
                Dynamics::Stepped => Some(STEPPED_DEFAULT_MAX_STEPS),
                Dynamics::Event => None,
            });
            let load = ThermalLoad {
                force: args.force,
                kt: args.kt,
                max_steps: max_steps.map(|m| m as f64),
            };
            let extra = json!({
                "force": args.force,
                "kt": args.kt,
                "dynamics": dynamics,
                "max_steps": max_steps,
                "with_strength": args.with_strength,
            });
            let observable = run::Observable::Lifetime {
                load,
                dynamics,
                with_strength: args.with_strength,
            };
            simulate("lifetime", &args.common, observable, extra)
        }
    }
}

fn simulate(
    command: &str,
    common: &Common,
    observable: run::Observable,
    extra: serde_json::Value,
) -> Result<(), Failure> {
    let (width, height) = common.dimensions();
    let lattice = Lattice::square(width, height, common.lateral.into()).map_err(|e| {
        let flag = if e.to_string().starts_with("Ly") {
            "--height"
        } else {
            common.width_flag()
        };
        bad_input(format!(
            "invalid value for {flag}: {e} ({} lateral boundary)",
            common.lateral_name()
        ))
    })?;
    let lattice = Arc::new(lattice);
    let pattern = if common.fixed_network {
        Pattern::Fixed
    } else {
        Pattern::Redrawn
    };
    let ensemble =
        Ensemble::homogeneous(Arc::clone(&lattice), common.porosity, common.seed, pattern)
            .map_err(|e| bad_input(format!("invalid value for --porosity: {e}")))?;
    let requested: BackendKind = common.backend.into();
    let backend = requested.resolve(ensemble.system().dofs());
    // Refuse a backend that cannot take this size before any work starts.
    backend
        .create(ensemble.system())
        .map_err(|e| bad_input(format!("invalid value for --backend: {e}")))?;
    let samples: Vec<(u64, u64)> = match common.sample_seed {
        Some(seed) => vec![(0, seed)],
        None => (0..common.samples)
            .map(|i| (i, ensemble.sample_seed(i)))
            .collect(),
    };
    let threads = common.threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |t| t as usize,
    );
    let records =
        run::run_samples(&ensemble, backend, observable, &samples, threads).map_err(|e| {
            Failure {
                code: 1,
                message: e.to_string(),
            }
        })?;
    let mut parameters = json!({
        "lattice": lattice.description(),
        "width": width,
        "height": height,
        "lateral": common.lateral_name(),
        "springs": lattice.spring_count(),
        "porosity": common.porosity,
        "absent_springs": thermofrac_model::porosity::absent_count(lattice.spring_count(), common.porosity).unwrap_or(0),
        "ensemble": pattern,
        "samples": samples.len(),
        "seed": common.seed,
        "sample_seed": common.sample_seed,
        "backend": backend.name(),
        "backend_requested": requested.name(),
        "threads": threads,
    });
    if let (Some(p), Some(e)) = (parameters.as_object_mut(), extra.as_object()) {
        p.extend(e.clone());
    }
    let document = output::json_document(command, parameters, &records);
    match common.format {
        Format::Json => println!("{}", serde_json::to_string_pretty(&document).expect("json")),
        Format::Csv => print!("{}", output::csv(&document)),
        Format::Table => print!("{}", output::table(&document)),
    }
    Ok(())
}
