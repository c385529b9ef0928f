//! The sweep store: one SQLite file (WAL mode) holding the plan, one row per completed
//! sample, the calibrations of relative and target loads, and a log of runs.
//!
//! A file is ours when its `application_id` is [`APPLICATION_ID`]; any other file
//! (another application's database, a corrupt file) is refused before anything is
//! written to it. Samples are keyed by `(point_key, replica)`, so a sample is stored at
//! most once whatever the runs, shards and merges.

use crate::plan::{Plan, Point};
use crate::sample::SampleRecord;
use crate::schema::{FieldSpec, PLAIN, POINT, to_sql};
use rusqlite::types::Value;
use rusqlite::{Connection, OpenFlags, OptionalExtension, params};
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// `PRAGMA application_id` of a thermofrac store ("TFRC").
pub const APPLICATION_ID: i64 = 0x5446_5243;
/// `PRAGMA user_version`: the schema's version. Version 1 (before the readings'
/// columns) is brought up to date when opened.
const SCHEMA_VERSION: i64 = 2;

/// What turns a version-1 store into a version-2 one: the readings' columns, with the
/// defaults every version-1 sample was run with.
const MIGRATE_FROM_1: &str = "BEGIN;
    ALTER TABLE samples ADD COLUMN pore_sites TEXT NOT NULL DEFAULT 'all';
    ALTER TABLE samples ADD COLUMN criterion TEXT;
    UPDATE samples SET criterion = 'two-sided' WHERE observable = 'lifetime';
    PRAGMA user_version = 2;
    COMMIT;";

/// A store that cannot be used.
#[derive(Debug, Error)]
pub enum StoreError {
    /// The file is not a thermofrac store (or is damaged).
    #[error("{path}: not a thermofrac sweep database ({reason}); it was left untouched")]
    Foreign {
        /// The file.
        path: PathBuf,
        /// What was found.
        reason: String,
    },
    /// The file does not exist.
    #[error("{0}: no such sweep database")]
    Missing(PathBuf),
    /// The plan differs from the stored one.
    #[error(
        "{path} holds the samples of another plan (stored from {stored}); refusing to mix them: \
         run with --replan to adopt the new plan (samples of points both plans share are kept), \
         or give another --db"
    )]
    PlanChanged {
        /// The store.
        path: PathBuf,
        /// Where the stored plan came from.
        stored: String,
    },
    /// Two stores disagree.
    #[error("{path}: {problem}")]
    Mismatch {
        /// The store at fault.
        path: PathBuf,
        /// What differs.
        problem: String,
    },
    /// SQLite failed.
    #[error("{path}: {source}")]
    Sqlite {
        /// The store.
        path: PathBuf,
        /// The error.
        source: rusqlite::Error,
    },
}

crate::record! {
    /// The columns of a stored sample that say which sample it is: its point's
    /// identity and parameters, and the load it was given. A stored row is these,
    /// then the stored fields of its [`SampleRecord`].
    #[derive(Debug, Clone, PartialEq)]
    pub struct StoredPoint {
        /// The point's identity: every parameter and setting its samples depend on.
        point_key: String => ("TEXT NOT NULL", PLAIN),
        /// The replica.
        replica: u64 => ("INTEGER NOT NULL", PLAIN),
        /// The point's index in the plan's order.
        point: usize => ("INTEGER NOT NULL", POINT),
        /// The plan's observable.
        observable: &'static str => ("TEXT NOT NULL", POINT),
        /// Lattice side `L`.
        size: usize => ("INTEGER NOT NULL", POINT),
        /// Lateral boundary.
        lateral: &'static str => ("TEXT NOT NULL", POINT),
        /// Porosity `Φ`.
        porosity: f64 => ("REAL NOT NULL", POINT),
        /// Porosity ensemble.
        ensemble: &'static str => ("TEXT NOT NULL", POINT),
        /// The backend the plan asked for.
        backend_requested: &'static str => ("TEXT NOT NULL", POINT),
        /// Dynamics (lifetime points).
        dynamics: Option<&'static str> => ("TEXT", POINT),
        /// Temperature `k_BT` (lifetime points).
        kt: Option<f64> => ("REAL", POINT),
        /// How the load is given: force, relative or target (lifetime points).
        load_kind: Option<&'static str> => ("TEXT", POINT),
        /// The load's value in that form (lifetime points).
        load_value: Option<f64> => ("REAL", POINT),
        /// The `F0` applied (lifetime points).
        force: Option<f64> => ("REAL", PLAIN),
        /// `⟨F_c⟩` that set a relative or target load.
        reference_critical_force: Option<f64> => ("REAL", PLAIN),
        /// `⟨E⟩` that set a relative or target load.
        reference_modulus: Option<f64> => ("REAL", PLAIN),
    }
}

