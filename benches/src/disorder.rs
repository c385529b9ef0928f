//! Quasi-static runs under threshold disorder (`cargo xtask bench-report`): where the
//! updating Cholesky backend spends a run's breaks (the profile), and the same runs side
//! by side with FuseNetwork, a published C code for random fuse networks (CHOLMOD with a
//! rank-1 downdate per break), when its executable is present (`scripts/fusenetwork.sh`
//! builds it; nothing in the build needs it).
//!
//! The peer solves a diamond lattice of `S × S` bonds between bus bars, periodic
//! laterally, with `S(S − 1)/2` unknowns; thermofrac the square lattice of side `L`,
//! periodic, with `L² + 1`: the two are matched by their unknowns, `S` the even side
//! nearest `√2 L` ([`peer_side`]). The thresholds match
//! in law: the peer's uniform law on (0, 1] against `uniform:0.99` (on [0.01, 1.99],
//! twice the scale, which leaves the breaking sequence's statistics unchanged and
//! doubles `F_c`), its Weibull law of modulus 10 against `weibull:10`.

use crate::timing::{median, seconds};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;
use thermofrac_model::{
    Ensemble, LateralBoundary, Lattice, LinearBackend, MostLoadedSearch, PorosityEnsemble,
    ThresholdLaw,
};
use thermofrac_solvers::{BackendKind, CholeskySettings, SparseCholesky};

/// A threshold law both programs draw from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum PeerLaw {
    /// Uniform: the peer's on (0, 1], thermofrac's `uniform:0.99`.
    Uniform,
    /// Weibull of modulus 10 (scale 1) in both.
    Weibull10,
}

impl PeerLaw {
    /// thermofrac's law (the `--thresholds` value).
    pub fn thermofrac(self) -> &'static str {
        match self {
            Self::Uniform => "uniform:0.99",
            Self::Weibull10 => "weibull:10",
        }
    }

    /// The law in thermofrac's model.
    fn law(self) -> ThresholdLaw {
        match self {
            Self::Uniform => ThresholdLaw::Uniform(0.99),
            Self::Weibull10 => ThresholdLaw::Weibull(10.0),
        }
    }

    /// The peer's input line for the law (`0 b 0`: `U^(1/b)`; `1 m 0`: Weibull).
    fn peer_line(self) -> &'static str {
        match self {
            Self::Uniform => "0 1.0 0",
            Self::Weibull10 => "1 10 0",
        }
    }

    /// thermofrac's threshold scale over the peer's (`F_c` scales with it).
    pub fn scale(self) -> f64 {
        match self {
            Self::Uniform => 2.0,
            Self::Weibull10 => 1.0,
        }
    }

    /// How the tables name the law.
    pub fn label(self) -> &'static str {
        match self {
            Self::Uniform => "uniform",
            Self::Weibull10 => "Weibull 10",
        }
    }
}

/// The profiled runs: `(side, law)`.
pub const PROFILE_CASES: [(usize, PeerLaw); 4] = [
    (128, PeerLaw::Uniform),
    (256, PeerLaw::Uniform),
    (128, PeerLaw::Weibull10),
    (256, PeerLaw::Weibull10),
];

/// The updating backend in each of its orderings, as the profile and the side-by-side
/// runs measure it: `cholesky` (AMD) and `cholesky-nd` (nested dissection).
pub const UPDATING: [BackendKind; 2] = [BackendKind::Cholesky, BackendKind::CholeskyNd];

/// The timed side-by-side runs: `(side, law, runs)`, each run `runs` times per program,
/// alternating (the median is reported): [`PEER_REPEATS`] where a run takes seconds,
/// once where the peer's takes minutes (L = 256 under the uniform law).
pub const PEER_CASES: [(usize, PeerLaw, usize); 6] = [
    (64, PeerLaw::Uniform, PEER_REPEATS),
    (128, PeerLaw::Uniform, PEER_REPEATS),
    (256, PeerLaw::Uniform, 1),
    (128, PeerLaw::Weibull10, PEER_REPEATS),
    (256, PeerLaw::Weibull10, PEER_REPEATS),
    (512, PeerLaw::Weibull10, 1),
];

