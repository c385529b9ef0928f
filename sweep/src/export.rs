//! Reading a store out: tidy per-sample rows, per-point summaries (CSV or JSON), the
//! status of a sweep, and its lifetimes as a dataset for the lifetime-law fits.

use crate::output::{csv_text, quantities};
use crate::plan::Point;
use crate::schema::from_sql;
use crate::shard::Shard;
use crate::store::{RunLog, Store, StoreError, Table, point_columns, shard_of};
use rusqlite::types::Value;
use serde_json::{Map, Value as Json, json};
use std::collections::BTreeMap;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use thermofrac_analysis::data::{DataError, Dataset, Defaults, RawRow, observations};
use thermofrac_analysis::numbers::count;
use thermofrac_analysis::stats::Summary;

/// Rows as JSON objects, in column order.
fn objects(table: &Table) -> Vec<Map<String, Json>> {
    table
        .rows
        .iter()
        .map(|row| {
            table
                .columns
                .iter()
                .cloned()
                .zip(row.iter().map(from_sql))
                .collect()
        })
        .collect()
}

/// One summary row per point: its parameters, `F0` (absent when samples differ, as
/// they cannot), counts, and mean, std and stderr of every measured quantity.
fn point_summaries(samples: &[Map<String, Json>]) -> Vec<Map<String, Json>> {
    let mut groups: BTreeMap<i64, Vec<&Map<String, Json>>> = BTreeMap::new();
    for s in samples {
        let point = s["point"].as_i64().unwrap_or(-1);
        groups.entry(point).or_default().push(s);
    }
    groups
        .into_values()
        .map(|rows| {
            let first = rows[0];
            let mut out = Map::new();
            for c in point_columns() {
                out.insert(
                    c.name.into(),
                    first.get(c.name).cloned().unwrap_or(Json::Null),
                );
            }
            out.insert("force".into(), first["force"].clone());
            out.insert("samples".into(), json!(rows.len()));
            let count = |key: &str| rows.iter().filter(|r| r[key] == json!(1)).count();
            out.insert("broken_at_start".into(), json!(count("broken_at_start")));
            out.insert("censored".into(), json!(count("censored")));
            for q in quantities() {
                let values: Vec<f64> = rows
                    .iter()
                    .filter_map(|r| r.get(q).and_then(Json::as_f64))
                    .filter(|v| v.is_finite())
                    .collect();
                let s = Summary::of(&values);
                let number = |x: f64| if x.is_finite() { json!(x) } else { Json::Null };
                out.insert(format!("{q}_n"), json!(s.n));
                out.insert(format!("{q}_mean"), number(s.mean));
                out.insert(format!("{q}_std"), number(s.std));
                out.insert(format!("{q}_stderr"), number(s.stderr));
            }
            out
        })
        .collect()
}

/// CSV with the first row's keys as the header.
fn csv(rows: &[Map<String, Json>]) -> String {
    let Some(first) = rows.first() else {
        return String::new();
    };
    let header: Vec<&str> = first.keys().map(String::as_str).collect();
    csv_text(
        &header,
        rows.iter().map(|r| header.iter().map(|k| &r[*k]).collect()),
    )
}

/// What to export.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// One row per sample (or per point with `summary`).
    Csv,
    /// `{"plan", "samples", "points"}`.
    Json,
}

thermofrac_model::named_enum!(ExportFormat {
    Csv => "csv",
    Json => "json",
});

/// The store's contents in `format`; CSV gives the samples, or the per-point summary
/// when `summary`. A damaged store is refused (see [`crate::store::Audit`]).
pub fn export(store: &Store, format: ExportFormat, summary: bool) -> Result<String, StoreError> {
    store.check_intact()?;
    let table = store.samples()?;
    let samples = objects(&table);
    let points = point_summaries(&samples);
    Ok(match format {
        ExportFormat::Csv if summary => csv(&points),
        // A store with no samples yet still gives its header.
        ExportFormat::Csv if samples.is_empty() => {
            let header: Vec<&str> = table.columns.iter().map(String::as_str).collect();
            csv_text(&header, std::iter::empty())
        }
        ExportFormat::Csv => csv(&samples),
        ExportFormat::Json => {
            let plan = store.plan()?;
            let doc = json!({
                "plan": {
                    "name": plan.spec.name,
                    "file": plan.file.display().to_string(),
                    "spec": plan.spec,
                },
                "samples": samples,
                "points": points,
            });
            let mut text = serde_json::to_string_pretty(&doc).expect("json");
            text.push('\n');
            text
        }
    })
}

