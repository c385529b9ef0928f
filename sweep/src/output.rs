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

/// CSV of a run: a header and one row per sample (empty cell for a missing value).
pub fn csv(document: &Value) -> String {
    let samples = document["samples"].as_array().cloned().unwrap_or_default();
    let Some(first) = samples.first().and_then(Value::as_object) else {
        return String::new();
    };
    let header: Vec<&str> = first.keys().map(String::as_str).collect();
    csv_text(
        &header,
        samples
            .iter()
            .map(|s| header.iter().map(|k| &s[*k]).collect()),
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
