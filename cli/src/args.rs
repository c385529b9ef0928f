//! Command-line arguments. Values are checked by the model's parameter rules
//! (`thermofrac_model::parameters`) and named choices parsed by the model's own enums;
//! clap reports a bad value with the flag's name and the allowed range, exit code 2.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use thermofrac_model::parameters::{POROSITY, POSITIVE, TEMPERATURE};
use thermofrac_model::{
    BreakingCriterion, Dynamics, Geometry, LateralBoundary, Named, NoiseVariance, PoreSites,
    PorosityEnsemble, ScenarioSpec, StiffnessLaw, ThresholdLaw,
};
use thermofrac_solvers::BackendKind;
use thermofrac_sweep::Shard;
use thermofrac_sweep::export::ExportFormat;

/// A clap parser for one of the model's named enums: its names are the possible values.
fn named<T: Named + std::str::FromStr + Send + Sync + Clone>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(T::NAMES).map(|name| {
        name.parse::<T>()
            .unwrap_or_else(|_| unreachable!("clap admits only the listed names"))
    })
}

/// Thermally activated fracture of porous spring networks (Guarino & Ciliberto).
#[derive(Debug, Parser)]
#[command(name = "thermofrac", version = env!("THERMOFRAC_VERSION"), about, long_about = None)]
pub struct Cli {
    /// What to compute.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Young modulus E of each sample (E0 = 1 for the intact network).
    #[command(allow_negative_numbers = true)]
    Modulus(#[command(flatten)] Common),
    /// Critical force F_c of each sample (quasi-static breaking at k_BT = 0).
    #[command(allow_negative_numbers = true)]
    Strength(StrengthArgs),
    /// Thermal lifetime of each sample at constant load F0 and temperature k_BT.
    #[command(allow_negative_numbers = true)]
    Lifetime(LifetimeArgs),
    /// Fit eq. (3) and Pomeau's eq. (2) to lifetimes (a CSV file or a sweep database).
    Fit(FitArgs),
    /// List the linear-solver backends.
    Backends,
    /// Parameter sweeps from a TOML plan into an SQLite store (resumable, shardable).
    Sweep {
        /// What to do.
        #[command(subcommand)]
        command: SweepCommand,
    },
    /// Print a shell completion script (e.g. `thermofrac completions bash > thermofrac.bash`).
    Completions {
        /// The shell to complete for.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
}

/// The `sweep` subcommands.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Run a plan, or what of it is not yet stored, into its database.
    Run(SweepRunArgs),
    /// Show a database's plan, progress and runs.
    Status {
        /// The sweep database.
        db: PathBuf,
    },
    /// Write a database's samples (or per-point summary) as CSV or JSON.
    Export {
        /// The sweep database.
        db: PathBuf,
        /// Output format (JSON holds the plan, the samples and the per-point summary).
        #[arg(long, value_parser = named::<ExportFormat>(), default_value_t = ExportFormat::Csv)]
        format: ExportFormat,
        /// Write to this file instead of stdout.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// CSV: one row per point (mean, std, stderr) instead of one per sample.
        #[arg(long)]
        summary: bool,
    },
    /// Write an sbatch job-array script: one shard per task, each into its own database.
    Slurm(SlurmArgs),
    /// Merge shard databases of one plan into OUT (created if missing).
    Merge {
        /// The merged database.
        out: PathBuf,
        /// Shard databases.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
}

/// Options of `sweep run`.
#[derive(Debug, Clone, Args)]
pub struct SweepRunArgs {
    /// The plan (TOML).
    pub plan: PathBuf,
    /// The database (default: the plan's path with extension .sqlite).
    #[arg(long, value_name = "FILE")]
    pub db: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// Run only shard I of N (a deterministic 1/N of the samples).
    #[arg(long, value_name = "I/N", value_parser = clap::value_parser!(Shard))]
    pub shard: Option<Shard>,
    /// Adopt a changed plan for an existing database (samples of unchanged points are kept).
    #[arg(long)]
    pub replan: bool,
}

/// Options of `sweep slurm`.
#[derive(Debug, Clone, Args)]
pub struct SlurmArgs {
    /// The plan (TOML).
    pub plan: PathBuf,
    /// Array tasks, one shard each.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub array: u64,
    /// CPUs (worker threads) per task.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: u64,
    /// Wall-time limit per task, as sbatch takes it (e.g. 04:00:00).
    #[arg(long, value_name = "TIME")]
    pub time: Option<String>,
    /// Partition to submit to.
    #[arg(long, value_name = "NAME")]
    pub partition: Option<String>,
    /// Write the script to this file instead of stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// Output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A readable summary.
    Table,
    /// One JSON document: command, parameters, samples, summary.
    Json,
    /// A header and one row per sample.
    Csv,
}

/// The scenario's defaults, declared once in the model.
const DEFAULT: ScenarioSpec = ScenarioSpec::DEFAULT;

/// Options shared by every simulation command.
#[derive(Debug, Clone, Args)]
pub struct Common {
    /// Network geometry: the paper's `square` lattice, the equal-load-sharing fibre
    /// `bundle` (its `--size` is the number of fibres), or the 3D `cubic` lattice
    /// (`--size L`: L × L × L free nodes, load along the height).
    #[arg(long, value_parser = named::<Geometry>(), default_value_t = DEFAULT.geometry)]
    pub geometry: Geometry,
    /// Lattice side L (Lx = Ly = L; at least 3 with a periodic lateral boundary, at
    /// most 8192; cubic: Lx = Ly = Lz = L, at most 1024), or a bundle's fibres N (at
    /// most 10⁸).
    #[arg(long, value_name = "L", default_value_t = DEFAULT.width, value_parser = side,
          conflicts_with_all = ["width", "height"])]
    pub size: usize,
    /// Lattice width Lx (nodes per row); use with --height.
    #[arg(long, value_name = "LX", value_parser = side, requires = "height")]
    pub width: Option<usize>,
    /// Lattice height Ly (rows of nodes; cubic: the layers Lz, along the load); use
    /// with --width.
    #[arg(long, value_name = "LY", value_parser = side, requires = "width")]
    pub height: Option<usize>,
    /// Cubic only: the second lateral side Ly (with --width and --height; default
    /// --width).
    #[arg(long, value_name = "LY", value_parser = side, requires = "width",
          conflicts_with = "size")]
    pub depth: Option<usize>,
    /// Porosity Φ: fraction of springs absent before loading, in [0, 1).
    #[arg(long, value_name = "PHI", default_value_t = DEFAULT.porosity, allow_hyphen_values = true, value_parser = |s: &str| POROSITY.parse(s))]
    pub porosity: f64,
    /// Lateral boundary condition.
    #[arg(long, value_parser = named::<LateralBoundary>(), default_value_t = DEFAULT.lateral)]
    pub lateral: LateralBoundary,
    /// Number of samples (at least 1).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub samples: u64,
    /// Master seed; sample i uses its own seed derived from it.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Re-run one sample alone from the `seed` a previous run reported for it.
    #[arg(long, value_name = "SEED", conflicts_with = "samples")]
    pub sample_seed: Option<u64>,
    /// Linear-solver backend.
    #[arg(long, value_parser = named::<BackendKind>(), default_value_t = BackendKind::Auto)]
    pub backend: BackendKind,
    /// Worker threads (samples run in parallel; default: all cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Porosity ensemble: `redrawn` (a pattern per sample) or `fixed` (one pattern,
    /// drawn from --seed, for all samples; only the noise differs).
    #[arg(long, value_parser = named::<PorosityEnsemble>(), default_value_t = DEFAULT.ensemble)]
    pub ensemble: PorosityEnsemble,
    /// Which springs porosity may remove (a reading of the paper): `all` (bar springs
    /// included) or `interior` (springs between two free nodes only).
    #[arg(long, value_parser = named::<PoreSites>(), default_value_t = DEFAULT.pore_sites)]
    pub pore_sites: PoreSites,
    /// Breaking thresholds: `homogeneous` (f_c = 1), or drawn per spring and sample
    /// from `uniform:D` (on [1−D, 1+D]), `gaussian:S` (mean 1, sd S, > 0),
    /// `weibull:K` (shape K, scale 1) or `lognormal:S` (mean 1, ln f_c of sd S).
    #[arg(long, value_name = "LAW", default_value_t = DEFAULT.thresholds,
          value_parser = |s: &str| s.parse::<ThresholdLaw>())]
    pub thresholds: ThresholdLaw,
    /// Spring stiffnesses: `homogeneous` (k = 1), or drawn per spring and sample from
    /// `two-phase:H,P` (k = H with probability P, else 1) or `log-uniform:W`
    /// (ln k uniform on [−W, W]).
    #[arg(long, value_name = "LAW", default_value_t = DEFAULT.stiffness,
          value_parser = |s: &str| s.parse::<StiffnessLaw>())]
    pub stiffness: StiffnessLaw,
    /// The same as `--ensemble fixed` (the older spelling).
    #[arg(long, conflicts_with = "ensemble")]
    pub fixed_network: bool,
}