/// Runs of each program per timed case that takes seconds.
pub const PEER_REPEATS: usize = 3;

/// The statistics check: `(side, law, samples)` run by both programs.
pub const PEER_STATISTICS: [(usize, PeerLaw, usize); 2] =
    [(64, PeerLaw::Uniform, 16), (128, PeerLaw::Weibull10, 16)];

/// The master seed of the profiled and timed thermofrac runs (their sample 0).
const SEED: u64 = 2026;

/// The peer's side matched to thermofrac's side `side` by unknowns: the even `S`
/// nearest `√2 L` (`S(S − 1)/2 ≈ L²`).
pub fn peer_side(side: usize) -> usize {
    2 * (side as f64 * std::f64::consts::SQRT_2 / 2.0).round() as usize
}

/// The peer's unknowns at its side `s`.
pub fn peer_unknowns(s: usize) -> usize {
    s * (s - 1) / 2
}

/// The peer's seeds (its six MRG32k3a seeds, read from a file).
const PEER_SEEDS: &str = "12345 23456 34567 45678 56789 67890\n";

/// Where one disordered quasi-static run of the updating Cholesky backend spends its
/// time, and how much of the factor each break reads.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProfileRow {
    /// The backend: `cholesky` or `cholesky-nd`.
    #[serde(default = "cholesky")]
    pub backend: String,
    /// Lattice side (square, periodic, no porosity).
    pub side: usize,
    /// The threshold law.
    pub law: PeerLaw,
    /// Unknowns (the factor's columns).
    pub unknowns: u64,
    /// The factor's stored entries.
    pub factor_entries: u64,
    /// Breaks to rupture.
    pub breaks: u64,
    /// The whole run, the first factorisation included.
    pub seconds: f64,
    /// Of which factorising (the first and any refreshes) …
    pub factor_seconds: f64,
    /// … the rank-1 updates …
    pub update_seconds: f64,
    /// … and the search (the backward solves, bounds and picks).
    pub search_seconds: f64,
    /// Per break, the share of the factor's columns solved (a full backward solve
    /// solves each once) …
    pub columns_share: f64,
    /// … and of its entries read.
    pub entries_share: f64,
    /// Per break, the share of the factor's entries on the elimination-tree path of
    /// the spring found (see [`SparseCholesky::path_entries`]): the least an exact
    /// search over the factor must read, as a perfect bound would.
    #[serde(default)]
    pub least_entries_share: f64,
}

fn cholesky() -> String {
    BackendKind::Cholesky.name().into()
}

