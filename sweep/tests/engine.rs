//! The sweep engine through its library interface: shards and merges equal the whole
//! run whatever the thread count, resume skips what is stored, and foreign files and
//! changed plans are refused and left untouched. (`cli/tests/sweep.rs` tests the same
//! engine through the binary: kills, the Slurm script, messages and exit codes.)

use rusqlite::Connection;
use rusqlite::types::Value;
use std::path::{Path, PathBuf};
use thermofrac_sweep::export::{ExportFormat, export, status};
use thermofrac_sweep::merge::merge;
use thermofrac_sweep::store::sample_columns;
use thermofrac_sweep::{Plan, RunOptions, Shard, Store, StoreError, SweepError, run};

/// A lifetime plan with a target load (so calibration runs too): 16 points × 7.
const LIFETIME_PLAN: &str = include_str!("fixtures/tiny-lifetimes.toml");

fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("thermofrac-engine-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn plan(text: &str) -> Plan {
    Plan::parse(Path::new("tiny.toml"), text).unwrap()
}

fn options(threads: usize, shard: Shard) -> RunOptions<'static> {
    RunOptions {
        threads: Some(threads),
        shard,
        ..RunOptions::default()
    }
}

/// Every stored sample without its timings, ordered by point and replica.
fn results(db: &Path) -> Vec<Vec<Value>> {
    let table = Store::open(db).unwrap().samples().unwrap();
    let keep: Vec<usize> = table
        .columns
        .iter()
        .enumerate()
        .filter(|(_, c)| !sample_columns().any(|f| f.name == c.as_str() && f.timing()))
        .map(|(i, _)| i)
        .collect();
    assert!(keep.len() < table.columns.len(), "timings are left out");
    table
        .rows
        .iter()
        .map(|r| keep.iter().map(|&i| r[i].clone()).collect())
        .collect()
}

#[test]
fn shards_merge_to_the_whole_run_whatever_the_threads() {
    let dir = workdir("shards");
    let plan = plan(LIFETIME_PLAN);
    let whole = dir.join("whole.sqlite");
    let outcome = run(&plan, &whole, &options(1, Shard::ALL)).unwrap();
    assert_eq!((outcome.planned, outcome.written), (112, 112));
    // Running again stores nothing new.
    let again = run(&plan, &whole, &options(2, Shard::ALL)).unwrap();
    assert_eq!((again.already, again.written), (112, 0));

    let shards: Vec<PathBuf> = (1..=3)
        .map(|i| dir.join(format!("shard-{i}.sqlite")))
        .collect();
    let mut written = Vec::new();
    for (i, threads) in [(1, 2), (2, 1), (3, 3)] {
        let shard = Shard { index: i, count: 3 };
        let outcome = run(&plan, &shards[i as usize - 1], &options(threads, shard)).unwrap();
        assert!(outcome.written > 0 && outcome.written < 112);
        // A shard's own store is measured against its shard: complete.
        let status = status(&Store::open(&shards[i as usize - 1]).unwrap()).unwrap();
        let line = format!("stored: {0}/{0} (100.0%) — complete", outcome.written);
        assert!(status.contains(&line), "{status}");
        assert!(status.contains(&format!("holds shard {i}/3")), "{status}");
        written.push(outcome.written as usize);
    }
    // Two shards of three: the third is named missing.
    let merged = dir.join("merged.sqlite");
    let report = merge(&merged, &shards[..2]).unwrap();
    assert_eq!(report.missing, vec![Shard { index: 3, count: 3 }]);
    assert_eq!(report.stored.0 as usize, written[0] + written[1]);
    assert_eq!(report.stored.1, 112);
    let report = merge(&merged, &shards).unwrap();
    assert!(report.missing.is_empty());
    assert_eq!(report.stored, (112, 112));
    let added: Vec<usize> = report.inputs.iter().map(|i| i.count.added).collect();
    assert_eq!(added, vec![0, 0, written[2]]);
    // Merging again changes nothing, the run log included.
    let runs = Store::open(&merged).unwrap().runs().unwrap().len();
    assert_eq!(runs, 3);
    let report = merge(&merged, &shards).unwrap();
    assert!(report.inputs.iter().all(|i| i.count.added == 0));
    assert_eq!(Store::open(&merged).unwrap().runs().unwrap().len(), runs);
    assert_eq!(results(&merged), results(&whole));

    let store = Store::open(&merged).unwrap();
    let samples = export(&store, ExportFormat::Csv, false).unwrap();
    assert_eq!(samples.lines().count(), 1 + 112);
    let points = export(&store, ExportFormat::Csv, true).unwrap();
    assert_eq!(points.lines().count(), 1 + 16);
    assert!(points.lines().next().unwrap().contains("lifetime_mean"));
}

