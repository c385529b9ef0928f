//! The sweep store: one SQLite file (WAL mode) holding the plan, one row per completed
//! sample, the calibrations of relative and target loads, and a log of runs.
//!
//! A file is ours when its `application_id` is [`APPLICATION_ID`]; any other file
//! (another application's database, a corrupt file) is refused before anything is
//! written to it. Samples are keyed by `(point_key, replica)`, so a sample is stored at
//! most once whatever the runs, shards and merges.

use crate::plan::{KeySettings, Plan, Point, ThermalPoint};
use crate::sample::SampleRecord;
use crate::schema::{FieldSpec, PLAIN, POINT, to_sql};
use crate::shard::Shard;
use rusqlite::types::Value;
use rusqlite::{Connection, OpenFlags, OptionalExtension, params};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use thermofrac_analysis::files::{OutputError, same_file};
use thermofrac_analysis::numbers::count;
use thermofrac_model::ScenarioSpec;
use thiserror::Error;

/// How long a store waits for another process's write (a concurrent run, a merge)
/// before giving up.
pub const LOCK_WAIT: std::time::Duration = std::time::Duration::from_secs(600);

/// `PRAGMA application_id` of a thermofrac store ("TFRC").
pub const APPLICATION_ID: i64 = 0x5446_5243;
/// `PRAGMA user_version`: the schema's version, the latest that added a column (see
/// [`sample_columns`]). Older stores are brought up to date when opened: version 2 added
/// the readings' columns, 3 the bursts' and the medium's, 4 the cascades' and stiffness,
/// 5 the first break's load.
const SCHEMA_VERSION: i64 = 5;

/// What a migration fills in besides its new columns' declared defaults: every lifetime
/// sample before version 2 was run with the two-sided criterion.
const BACKFILLS: [(i64, &str); 1] = [(
    2,
    "UPDATE samples SET criterion = 'two-sided' WHERE observable = 'lifetime';",
)];

/// What turns a store of version `version − 1` into one of `version`: the columns
/// declared `since` it (null, or their declared default, in the samples already
/// stored), its backfills, and the new version.
fn migration_to(version: i64) -> String {
    let mut sql: String = sample_columns()
        .filter(|f| f.since == version)
        .map(|f| format!("ALTER TABLE samples ADD COLUMN {} {};\n", f.name, f.sql))
        .collect();
    for (_, backfill) in BACKFILLS.iter().filter(|(v, _)| *v == version) {
        sql.push_str(backfill);
        sql.push('\n');
    }
    sql.push_str(&format!("PRAGMA user_version = {version};"));
    sql
}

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
    /// The file is a store, but its plan row is gone.
    #[error(
        "{0}: a damaged sweep database: it holds no plan (its `plan` row is missing), so its \
         samples cannot be read against one"
    )]
    NoPlan(PathBuf),
    /// Stored samples belong to no point of any plan (see [`Audit`]).
    #[error("{path}: a damaged sweep database: {problem}")]
    Damaged {
        /// The store.
        path: PathBuf,
        /// What is damaged.
        problem: String,
    },
    /// The file or its directory cannot be used as asked: permissions, a read-only file
    /// system, a full disk.
    #[error("{path}: {problem}")]
    Unavailable {
        /// The store.
        path: PathBuf,
        /// What failed, in words, and SQLite's own message.
        problem: String,
    },
    /// The store would be written over a file the command reads.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The directory to hold it does not exist.
    #[error("{0}: no such directory to hold the database (create it first)")]
    NoDirectory(PathBuf),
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
    /// Another process kept the database locked for [`LOCK_WAIT`].
    #[error(
        "{path}: another process kept the database locked for {secs} s; this command stored \
         nothing more (what is stored is kept)",
        path = .0.display(),
        secs = LOCK_WAIT.as_secs()
    )]
    Busy(PathBuf),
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
    /// The readings of the paper a stored sample was run with (docs/src/model.md, "Readings of
    /// the paper"): the last columns of a stored row, added in schema version 2.
    #[derive(Debug, Clone, PartialEq)]
    pub struct StoredReadings {
        /// Which springs porosity may remove.
        pore_sites: &'static str => ("TEXT NOT NULL DEFAULT 'all'", POINT, since 2),
        /// When the noise breaks a spring (lifetime points).
        criterion: Option<&'static str> => ("TEXT", POINT, since 2),
    }
}