/// Profiles one run of `kind` (one of [`UPDATING`]) to rupture at `side` under `law`
/// (sample 0 of master seed 2026).
pub fn profile(kind: BackendKind, side: usize, law: PeerLaw) -> ProfileRow {
    let ensemble = disordered(side, law);
    let seed = ensemble.sample_seed(0);
    let mut network = ensemble.network(seed).expect("an intact network");
    let settings = CholeskySettings::DEFAULT.for_backend(kind);
    let mut backend = SparseCholesky::with_settings(Arc::clone(ensemble.system()), &settings)
        .expect("the backend accepts it");
    let start = Instant::now();
    backend.load(&network).expect("solvable");
    let (mut breaks, mut least) = (0u64, 0u64);
    while let Some((spring, _)) = backend
        .most_loaded_spring(&network, f64::INFINITY)
        .expect("solvable")
    {
        least += backend.path_entries(spring);
        let removal = network.break_springs(&[spring]);
        breaks += 1;
        if !network.is_spanning() {
            break;
        }
        if !removal.leaves_system_unchanged() {
            backend.remove(&network, &removal).expect("solvable");
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    let report = backend.report();
    let counts = backend.search_counts();
    let per_break = |v: u64, of: u64| v as f64 / (breaks.max(1) * of) as f64;
    ProfileRow {
        backend: kind.name().into(),
        side,
        law,
        unknowns: counts.columns,
        factor_entries: counts.factor_entries,
        breaks,
        seconds,
        factor_seconds: report.factor_time.as_secs_f64(),
        update_seconds: report.update_time.as_secs_f64(),
        search_seconds: report.solve_time.as_secs_f64(),
        columns_share: per_break(counts.columns_solved, counts.columns),
        entries_share: per_break(counts.entries_read, counts.factor_entries),
        least_entries_share: per_break(least, counts.factor_entries),
    }
}

/// The square periodic `side × side` lattice without pores, thresholds from `law`.
fn disordered(side: usize, law: PeerLaw) -> Ensemble {
    let lattice = Lattice::square(side, side, LateralBoundary::Periodic).expect("a valid side");
    Ensemble::homogeneous(Arc::new(lattice), 0.0, SEED, PorosityEnsemble::Redrawn)
        .and_then(|e| e.with_threshold_law(law.law()))
        .expect("a valid law")
}

/// One program's run of one case: its wall time (the whole process) and, per sample,
/// breaks to rupture and strength (thermofrac's `F_c`; the peer's peak current per unit
/// length).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Run {
    /// Wall time of the process.
    pub seconds: f64,
    /// Breaks to rupture per sample.
    pub breaks: Vec<u64>,
    /// Strength per sample.
    pub strength: Vec<f64>,
}

/// One timed case: the median run of each program.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PeerRow {
    /// Lattice side.
    pub side: usize,
    /// Threshold law.
    pub law: PeerLaw,
    /// The peer's runs' wall times, in order (each run just before thermofrac's).
    pub peer_seconds: Vec<f64>,
    /// thermofrac's runs' wall times, in order (`cholesky`, each just after the peer's) …
    pub thermofrac_seconds: Vec<f64>,
    /// … and `cholesky-nd`'s (each just after `cholesky`'s; the same breaks).
    #[serde(default)]
    pub thermofrac_nd_seconds: Vec<f64>,
    /// Breaks to rupture of the peer's sample …
    pub peer_breaks: u64,
    /// … and of thermofrac's.
    pub thermofrac_breaks: u64,
}

/// The statistics of both programs' samples in one case.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PeerStatistics {
    /// Lattice side.
    pub side: usize,
    /// Threshold law.
    pub law: PeerLaw,
    /// The peer's samples.
    pub peer: Run,
    /// thermofrac's samples.
    pub thermofrac: Run,
}

/// The report's disorder sections: the profile and the peer.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Disorder {
    /// The profiled runs.
    pub profile: Vec<ProfileRow>,
    /// The side-by-side runs.
    pub peer: PeerComparison,
}

/// The side-by-side runs, or why there are none.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum PeerComparison {
    /// The peer's executable was not found at this path.
    Absent(PathBuf),
    /// Measured.
    Measured {
        /// The timed cases.
        rows: Vec<PeerRow>,
        /// The statistics check.
        statistics: Vec<PeerStatistics>,
    },
}