#[test]
fn foreign_files_and_changed_plans_are_refused_untouched() {
    let dir = workdir("foreign");
    let plan = plan(LIFETIME_PLAN);

    let corrupt = dir.join("corrupt.sqlite");
    let garbage = b"this is not a database, but somebody's data\n".repeat(200);
    std::fs::write(&corrupt, &garbage).unwrap();
    let e = run(&plan, &corrupt, &options(1, Shard::ALL)).unwrap_err();
    assert!(
        matches!(e, SweepError::Store(StoreError::Foreign { .. })),
        "{e}"
    );
    assert_eq!(std::fs::read(&corrupt).unwrap(), garbage);

    let foreign = dir.join("foreign.sqlite");
    Connection::open(&foreign)
        .unwrap()
        .execute_batch("CREATE TABLE t (x); INSERT INTO t VALUES (1);")
        .unwrap();
    let before = std::fs::read(&foreign).unwrap();
    let e = run(&plan, &foreign, &options(1, Shard::ALL)).unwrap_err();
    assert!(e.to_string().contains("application id"), "{e}");
    assert_eq!(std::fs::read(&foreign).unwrap(), before);

    // An SQLite file with nothing in it (what a kill during creation leaves) is taken.
    let blank = dir.join("blank.sqlite");
    Connection::open(&blank)
        .unwrap()
        .execute_batch("PRAGMA journal_mode = WAL;")
        .unwrap();
    assert_eq!(
        run(&plan, &blank, &options(2, Shard::ALL)).unwrap().written,
        112
    );

    // A changed plan is refused, unless replanned; unchanged points keep their samples.
    let changed = self::plan(&LIFETIME_PLAN.replace("kt = [0.01, 0.03]", "kt = [0.01]"));
    let e = run(&changed, &blank, &options(1, Shard::ALL)).unwrap_err();
    assert!(
        matches!(e, SweepError::Store(StoreError::PlanChanged { .. })),
        "{e}"
    );
    let replan = RunOptions {
        replan: true,
        ..options(1, Shard::ALL)
    };
    let outcome = run(&changed, &blank, &replan).unwrap();
    assert_eq!((outcome.planned, outcome.written), (56, 0));
    let status = status(&Store::open(&blank).unwrap()).unwrap();
    assert!(
        status.contains("also stored: 56 samples of points no longer in the plan"),
        "{status}"
    );
    // Samples of points no longer in the plan are sound, not damaged: they export.
    assert!(!status.contains("damaged"), "{status}");
    let store = Store::open_read_only(&blank).unwrap();
    let samples = export(&store, ExportFormat::Csv, false).unwrap();
    assert_eq!(samples.lines().count(), 1 + 112);
}

#[test]
fn readings_are_plan_axes_stored_with_each_sample() {
    let dir = workdir("readings");
    let text = r#"
observable = "lifetime"
samples = 3
seed = 2
[grid]
size = [6]
porosity = [0.2]
kt = [0.05]
pore_sites = ["all", "interior"]
criterion = ["two-sided", "one-sided"]
[load]
force = [0.3]
"#;
    let plan = plan(text);
    assert_eq!(plan.points().len(), 4);
    let db = dir.join("readings.sqlite");
    assert_eq!(
        run(&plan, &db, &options(2, Shard::ALL)).unwrap().written,
        12
    );
    let summary = export(&Store::open(&db).unwrap(), ExportFormat::Csv, true).unwrap();
    let mut rows = csv::Reader::from_reader(summary.as_bytes());
    let header = rows.headers().unwrap().clone();
    let at = |name: &str| header.iter().position(|h| h == name).unwrap();
    let seen: Vec<(String, String)> = rows
        .records()
        .map(|r| {
            let r = r.unwrap();
            (
                r[at("pore_sites")].to_string(),
                r[at("criterion")].to_string(),
            )
        })
        .collect();
    assert_eq!(
        seen,
        [
            ("all", "two-sided"),
            ("all", "one-sided"),
            ("interior", "two-sided"),
            ("interior", "one-sided")
        ]
        .map(|(a, b)| (a.to_string(), b.to_string()))
    );
    // The default readings add nothing to a point's key: plans written before the
    // readings existed keep their keys, seeds and stored samples.
    let points = plan.points();
    assert!(!points[0].key.contains("criterion") && !points[0].key.contains("pore_sites"));
    assert!(points[1].key.contains(";criterion=one-sided"));
    assert!(points[2].ensemble_key().contains(";pore_sites=interior"));
    // A criterion is a lifetime setting.
    let e = Plan::parse(
        Path::new("s.toml"),
        "observable = \"strength\"\nsamples = 1\nseed = 1\n[grid]\nsize = [4]\n\
         porosity = [0.0]\ncriterion = [\"one-sided\"]\n",
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("grid.criterion: only a lifetime plan"),
        "{e}"
    );
}