/// Options of `fit`.
#[derive(Debug, Clone, Args)]
#[command(group(clap::ArgGroup::new("source").required(true).args(["data", "db"])))]
pub struct FitArgs {
    /// Lifetimes as CSV: porosity, stress, lifetime, temperature (K) or kt; optional
    /// strength, modulus.
    pub data: Option<PathBuf>,
    /// A lifetime sweep's database instead of a CSV file (model units).
    #[arg(long, value_name = "FILE")]
    pub db: Option<PathBuf>,
    /// E_solid for E = (1 − 2Φ) E_solid when there is no modulus column (model units: 1).
    #[arg(long, value_name = "E", allow_hyphen_values = true, value_parser = |s: &str| POSITIVE.parse(s))]
    pub solid_modulus: Option<f64>,
    /// F_c(Φ) when there is no strength column: log:A,B (A + B ln Φ) or exp:F0,NU (F0 e^(−NU Φ)).
    #[arg(long, value_name = "LAW")]
    pub strength_law: Option<thermofrac_analysis::data::StrengthLaw>,
    /// Directory for fit.json and the figure (default: beside the data, STEM-fit for data STEM.csv).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Output format on stdout.
    #[arg(long, value_enum, default_value_t = FitFormat::Table)]
    pub format: FitFormat,
}

