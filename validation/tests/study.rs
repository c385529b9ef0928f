//! The committed fidelity numbers are what the current code gives: the small study
//! profile, recomputed here, equals `docs/src/fidelity-small.json` (written by
//! `cargo xtask study --small --docs` from the same code as `docs/src/fidelity.md`), and
//! likewise the 3D size study and `docs/src/fidelity-cubic-small.json`.

use thermofrac_validation::study::{StudyProfile, run};

#[test]
fn the_committed_small_study_is_what_the_code_gives() {
    let out = std::env::temp_dir().join(format!("thermofrac-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let study = run(&StudyProfile::small(), Some(2), &out).unwrap();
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