#[test]
fn older_stores_are_brought_up_to_date_with_their_samples_kept() {
    let dir = workdir("migrate");
    let plan = plan(LIFETIME_PLAN);
    let db = dir.join("v1.sqlite");
    run(&plan, &db, &options(2, Shard::ALL)).unwrap();
    // Cascades were not recorded before version 4: a migrated store holds nulls there.
    Connection::open(&db)
        .unwrap()
        .execute_batch(
            "UPDATE samples SET cascades = NULL, largest_cascade = NULL, rupture_cascade = NULL",
        )
        .unwrap();
    let before = results(&db);
    // Make it what an older thermofrac wrote: version 4 had no first-break column,
    // version 3 no stiffness column,
    // version 2 no bursts' or medium's columns, version 1 no readings' columns either.
    let version = || -> i64 {
        Connection::open(&db)
            .unwrap()
            .query_row("PRAGMA user_version", [], |r| r.get(0))
            .unwrap()
    };
    let downgrade = |to: i64| {
        let mut sql = String::from(
            "ALTER TABLE samples DROP COLUMN first_break_force;
             ALTER TABLE samples DROP COLUMN stiffness;
             ALTER TABLE samples DROP COLUMN cascades;
             ALTER TABLE samples DROP COLUMN largest_cascade;
             ALTER TABLE samples DROP COLUMN rupture_cascade;",
        );
        if to <= 2 {
            sql.push_str(
                "ALTER TABLE samples DROP COLUMN thresholds;
                 ALTER TABLE samples DROP COLUMN geometry;
                 ALTER TABLE samples DROP COLUMN bursts;
                 ALTER TABLE samples DROP COLUMN largest_burst;
                 ALTER TABLE samples DROP COLUMN rupture_burst;",
            );
        }
        if to <= 1 {
            sql.push_str(
                "ALTER TABLE samples DROP COLUMN pore_sites;
                 ALTER TABLE samples DROP COLUMN criterion;",
            );
        }
        sql.push_str(&format!("PRAGMA user_version = {to};"));
        Connection::open(&db).unwrap().execute_batch(&sql).unwrap();
    };
    downgrade(3);
    // Runs that open the same old store at once: one migrates, the others find it
    // done (none fails on a column added twice).
    let opened: Vec<bool> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..4)
            .map(|_| scope.spawn(|| Store::open(&db).is_ok()))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(opened, [true; 4]);
    assert_eq!(version(), 5);
    assert_eq!(results(&db), before, "the defaults fill the new columns");
    downgrade(2);
    assert_eq!(results(&db), before, "the defaults fill the new columns");
    assert_eq!(version(), 5);
    downgrade(1);
    let after = results(&db);
    assert_eq!(after, before, "the defaults fill the new columns");
    assert_eq!(version(), 5);
    // A resumed run finds every sample stored.
    let outcome = run(&plan, &db, &options(1, Shard::ALL)).unwrap();
    assert_eq!((outcome.already, outcome.written), (112, 0));
}