/// Runs both programs (`peer`: FuseNetwork's `dia1P`; `thermofrac`: the command line)
/// through every timed case and the statistics check, in `work` (scratch files).
pub fn compare(peer: &Path, thermofrac: &Path, work: &Path) -> Result<PeerComparison, String> {
    if !peer.is_file() {
        return Ok(PeerComparison::Absent(peer.to_path_buf()));
    }
    std::fs::create_dir_all(work).map_err(|e| format!("{}: {e}", work.display()))?;
    let mut rows = Vec::new();
    for (side, law, runs) in PEER_CASES {
        eprintln!(
            "bench-report: FuseNetwork against thermofrac, L = {side}, {} …",
            law.label()
        );
        let (mut peer_seconds, mut thermofrac_seconds) = (Vec::new(), Vec::new());
        let mut thermofrac_nd_seconds = Vec::new();
        let (mut peer_breaks, mut thermofrac_breaks) = (0, 0);
        for _ in 0..runs {
            let p = run_peer(peer, work, peer_side(side), law, 1)?;
            let t = run_thermofrac(thermofrac, BackendKind::Cholesky, side, law, 1)?;
            let nd = run_thermofrac(thermofrac, BackendKind::CholeskyNd, side, law, 1)?;
            if nd.breaks != t.breaks {
                return Err(format!(
                    "cholesky-nd broke {:?} springs against cholesky's {:?} (L = {side})",
                    nd.breaks, t.breaks
                ));
            }
            peer_seconds.push(p.seconds);
            thermofrac_seconds.push(t.seconds);
            thermofrac_nd_seconds.push(nd.seconds);
            (peer_breaks, thermofrac_breaks) = (p.breaks[0], t.breaks[0]);
        }
        rows.push(PeerRow {
            side,
            law,
            peer_seconds,
            thermofrac_seconds,
            thermofrac_nd_seconds,
            peer_breaks,
            thermofrac_breaks,
        });
    }
    let mut statistics = Vec::new();
    for (side, law, samples) in PEER_STATISTICS {
        eprintln!(
            "bench-report: {samples} samples of each, L = {side}, {} …",
            law.label()
        );
        statistics.push(PeerStatistics {
            side,
            law,
            peer: run_peer(peer, work, peer_side(side), law, samples)?,
            thermofrac: run_thermofrac(thermofrac, BackendKind::Cholesky, side, law, samples)?,
        });
    }
    Ok(PeerComparison::Measured { rows, statistics })
}

/// One run of the peer: `samples` samples at its side `side` under `law`, from its
/// fixed seeds.
fn run_peer(
    peer: &Path,
    work: &Path,
    side: usize,
    law: PeerLaw,
    samples: usize,
) -> Result<Run, String> {
    let io = |e: std::io::Error| format!("{}: {e}", work.display());
    std::fs::write(work.join("seed.txt"), PEER_SEEDS).map_err(io)?;
    let _ = std::fs::remove_file(work.join("run.dat"));
    // Every line carries a comment: the peer's reader takes the rest of each line
    // after a file name as a comment, the next line when there is none.
    let input = format!(
        "{side} # size\n{samples} # samples\n{} # thresholds\n0 # diagnostics\n\
         1 run.log # diagnostics file\nrun.dat # output\n1 seed.txt # seeds\n",
        law.peer_line()
    );
    std::fs::write(work.join("run.inp"), input).map_err(io)?;
    let start = Instant::now();
    let status = Command::new(peer)
        .arg("run.inp")
        .current_dir(work)
        .output()
        .map_err(|e| format!("{}: {e}", peer.display()))?;
    let seconds = start.elapsed().as_secs_f64();
    // The peer exits 0 on a fatal error too and reports it only in its log.
    let output = std::fs::read_to_string(work.join("run.dat")).unwrap_or_default();
    let (breaks, strength) = peer_samples(&output);
    if !status.status.success() || breaks.len() != samples {
        let log = std::fs::read_to_string(work.join("run.log")).unwrap_or_default();
        return Err(format!(
            "FuseNetwork gave {} of {samples} samples (exit {}): {}",
            breaks.len(),
            status.status,
            log.lines().last().unwrap_or("")
        ));
    }
    Ok(Run {
        seconds,
        breaks,
        strength,
    })
}

