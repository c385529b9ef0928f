//! Writes results as a readable table, one JSON document, or CSV (through the `csv`
//! crate), with one number formatter for the readable forms.

use crate::sample::SampleRecord;
use serde_json::{Map, Value, json};
use std::fmt::Write as _;
use thermofrac_analysis::numbers::NumberStyle;
use thermofrac_analysis::stats::Summary;

/// The quantities summarised, in output order: the [`SampleRecord`] fields flagged
/// [`SUMMARY`](crate::schema::SUMMARY).
pub fn quantities() -> impl Iterator<Item = &'static str> {
    SampleRecord::FIELDS
        .iter()
        .filter(|f| f.summarised())
        .map(|f| f.name)
}

/// Per quantity present in the samples, the summary of its finite values (censored
/// samples have no lifetime, and `ln τ` of a sample broken at start is `−∞`, so they
/// are left out of those quantities).
pub fn summarise(samples: &[Value]) -> Map<String, Value> {
    let mut summary = Map::new();
    for q in quantities() {
        if !samples.iter().any(|s| s.get(q).is_some()) {
            continue;
        }
        let values: Vec<f64> = samples
            .iter()
            .filter_map(|s| s.get(q).and_then(Value::as_f64))
            .collect();
        let s = Summary::of(&values);
        summary.insert(
            q.into(),
            json!({"mean": s.mean, "std": s.std, "stderr": s.stderr, "n": s.n}),
        );
    }
    let count = |key: &str| {
        samples
            .iter()
            .filter(|s| s.get(key) == Some(&Value::Bool(true)))
            .count()
    };
    summary.insert("broken_at_start".into(), json!(count("broken_at_start")));
    if samples.iter().any(|s| s.get("censored").is_some()) {
        summary.insert("censored".into(), json!(count("censored")));
    }
    summary
}

/// The JSON document `{"command", "parameters", "samples", "summary"}`.
pub fn json_document(command: &str, parameters: Value, records: &[SampleRecord]) -> Value {
    let samples: Vec<Value> = records
        .iter()
        .map(|r| serde_json::to_value(r).expect("records serialise"))
        .collect();
    let summary = summarise(&samples);
    json!({
        "command": command,
        "parameters": parameters,
        "samples": samples,
        "summary": summary,
    })
}

/// The text of a JSON value in a CSV cell or a table: nothing for null, strings
/// unquoted.
pub fn cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// CSV text: a header and one record per row (cells quoted where CSV needs it).
pub fn csv_text<'a>(header: &[&str], rows: impl Iterator<Item = Vec<&'a Value>>) -> String {
    let mut writer = csv::Writer::from_writer(Vec::new());
    let mut write = |record: Vec<String>| {
        writer
            .write_record(&record)
            .expect("writing to memory does not fail");
    };
    write(header.iter().map(|h| h.to_string()).collect());
    for row in rows {
        write(row.into_iter().map(cell).collect());
    }
    let bytes = writer
        .into_inner()
        .expect("writing to memory does not fail");
    String::from_utf8(bytes).expect("CSV of UTF-8 cells is UTF-8")
}

/// CSV of a run's records, from their schema: a header of the fields any record
/// reports, in schema order, and one row per record (an empty cell where a record
/// reports no value).
pub fn csv(records: &[SampleRecord]) -> String {
    if records.is_empty() {
        return String::new();
    }
    let cells: Vec<Vec<Option<Value>>> = records.iter().map(SampleRecord::cells).collect();
    let reported: Vec<usize> = (0..SampleRecord::FIELDS.len())
        .filter(|&i| cells.iter().any(|row| row[i].is_some()))
        .collect();
    let header: Vec<&str> = reported
        .iter()
        .map(|&i| SampleRecord::FIELDS[i].name)
        .collect();
    csv_text(
        &header,
        cells.iter().map(|row| {
            reported
                .iter()
                .map(|&i| row[i].as_ref().unwrap_or(&Value::Null))
                .collect()
        }),
    )
}

/// How the run table writes numbers: 6 decimals, or 4 in exponent form below 1e-3 and
/// from 1e6.
const NUMBERS: NumberStyle = NumberStyle {
    decimals: 6,
    exponent_decimals: 4,
    low: 1e-3,
    high: 1e6,
    zero: None,
    undefined: None,
};

/// A number of the run table; `—` for a missing value.
fn number(x: &Value) -> String {
    x.as_f64().map_or_else(|| "—".into(), |v| NUMBERS.format(v))
}

/// A readable summary: parameters, then one line per quantity.
pub fn table(document: &Value) -> String {
    let mut out = String::new();
    let p = &document["parameters"];
    let _ = writeln!(
        out,
        "thermofrac {} — {}",
        cell(&document["command"]),
        cell(&p["lattice"])
    );
    if let Some(obj) = p.as_object() {
        let mut line = Vec::new();
        for (k, v) in obj {
            if k != "lattice" && !v.is_null() {
                line.push(format!("{k} = {}", cell(v)));
            }
        }
        let _ = writeln!(out, "{}", line.join(", "));
    }
    let summary = &document["summary"];
    let _ = writeln!(
        out,
        "{:<16} {:>14} {:>14} {:>14} {:>6}",
        "quantity", "mean", "std", "stderr", "n"
    );
    for q in quantities() {
        let Some(s) = summary.get(q) else { continue };
        let _ = writeln!(
            out,
            "{:<16} {:>14} {:>14} {:>14} {:>6}",
            q,
            number(&s["mean"]),
            number(&s["std"]),
            number(&s["stderr"]),
            cell(&s["n"])
        );
    }
    let _ = write!(
        out,
        "broken at start: {}",
        cell(&summary["broken_at_start"])
    );
    if let Some(c) = summary.get("censored") {
        let _ = write!(out, ", censored: {}", cell(c));
    }
    out.push('\n');
    out
}