#[test]
fn a_refused_merge_writes_nothing() {
    let dir = workdir("refused-merge");
    let plan = plan(LIFETIME_PLAN);
    let shards: Vec<PathBuf> = (1..=2).map(|i| dir.join(format!("s{i}.sqlite"))).collect();
    for (i, db) in shards.iter().enumerate() {
        let shard = Shard {
            index: i as u64 + 1,
            count: 2,
        };
        run(&plan, db, &options(1, shard)).unwrap();
    }
    // A missing input: no output is created.
    let out = dir.join("out.sqlite");
    let e = merge(&out, &[shards[0].clone(), dir.join("missing.sqlite")]).unwrap_err();
    assert!(matches!(e, StoreError::Missing(_)), "{e}");
    assert!(!out.exists());
    // A conflict in the second input: a new output is not created, an existing one is
    // left as it was.
    let tampered = dir.join("tampered.sqlite");
    std::fs::copy(&shards[1], &tampered).unwrap();
    Connection::open(&tampered)
        .unwrap()
        .execute_batch("UPDATE samples SET lifetime = 12345.0 WHERE rowid = 1")
        .unwrap();
    let conflicted = [shards[1].clone(), tampered.clone()];
    let e = merge(&out, &conflicted).unwrap_err();
    assert!(e.to_string().contains("other results"), "{e}");
    assert!(!out.exists());
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.contains("merging")), "{names:?}");
    merge(&out, &shards[..1]).unwrap();
    let before = results(&out);
    let e = merge(&out, &conflicted).unwrap_err();
    assert!(e.to_string().contains("nothing was written"), "{e}");
    assert_eq!(results(&out), before);
    let e = merge(&out, &[shards[0].clone(), shards[0].clone()]).unwrap_err();
    assert!(e.to_string().contains("given twice"), "{e}");
}

#[test]
fn concurrent_runs_on_one_new_store_wait_for_each_other() {
    let dir = workdir("concurrent");
    let plan = plan(LIFETIME_PLAN);
    let whole = dir.join("whole.sqlite");
    run(&plan, &whole, &options(2, Shard::ALL)).unwrap();
    // Four runs started together on a file that does not exist yet: one creates the
    // store, the others wait for it; each ends with every sample stored, once.
    for round in 0..3 {
        let db = dir.join(format!("shared-{round}.sqlite"));
        let outcomes: Vec<_> = std::thread::scope(|scope| {
            let runs: Vec<_> = (0..4)
                .map(|_| scope.spawn(|| run(&plan, &db, &options(1, Shard::ALL))))
                .collect();
            runs.into_iter().map(|r| r.join().unwrap()).collect()
        });
        for outcome in outcomes {
            let outcome = outcome.unwrap_or_else(|e| panic!("round {round}: {e}"));
            assert_eq!(outcome.stored, 112, "the last line counts what is stored");
        }
        assert_eq!(results(&db), results(&whole));
    }
}

#[test]
fn threshold_laws_are_a_plan_axis_stored_with_each_sample() {
    let dir = workdir("thresholds");
    let text = r#"
observable = "strength"
samples = 4
seed = 3
[grid]
size = [8]
porosity = [0.0, 0.1]
thresholds = ["homogeneous", "gaussian:0.1"]
"#;
    let plan = plan(text);
    let points = plan.points();
    assert_eq!(points.len(), 4);
    // The default adds nothing to a key (old stores keep their samples).
    assert!(!points[0].key.contains("thresholds"));
    assert!(
        points[1]
            .ensemble_key()
            .ends_with(";thresholds=gaussian:0.1")
    );
    let db = dir.join("t.sqlite");
    run(&plan, &db, &options(2, Shard::ALL)).unwrap();
    let csv = export(&Store::open(&db).unwrap(), ExportFormat::Csv, true).unwrap();
    let mut rows = csv::Reader::from_reader(csv.as_bytes());
    let header = rows.headers().unwrap().clone();
    let at = |name: &str| header.iter().position(|h| h == name).unwrap();
    let laws: Vec<String> = rows
        .records()
        .map(|r| r.unwrap()[at("thresholds")].to_string())
        .collect();
    assert_eq!(
        laws,
        ["homogeneous", "gaussian:0.1", "homogeneous", "gaussian:0.1"]
    );
    // Homogeneous points equal a plan without the axis, sample for sample.
    let plain = self::plan(&text.replace("thresholds = [\"homogeneous\", \"gaussian:0.1\"]\n", ""));
    let plain_db = dir.join("plain.sqlite");
    run(&plain, &plain_db, &options(1, Shard::ALL)).unwrap();
    let strengths = |db: &Path, law: &str| -> Vec<Value> {
        Connection::open(db)
            .unwrap()
            .prepare("SELECT critical_force FROM samples WHERE thresholds = ?1 ORDER BY porosity, replica")
            .unwrap()
            .query_map([law], |r| r.get(0))
            .unwrap()
            .collect::<Result<_, _>>()
            .unwrap()
    };
    assert_eq!(
        strengths(&db, "homogeneous"),
        strengths(&plain_db, "homogeneous")
    );
    assert_ne!(
        strengths(&db, "gaussian:0.1"),
        strengths(&db, "homogeneous")
    );
    // A bad law in a plan names its key.
    let e = Plan::parse(
        Path::new("s.toml"),
        &text.replace("gaussian:0.1", "gaussian:-1"),
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("'gaussian:-1' is not allowed: it needs S ≥ 0"),
        "{e}"
    );
}