/// The peer's samples in its output (a line `i j V I s` per broken bond, each sample
/// ended by `0 0 0 0 0`): breaks to rupture and the peak current of each.
fn peer_samples(output: &str) -> (Vec<u64>, Vec<f64>) {
    let (mut breaks, mut strength) = (Vec::new(), Vec::new());
    let (mut count, mut peak) = (0u64, 0.0f64);
    for line in output.lines().filter(|l| !l.starts_with('%')) {
        let fields: Vec<f64> = line
            .split_whitespace()
            .filter_map(|f| f.parse().ok())
            .collect();
        if fields.len() < 5 {
            continue;
        }
        if fields.iter().all(|&f| f == 0.0) {
            breaks.push(count);
            strength.push(peak);
            (count, peak) = (0, 0.0);
        } else {
            count += 1;
            peak = peak.max(fields[3]);
        }
    }
    (breaks, strength)
}

/// One run of thermofrac's command line: `strength` with the matching law, the
/// backend `kind`, one thread, `samples` samples of master seed 2026.
fn run_thermofrac(
    thermofrac: &Path,
    kind: BackendKind,
    side: usize,
    law: PeerLaw,
    samples: usize,
) -> Result<Run, String> {
    let start = Instant::now();
    let output = Command::new(thermofrac)
        .args([
            "strength",
            "--size",
            &side.to_string(),
            "--thresholds",
            law.thermofrac(),
        ])
        .args([
            "--samples",
            &samples.to_string(),
            "--seed",
            &SEED.to_string(),
        ])
        .args([
            "--backend",
            kind.name(),
            "--threads",
            "1",
            "--format",
            "json",
        ])
        .output()
        .map_err(|e| format!("{}: {e}", thermofrac.display()))?;
    let seconds = start.elapsed().as_secs_f64();
    if !output.status.success() {
        return Err(String::from_utf8_lossy(&output.stderr).into_owned());
    }
    let document: serde_json::Value =
        serde_json::from_slice(&output.stdout).map_err(|e| e.to_string())?;
    let samples = document["samples"].as_array().cloned().unwrap_or_default();
    Ok(Run {
        seconds,
        breaks: samples
            .iter()
            .filter_map(|s| s["breaks_to_rupture"].as_u64())
            .collect(),
        strength: samples
            .iter()
            .filter_map(|s| s["critical_force"].as_f64())
            .collect(),
    })
}

/// Mean and standard error.
fn mean_error(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, (var / n).sqrt())
}

/// The profile's table (Markdown).
pub fn profile_markdown(rows: &[ProfileRow], s: &mut String) {
    let _ = writeln!(
        s,
        "\n## Quasi-static runs under threshold disorder\n\nWhere a whole `strength` run of \
         `cholesky` (AMD ordering) and of `cholesky-nd` (nested dissection) spends its time under wide (uniform:0.99) and narrow (weibull:10) \
         threshold disorder, on the periodic square lattice without pores (sample 0 of \
         master seed 2026, one thread, in process): the factorisations, the rank-1 updates \
         and the search for each next break (its backward solves, bounds and picks), and \
         how much of the factor one break reads — a full backward solve reads every \
         column and entry once — against the least an exact search over the factor can \
         read: the entries on the elimination-tree path of the spring it finds (that \
         spring's elongation needs every column above it), which is what a perfect bound \
         would leave.\n"
    );
    let _ = writeln!(
        s,
        "| backend | L | thresholds | unknowns | factor entries | breaks | run | factorising | updates | search | per break | columns solved per break | entries read per break | least (the found spring's path) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let share = |t: f64| format!("{:.0}%", 100.0 * t / r.seconds);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1}% | {:.1}% | {:.1}% |",
            r.backend,
            r.side,
            r.law.thermofrac(),
            r.unknowns,
            r.factor_entries,
            r.breaks,
            seconds(r.seconds),
            share(r.factor_seconds),
            share(r.update_seconds),
            share(r.search_seconds),
            seconds(r.seconds / r.breaks.max(1) as f64),
            100.0 * r.columns_share,
            100.0 * r.entries_share,
            100.0 * r.least_entries_share
        );
    }
    let _ = writeln!(
        s,
        "\nThe search's bound is the discrete maximum principle: a subtree's change lies \
         within the hull of the change on its separator. Near a break that hull is about \
         1/d wide at distance d while elongations inside change by about 1/d², so under \
         wide disorder, where many springs sit close to the largest ratio, most subtrees \
         fail it and the search reads several times the least it could: a faster search \
         needs a bound on differences of the change (its gradient) rather than on its \
         values."
    );
}