crate::record! {
    /// The medium a stored sample was drawn from (docs/src/model.md, "Extensions"): columns
    /// added in schema versions 3 and 4 (stiffness), after [`StoredReadings`].
    #[derive(Debug, Clone, PartialEq)]
    pub struct StoredMedium {
        /// Its geometry (`square`, `bundle`).
        geometry: &'static str => ("TEXT NOT NULL DEFAULT 'square'", POINT, since 3),
        /// How its thresholds were drawn (`homogeneous`, `gaussian:0.1`, …).
        thresholds: String => ("TEXT NOT NULL DEFAULT 'homogeneous'", POINT, since 3),
        /// How its stiffnesses were drawn (`homogeneous`, `two-phase:0.1,0.5`, …).
        stiffness: String => ("TEXT NOT NULL DEFAULT 'homogeneous'", POINT, since 4),
    }
}

/// Columns of the `samples` table, in order: a [`StoredPoint`], the stored fields of a
/// [`SampleRecord`], then [`StoredReadings`] and [`StoredMedium`].
pub fn sample_columns() -> impl Iterator<Item = &'static FieldSpec> {
    StoredPoint::FIELDS
        .iter()
        .chain(SampleRecord::FIELDS.iter().filter(|f| f.stored()))
        .chain(StoredReadings::FIELDS)
        .chain(StoredMedium::FIELDS)
}