crate::record! {
    /// The readings of the paper a stored sample was run with (MODEL.md, "Readings of
    /// the paper"): the last columns of a stored row, added in schema version 2.
    #[derive(Debug, Clone, PartialEq)]
    pub struct StoredReadings {
        /// Which springs porosity may remove.
        pore_sites: &'static str => ("TEXT NOT NULL DEFAULT 'all'", POINT),
        /// When the noise breaks a spring (lifetime points).
        criterion: Option<&'static str> => ("TEXT", POINT),
    }
}

/// Columns of the `samples` table, in order: a [`StoredPoint`], the stored fields of a
/// [`SampleRecord`], then [`StoredReadings`].
pub fn sample_columns() -> impl Iterator<Item = &'static FieldSpec> {
    StoredPoint::FIELDS
        .iter()
        .chain(SampleRecord::FIELDS.iter().filter(|f| f.stored()))
        .chain(StoredReadings::FIELDS)
}

/// The columns that describe a point, in the order a summary export gives them.
pub fn point_columns() -> impl Iterator<Item = &'static FieldSpec> {
    StoredPoint::FIELDS
        .iter()
        .chain(StoredReadings::FIELDS)
        .filter(|f| f.describes_point())
}

/// Columns of the `calibrations` table.
const CALIBRATION_COLUMNS: [(&str, &str); 6] = [
    ("calibration_key", "TEXT NOT NULL PRIMARY KEY"),
    ("runs", "INTEGER NOT NULL"),
    ("mean_critical_force", "REAL NOT NULL"),
    ("stderr_critical_force", "REAL NOT NULL"),
    ("mean_modulus", "REAL NOT NULL"),
    ("broken_at_start", "INTEGER NOT NULL"),
];

/// The measured `⟨F_c⟩` and `⟨E⟩` of one ensemble, for relative and target loads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Strength runs.
    pub runs: u64,
    /// `⟨F_c⟩` (samples broken at start count as 0).
    pub mean_critical_force: f64,
    /// Its standard error.
    pub stderr_critical_force: f64,
    /// `⟨E⟩`.
    pub mean_modulus: f64,
    /// Runs broken at start.
    pub broken_at_start: u64,
}

/// One completed sample, ready to store.
#[derive(Debug, Clone)]
pub struct SampleRow {
    /// Its point.
    pub point: Point,
    /// Its replica.
    pub replica: u64,
    /// The plan's observable.
    pub observable: &'static str,
    /// `F0` of a lifetime sample.
    pub force: Option<f64>,
    /// `⟨F_c⟩` and `⟨E⟩` that set a relative or target load.
    pub reference: Option<Calibration>,
    /// Its results.
    pub record: SampleRecord,
}