/// The side-by-side section (Markdown).
pub fn peer_markdown(comparison: &PeerComparison, s: &mut String) {
    let _ = writeln!(
        s,
        "\n## Against FuseNetwork\n\nFuseNetwork (Shekhawat, Zapperi and Sethna, PRL 110, \
         185505 (2013): random fuse networks on a diamond lattice between bus bars, \
         periodic laterally, CHOLMOD with one rank-1 downdate per break), built by \
         `scripts/fusenetwork.sh` with Debian's CHOLMOD, against `thermofrac strength \
         --backend cholesky --threads 1` and the same with `--backend cholesky-nd` (the \
         same breaks: a nested-dissection ordering) on the square lattice of side L, matched by \
         unknowns (the peer's side S is the even side nearest √2 L: S(S − 1)/2 unknowns \
         against L² + 1), the same law of thresholds (the peer's uniform on (0, 1] against `uniform:0.99`, \
         Weibull of modulus 10 in both). Wall time of each whole process, the two \
         programs in turn, {PEER_REPEATS} runs each where a run takes seconds and one where \
         the peer's takes minutes (medians; every run in the JSON). The target is \
         thermofrac at least 5× faster.\n"
    );
    let (rows, statistics) = match comparison {
        PeerComparison::Absent(path) => {
            let _ = writeln!(
                s,
                "Not measured: no FuseNetwork executable at `{}` (build it with \
                 `scripts/fusenetwork.sh`, or point `FUSENETWORK` at it).",
                path.display()
            );
            return;
        }
        PeerComparison::Measured { rows, statistics } => (rows, statistics),
    };
    let _ = writeln!(
        s,
        "| L (S) | unknowns (FuseNetwork / thermofrac) | thresholds | runs | breaks (FuseNetwork / thermofrac) | FuseNetwork | cholesky | ratio | cholesky-nd | ratio | per break (FuseNetwork / cholesky / cholesky-nd) |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let (p, t) = (median(&r.peer_seconds), median(&r.thermofrac_seconds));
        let nd = (!r.thermofrac_nd_seconds.is_empty()).then(|| median(&r.thermofrac_nd_seconds));
        let per_break = |t: f64| seconds(t / r.thermofrac_breaks.max(1) as f64);
        let _ = writeln!(
            s,
            "| {} ({}) | {} / {} | {} | {} | {} / {} | {} | {} | {:.2}× | {} | {} | {} / {} / {} |",
            r.side,
            peer_side(r.side),
            peer_unknowns(peer_side(r.side)),
            r.side * r.side + 1,
            r.law.label(),
            r.peer_seconds.len(),
            r.peer_breaks,
            r.thermofrac_breaks,
            seconds(p),
            seconds(t),
            p / t,
            nd.map_or("—".into(), seconds),
            nd.map_or("—".into(), |nd| format!("{:.2}×", p / nd)),
            seconds(p / r.peer_breaks.max(1) as f64),
            per_break(t),
            nd.map_or("—".into(), per_break)
        );
    }
    let _ = writeln!(
        s,
        "\nThe same physics, not the same lattice: breaks to rupture and strength over \
         several samples of each (mean ± standard error; thermofrac's `F_c` divided by \
         its threshold scale, 2 for the uniform law; the peer's strength is its peak \
         current per unit length):\n"
    );
    let _ = writeln!(
        s,
        "| L (S) | thresholds | samples | breaks, FuseNetwork | breaks, thermofrac | strength, FuseNetwork | strength, thermofrac |\n|---|---|---|---|---|---|---|"
    );
    for st in statistics {
        let floats = |v: &[u64]| v.iter().map(|&b| b as f64).collect::<Vec<f64>>();
        let scaled: Vec<f64> = st
            .thermofrac
            .strength
            .iter()
            .map(|f| f / st.law.scale())
            .collect();
        let show = |(m, e): (f64, f64), digits: usize| format!("{m:.digits$} ± {e:.digits$}");
        let _ = writeln!(
            s,
            "| {} ({}) | {} | {} | {} | {} | {} | {} |",
            st.side,
            peer_side(st.side),
            st.law.label(),
            st.peer.breaks.len(),
            show(mean_error(&floats(&st.peer.breaks)), 0),
            show(mean_error(&floats(&st.thermofrac.breaks)), 0),
            show(mean_error(&st.peer.strength), 4),
            show(mean_error(&scaled), 4)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_peers_output_gives_each_samples_breaks_and_peak_current() {
        let output = "% a comment\n1 2 0.5 0.25 0\n3 4 0.6 0.75 0\n5 6 0.7 0.5 1\n0 0 0 0 0\n\
                      7 8 0.1 0.125 0\n0 0 0 0 0\n";
        assert_eq!(peer_samples(output), (vec![3, 1], vec![0.75, 0.125]));
        assert_eq!(peer_samples(""), (vec![], vec![]));
    }

    #[test]
    fn a_profiled_run_reads_less_than_a_full_solve_per_break() {
        // L = 32 with the peer's uniform law, in both orderings: the run breaks
        // hundreds of springs (the same ones), the search solves only part of the
        // factor per break, and never less than the path of the spring it finds.
        let rows = UPDATING.map(|kind| profile(kind, 32, PeerLaw::Uniform));
        for row in &rows {
            assert!(row.breaks > 100, "{row:?}");
            assert!(
                row.columns_share > 0.0 && row.columns_share < 1.0,
                "{row:?}"
            );
            assert!(
                row.least_entries_share > 0.0 && row.least_entries_share <= row.entries_share,
                "{row:?}"
            );
            assert!(row.entries_share < 1.0, "{row:?}");
            let parts = row.factor_seconds + row.update_seconds + row.search_seconds;
            assert!(parts <= row.seconds, "{row:?}");
        }
        assert_eq!(rows[0].breaks, rows[1].breaks);
        let mut md = String::new();
        profile_markdown(&rows, &mut md);
        assert!(
            md.contains("| cholesky | 32 | uniform:0.99 | 1025 |"),
            "{md}"
        );
        assert!(
            md.contains("| cholesky-nd | 32 | uniform:0.99 | 1025 |"),
            "{md}"
        );
    }

    #[test]
    fn the_peer_is_matched_by_unknowns() {
        // S = √2 L + ε with |ε| ≤ 1 gives S(S − 1)/2 = L² + √2 L (ε − 1/2) + O(1):
        // within about 2.2/L of L² + 1 (3.4% at L = 64).
        assert_eq!(peer_side(64), 90);
        for (side, _, _) in PEER_CASES {
            let s = peer_side(side);
            let ratio = peer_unknowns(s) as f64 / (side * side + 1) as f64;
            assert!(
                s.is_multiple_of(2) && (ratio - 1.0).abs() <= 2.2 / side as f64,
                "{side}: {s}, {ratio}"
            );
        }
    }

    #[test]
    fn without_the_peer_the_section_says_how_to_build_it() {
        let absent = Path::new("/nonexistent/dia1P");
        let comparison =
            compare(absent, Path::new("thermofrac"), Path::new("/nonexistent")).unwrap();
        let mut md = String::new();
        peer_markdown(&comparison, &mut md);
        assert!(
            md.contains("Not measured") && md.contains("scripts/fusenetwork.sh"),
            "{md}"
        );
    }
}