/// The columns that describe a point, in the order a summary export gives them.
pub fn point_columns() -> impl Iterator<Item = &'static FieldSpec> {
    StoredPoint::FIELDS
        .iter()
        .chain(StoredReadings::FIELDS)
        .chain(StoredMedium::FIELDS)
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
            size: p.scenario.size(),
            lateral: p.scenario.lateral.name(),
            porosity: p.scenario.porosity,
            ensemble: p.scenario.ensemble.name(),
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
            pore_sites: self.point.scenario.pore_sites.name(),
            criterion: self.point.thermal.map(|t| t.criterion.name()),
        }
    }

    /// The medium it was drawn from.
    pub fn stored_medium(&self) -> StoredMedium {
        StoredMedium {
            geometry: self.point.scenario.geometry.name(),
            thresholds: self.point.scenario.thresholds.to_string(),
            stiffness: self.point.scenario.stiffness.to_string(),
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
            .chain(
                StoredMedium::FIELDS
                    .iter()
                    .zip(self.stored_medium().cells()),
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

/// The shard `I/N` that every logged run ran, if they all ran one and the same shard
/// (a shard's own store); `None` for a store of the whole plan, a merged one, or one
/// without runs.
pub fn shard_of(runs: &[RunLog]) -> Option<Shard> {
    let first: Shard = runs.first()?.shard.parse().ok()?;
    runs.iter()
        .all(|r| r.shard == runs[0].shard)
        .then_some(first)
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

/// Wraps an SQLite error with the store's path, saying what failed: a lock held too
/// long, a file that is not a database, or a file or directory that cannot be opened or
/// written (permissions, a read-only file system, a full disk or a file size limit).
pub fn sqlite_error(path: &Path) -> impl Fn(rusqlite::Error) -> StoreError + Copy + '_ {
    use rusqlite::ErrorCode as Code;
    move |source| {
        let code = source.sqlite_error_code();
        let problem = match code {
            Some(Code::DatabaseBusy | Code::DatabaseLocked) => {
                return StoreError::Busy(path.to_path_buf());
            }
            Some(Code::NotADatabase) => {
                return StoreError::Foreign {
                    path: path.to_path_buf(),
                    reason: source.to_string(),
                };
            }
            Some(Code::ReadOnly) => {
                "cannot write the database: the file, its directory or \
                                     its file system is read-only"
            }
            Some(Code::CannotOpen) => {
                "cannot open the database: permission denied, or its \
                                       directory does not let SQLite create its journal files"
            }
            Some(Code::PermissionDenied) => "permission denied",
            Some(Code::DiskFull) => "cannot write the database: the disk is full",
            Some(Code::SystemIoFailure) => {
                "an input/output error (a full disk, a file size \
                                            limit, or a failing device)"
            }
            _ => {
                return StoreError::Sqlite {
                    path: path.to_path_buf(),
                    source,
                };
            }
        };
        StoreError::Unavailable {
            path: path.to_path_buf(),
            problem: format!("{problem} ({source})"),
        }
    }
}

/// How a store that cannot be written is opened to be read. A store in WAL mode needs
/// its `-shm` side file, which a read-only directory cannot hold; with no `-wal` file
/// beside it, every commit is in the main file and no writer is at work (a writer
/// keeps its `-wal` while it runs), so it is read as an immutable file (the
/// `immutable=1` URI, [`immutable_uri`]). With a `-wal`, SQLite reads it as usual.
fn read_only_flags(path: &Path) -> OpenFlags {
    let mut wal = path.as_os_str().to_owned();
    wal.push("-wal");
    if Path::new(&wal).exists() {
        OpenFlags::SQLITE_OPEN_READ_ONLY
    } else {
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_URI
    }
}

/// `file:PATH?immutable=1`, the characters a URI path reserves escaped.
fn immutable_uri(path: &Path) -> String {
    let mut uri = String::from("file:");
    for c in path.to_string_lossy().chars() {
        match c {
            '%' | '?' | '#' => uri.push_str(&format!("%{:02X}", c as u32)),
            c => uri.push(c),
        }
    }
    uri + "?immutable=1"
}

/// What a store's samples table holds, row by row: the samples that are sound (each
/// stored key is the one its own row's parameters and seed produce) and those that
/// are not, and whether the table and its key index agree.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Audit {
    /// The `(point_key, replica)` of every sound sample.
    pub sound: HashSet<(String, u64)>,
    /// The keys of damaged samples, as stored.
    pub damaged: Vec<(String, u64)>,
    /// Whether the key index disagrees with the table (lookups and exports would see
    /// other samples).
    pub index_differs: bool,
}

impl Audit {
    /// The damage in words, or `None` when there is none.
    pub fn problem(&self) -> Option<String> {
        let mut parts = Vec::new();
        if let Some((key, replica)) = self.damaged.first() {
            parts.push(format!(
                "{} whose key is not the one its own parameters and seed give (such as \
                 replica {replica} of point `{key}`)",
                count(self.damaged.len() as u64, "stored sample")
            ));
        }
        if self.index_differs {
            parts.push("its samples table and their key index disagree".into());
        }
        (!parts.is_empty()).then(|| {
            format!(
                "{}; restore it from a copy, or run the plan into another --db",
                parts.join(", and ")
            )
        })
    }
}

/// The columns a sample's key is rebuilt from (see [`point_of`]).
const KEY_COLUMNS: &str = "point_key, replica, seed, size, lateral, porosity, ensemble, \
    backend_requested, dynamics, kt, load_kind, load_value, pore_sites, criterion, geometry, \
    thresholds, stiffness";

/// The point a stored row describes (its key left empty), from the columns after the
/// key, replica and seed of [`KEY_COLUMNS`]; `None` when a value is not one a plan
/// gives.
fn point_of(v: &[Value]) -> Option<Point> {
    let real = |i: usize| match v[i] {
        Value::Real(x) => Some(x),
        Value::Integer(n) => Some(n as f64),
        _ => None,
    };
    fn named<T: std::str::FromStr>(v: &Value) -> Option<T> {
        match v {
            Value::Text(t) => t.parse().ok(),
            _ => None,
        }
    }
    let thermal = match &v[8] {
        Value::Null => None,
        _ => Some(ThermalPoint {
            dynamics: named(&v[8])?,
            criterion: named(&v[13])?,
            kt: real(9)?,
            load_kind: named(&v[10])?,
            load_value: real(11)?,
        }),
    };
    let size = match v[3] {
        Value::Integer(n) => usize::try_from(n).ok()?,
        _ => return None,
    };
    Some(Point {
        index: 0,
        key: String::new(),
        scenario: ScenarioSpec {
            lateral: named(&v[4])?,
            porosity: real(5)?,
            ensemble: named(&v[6])?,
            pore_sites: named(&v[12])?,
            thresholds: named(&v[15])?,
            stiffness: named(&v[16])?,
            ..ScenarioSpec::sized(named(&v[14])?, size)
        },
        backend: named(&v[7])?,
        thermal,
    })
}

/// The sample seed that replica `replica` of the point with this key and row gets, if
/// the key is the one the row's parameters give.
fn seed_of(key: &str, columns: &[Value]) -> Option<u64> {
    let settings = KeySettings::of_key(key)?;
    let point = point_of(columns)?;
    (point.key_with(&settings) == key).then(|| point.ensemble_seed(settings.seed))
}

impl Store {
    fn sqlite(&self) -> impl Fn(rusqlite::Error) -> StoreError + '_ {
        sqlite_error(&self.path)
    }

    /// Opens an existing store (read and write), refusing a file that is not one, or a
    /// store without its plan.
    pub fn open(path: &Path) -> Result<Self, StoreError> {
        let store = Self::open_any(path, OpenFlags::SQLITE_OPEN_READ_WRITE)?;
        store.plan_row()?;
        Ok(store)
    }

    /// Opens an existing store to read it only (what `status` and `export` need): a
    /// store in a read-only directory or file system, or one this user may not write,
    /// is read all the same. (A store of an older schema is first brought up to date,
    /// which needs write access.)
    ///
    /// A store this user may write is opened for writing all the same (nothing is
    /// written): SQLite then removes the write-ahead log's side files when the store is
    /// closed, which a read-only connection cannot, so reading leaves no file behind.
    pub fn open_read_only(path: &Path) -> Result<Self, StoreError> {
        let writable = Self::open_any(path, OpenFlags::SQLITE_OPEN_READ_WRITE).map(|store| {
            let read_only = store.conn.is_readonly(rusqlite::MAIN_DB).unwrap_or(true);
            (!read_only).then_some(store)
        });
        let store = match writable {
            Ok(Some(store)) => store,
            Ok(None) | Err(StoreError::Unavailable { .. }) => {
                Self::open_any(path, read_only_flags(path))?
            }
            Err(e) => return Err(e),
        };
        store.plan_row()?;
        Ok(store)
    }

    /// Opens a store with `flags`, checking its identity and bringing an older schema
    /// up to date; its plan is not looked at.
    fn open_any(path: &Path, flags: OpenFlags) -> Result<Self, StoreError> {
        if !path.is_file() {
            return Err(StoreError::Missing(path.to_path_buf()));
        }
        let store = Self::connect(path, flags)?;
        match store.identity()? {
            (APPLICATION_ID, SCHEMA_VERSION) => Ok(store),
            (APPLICATION_ID, 1..SCHEMA_VERSION)
                if flags.contains(OpenFlags::SQLITE_OPEN_READ_ONLY) =>
            {
                drop(store);
                Self::open_any(path, OpenFlags::SQLITE_OPEN_READ_WRITE)?;
                Self::open_any(path, flags)
            }
            (APPLICATION_ID, 1..SCHEMA_VERSION) => {
                store.migrate()?;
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

    /// The stored plan's `(canonical, file, source)`.
    fn plan_row(&self) -> Result<(String, String, String), StoreError> {
        self.conn
            .query_row("SELECT canonical, file, source FROM plan", [], |r| {
                Ok((r.get(0)?, r.get(1)?, r.get(2)?))
            })
            .optional()
            .map_err(self.sqlite())?
            .ok_or_else(|| StoreError::NoPlan(self.path.clone()))
    }

    /// Whether the store holds any sample.
    fn has_samples(&self) -> Result<bool, StoreError> {
        self.conn
            .query_row("SELECT EXISTS (SELECT 1 FROM samples)", [], |r| r.get(0))
            .map_err(self.sqlite())
    }

    /// Opens the store of `plan` at `path`, creating it when the file does not exist,
    /// is empty, or is an SQLite database with nothing in it (what a run killed while
    /// creating the store leaves). An existing store must hold the same plan, unless
    /// `replan`, which stores the new one, or unless it holds no sample yet (a plan
    /// refused after its calibration, then corrected). A damaged store is refused, and
    /// so is a `path` that is the plan's own file.
    pub fn for_plan(path: &Path, plan: &Plan, replan: bool) -> Result<Self, StoreError> {
        if same_file(path, &plan.file) {
            return Err(OutputError::Input {
                output: path.to_path_buf(),
                input: plan.file.clone(),
            }
            .into());
        }
        let flags = OpenFlags::SQLITE_OPEN_READ_WRITE | OpenFlags::SQLITE_OPEN_CREATE;
        let blank = Self::connect(path, flags)?;
        // A file that is not a database fails here, before anything is written.
        if blank.identity()? == (0, 0) && blank.is_empty()? {
            // Two runs may meet here on a new file: the write lock makes one create the
            // store while the other waits, then finds it made.
            blank
                .conn
                .execute_batch("BEGIN IMMEDIATE")
                .map_err(blank.sqlite())?;
            if blank.identity()? == (0, 0) && blank.is_empty()? {
                blank.create(plan)?;
                blank.prepare_for_writing()?;
                return Ok(blank);
            }
            blank
                .conn
                .execute_batch("ROLLBACK")
                .map_err(blank.sqlite())?;
        }
        drop(blank);
        let store = Self::open_any(path, OpenFlags::SQLITE_OPEN_READ_WRITE)?;
        let stored = match store.plan_row() {
            Ok((canonical, file, _)) => Some((canonical, file)),
            Err(StoreError::NoPlan(_)) if !store.has_samples()? => None,
            Err(e) => return Err(e),
        };
        match stored {
            Some((canonical, _)) if canonical == plan.canonical() => {}
            Some((_, file)) if !replan && store.has_samples()? => {
                return Err(StoreError::PlanChanged {
                    path: path.to_path_buf(),
                    stored: file,
                });
            }
            _ => store.write_plan(plan)?,
        }
        store.check_intact()?;
        Ok(store)
    }

    fn connect(path: &Path, flags: OpenFlags) -> Result<Self, StoreError> {
        let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
        if let Some(dir) = parent.filter(|d| !d.is_dir()) {
            return Err(StoreError::NoDirectory(dir.to_path_buf()));
        }
        let conn = if flags.contains(OpenFlags::SQLITE_OPEN_URI) {
            Connection::open_with_flags(immutable_uri(path), flags)
        } else {
            Connection::open_with_flags(path, flags)
        }
        .map_err(sqlite_error(path))?;
        conn.busy_timeout(LOCK_WAIT).map_err(sqlite_error(path))?;
        Ok(Self {
            conn,
            path: path.to_path_buf(),
        })
    }

    /// `(application_id, user_version)`; reading the header of a file that is not a
    /// database fails here, before anything is written.
    /// Brings an older store up to date, one version per write transaction that
    /// re-reads the version under the lock: a run that opened the same old store at the
    /// same time and migrated it first leaves nothing to do.
    fn migrate(&self) -> Result<(), StoreError> {
        loop {
            self.conn
                .execute_batch("BEGIN IMMEDIATE")
                .map_err(self.sqlite())?;
            let step = match self.identity() {
                Ok((_, v @ 1..SCHEMA_VERSION)) => migration_to(v + 1),
                done => {
                    self.conn.execute_batch("COMMIT").map_err(self.sqlite())?;
                    return done.map(drop);
                }
            };
            let result = self
                .conn
                .execute_batch(&step)
                .and_then(|()| self.conn.execute_batch("COMMIT"));
            if let Err(e) = result {
                let _ = self.conn.execute_batch("ROLLBACK");
                return Err(self.sqlite()(e));
            }
        }
    }

    fn identity(&self) -> Result<(i64, i64), StoreError> {
        let read = |pragma: &str| {
            self.conn
                .query_row(&format!("PRAGMA {pragma}"), [], |r| r.get::<_, i64>(0))
        };
        // A file that is not a database is foreign; another failure (permissions, the
        // disk) is named as such.
        match (read("application_id"), read("user_version")) {
            (Ok(id), Ok(version)) => Ok((id, version)),
            (Err(e), _) | (_, Err(e)) => Err(self.sqlite()(e)),
        }
    }

    fn is_empty(&self) -> Result<bool, StoreError> {
        let tables: i64 = self
            .conn
            .query_row("SELECT count(*) FROM sqlite_master", [], |r| r.get(0))
            .map_err(self.sqlite())?;
        Ok(tables == 0)
    }

    /// Marks the file as a store, creates the tables and stores the plan, inside the
    /// caller's transaction, which it commits: a process killed meanwhile leaves an
    /// empty file, never a marked one without its plan.
    fn create(&self, plan: &Plan) -> Result<(), StoreError> {
        let columns = |cols: &[(&str, &str)]| {
            cols.iter()
                .map(|(n, t)| format!("{n} {t}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let sql = format!(
            "PRAGMA application_id = {APPLICATION_ID};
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
        let (_, file, source) = self.plan_row()?;
        Plan::parse_stored(Path::new(&file), &source).map_err(|e| StoreError::Mismatch {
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
        let tx = self
            .conn
            .transaction_with_behavior(rusqlite::TransactionBehavior::Immediate)
            .map_err(err)?;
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
        // Named columns, in the schema's order (a migrated store has its added columns
        // last).
        let names: Vec<&str> = sample_columns().map(|f| f.name).collect();
        let mut stmt = self
            .conn
            .prepare(&format!(
                "SELECT {} FROM samples ORDER BY point, replica",
                names.join(", ")
            ))
            .map_err(self.sqlite())?;
        let columns: Vec<String> = stmt.column_names().iter().map(|c| c.to_string()).collect();
        let n = columns.len();
        let rows = stmt
            .query_map([], |r| (0..n).map(|i| r.get::<_, Value>(i)).collect())
            .map_err(self.sqlite())?;
        let rows = rows.collect::<Result<_, _>>().map_err(self.sqlite())?;
        Ok(Table { columns, rows })
    }

    /// Closes the connection (checkpointing its journal into the file).
    pub(crate) fn close(self) -> Result<(), StoreError> {
        let path = self.path;
        self.conn.close().map_err(|(_, e)| sqlite_error(&path)(e))
    }

    /// The stored plan's canonical form.
    pub(crate) fn canonical(&self) -> Result<String, StoreError> {
        self.plan_row().map(|(canonical, _, _)| canonical)
    }

    /// Reads every stored sample's key, parameters and seed from the samples table
    /// itself, and every key from its index: see [`Audit`].
    pub fn audit(&self) -> Result<Audit, StoreError> {
        let err = sqlite_error(&self.path);
        // Both reads see one snapshot: another process may store samples in between.
        let snapshot = if self.conn.is_autocommit() {
            Some(self.conn.unchecked_transaction().map_err(err)?)
        } else {
            None
        };
        let mut audit = Audit::default();
        let mut table = HashSet::new();
        let mut rows = 0usize;
        // The first row of each key, and the ensemble seed it gives (if sound).
        let mut seen: HashMap<String, (Vec<Value>, Option<u64>)> = HashMap::new();
        let mut stmt = self
            .conn
            .prepare(&format!("SELECT {KEY_COLUMNS} FROM samples NOT INDEXED"))
            .map_err(err)?;
        let n = stmt.column_count();
        let mut query = stmt.query([]).map_err(err)?;
        while let Some(r) = query.next().map_err(err)? {
            let v: Vec<Value> = (0..n)
                .map(|i| r.get(i))
                .collect::<Result<_, _>>()
                .map_err(err)?;
            rows += 1;
            let (Value::Text(key), Value::Integer(replica)) = (&v[0], &v[1]) else {
                audit.damaged.push((text_of(&v[0]), 0));
                continue;
            };
            let replica = *replica as u64;
            let (first, ensemble_seed) = seen
                .entry(key.clone())
                .or_insert_with(|| (v[3..].to_vec(), seed_of(key, &v)));
            let seed = thermofrac_model::rng::sample_seed;
            let sound = first[..] == v[3..]
                && ensemble_seed.is_some_and(|s| v[2] == Value::Text(seed(s, replica).to_string()));
            if sound {
                audit.sound.insert((key.clone(), replica));
            } else {
                audit.damaged.push((key.clone(), replica));
            }
            table.insert((key.clone(), replica));
        }
        drop(query);
        let mut index = self
            .conn
            .prepare("SELECT point_key, replica FROM samples INDEXED BY sqlite_autoindex_samples_1")
            .map_err(err)?;
        let mut keys = index.query([]).map_err(err)?;
        let mut indexed = 0usize;
        while let Some(r) = keys.next().map_err(err)? {
            indexed += 1;
            let key = (r.get::<_, String>(0), r.get::<_, i64>(1));
            let present = match key {
                (Ok(k), Ok(i)) => table.contains(&(k, i as u64)),
                _ => false,
            };
            audit.index_differs |= !present;
        }
        audit.index_differs |= indexed != rows || table.len() != rows;
        drop(keys);
        drop(index);
        // A read-only transaction: ending it changes nothing.
        drop(snapshot);
        Ok(audit)
    }

    /// Refuses a damaged store (see [`Audit`]).
    pub fn check_intact(&self) -> Result<(), StoreError> {
        match self.audit()?.problem() {
            Some(problem) => Err(StoreError::Damaged {
                path: self.path.clone(),
                problem,
            }),
            None => Ok(()),
        }
    }

    /// Copies the samples, calibrations and run log of other stores of the same plan,
    /// all in one transaction: a conflict or failure anywhere leaves this store as it
    /// was. A sample (or calibration) present twice must have the same results,
    /// timings aside, and is kept once; a run already in the log is not logged again,
    /// so merging the same inputs twice changes nothing.
    pub(crate) fn absorb(&mut self, sources: &[Store]) -> Result<Vec<MergeCount>, StoreError> {
        let err = sqlite_error(&self.path);
        let tx = self
            .conn
            .transaction_with_behavior(rusqlite::TransactionBehavior::Immediate)
            .map_err(err)?;
        let mut counts = Vec::with_capacity(sources.len());
        for source in sources {
            let samples = copy_rows(
                &tx,
                &self.path,
                source,
                "samples",
                &sample_columns()
                    .map(|f| (f.name, !f.timing()))
                    .collect::<Vec<_>>(),
                2,
            )?;
            if let Some(row) = samples.conflict {
                return Err(StoreError::Mismatch {
                    path: source.path.clone(),
                    problem: format!(
                        "replica {} of point `{}` has other results than in {}; refusing to \
                         merge (nothing was written)",
                        row[1],
                        row[0],
                        self.path.display()
                    ),
                });
            }
            let calibrations = copy_rows(
                &tx,
                &self.path,
                source,
                "calibrations",
                &CALIBRATION_COLUMNS.map(|(name, _)| (name, true)),
                1,
            )?;
            if let Some(row) = calibrations.conflict {
                return Err(StoreError::Mismatch {
                    path: source.path.clone(),
                    problem: format!(
                        "its calibration `{}` differs from the one in {}; refusing to merge \
                         (nothing was written)",
                        row[0],
                        self.path.display()
                    ),
                });
            }
            let log = [
                "started", "finished", "shard", "threads", "written", "version",
            ];
            copy_rows(
                &tx,
                &self.path,
                source,
                "runs",
                &log.map(|c| (c, true)),
                log.len(),
            )?;
            counts.push(MergeCount {
                added: samples.added,
                duplicates: samples.offered - samples.added,
            });
        }
        tx.commit().map_err(err)?;
        Ok(counts)
    }
}

/// What copying one table did.
struct Copied {
    offered: usize,
    added: usize,
    /// The key of a row present in both with other results.
    conflict: Option<Vec<String>>,
}

/// Copies the rows of `table` from `source` into the open transaction `tx` on the
/// store at `target`: a row whose first `key` columns are already there is kept once,
/// and must agree on every column flagged `true` (compared; the others are timings).
fn copy_rows(
    tx: &rusqlite::Transaction,
    target: &Path,
    source: &Store,
    table: &str,
    columns: &[(&str, bool)],
    key: usize,
) -> Result<Copied, StoreError> {
    let names: Vec<&str> = columns.iter().map(|c| c.0).collect();
    let list = names.join(", ");
    let holes: Vec<String> = (1..=names.len()).map(|i| format!("?{i}")).collect();
    let matches = |cols: &[&str]| {
        cols.iter()
            .enumerate()
            .map(|(i, c)| format!("{c} IS ?{}", i + 1))
            .collect::<Vec<_>>()
            .join(" AND ")
    };
    let insert = format!(
        "INSERT INTO main.{table} ({list}) SELECT {} WHERE NOT EXISTS \
             (SELECT 1 FROM main.{table} WHERE {})",
        holes.join(", "),
        matches(&names[..key])
    );
    let compared: Vec<&str> = columns.iter().filter(|c| c.1).map(|c| c.0).collect();
    let agree = format!(
        "SELECT {} FROM main.{table} WHERE {}",
        compared.join(", "),
        matches(&names[..key])
    );
    let theirs = sqlite_error(&source.path);
    let ours = sqlite_error(target);
    let mut read = source
        .conn
        .prepare(&format!("SELECT {list} FROM {table}"))
        .map_err(theirs)?;
    let mut write = tx.prepare(&insert).map_err(ours)?;
    let mut existing = tx.prepare(&agree).map_err(ours)?;
    let mut rows = read.query([]).map_err(theirs)?;
    let mut copied = Copied {
        offered: 0,
        added: 0,
        conflict: None,
    };
    while let Some(row) = rows.next().map_err(theirs)? {
        let values: Vec<Value> = (0..names.len())
            .map(|i| row.get::<_, Value>(i))
            .collect::<Result<_, _>>()
            .map_err(theirs)?;
        copied.offered += 1;
        if write
            .execute(rusqlite::params_from_iter(&values))
            .map_err(ours)?
            == 1
        {
            copied.added += 1;
            continue;
        }
        let present: Vec<Value> = existing
            .query_row(rusqlite::params_from_iter(&values[..key]), |r| {
                (0..compared.len()).map(|i| r.get::<_, Value>(i)).collect()
            })
            .map_err(ours)?;
        let offered: Vec<&Value> = columns
            .iter()
            .zip(&values)
            .filter(|(c, _)| c.1)
            .map(|(_, v)| v)
            .collect();
        if present.iter().ne(offered) {
            copied.conflict = Some(values[..key].iter().map(text_of).collect());
            return Ok(copied);
        }
    }
    Ok(copied)
}

/// A key value as text, for messages.
fn text_of(v: &Value) -> String {
    match v {
        Value::Text(t) => t.clone(),
        Value::Integer(i) => i.to_string(),
        Value::Real(x) => x.to_string(),
        Value::Null => "null".into(),
        Value::Blob(_) => "(blob)".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The migrations derived from the columns' `since` are the statements the store
    /// has always run (written out here as released), and the schema version is the
    /// latest any column names.
    #[test]
    fn migrations_follow_from_the_declared_columns() {
        let released = [
            "ALTER TABLE samples ADD COLUMN pore_sites TEXT NOT NULL DEFAULT 'all';
             ALTER TABLE samples ADD COLUMN criterion TEXT;
             UPDATE samples SET criterion = 'two-sided' WHERE observable = 'lifetime';
             PRAGMA user_version = 2;",
            "ALTER TABLE samples ADD COLUMN bursts INTEGER;
             ALTER TABLE samples ADD COLUMN largest_burst INTEGER;
             ALTER TABLE samples ADD COLUMN rupture_burst INTEGER;
             ALTER TABLE samples ADD COLUMN geometry TEXT NOT NULL DEFAULT 'square';
             ALTER TABLE samples ADD COLUMN thresholds TEXT NOT NULL DEFAULT 'homogeneous';
             PRAGMA user_version = 3;",
            "ALTER TABLE samples ADD COLUMN cascades INTEGER;
             ALTER TABLE samples ADD COLUMN largest_cascade INTEGER;
             ALTER TABLE samples ADD COLUMN rupture_cascade INTEGER;
             ALTER TABLE samples ADD COLUMN stiffness TEXT NOT NULL DEFAULT 'homogeneous';
             PRAGMA user_version = 4;",
            "ALTER TABLE samples ADD COLUMN first_break_force REAL;
             PRAGMA user_version = 5;",
        ];
        let lines =
            |sql: &str| -> Vec<String> { sql.lines().map(|l| l.trim().to_string()).collect() };
        for (version, sql) in (2..).zip(released) {
            assert_eq!(
                lines(&migration_to(version)),
                lines(sql),
                "to version {version}"
            );
        }
        let latest = sample_columns().map(|f| f.since).max();
        assert_eq!(latest, Some(SCHEMA_VERSION));
    }

    /// A store that cannot be written is read as an immutable file when no `-wal` is
    /// beside it (a read-only directory cannot hold the `-shm` that WAL mode needs
    /// otherwise): the URI escapes what a URI path reserves, and a store opened that
    /// way reads as usual.
    #[test]
    fn a_store_that_cannot_be_written_is_read_as_an_immutable_file() {
        assert_eq!(
            immutable_uri(Path::new("/a b/x%?#.sqlite")),
            "file:/a b/x%25%3F%23.sqlite?immutable=1"
        );
        let dir = std::env::temp_dir().join(format!("thermofrac-immutable-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("s%1.sqlite");
        let plan = Plan::parse(
            Path::new("p.toml"),
            "name = \"p\"\nobservable = \"modulus\"\nsamples = 2\nseed = 1\n[grid]\nsize = [8]\nporosity = [0.1]\n",
        )
        .unwrap();
        Store::for_plan(&path, &plan, false).unwrap();
        assert_eq!(
            read_only_flags(&path),
            OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_URI
        );
        let store = Store::open_any(&path, read_only_flags(&path)).unwrap();
        assert!(store.conn.is_readonly(rusqlite::MAIN_DB).unwrap());
        assert_eq!(store.plan().unwrap().spec.name, "p");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn sqlite_failures_are_named_by_what_failed() {
        use rusqlite::ffi;
        let path = Path::new("s.sqlite");
        let failure = |code| {
            let e = rusqlite::Error::SqliteFailure(ffi::Error::new(code), None);
            sqlite_error(path)(e)
        };
        for (code, words) in [
            (ffi::SQLITE_READONLY, "read-only"),
            (ffi::SQLITE_CANTOPEN, "permission denied"),
            (ffi::SQLITE_PERM, "permission denied"),
            (ffi::SQLITE_FULL, "the disk is full"),
            (ffi::SQLITE_IOERR_WRITE, "input/output error"),
        ] {
            let e = failure(code);
            assert!(matches!(e, StoreError::Unavailable { .. }), "{code}: {e}");
            let text = e.to_string();
            assert!(
                text.starts_with("s.sqlite: ") && text.contains(words),
                "{text}"
            );
            assert!(!text.contains("not a thermofrac"), "{text}");
        }
        assert!(matches!(
            failure(ffi::SQLITE_NOTADB),
            StoreError::Foreign { .. }
        ));
        assert!(matches!(failure(ffi::SQLITE_BUSY), StoreError::Busy(_)));
        assert!(matches!(
            failure(ffi::SQLITE_CONSTRAINT),
            StoreError::Sqlite { .. }
        ));
    }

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
