//! Formats a run's results as a table, one JSON document, or CSV.

use crate::run::SampleRecord;
use serde_json::{Map, Value, json};
use std::fmt::Write as _;
use thermofrac_model::stats::Summary;

/// Quantities summarised, in output order, with the samples that count for each.
pub const QUANTITIES: [&str; 8] = [
    "modulus",
    "critical_force",
    "plastic_bound",
    "lifetime",
    "log_lifetime",
    "thermal_breaks",
    "overload_breaks",
    "wall_seconds",
];

/// Per quantity present in the samples, the summary of its finite values (censored
/// samples have no lifetime, and `ln τ` of a sample broken at start is `−∞`, so they
/// are left out of those quantities).
pub fn summarise(samples: &[Value]) -> Map<String, Value> {
    let mut summary = Map::new();
    for q in QUANTITIES {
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

fn cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// CSV: a header and one row per sample (empty cell for a missing value).
pub fn csv(document: &Value) -> String {
    let samples = document["samples"].as_array().cloned().unwrap_or_default();
    let mut out = String::new();
    let Some(first) = samples.first().and_then(Value::as_object) else {
        return out;
    };
    let header: Vec<&String> = first.keys().collect();
    let line: Vec<&str> = header.iter().map(|k| k.as_str()).collect();
    out.push_str(&line.join(","));
    out.push('\n');
    for s in &samples {
        let row: Vec<String> = header.iter().map(|k| cell(&s[k.as_str()])).collect();
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

fn number(x: &Value) -> String {
    match x.as_f64() {
        Some(v) if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-3) => format!("{v:.4e}"),
        Some(v) => format!("{v:.6}"),
        None => "—".into(),
    }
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
    for q in QUANTITIES {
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
