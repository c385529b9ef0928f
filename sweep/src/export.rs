//! Reading a store out: tidy per-sample rows, per-point summaries (CSV or JSON), the
//! status of a sweep, and its lifetimes as a dataset for the lifetime-law fits.

use crate::output::{csv_text, quantities};
use crate::schema::from_sql;
use crate::shard::Shard;
use crate::store::{Store, StoreError, Table, point_columns, shard_of};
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
/// when `summary`.
pub fn export(store: &Store, format: ExportFormat, summary: bool) -> Result<String, StoreError> {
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
/// incomplete, and the run log.
pub fn status(store: &Store) -> Result<String, StoreError> {
    let plan = store.plan()?;
    let points = plan.points();
    let replicas = plan.spec.samples;
    let runs = store.runs()?;
    // A store that only shard I/N ever ran into is measured against that shard.
    let shard = shard_of(&runs).unwrap_or(Shard::ALL);
    let mut have: HashMap<&str, u64> = points.iter().map(|p| (p.key.as_str(), 0)).collect();
    let mut outside = 0u64;
    for (key, replica) in store.completed()? {
        match have.get_mut(key.as_str()) {
            Some(n) if replica < replicas => *n += 1,
            _ => outside += 1,
        }
    }
    let wanted = |p: &crate::plan::Point| shard.samples_of(p.index as u64, replicas);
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
        if stored_in_plan >= planned {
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
    let incomplete: Vec<(usize, u64, u64)> = points
        .iter()
        .map(|p| (p.index, have[p.key.as_str()], wanted(p)))
        .filter(|&(_, have, want)| have < want)
        .collect();
    if !incomplete.is_empty() {
        let _ = writeln!(out, "incomplete points: {}", incomplete.len());
        for (index, have, want) in incomplete.iter().take(10) {
            let _ = writeln!(out, "  {have}/{want}  {}", points[*index].key);
        }
        if incomplete.len() > 10 {
            let _ = writeln!(out, "  … and {} more", incomplete.len() - 10);
        }
    }
    let _ = writeln!(out, "runs: {}", runs.len());
    for r in &runs {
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
    Ok(out)
}

/// Columns of a sweep's samples that feed the fit, under the names the fit reads.
const SWEEP_COLUMNS: [(&str, &str); 4] = [
    ("porosity", "porosity"),
    ("force", "stress"),
    ("kt", "kt"),
    ("lifetime", "lifetime"),
];

/// Why a store's lifetimes cannot be fitted.
#[derive(Debug, thiserror::Error)]
pub enum LifetimeDataError {
    /// The store cannot be read.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// It holds no ruptured lifetime sample.
    #[error("{0}: no ruptured lifetime samples to fit")]
    Empty(PathBuf),
    /// Its lifetimes are not fit to fit.
    #[error(transparent)]
    Data(#[from] DataError),
}

/// The lifetimes of a sweep database, for `thermofrac fit --db`: its ruptured lifetime
/// samples, each with its own `F_c` and `E` when measured, else those that set its load.
pub fn lifetime_dataset(db: &Path, defaults: Defaults) -> Result<Dataset, LifetimeDataError> {
    let store = Store::open(db)?;
    let table = store.samples()?;
    let at = |name: &str| table.columns.iter().position(|c| c == name);
    let number = |row: &[Value], name: &str| match at(name).map(|i| &row[i]) {
        Some(Value::Real(v)) => Some(*v),
        Some(Value::Integer(v)) => Some(*v as f64),
        _ => None,
    };
    let mut rows = Vec::new();
    for (i, row) in table.rows.iter().enumerate() {
        if !matches!(at("observable").map(|c| &row[c]), Some(Value::Text(t)) if t == "lifetime") {
            continue;
        }
        let Some(lifetime) = number(row, "lifetime") else {
            continue; // censored
        };
        let mut values = HashMap::new();
        for (column, name) in SWEEP_COLUMNS {
            if let Some(v) = number(row, column) {
                values.insert(name, v);
            }
        }
        values.insert("lifetime", lifetime);
        let strength = number(row, "critical_force").or(number(row, "reference_critical_force"));
        let modulus = number(row, "modulus").or(number(row, "reference_modulus"));
        if let Some(f) = strength {
            values.insert("strength", f);
        }
        if let Some(e) = modulus {
            values.insert("modulus", e);
        }
        rows.push(RawRow {
            row: i + 1,
            line: 0,
            values,
        });
    }
    if rows.is_empty() {
        return Err(LifetimeDataError::Empty(db.to_path_buf()));
    }
    let has = |c: &str| rows.iter().all(|r| r.values.contains_key(c));
    let mut columns = vec!["porosity", "stress", "kt", "lifetime"];
    if has("strength") {
        columns.push("strength");
    }
    if has("modulus") {
        columns.push("modulus");
    }
    Ok(observations(db, &columns, &rows, defaults)?)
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