/// Output formats of `fit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FitFormat {
    /// A readable summary.
    Table,
    /// The fits as one JSON document.
    Json,
}

/// Options of `strength`.
#[derive(Debug, Clone, Args)]
pub struct StrengthArgs {
    /// Shared options.
    #[command(flatten)]
    pub common: Common,
    /// Also compute each sample's plastic-limit bound F_plastic ≥ F_c (max flow between
    /// the bars, a linear program) as `plastic_bound`.
    #[arg(long)]
    pub plastic_bound: bool,
    /// Also write every burst of every sample's quasi-static run to this CSV file
    /// (sample, seed, burst, load, size, ruptures), for histograms.
    #[arg(long, value_name = "FILE")]
    pub bursts: Option<PathBuf>,
}

/// Options of `lifetime`.
#[derive(Debug, Clone, Args)]
pub struct LifetimeArgs {
    /// Shared options.
    #[command(flatten)]
    pub common: Common,
    /// Per-column force F0 (> 0).
    #[arg(long, value_name = "F0", allow_hyphen_values = true, value_parser = |s: &str| POSITIVE.parse(s))]
    pub force: f64,
    /// Temperature k_BT, the variance of the force noise (≥ 0).
    #[arg(long, value_name = "KT", allow_hyphen_values = true, value_parser = |s: &str| TEMPERATURE.parse(s))]
    pub kt: f64,
    /// What the temperature is the variance of (a reading of the paper): `kt`
    /// (`⟨δ²⟩ = k_BT`) or `2kt` (`⟨δ²⟩ = 2k_BT`).
    #[arg(long, value_parser = named::<NoiseVariance>(), default_value_t = NoiseVariance::Kt)]
    pub noise_variance: NoiseVariance,
    /// Dynamics: `event` (exact event-driven sampling) or `stepped` (one Gaussian per
    /// intact spring per step).
    #[arg(long, value_parser = named::<Dynamics>(), default_value_t = Dynamics::Event)]
    pub dynamics: Dynamics,
    /// When the noise breaks a spring (a reading of the paper): `two-sided`
    /// (`|f + δ| > f_c`) or `one-sided` (`|f| + δ > f_c`).
    #[arg(long, value_parser = named::<BreakingCriterion>(), default_value_t = BreakingCriterion::TwoSided)]
    pub criterion: BreakingCriterion,
    /// Censor samples still intact after N steps (default: 1000000 for stepped, no cap for event).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub max_steps: Option<u64>,
    /// Also measure each sample's own F_c and E (on a copy of its network).
    #[arg(long)]
    pub with_strength: bool,
    /// Also write every cascade of every sample's thermal run to this CSV file
    /// (sample, seed, cascade, time, size, ruptures): each starts with a thermal break
    /// and takes the overload breaks after it, for histograms.
    #[arg(long, value_name = "FILE")]
    pub cascades: Option<PathBuf>,
    /// Also write every sample's trace to this CSV file, streamed as the runs go: a row
    /// for the state at load and one per step with breaks (sample, seed, time, thermal,
    /// overload, energy, largest_energy, strain, modulus, largest_ratio), for creep
    /// curves and acoustic-emission statistics (its cascades follow from it).
    #[arg(long, value_name = "FILE", conflicts_with = "cascades")]
    pub trace: Option<PathBuf>,
    /// Also write a film of the first sample's run to this animated GIF (square
    /// lattice): the network with springs turning blue as they break and the final
    /// crack black, beside its creep curve.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["cascades", "trace"])]
    pub film: Option<PathBuf>,
    /// Also write the film's frames as SVG files (frame_000.svg, …) into this new
    /// directory (alone or with --film; an existing one is refused, never replaced).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["cascades", "trace"])]
    pub film_frames: Option<PathBuf>,
}

