//! The committed fidelity numbers are what the current code gives: the small study
//! profile, recomputed here, equals `docs/src/fidelity-small.json` (written by
//! `cargo xtask study --small --docs` from the same code as `docs/src/fidelity.md`), and
//! likewise the 3D size study and `docs/src/fidelity-cubic-small.json`.

use thermofrac_validation::study::{StudyProfile, run, run_side};

#[test]
fn the_committed_small_study_is_what_the_code_gives() {
    let out = std::env::temp_dir().join(format!("thermofrac-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    // One job-array task computes the large side's stages alone; the run collects them.
    let profile = StudyProfile::small();
    let large = profile.large[0].side;
    assert_eq!(run_side(&profile, large, Some(1), &out).unwrap(), 1);
    // A side in the large designs (at one porosity) and the strength-only sides.
    assert_eq!(run_side(&profile, 20, Some(1), &out).unwrap(), 2);
    assert!(out.join(format!("stages/small-size-{large}.json")).exists());
    let e = run_side(&profile, 7, Some(1), &out)
        .unwrap_err()
        .to_string();
    assert!(e.contains("side 7 is not in the small profile"), "{e}");
    let study = run(&profile, Some(2), &out).unwrap();
    let fresh = serde_json::to_value(&study).unwrap();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../docs/src/fidelity-small.json"
    );
    let committed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(
        fresh, committed,
        "docs/src/fidelity-small.json is stale: run `cargo xtask study --small --docs` (and the \
         full study for docs/src/fidelity.md)"
    );
    // A second run resumes from the stages the first kept, with the same result.
    let again = run(&StudyProfile::small(), Some(1), &out).unwrap();
    assert_eq!(serde_json::to_value(&again).unwrap(), committed);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn the_committed_small_cubic_study_is_what_the_code_gives() {
    let out = std::env::temp_dir().join(format!("thermofrac-cubic-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let study =
        thermofrac_validation::study::cubic::run(&StudyProfile::small(), Some(2), &out).unwrap();
    let fresh = serde_json::to_value(&study).unwrap();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../docs/src/fidelity-cubic-small.json"
    );
    let committed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(
        fresh, committed,
        "docs/src/fidelity-cubic-small.json is stale: run `cargo xtask study --small --only cubic \
         --docs` (and the full study for docs/src/fidelity-cubic.md)"
    );
    let sides: Vec<usize> = study.sides.iter().map(|s| s.side).collect();
    let designed: Vec<usize> = StudyProfile::small().cubic.iter().map(|d| d.side).collect();
    assert_eq!(sides, designed);
}