#[test]
fn stiffness_laws_are_a_plan_axis_stored_with_each_sample() {
    let dir = workdir("stiffness");
    let text = r#"
observable = "strength"
samples = 3
seed = 6
[grid]
size = [10]
porosity = [0.05]
stiffness = ["homogeneous", "two-phase:0.1,0.5"]
"#;
    let plan = plan(text);
    let points = plan.points();
    assert_eq!(points.len(), 2);
    assert!(!points[0].key.contains("stiffness"));
    assert!(
        points[1]
            .ensemble_key()
            .ends_with(";stiffness=two-phase:0.1,0.5")
    );
    let db = dir.join("k.sqlite");
    run(&plan, &db, &options(2, Shard::ALL)).unwrap();
    let conn = Connection::open(&db).unwrap();
    let moduli = |law: &str| -> Vec<f64> {
        conn.prepare("SELECT modulus FROM samples WHERE stiffness = ?1 ORDER BY replica")
            .unwrap()
            .query_map([law], |r| r.get(0))
            .unwrap()
            .collect::<Result<_, _>>()
            .unwrap()
    };
    let (unit, soft) = (moduli("homogeneous"), moduli("two-phase:0.1,0.5"));
    assert_eq!((unit.len(), soft.len()), (3, 3));
    // Half the springs at k = 0.1: E near √0.1 ≈ 0.32 (Keller–Dykhne), far below 1.
    assert!(soft.iter().all(|&e| e > 0.2 && e < 0.45), "{soft:?}");
    assert!(unit.iter().all(|&e| e > 0.8), "{unit:?}");
    // The homogeneous point equals a plan without the axis.
    let plain =
        self::plan(&text.replace("stiffness = [\"homogeneous\", \"two-phase:0.1,0.5\"]\n", ""));
    let plain_db = dir.join("plain.sqlite");
    run(&plain, &plain_db, &options(1, Shard::ALL)).unwrap();
    let plain_moduli: Vec<f64> = Connection::open(&plain_db)
        .unwrap()
        .prepare("SELECT modulus FROM samples ORDER BY replica")
        .unwrap()
        .query_map([], |r| r.get(0))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(plain_moduli, unit);
    // A bad law names its key and range; a bundle with stiffness disorder is refused
    // before a store exists.
    let e = Plan::parse(Path::new("k.toml"), &text.replace("0.1,0.5", "0,0.5")).unwrap_err();
    assert!(
        e.to_string().contains("'two-phase:0,0.5' is not allowed"),
        "{e}"
    );
    let bundle = self::plan(&format!("{text}geometry = [\"bundle\"]\n"));
    let bundle_db = dir.join("bundle.sqlite");
    let e = run(&bundle, &bundle_db, &options(1, Shard::ALL)).unwrap_err();
    assert!(
        e.to_string().contains("grid.stiffness") && e.to_string().contains("for the lattice"),
        "{e}"
    );
    assert!(!bundle_db.exists());
}