impl SampleRow {
    /// Its identity, parameters and load.
    pub fn stored_point(&self) -> StoredPoint {
        let p = &self.point;
        let t = p.thermal.as_ref();
        StoredPoint {
            point_key: p.key.clone(),
            replica: self.replica,
            point: p.index,
            observable: self.observable,
            size: p.size,
            lateral: p.lateral.name(),
            porosity: p.porosity,
            ensemble: p.ensemble.name(),
            backend_requested: p.backend.name(),
            dynamics: t.map(|t| t.dynamics.name()),
            kt: t.map(|t| t.kt),
            load_kind: t.map(|t| t.load_kind.name()),
            load_value: t.map(|t| t.load_value),
            force: self.force,
            reference_critical_force: self.reference.map(|c| c.mean_critical_force),
            reference_modulus: self.reference.map(|c| c.mean_modulus),
        }
    }

    /// The readings it was run with.
    pub fn stored_readings(&self) -> StoredReadings {
        StoredReadings {
            pore_sites: self.point.pore_sites.name(),
            criterion: self.point.thermal.map(|t| t.criterion.name()),
        }
    }

    /// The values of [`sample_columns`], in order.
    fn values(&self) -> Vec<Value> {
        let stored = SampleRecord::FIELDS
            .iter()
            .zip(self.record.cells())
            .filter(|(f, _)| f.stored());
        StoredPoint::FIELDS
            .iter()
            .zip(self.stored_point().cells())
            .chain(stored)
            .chain(
                StoredReadings::FIELDS
                    .iter()
                    .zip(self.stored_readings().cells()),
            )
            .map(|(f, v)| to_sql(v.as_ref(), f.sql))
            .collect()
    }
}

/// Everything in a store's `samples` table.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows, ordered by point and replica.
    pub rows: Vec<Vec<Value>>,
}

/// What a merge did with one input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MergeCount {
    /// New samples copied.
    pub added: usize,
    /// Samples already present (identical results), dropped.
    pub duplicates: usize,
}

/// A run in the store's log.
#[derive(Debug, Clone, PartialEq)]
pub struct RunLog {
    /// When it started, `YYYY-MM-DD HH:MM:SS UTC`.
    pub started: String,
    /// How long it ran, if it finished (s).
    pub seconds: Option<f64>,
    /// `I/N`, or `all`.
    pub shard: String,
    /// Worker threads.
    pub threads: u64,
    /// Samples it stored.
    pub written: u64,
}

/// An open store.
pub struct Store {
    conn: Connection,
    path: PathBuf,
}

fn now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// Wraps an SQLite error with the store's path.
fn sqlite_error(path: &Path) -> impl Fn(rusqlite::Error) -> StoreError + Copy + '_ {
    move |source| StoreError::Sqlite {
        path: path.to_path_buf(),
        source,
    }
}