/// A readable status: the plan, samples stored against planned, points still
/// incomplete, and the run log; and what is damaged, if anything (a damaged sample
/// does not count as stored).
pub fn status(store: &Store) -> Result<String, StoreError> {
    let plan = store.plan()?;
    let points = plan.points();
    let replicas = plan.spec.samples;
    let runs = store.runs()?;
    // A store that only shard I/N ever ran into is measured against that shard.
    let shard = shard_of(&runs).unwrap_or(Shard::ALL);
    let mut have: HashMap<&str, u64> = points.iter().map(|p| (p.key.as_str(), 0)).collect();
    let mut outside = 0u64;
    let audit = store.audit()?;
    for (key, replica) in &audit.sound {
        match have.get_mut(key.as_str()) {
            Some(n) if *replica < replicas => *n += 1,
            _ => outside += 1,
        }
    }
    let wanted = |p: &Point| shard.samples_of(p.index as u64, replicas);
    let planned: u64 = points.iter().map(wanted).sum();
    let stored_in_plan: u64 = have.values().sum();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "plan {} ({}), observable {}: {} × {} = {}",
        plan.spec.name,
        plan.file.display(),
        plan.spec.observable.name(),
        count(points.len() as u64, "point"),
        count(replicas, "replica"),
        count(plan.sample_count(), "sample"),
    );
    if shard != Shard::ALL {
        let _ = writeln!(
            out,
            "this store holds shard {shard} of the plan ({} of them; merge the shards for the whole)",
            count(planned, "sample")
        );
    }
    let _ = writeln!(
        out,
        "stored: {stored_in_plan}/{planned} ({:.1}%){}",
        100.0 * stored_in_plan as f64 / planned.max(1) as f64,
        if stored_in_plan >= planned && audit.problem().is_none() {
            " — complete"
        } else {
            ""
        }
    );
    if outside > 0 {
        let _ = writeln!(
            out,
            "also stored: {} of points no longer in the plan",
            count(outside, "sample")
        );
    }
    if let Some(problem) = audit.problem() {
        let _ = writeln!(out, "damaged: {problem}");
    }
    let incomplete: Vec<(usize, u64, u64)> = points
        .iter()
        .map(|p| (p.index, have[p.key.as_str()], wanted(p)))
        .filter(|&(_, have, want)| have < want)
        .collect();
    write_incomplete(&mut out, &points, &incomplete);
    write_runs(&mut out, &runs);
    Ok(out)
}

/// The first points still short of their samples, `(index, stored, wanted)`.
fn write_incomplete(out: &mut String, points: &[Point], incomplete: &[(usize, u64, u64)]) {
    if incomplete.is_empty() {
        return;
    }
    let _ = writeln!(out, "incomplete points: {}", incomplete.len());
    for (index, have, want) in incomplete.iter().take(10) {
        let _ = writeln!(out, "  {have}/{want}  {}", points[*index].key);
    }
    if incomplete.len() > 10 {
        let _ = writeln!(out, "  … and {} more", incomplete.len() - 10);
    }
}

/// The run log, one line a run.
fn write_runs(out: &mut String, runs: &[RunLog]) {
    let _ = writeln!(out, "runs: {}", runs.len());
    for r in runs {
        let end = match r.seconds {
            Some(t) => format!("{t:.0} s"),
            None => "did not finish".into(),
        };
        let _ = writeln!(
            out,
            "  {}  shard {:<7} {:>12}  {:>15}  {end}",
            r.started,
            r.shard,
            count(r.threads, "thread"),
            count(r.written, "sample")
        );
    }
}

/// Columns of a sweep's samples that feed the fit, under the names the fit reads
/// (`critical_force` and `modulus` fall back on the calibration's `reference_*`; the
/// fit takes `ln τ` from `lifetime`, or from `log_lifetime` where `τ` overflowed).
const SWEEP_COLUMNS: [(&str, &str); 7] = [
    ("porosity", "porosity"),
    ("force", "stress"),
    ("kt", "kt"),
    ("lifetime", "lifetime"),
    ("log_lifetime", "log_lifetime"),
    ("critical_force", "strength"),
    ("modulus", "modulus"),
];

/// Why a store's lifetimes cannot be fitted.
#[derive(Debug, thiserror::Error)]
pub enum LifetimeDataError {
    /// The store cannot be read.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// It holds no ruptured lifetime sample.
    #[error("{0}: no ruptured lifetime samples to fit ({1})")]
    Empty(PathBuf, String),
    /// A sample is not fit to fit.
    #[error("{db}: replica {replica} of point `{point}`, {column}: {problem}")]
    Sample {
        /// The store.
        db: PathBuf,
        /// The sample's point key.
        point: String,
        /// Its replica.
        replica: i64,
        /// The store's column at fault (or what is missing).
        column: String,
        /// What is wrong.
        problem: String,
    },
    /// The store as a whole is not fit to fit (a column missing everywhere).
    #[error("{db}: {problem}")]
    Unfit {
        /// The store.
        db: PathBuf,
        /// What is wrong.
        problem: String,
    },
}

/// The lifetimes of a sweep database that a fit takes, and those it leaves out.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepLifetimes {
    /// The ruptured samples, each with its own `F_c` and `E` when measured, else those
    /// of the calibration that set its load; `ln τ` is fitted, so a lifetime too long
    /// for an `f64` counts with its logarithm.
    pub dataset: Dataset,
    /// Lifetime samples left out as censored (no rupture within the step cap, or a
    /// stable network).
    pub censored: u64,
    /// Lifetime samples left out as broken at start (their lifetime is 0).
    pub broken_at_start: u64,
}

