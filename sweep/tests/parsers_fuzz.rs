//! Mutation fuzzing of the two text formats a user hands the engine: sweep plans (TOML)
//! and lifetime data (CSV, read by `thermofrac fit`). Valid files are mutated at random
//! (seeded, so every run tries the same inputs) with extreme numbers, stray syntax,
//! deleted and repeated lines, flipped bytes and truncation. Whatever comes out, the
//! parser must answer — never panic — and an accepted input must satisfy what the rest
//! of the engine relies on; a refused one must name its file.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use thermofrac_analysis::data::{Defaults, StrengthLaw, read_csv};
use thermofrac_analysis::lifetime::fit_lifetimes;
use thermofrac_sweep::plan::MAX_PLAN_SAMPLES;
use thermofrac_sweep::{Plan, execute};

/// Tokens that have broken parsers before: extreme and special numbers, structure.
const TOKENS: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "-0.0",
    "nan",
    "inf",
    "-inf",
    "1e-320",
    "5e-324",
    "18446744073709551615",
    "18446744073709551616",
    "9223372036854775807",
    "8192",
    "0.5",
    "[]",
    "[1, 1]",
    "\"\"",
    "\n",
    "[grid]",
    "[load]",
    "=",
    ",",
    "\"fixed\"",
    "\"dense-lu\"",
    "force = [0.1]",
    "target = [1.0]",
    "kt = [0.0]",
    "\u{0}",
    "é",
    "\r\n",
    "#",
    "\"",
    "porosity,stress",
    ",,",
    "1,2,3,4,5,6,7,8",
];

/// One random mutation of `text`.
fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut bytes = text.as_bytes().to_vec();
    let at = |rng: &mut ChaCha8Rng, len: usize| rng.random_range(0..=len);
    match rng.random_range(0..7) {
        0 => {
            let i = at(rng, bytes.len());
            let token = TOKENS[rng.random_range(0..TOKENS.len())];
            bytes.splice(i..i, token.bytes());
        }
        1 => {
            let i = at(rng, bytes.len());
            let j = (i + rng.random_range(1..20)).min(bytes.len());
            bytes.drain(i..j);
        }
        2 => {
            // Replace a run of digits with a token.
            let starts: Vec<usize> = (0..bytes.len())
                .filter(|&i| {
                    bytes[i].is_ascii_digit() && (i == 0 || !bytes[i - 1].is_ascii_digit())
                })
                .collect();
            if let Some(&i) = starts.get(rng.random_range(0..starts.len().max(1))) {
                let j = (i..bytes.len())
                    .find(|&j| !bytes[j].is_ascii_digit() && bytes[j] != b'.')
                    .unwrap_or(bytes.len());
                let token = TOKENS[rng.random_range(0..TOKENS.len())];
                bytes.splice(i..j, token.bytes());
            }
        }
        3 => {
            let lines: Vec<&str> = text.lines().collect();
            let k = rng.random_range(0..lines.len());
            let mut out: Vec<&str> = lines.clone();
            out.insert(k, lines[k]);
            return out.join("\n") + "\n";
        }
        4 => {
            let lines: Vec<&str> = text.lines().collect();
            let k = rng.random_range(0..lines.len());
            let out: Vec<&str> = lines
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, l)| *l)
                .collect();
            return out.join("\n") + "\n";
        }
        5 => {
            if !bytes.is_empty() {
                let i = rng.random_range(0..bytes.len());
                bytes[i] = rng.random_range(0x20..0x7f);
            }
        }
        _ => {
            let i = at(rng, bytes.len());
            bytes.truncate(i);
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Up to `depth` mutations stacked on `seed`.
fn mutant(seed: &str, depth: usize, rng: &mut ChaCha8Rng) -> String {
    let mut text = seed.to_string();
    for _ in 0..rng.random_range(1..=depth) {
        text = mutate(&text, rng);
    }
    text
}

fn corpus(dir: &str, ext: &str) -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mut texts: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    texts.sort();
    texts.into_iter().map(|(_, t)| t).collect()
}

#[test]
fn mutated_plans_are_accepted_consistently_or_refused_by_name() {
    let mut seeds = corpus("../plans", "toml");
    seeds.push(include_str!("fixtures/tiny-lifetimes.toml").to_string());
    let mut rng = ChaCha8Rng::seed_from_u64(0x007f_11a5);
    let path = Path::new("mutant.toml");
    let (mut accepted, mut checked) = (0, 0);
    for _ in 0..4000 {
        let text = mutant(&seeds[rng.random_range(0..seeds.len())], 3, &mut rng);
        match Plan::parse(path, &text) {
            Err(e) => {
                assert_eq!(e.file, path);
                assert!(e.to_string().starts_with("mutant.toml: "), "{e}");
            }
            Ok(plan) => {
                accepted += 1;
                let n = plan.sample_count();
                assert!((1..=MAX_PLAN_SAMPLES).contains(&n), "{n} samples:\n{text}");
                assert_eq!(
                    Plan::parse(path, &text).unwrap().canonical(),
                    plan.canonical()
                );
                if plan.spec.grid.size.iter().all(|&s| s <= 24) && n <= 100_000 {
                    let points = plan.points();
                    assert_eq!(points.len() as u64 * plan.spec.samples, n);
                    let keys: std::collections::HashSet<_> =
                        points.iter().map(|p| &p.key).collect();
                    assert_eq!(keys.len(), points.len(), "point keys are distinct:\n{text}");
                    // Building every point's lattice and checking its backend answers too.
                    let _ = execute::check(&plan);
                    checked += 1;
                }
            }
        }
    }
    // The mutants must reach both sides, or the test would prove little.
    assert!(
        accepted > 200 && checked > 100,
        "{accepted} accepted, {checked} checked"
    );
}

#[test]
fn mutated_lifetime_files_are_read_soundly_or_refused_by_name() {
    let seeds = corpus("../examples", "csv");
    let dir = std::env::temp_dir().join(format!("thermofrac-csv-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let defaults = Defaults {
        solid_modulus: Some(2e10),
        strength_law: Some(StrengthLaw::Logarithmic { a: -5e7, b: -7.9e7 }),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0x00c5_f022);
    let mut accepted = 0;
    for i in 0..1500 {
        let text = mutant(&seeds[rng.random_range(0..seeds.len())], 3, &mut rng);
        let path = dir.join(format!("m{i}.csv"));
        std::fs::write(&path, &text).unwrap();
        match read_csv(&path, defaults) {
            Err(e) => assert!(
                e.to_string().starts_with(&path.display().to_string()),
                "{e}"
            ),
            Ok(data) => {
                accepted += 1;
                assert!(!data.observations.is_empty());
                for o in &data.observations {
                    assert!((0.0..0.5).contains(&o.porosity), "{o:?}");
                    assert!(o.stress > 0.0 && o.kt > 0.0 && o.modulus > 0.0, "{o:?}");
                    assert!(o.strength > o.stress && o.log_lifetime.is_finite(), "{o:?}");
                }
                // The fits answer on whatever was accepted (a result or an error).
                let _ = fit_lifetimes(&data.observations, data.units);
            }
        }
        std::fs::remove_file(&path).unwrap();
    }
    assert!(accepted > 200, "{accepted} accepted");
}