impl Store {
    fn sqlite(&self) -> impl Fn(rusqlite::Error) -> StoreError + '_ {
        sqlite_error(&self.path)
    }

    /// Opens an existing store (read and write), refusing a file that is not one.
    pub fn open(path: &Path) -> Result<Self, StoreError> {
        if !path.is_file() {
            return Err(StoreError::Missing(path.to_path_buf()));
        }
        let store = Self::connect(path, OpenFlags::SQLITE_OPEN_READ_WRITE)?;
        match store.identity()? {
            (APPLICATION_ID, SCHEMA_VERSION) => Ok(store),
            (APPLICATION_ID, 1) => {
                store
                    .conn
                    .execute_batch(MIGRATE_FROM_1)
                    .map_err(store.sqlite())?;
                Ok(store)
            }
            (APPLICATION_ID, v) => Err(StoreError::Foreign {
                path: path.to_path_buf(),
                reason: format!(
                    "schema version {v}, this thermofrac reads version {SCHEMA_VERSION}"
                ),
            }),
            (0, _) if store.is_empty()? => Err(StoreError::Foreign {
                path: path.to_path_buf(),
                reason: "an empty database with no plan".into(),
            }),
            (id, _) => Err(StoreError::Foreign {
                path: path.to_path_buf(),
                reason: format!("an SQLite database with application id {id:#x}"),
            }),
        }
    }

    /// Opens the store of `plan` at `path`, creating it when the file does not exist,
    /// is empty, or is an SQLite database with nothing in it (what a run killed while
    /// creating the store leaves). An existing store must hold the same plan, unless
    /// `replan`, which stores the new one.
    pub fn for_plan(path: &Path, plan: &Plan, replan: bool) -> Result<Self, StoreError> {
        let flags = OpenFlags::SQLITE_OPEN_READ_WRITE | OpenFlags::SQLITE_OPEN_CREATE;
        if std::fs::metadata(path).map_or(true, |m| m.len() == 0) {
            let store = Self::connect(path, flags)?;
            store.create(plan)?;
            return Ok(store);
        }
        let blank = Self::connect(path, OpenFlags::SQLITE_OPEN_READ_WRITE)?;
        if blank.identity()? == (0, 0) && blank.is_empty()? {
            blank.create(plan)?;
            return Ok(blank);
        }
        drop(blank);
        let store = Self::open(path)?;
        let stored: (String, String) = store
            .conn
            .query_row("SELECT canonical, file FROM plan", [], |r| {
                Ok((r.get(0)?, r.get(1)?))
            })
            .map_err(store.sqlite())?;
        if stored.0 != plan.canonical() {
            if !replan {
                return Err(StoreError::PlanChanged {
                    path: path.to_path_buf(),
                    stored: stored.1,
                });
            }
            store.write_plan(plan)?;
        }
        Ok(store)
    }

    fn connect(path: &Path, flags: OpenFlags) -> Result<Self, StoreError> {
        let conn = Connection::open_with_flags(path, flags).map_err(sqlite_error(path))?;
        conn.busy_timeout(std::time::Duration::from_secs(30))
            .map_err(sqlite_error(path))?;
        Ok(Self {
            conn,
            path: path.to_path_buf(),
        })
    }

    /// `(application_id, user_version)`; reading the header of a file that is not a
    /// database fails here, before anything is written.
    fn identity(&self) -> Result<(i64, i64), StoreError> {
        let read = |pragma: &str| {
            self.conn
                .query_row(&format!("PRAGMA {pragma}"), [], |r| r.get::<_, i64>(0))
        };
        match (read("application_id"), read("user_version")) {
            (Ok(id), Ok(version)) => Ok((id, version)),
            (Err(e), _) | (_, Err(e)) => Err(StoreError::Foreign {
                path: self.path.clone(),
                reason: e.to_string(),
            }),
        }
    }

    fn is_empty(&self) -> Result<bool, StoreError> {
        let tables: i64 = self
            .conn
            .query_row("SELECT count(*) FROM sqlite_master", [], |r| r.get(0))
            .map_err(self.sqlite())?;
        Ok(tables == 0)
    }

    /// Marks the file as a store, creates the tables and stores the plan, all in one
    /// transaction: a process killed meanwhile leaves an empty file, never a marked one
    /// without its plan.
    fn create(&self, plan: &Plan) -> Result<(), StoreError> {
        let columns = |cols: &[(&str, &str)]| {
            cols.iter()
                .map(|(n, t)| format!("{n} {t}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let sql = format!(
            "PRAGMA journal_mode = WAL;
             BEGIN;
             PRAGMA application_id = {APPLICATION_ID};
             PRAGMA user_version = {SCHEMA_VERSION};
             CREATE TABLE plan (id INTEGER PRIMARY KEY CHECK (id = 1), name TEXT NOT NULL,
                 file TEXT NOT NULL, source TEXT NOT NULL, canonical TEXT NOT NULL);
             CREATE TABLE samples ({}, PRIMARY KEY (point_key, replica));
             CREATE TABLE calibrations ({});
             CREATE TABLE runs (id INTEGER PRIMARY KEY, started REAL NOT NULL, finished REAL,
                 shard TEXT NOT NULL, threads INTEGER NOT NULL, written INTEGER NOT NULL,
                 version TEXT NOT NULL);",
            sample_columns()
                .map(|f| format!("{} {}", f.name, f.sql))
                .collect::<Vec<_>>()
                .join(", "),
            columns(&CALIBRATION_COLUMNS)
        );
        self.conn.execute_batch(&sql).map_err(self.sqlite())?;
        self.write_plan(plan)?;
        self.conn.execute_batch("COMMIT;").map_err(self.sqlite())
    }

    fn write_plan(&self, plan: &Plan) -> Result<(), StoreError> {
        self.conn
            .execute(
                "INSERT OR REPLACE INTO plan (id, name, file, source, canonical)
                 VALUES (1, ?1, ?2, ?3, ?4)",
                params![
                    plan.spec.name,
                    plan.file.display().to_string(),
                    plan.source,
                    plan.canonical()
                ],
            )
            .map_err(self.sqlite())?;
        Ok(())
    }

    /// Opens for writing: WAL journal, and a commit survives the process being killed.
    pub fn prepare_for_writing(&self) -> Result<(), StoreError> {
        self.conn
            .execute_batch("PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL;")
            .map_err(self.sqlite())
    }

    /// The stored plan (re-checked from its stored text).
    pub fn plan(&self) -> Result<Plan, StoreError> {
        let (file, source): (String, String) = self
            .conn
            .query_row("SELECT file, source FROM plan", [], |r| {
                Ok((r.get(0)?, r.get(1)?))
            })
            .map_err(self.sqlite())?;
        Plan::parse(Path::new(&file), &source).map_err(|e| StoreError::Mismatch {
            path: self.path.clone(),
            problem: format!("its stored plan no longer reads: {e}"),
        })
    }

    /// The `(point_key, replica)` of every stored sample.
    pub fn completed(&self) -> Result<HashSet<(String, u64)>, StoreError> {
        let mut stmt = self
            .conn
            .prepare("SELECT point_key, replica FROM samples")
            .map_err(self.sqlite())?;
        let rows = stmt
            .query_map([], |r| {
                Ok((r.get::<_, String>(0)?, r.get::<_, i64>(1)? as u64))
            })
            .map_err(self.sqlite())?;
        rows.collect::<Result<_, _>>().map_err(self.sqlite())
    }

    /// Stores samples in one transaction; a sample already stored is left as it is.
    /// Returns how many were new.
    pub fn insert(&mut self, rows: &[SampleRow]) -> Result<usize, StoreError> {
        let err = sqlite_error(&self.path);
        let names: Vec<&str> = sample_columns().map(|f| f.name).collect();
        let holes: Vec<String> = (1..=names.len()).map(|i| format!("?{i}")).collect();
        let sql = format!(
            "INSERT INTO samples ({}) VALUES ({}) ON CONFLICT DO NOTHING",
            names.join(", "),
            holes.join(", ")
        );
        let tx = self.conn.transaction().map_err(err)?;
        let mut added = 0;
        {
            let mut stmt = tx.prepare_cached(&sql).map_err(err)?;
            for row in rows {
                added += stmt
                    .execute(rusqlite::params_from_iter(row.values()))
                    .map_err(err)?;
            }
        }
        tx.commit().map_err(err)?;
        Ok(added)
    }

    /// A stored calibration.
    pub fn calibration(&self, key: &str) -> Result<Option<Calibration>, StoreError> {
        self.conn
            .query_row(
                "SELECT runs, mean_critical_force, stderr_critical_force, mean_modulus,
                        broken_at_start FROM calibrations WHERE calibration_key = ?1",
                [key],
                |r| {
                    Ok(Calibration {
                        runs: r.get::<_, i64>(0)? as u64,
                        mean_critical_force: r.get(1)?,
                        stderr_critical_force: r.get(2)?,
                        mean_modulus: r.get(3)?,
                        broken_at_start: r.get::<_, i64>(4)? as u64,
                    })
                },
            )
            .optional()
            .map_err(self.sqlite())
    }

    /// Stores a calibration.
    pub fn put_calibration(&self, key: &str, c: &Calibration) -> Result<(), StoreError> {
        self.conn
            .execute(
                "INSERT INTO calibrations VALUES (?1, ?2, ?3, ?4, ?5, ?6) ON CONFLICT DO NOTHING",
                params![
                    key,
                    c.runs as i64,
                    c.mean_critical_force,
                    c.stderr_critical_force,
                    c.mean_modulus,
                    c.broken_at_start as i64
                ],
            )
            .map_err(self.sqlite())?;
        Ok(())
    }

    /// Logs the start of a run; returns its id.
    pub fn begin_run(&self, shard: &str, threads: usize) -> Result<i64, StoreError> {
        self.conn
            .execute(
                "INSERT INTO runs (started, shard, threads, written, version)
                 VALUES (?1, ?2, ?3, 0, ?4)",
                params![now(), shard, threads as i64, env!("CARGO_PKG_VERSION")],
            )
            .map_err(self.sqlite())?;
        Ok(self.conn.last_insert_rowid())
    }

    /// Logs samples written by a run, and (`finished`) its end.
    pub fn log_run(&self, id: i64, written: usize, finished: bool) -> Result<(), StoreError> {
        self.conn
            .execute(
                "UPDATE runs SET written = ?2, finished = ?3 WHERE id = ?1",
                params![id, written as i64, finished.then(now)],
            )
            .map_err(self.sqlite())?;
        Ok(())
    }

    /// The run log, oldest first.
    pub fn runs(&self) -> Result<Vec<RunLog>, StoreError> {
        let mut stmt = self
            .conn
            .prepare(
                "SELECT strftime('%Y-%m-%d %H:%M:%S UTC', started, 'unixepoch'),
                        finished - started, shard, threads, written
                 FROM runs ORDER BY id",
            )
            .map_err(self.sqlite())?;
        let rows = stmt
            .query_map([], |r| {
                Ok(RunLog {
                    started: r.get(0)?,
                    seconds: r.get(1)?,
                    shard: r.get(2)?,
                    threads: r.get::<_, i64>(3)? as u64,
                    written: r.get::<_, i64>(4)? as u64,
                })
            })
            .map_err(self.sqlite())?;
        rows.collect::<Result<_, _>>().map_err(self.sqlite())
    }

    /// Every stored sample, ordered by point and replica.
    pub fn samples(&self) -> Result<Table, StoreError> {
        let mut stmt = self
            .conn
            .prepare("SELECT * FROM samples ORDER BY point, replica")
            .map_err(self.sqlite())?;
        let columns: Vec<String> = stmt.column_names().iter().map(|c| c.to_string()).collect();
        let n = columns.len();
        let rows = stmt
            .query_map([], |r| (0..n).map(|i| r.get::<_, Value>(i)).collect())
            .map_err(self.sqlite())?;
        let rows = rows.collect::<Result<_, _>>().map_err(self.sqlite())?;
        Ok(Table { columns, rows })
    }

    /// Copies the samples, calibrations and run log of another store of the same plan.
    /// A sample present in both must have the same results (timings aside); it is kept
    /// once.
    pub fn merge(&mut self, other: &Path) -> Result<MergeCount, StoreError> {
        let source = Self::open(other)?;
        let (ours, theirs): (String, String) = (
            self.conn
                .query_row("SELECT canonical FROM plan", [], |r| r.get(0))
                .map_err(self.sqlite())?,
            source
                .conn
                .query_row("SELECT canonical FROM plan", [], |r| r.get(0))
                .map_err(source.sqlite())?,
        );
        if ours != theirs {
            return Err(StoreError::Mismatch {
                path: other.to_path_buf(),
                problem: format!(
                    "its plan differs from the plan of {}; refusing to merge",
                    self.path.display()
                ),
            });
        }
        drop(source);
        let path = self.path.clone();
        let err = sqlite_error(&path);
        self.conn
            .execute("ATTACH DATABASE ?1 AS shard", [other.display().to_string()])
            .map_err(err)?;
        let result = self.merge_attached(other);
        self.conn
            .execute("DETACH DATABASE shard", [])
            .map_err(err)?;
        result
    }

    fn merge_attached(&mut self, other: &Path) -> Result<MergeCount, StoreError> {
        let err = sqlite_error(&self.path);
        let same = |cols: &mut dyn Iterator<Item = &str>| {
            cols.map(|c| format!("s.{c} IS m.{c}"))
                .collect::<Vec<_>>()
                .join(" AND ")
        };
        let sample_results = same(&mut sample_columns().filter(|f| !f.timing()).map(|f| f.name));
        let calibration_results = same(&mut CALIBRATION_COLUMNS.iter().map(|c| c.0));
        let tx = self.conn.transaction().map_err(err)?;
        let conflict: Option<(String, i64)> = tx
            .query_row(
                &format!(
                    "SELECT s.point_key, s.replica FROM shard.samples s
                     JOIN main.samples m USING (point_key, replica)
                     WHERE NOT ({sample_results}) LIMIT 1"
                ),
                [],
                |r| Ok((r.get(0)?, r.get(1)?)),
            )
            .optional()
            .map_err(err)?;
        if let Some((key, replica)) = conflict {
            return Err(StoreError::Mismatch {
                path: other.to_path_buf(),
                problem: format!(
                    "replica {replica} of point `{key}` has other results than in {}; refusing to merge",
                    self.path.display()
                ),
            });
        }
        let conflict: Option<String> = tx
            .query_row(
                &format!(
                    "SELECT s.calibration_key FROM shard.calibrations s
                     JOIN main.calibrations m USING (calibration_key)
                     WHERE NOT ({calibration_results}) LIMIT 1"
                ),
                [],
                |r| r.get(0),
            )
            .optional()
            .map_err(err)?;
        if let Some(key) = conflict {
            return Err(StoreError::Mismatch {
                path: other.to_path_buf(),
                problem: format!("its calibration `{key}` differs; refusing to merge"),
            });
        }
        let offered: i64 = tx
            .query_row("SELECT count(*) FROM shard.samples", [], |r| r.get(0))
            .map_err(err)?;
        let added = tx
            .execute(
                "INSERT OR IGNORE INTO main.samples SELECT * FROM shard.samples",
                [],
            )
            .map_err(err)?;
        tx.execute(
            "INSERT OR IGNORE INTO main.calibrations SELECT * FROM shard.calibrations",
            [],
        )
        .map_err(err)?;
        tx.execute(
            "INSERT INTO main.runs (started, finished, shard, threads, written, version)
             SELECT started, finished, shard, threads, written, version FROM shard.runs",
            [],
        )
        .map_err(err)?;
        tx.commit().map_err(err)?;
        Ok(MergeCount {
            added,
            duplicates: offered as usize - added,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_run_log_dates_runs_in_utc() {
        let dir = std::env::temp_dir().join(format!("thermofrac-store-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("log.sqlite");
        let _ = std::fs::remove_file(&path);
        let text = "observable = \"modulus\"\nsamples = 1\nseed = 1\n[grid]\nsize = [4]\nporosity = [0.0]\n";
        let plan = Plan::parse(Path::new("log.toml"), text).unwrap();
        let store = Store::for_plan(&path, &plan, false).unwrap();
        let id = store.begin_run("all", 1).unwrap();
        store.log_run(id, 3, true).unwrap();
        for (started, text) in [
            (0.0, "1970-01-01 00:00:00 UTC"),
            (1_781_308_800.0 + 3_661.0, "2026-06-13 01:01:01 UTC"),
        ] {
            store
                .conn
                .execute(
                    "UPDATE runs SET started = ?1, finished = ?1 + 12 WHERE id = ?2",
                    params![started, id],
                )
                .unwrap();
            let log = &store.runs().unwrap()[0];
            assert_eq!(log.started, text);
            assert_eq!(log.seconds, Some(12.0));
            assert_eq!(log.written, 3);
        }
        drop(store);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