/// A lattice side: a whole number in the allowed range, with a message that says which
/// way a refused one is out of it.
fn side(s: &str) -> Result<usize, String> {
    let text = s.trim();
    let most = thermofrac_model::geometry::MAX_FIBRES;
    match text.parse::<usize>() {
        // Each geometry checks its own range (a lattice side, a bundle's fibres).
        Ok(0) => Err(format!(
            "'{s}' is not allowed: a size is a positive whole number"
        )),
        Ok(v) if v > most => Err(format!("'{s}' is not allowed: it must be at most {most}")),
        Ok(v) => Ok(v),
        Err(_) if text.parse::<i128>().is_ok_and(|v| v < 0) || text.starts_with('-') => Err(
            format!("'{s}' is not allowed: a side is a positive whole number"),
        ),
        Err(_) if !text.is_empty() && text.bytes().all(|b| b.is_ascii_digit()) => {
            Err(format!("'{s}' is not allowed: it must be at most {most}"))
        }
        Err(_) => Err(format!("'{s}' is not a whole number")),
    }
}

impl Common {
    /// The scenario these flags give: `--size` (or `--width`, `--height` and `--depth`),
    /// the geometry, boundary, porosity and the disorder laws.
    pub fn scenario(&self) -> ScenarioSpec {
        let sized = ScenarioSpec::sized(self.geometry, self.size);
        let sides = match (self.width, self.height) {
            (Some(w), Some(h)) => sized.with_sides(w, h, self.depth),
            _ => sized,
        };
        ScenarioSpec {
            lateral: self.lateral,
            porosity: self.porosity,
            ensemble: self.porosity_ensemble(),
            pore_sites: self.pore_sites,
            thresholds: self.thresholds,
            stiffness: self.stiffness,
            ..sides
        }
    }

    /// Which flag set the width (for error messages).
    pub fn width_flag(&self) -> &'static str {
        if self.width.is_some() {
            "--width"
        } else {
            "--size"
        }
    }

    /// The porosity ensemble (`--fixed-network` is `--ensemble fixed`).
    pub fn porosity_ensemble(&self) -> PorosityEnsemble {
        if self.fixed_network {
            PorosityEnsemble::Fixed
        } else {
            self.ensemble
        }
    }
}