impl SweepLifetimes {
    /// What was left out, in words (empty when nothing was).
    pub fn left_out(&self) -> String {
        left_out(self.censored, self.broken_at_start)
    }
}

fn left_out(censored: u64, broken_at_start: u64) -> String {
    let mut parts = Vec::new();
    if censored > 0 {
        parts.push(format!("{} censored", count(censored, "sample")));
    }
    if broken_at_start > 0 {
        parts.push(format!(
            "{} broken at start",
            count(broken_at_start, "sample")
        ));
    }
    parts.join(", ")
}

/// The lifetimes of a sweep database, for `thermofrac fit --db`.
pub fn lifetime_dataset(
    db: &Path,
    defaults: Defaults,
) -> Result<SweepLifetimes, LifetimeDataError> {
    let store = Store::open(db)?;
    let table = store.samples()?;
    let at = |name: &str| table.columns.iter().position(|c| c == name);
    let number = |row: &[Value], name: &str| match at(name).map(|i| &row[i]) {
        Some(Value::Real(v)) => Some(*v),
        Some(Value::Integer(v)) => Some(*v as f64),
        _ => None,
    };
    let text = |row: &[Value], name: &str| match at(name).map(|i| &row[i]) {
        Some(Value::Text(t)) => t.clone(),
        _ => String::new(),
    };
    let mut rows = Vec::new();
    let mut samples = Vec::new();
    let (mut censored, mut broken_at_start) = (0, 0);
    for row in &table.rows {
        if text(row, "observable") != "lifetime" {
            continue;
        }
        if number(row, "censored").is_some_and(|c| c != 0.0) {
            censored += 1;
            continue;
        }
        if number(row, "broken_at_start").is_some_and(|b| b != 0.0) {
            broken_at_start += 1;
            continue;
        }
        let mut values = HashMap::new();
        for (column, name) in SWEEP_COLUMNS {
            let reference = format!("reference_{column}");
            if let Some(v) = number(row, column).or_else(|| number(row, &reference)) {
                values.insert(name, v);
            }
        }
        samples.push((
            text(row, "point_key"),
            number(row, "replica").unwrap_or(0.0) as i64,
        ));
        rows.push(RawRow {
            row: rows.len() + 1,
            line: 0,
            values,
        });
    }
    if rows.is_empty() {
        let left = left_out(censored, broken_at_start);
        let why = if left.is_empty() {
            "none stored".to_string()
        } else {
            format!("left out: {left}")
        };
        return Err(LifetimeDataError::Empty(db.to_path_buf(), why));
    }
    let has = |c: &str| rows.iter().all(|r| r.values.contains_key(c));
    let mut columns = vec!["porosity", "stress", "kt", "lifetime"];
    if has("strength") {
        columns.push("strength");
    }
    if has("modulus") {
        columns.push("modulus");
    }
    let dataset =
        observations(db, &columns, &rows, defaults).map_err(|e| in_store_words(db, &samples, e))?;
    Ok(SweepLifetimes {
        dataset,
        censored,
        broken_at_start,
    })
}

/// The fit's refusal of a row or a column, in the store's words: the sample (its point
/// and replica, from `samples` by row) and the store's column name.
fn in_store_words(db: &Path, samples: &[(String, i64)], e: DataError) -> LifetimeDataError {
    let column = e.column.as_deref().map_or_else(String::new, |c| {
        SWEEP_COLUMNS
            .iter()
            .find(|(_, name)| *name == c)
            .map_or(c, |(column, _)| column)
            .to_string()
    });
    match e.row {
        Some((row, _)) => {
            let (point, replica) = samples[row - 1].clone();
            LifetimeDataError::Sample {
                db: db.to_path_buf(),
                point,
                replica,
                column,
                problem: e.problem,
            }
        }
        None => LifetimeDataError::Unfit {
            db: db.to_path_buf(),
            problem: format!("{column}: {}", e.problem),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summaries_group_by_point() {
        let rows: Vec<Map<String, Json>> = [(0, 1.0), (0, 3.0), (1, 5.0)]
            .iter()
            .map(|&(p, e)| {
                let v = json!({"point": p, "modulus": e, "force": null,
                               "broken_at_start": 0, "censored": null});
                v.as_object().unwrap().clone()
            })
            .collect();
        let s = point_summaries(&rows);
        assert_eq!(s.len(), 2);
        assert_eq!(s[0]["samples"], json!(2));
        assert_eq!(s[0]["modulus_mean"], json!(2.0));
        assert_eq!(s[0]["modulus_std"], json!(2.0_f64.sqrt()));
        assert_eq!(s[1]["modulus_n"], json!(1));
        assert_eq!(s[1]["modulus_std"], Json::Null);
    }
}