#[test]
fn geometry_is_a_plan_axis_with_its_own_sizes() {
    let dir = workdir("geometry");
    let text = r#"
observable = "strength"
samples = 3
seed = 4
[grid]
geometry = ["square", "bundle"]
size = [8]
porosity = [0.1]
thresholds = ["uniform:0.5"]
"#;
    let plan = plan(text);
    let points = plan.points();
    assert_eq!(points.len(), 2);
    assert!(!points[0].key.contains("geometry"));
    assert!(points[1].ensemble_key().contains(";geometry=bundle"));
    let db = dir.join("g.sqlite");
    run(&plan, &db, &options(2, Shard::ALL)).unwrap();
    let conn = Connection::open(&db).unwrap();
    let moduli: Vec<(String, f64)> = conn
        .prepare("SELECT geometry, modulus FROM samples ORDER BY point, replica")
        .unwrap()
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(moduli.len(), 6);
    // A bundle of 8 fibres with round(0.8) = 1 absent: E = 7/8 exactly.
    for (geometry, modulus) in &moduli[3..] {
        assert_eq!((geometry.as_str(), *modulus), ("bundle", 7.0 / 8.0));
    }
    assert!(moduli[..3].iter().all(|(g, _)| g == "square"));
    // A million fibres is a bundle's size, not a lattice's.
    let big = text.replace("size = [8]", "size = [1000000]");
    let e = Plan::parse(Path::new("g.toml"), &big).unwrap_err();
    assert!(
        e.to_string().contains("grid.size[0]: 1000000 is not allowed: it must be in [3, 8192] (a periodic square lattice)"),
        "{e}"
    );
    let bundle_only = big.replace("[\"square\", \"bundle\"]", "[\"bundle\"]");
    assert_eq!(
        Plan::parse(Path::new("g.toml"), &bundle_only)
            .unwrap()
            .sample_count(),
        3
    );
    // A thermal run of a million disordered fibres would follow each: refused.
    let thermal = bundle_only.replace("observable = \"strength\"", "observable = \"lifetime\"")
        + "kt = [0.01]\n[load]\nforce = [0.3]\n";
    let e = Plan::parse(Path::new("g.toml"), &thermal).unwrap_err();
    assert!(e.to_string().contains("takes at most 100000 fibres"), "{e}");
}

#[test]
fn the_cubic_lattice_is_a_plan_geometry() {
    let dir = workdir("cubic");
    let text = r#"
observable = "strength"
samples = 2
seed = 9
[grid]
geometry = ["square", "cubic"]
size = [5]
porosity = [0.0]
"#;
    let plan = plan(text);
    let points = plan.points();
    assert!(points[1].ensemble_key().contains(";geometry=cubic"));
    let db = dir.join("c.sqlite");
    run(&plan, &db, &options(2, Shard::ALL)).unwrap();
    let conn = Connection::open(&db).unwrap();
    let rows: Vec<(String, i64, f64)> = conn
        .prepare("SELECT geometry, unknowns, critical_force FROM samples ORDER BY point, replica")
        .unwrap()
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    // 5 × 5 + the bar, 5 × 5 × 5 + the bar; intact: F_c = 1 in both.
    assert_eq!(rows[0].1, 26);
    assert_eq!(rows[2].0, "cubic");
    assert_eq!(rows[2].1, 126);
    assert!(rows.iter().all(|r| (r.2 - 1.0).abs() < 1e-12), "{rows:?}");
    let e = Plan::parse(
        Path::new("c.toml"),
        &text.replace("size = [5]", "size = [2000]"),
    )
    .unwrap_err();
    assert!(e.to_string().contains("grid.size[0]"), "{e}");
}

#[test]
fn a_plan_is_checked_for_memory_before_any_lattice_is_built() {
    // An 8192² lattice alone takes gigabytes and tens of seconds to build: the plan's
    // check (what `sweep slurm` asks) builds none, and a run refuses it before it
    // builds one or creates the store.
    let huge = plan(
        "observable = \"strength\"\nsamples = 2\nseed = 1\n[grid]\nsize = [8, 8192]\nporosity = [0.0, 0.1]\n",
    );
    let started = std::time::Instant::now();
    thermofrac_sweep::execute::check(&huge).unwrap();
    let db = workdir("engine-memory").join("huge.sqlite");
    let Err(SweepError::Plan(e)) = run(&huge, &db, &options(2, Shard::ALL)) else {
        panic!("the plan is refused");
    };
    assert!(
        started.elapsed().as_secs_f64() < 5.0,
        "{:?}",
        started.elapsed()
    );
    assert_eq!(e.key, "grid.size");
    assert!(e.problem.contains("GiB of memory"), "{e}");
    assert!(!db.exists());
}
