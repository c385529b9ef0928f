//! Lifetime data from a CSV file: one row per sample, checked row by row.
//!
//! Columns (by header name, any order; lines starting with `#` are comments):
//! `porosity`, `stress` (the applied `F0`), `lifetime`, and either `temperature` (K:
//! SI units, `k_BT = k_B T`) or `kt` (the model's units); optionally `strength` (`F_c`)
//! and `modulus` (`E`). Without them `E = (1 − 2Φ) E_solid` and `F_c` comes from a
//! [`StrengthLaw`]. Other columns are ignored.

use crate::lifetime::{DesignProblem, Observation, Units, check_design};
use serde::Serialize;
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// Boltzmann's constant, J/K (exact in the SI since 2019).
pub const BOLTZMANN: f64 = 1.380_649e-23;

/// A problem with the data, located by row and column where it has one.
#[derive(Debug, Clone, PartialEq)]
pub struct DataError {
    /// The data file.
    pub file: PathBuf,
    /// Data row (1 = first row after the header) and its line in the file.
    pub row: Option<(usize, u64)>,
    /// The column at fault.
    pub column: Option<String>,
    /// What is wrong.
    pub problem: String,
}

impl fmt::Display for DataError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some((row, line)) = self.row {
            write!(f, ": row {row} (line {line})")?;
        }
        if let Some(c) = &self.column {
            write!(f, ", column `{c}`")?;
        }
        write!(f, ": {}", self.problem)
    }
}

impl std::error::Error for DataError {}

impl DataError {
    fn at(path: &Path, row: Option<(usize, u64)>, column: Option<&str>, problem: String) -> Self {
        Self {
            file: path.to_path_buf(),
            row,
            column: column.map(str::to_string),
            problem,
        }
    }
}

/// `F_c(Φ)` when the data have no strength column.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "law")]
pub enum StrengthLaw {
    /// `F_c = a + b ln Φ` (the paper's experimental strengths).
    Logarithmic {
        /// `a`.
        a: f64,
        /// `b`.
        b: f64,
    },
    /// `F_c = f0 e^{−ν Φ}` (the model's Fig. 1b).
    Exponential {
        /// `f0`.
        f0: f64,
        /// `ν`.
        nu: f64,
    },
}

impl StrengthLaw {
    /// `F_c(Φ)`.
    pub fn at(&self, porosity: f64) -> f64 {
        match *self {
            StrengthLaw::Logarithmic { a, b } => a + b * porosity.ln(),
            StrengthLaw::Exponential { f0, nu } => f0 * (-nu * porosity).exp(),
        }
    }
}

impl std::str::FromStr for StrengthLaw {
    type Err = String;
    /// `log:A,B` or `exp:F0,NU`.
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "'{s}' is not a strength law: write log:A,B (F_c = A + B ln Φ) or exp:F0,NU (F_c = F0 e^(−NU Φ))"
            )
        };
        let (kind, values) = s.split_once(':').ok_or_else(bad)?;
        let numbers: Vec<f64> = values
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?;
        let [p, q] = numbers[..] else {
            return Err(bad());
        };
        if !p.is_finite() || !q.is_finite() {
            return Err(bad());
        }
        match kind.trim() {
            "log" => Ok(StrengthLaw::Logarithmic { a: p, b: q }),
            "exp" => Ok(StrengthLaw::Exponential { f0: p, nu: q }),
            _ => Err(bad()),
        }
    }
}

/// What fills in missing columns.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Defaults {
    /// `E_solid` for `E = (1 − 2Φ) E_solid` (model units: 1 when not given).
    pub solid_modulus: Option<f64>,
    /// `F_c(Φ)` when there is no `strength` column.
    pub strength_law: Option<StrengthLaw>,
}

/// Lifetime data, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Units (from the temperature column's name).
    pub units: Units,
    /// One observation per row.
    pub observations: Vec<Observation>,
}

/// One raw row: column name → value, with its position.
pub struct RawRow<'a> {
    /// Data row number (from 1).
    pub row: usize,
    /// Line in the file.
    pub line: u64,
    /// Values by column.
    pub values: HashMap<&'a str, f64>,
}

/// The columns a lifetime file may have; any other column is ignored.
pub const COLUMNS: [&str; 7] = [
    "porosity",
    "stress",
    "lifetime",
    "temperature",
    "kt",
    "strength",
    "modulus",
];

/// Reads and checks a lifetime CSV file. Columns other than [`COLUMNS`] (a note, a
/// sample name) are ignored, as are empty cells past the header's last column (a
/// trailing comma); a column named twice is refused. Line numbers count every line
/// of the file, whatever its line endings.
pub fn read_csv(path: &Path, defaults: Defaults) -> Result<Dataset, DataError> {
    let bytes = std::fs::read(path)
        .map_err(|e| DataError::at(path, None, None, format!("cannot read: {e}")))?;
    // Lines end at '\n' (a '\r' before it is part of the ending), so that positions
    // are the lines an editor shows, for LF and CRLF files alike.
    let text = String::from_utf8_lossy(&bytes).replace("\r\n", "\n");
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| DataError::at(path, None, None, format!("cannot read the header: {e}")))?
        .iter()
        .map(str::to_string)
        .collect();
    let used = known_columns(path, &header)?;
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            DataError::at(path, Some((i + 1, line)), None, e.to_string())
        })?;
        rows.push(raw_row(path, i + 1, &record, header.len(), &used)?);
    }
    let names: Vec<&str> = used.iter().map(|&(_, c)| c).collect();
    observations(path, &names, &rows, defaults)
}

/// The known columns of `header` and where they are; a column named twice is refused.
fn known_columns(path: &Path, header: &[String]) -> Result<Vec<(usize, &'static str)>, DataError> {
    let mut used: Vec<(usize, &'static str)> = Vec::new();
    for (i, name) in header.iter().enumerate() {
        let Some(known) = COLUMNS.iter().find(|c| **c == name.as_str()) else {
            continue;
        };
        if let Some((j, _)) = used.iter().find(|(_, c)| c == known) {
            return Err(DataError::at(
                path,
                None,
                Some(known),
                format!(
                    "named twice in the header (columns {} and {}): keep one",
                    j + 1,
                    i + 1
                ),
            ));
        }
        used.push((i, known));
    }
    Ok(used)
}

/// Data row `row` (`record`, under a header of `columns` columns): the values of the
/// known columns `used`, each a finite number.
fn raw_row(
    path: &Path,
    row: usize,
    record: &csv::StringRecord,
    columns: usize,
    used: &[(usize, &'static str)],
) -> Result<RawRow<'static>, DataError> {
    let at = Some((row, record.position().map_or(0, |p| p.line())));
    if record.len() < columns {
        return Err(DataError::at(
            path,
            at,
            None,
            format!(
                "{} cells, but the header names {} columns",
                record.len(),
                columns
            ),
        ));
    }
    if let Some(extra) = record.iter().skip(columns).find(|c| !c.is_empty()) {
        return Err(DataError::at(
            path,
            at,
            None,
            format!(
                "'{extra}' lies past the header's {columns} columns: name its column in the header"
            ),
        ));
    }
    let mut values = HashMap::new();
    for &(c, name) in used {
        let cell = &record[c];
        let v: f64 = cell.parse().map_err(|_| {
            let problem = if cell.is_empty() {
                "empty cell: every row needs a value here".to_string()
            } else {
                format!("'{cell}' is not a number")
            };
            DataError::at(path, at, Some(name), problem)
        })?;
        if !v.is_finite() {
            return Err(DataError::at(
                path,
                at,
                Some(name),
                format!("{cell} is not a finite number"),
            ));
        }
        values.insert(name, v);
    }
    Ok(RawRow {
        row,
        line: at.map_or(0, |a| a.1),
        values,
    })
}

/// Checks raw rows (from a CSV file or a sweep database) and completes them.
pub fn observations(
    path: &Path,
    columns: &[&str],
    rows: &[RawRow],
    defaults: Defaults,
) -> Result<Dataset, DataError> {
    let (units, solid) = units_and_solid(path, columns, defaults)?;
    let mut out = Vec::with_capacity(rows.len());
    for raw in rows {
        out.push(observation(&Cells { path, raw }, units, solid, defaults)?);
    }
    if out.is_empty() {
        return Err(DataError::at(path, None, None, "no data rows".into()));
    }
    // The fits' problem as they scale it, before it is solved: a row that would make it
    // singular is named with the cell (or the flag) that sets it.
    let from_law = !columns.contains(&"strength");
    check_design(&out).map_err(|d| design_error(path, rows, d, units, solid, from_law))?;
    Ok(Dataset {
        units,
        observations: out,
    })
}

/// The units the columns give, and `E_solid` when `E = (1 − 2Φ) E_solid` stands in for
/// a modulus column; refuses columns (and defaults) that leave a value unknown.
fn units_and_solid(
    path: &Path,
    columns: &[&str],
    defaults: Defaults,
) -> Result<(Units, Option<f64>), DataError> {
    let has = |c: &str| columns.contains(&c);
    let expected = "columns: porosity, stress, lifetime, and temperature (K) or kt; optional strength, modulus";
    for c in ["porosity", "stress", "lifetime"] {
        if !has(c) {
            return Err(DataError::at(
                path,
                None,
                Some(c),
                format!("missing column ({expected})"),
            ));
        }
    }
    let units = match (has("temperature"), has("kt")) {
        (true, false) => Units::Si,
        (false, true) => Units::Model,
        (true, true) => {
            return Err(DataError::at(
                path,
                None,
                Some("kt"),
                "give temperature (K, SI units) or kt (model units), not both".into(),
            ));
        }
        (false, false) => {
            return Err(DataError::at(
                path,
                None,
                Some("temperature"),
                format!("missing column ({expected})"),
            ));
        }
    };
    if !has("strength") && defaults.strength_law.is_none() {
        return Err(DataError::at(
            path,
            None,
            Some("strength"),
            "missing column, and no strength law given (--strength-law log:A,B or exp:F0,NU)"
                .into(),
        ));
    }
    let solid = match (has("modulus"), defaults.solid_modulus, units) {
        (true, _, _) => None,
        (false, Some(e), _) => Some(e),
        (false, None, Units::Model) => Some(1.0),
        (false, None, Units::Si) => {
            return Err(DataError::at(
                path,
                None,
                Some("modulus"),
                "missing column, and no --solid-modulus for E = (1 − 2Φ) E_solid".into(),
            ));
        }
    };
    Ok((units, solid))
}

/// One raw row under check, with its file for the errors it names.
struct Cells<'a> {
    /// The data file.
    path: &'a Path,
    /// The row.
    raw: &'a RawRow<'a>,
}

impl Cells<'_> {
    /// The row's value in column `c`, if it has one.
    fn get(&self, c: &str) -> Option<f64> {
        self.raw.values.get(c).copied()
    }

    /// An error at column `c` of the row unless `ok`, saying its value breaks `rule`.
    fn need(&self, c: &str, ok: bool, rule: &str) -> Result<(), DataError> {
        if ok {
            Ok(())
        } else {
            Err(DataError::at(
                self.path,
                Some((self.raw.row, self.raw.line)),
                Some(c),
                format!("{} is not allowed: {rule}", self.get(c).unwrap_or(f64::NAN)),
            ))
        }
    }

    /// `k_BT`, from the temperature (K) or the `kt` column as `units` say.
    fn kt(&self, units: Units) -> Result<f64, DataError> {
        Ok(match units {
            Units::Si => {
                let t = self.get("temperature").unwrap_or(f64::NAN);
                self.need("temperature", t > 0.0, "temperatures (K) must be > 0")?;
                self.need(
                    "temperature",
                    BOLTZMANN * t > 0.0,
                    "k_BT = k_B T underflows to 0: temperatures are in kelvin",
                )?;
                BOLTZMANN * t
            }
            Units::Model => {
                let kt = self.get("kt").unwrap_or(f64::NAN);
                self.need("kt", kt > 0.0, "k_BT must be > 0")?;
                kt
            }
        })
    }

    /// `E`: `(1 − 2Φ) E_solid` with `solid` given, else the modulus column.
    fn modulus(&self, solid: Option<f64>, porosity: f64) -> Result<f64, DataError> {
        Ok(match solid {
            Some(e) => {
                let modulus = (1.0 - 2.0 * porosity) * e;
                self.need(
                    "porosity",
                    modulus > 0.0 && modulus.is_finite(),
                    "E = (1 − 2Φ) E_solid must be a positive finite number",
                )?;
                modulus
            }
            None => {
                let e = self.get("modulus").unwrap_or(f64::NAN);
                self.need("modulus", e > 0.0, "the modulus must be > 0")?;
                e
            }
        })
    }

    /// `F_c`, from the strength column or the defaults' law, which must exceed the
    /// stress `stress`.
    fn strength(&self, defaults: Defaults, porosity: f64, stress: f64) -> Result<f64, DataError> {
        let (strength, column) = match self.get("strength") {
            Some(f) => (f, "strength"),
            None => (
                defaults
                    .strength_law
                    .map_or(f64::NAN, |law| law.at(porosity)),
                "porosity",
            ),
        };
        if strength.is_nan() || strength <= stress {
            return Err(DataError::at(
                self.path,
                Some((self.raw.row, self.raw.line)),
                Some(column),
                format!(
                    "the strength F_c = {strength:.6e} is not above the stress {stress:.6e}: \
                     the lifetime laws hold for F0 < F_c"
                ),
            ));
        }
        Ok(strength)
    }
}

/// The observation of one row, checked, in `units`, with `E_solid` `solid` standing in
/// for a modulus column where given.
fn observation(
    cells: &Cells,
    units: Units,
    solid: Option<f64>,
    defaults: Defaults,
) -> Result<Observation, DataError> {
    let porosity = cells.get("porosity").unwrap_or(f64::NAN);
    cells.need(
        "porosity",
        (0.0..0.5).contains(&porosity),
        "porosities must be in [0, 0.5) (E = (1 − 2Φ)E vanishes at 0.5)",
    )?;
    let stress = cells.get("stress").unwrap_or(f64::NAN);
    cells.need("stress", stress > 0.0, "the applied stress must be > 0")?;
    // A lifetime, or (from a sweep database) its logarithm where τ overflowed.
    let (lifetime, log_lifetime) = match (cells.get("lifetime"), cells.get("log_lifetime")) {
        (Some(t), _) => {
            cells.need("lifetime", t > 0.0, "lifetimes must be > 0")?;
            (t, t.ln())
        }
        (None, Some(l)) => (l.exp(), l),
        (None, None) => (f64::NAN, f64::NAN),
    };
    let kt = cells.kt(units)?;
    let modulus = cells.modulus(solid, porosity)?;
    let strength = cells.strength(defaults, porosity, stress)?;
    Ok(Observation {
        porosity,
        stress,
        kt,
        lifetime,
        log_lifetime,
        strength,
        modulus,
    })
}

/// The design problem `d` of the observations from `rows`, as an error at the row and
/// the cell (or flag) that sets the input at fault: `E_solid` `solid` where it stands in
/// for a modulus column, `F_c` from the strength law where `from_law`.
fn design_error(
    path: &Path,
    rows: &[RawRow],
    d: DesignProblem,
    units: Units,
    solid: Option<f64>,
    from_law: bool,
) -> DataError {
    let raw = &rows[d.index];
    let v = d.value;
    let (column, who) = match d.input {
        "modulus" => match solid {
            Some(e) => (
                None,
                format!("E = (1 − 2Φ) E_solid = {v:e} (--solid-modulus {e:e})"),
            ),
            None => (Some("modulus"), format!("E = {v:e}")),
        },
        "strength" if from_law => (
            Some("porosity"),
            format!("F_c − F0 = {v:e} (F_c from --strength-law)"),
        ),
        "strength" => (Some("strength"), format!("F_c − F0 = {v:e}")),
        "kt" if units == Units::Si => (Some("temperature"), format!("k_BT = {v:e}")),
        "kt" => (Some("kt"), format!("k_BT = {v:e}")),
        "stress" => (Some("stress"), format!("F0 = {v:e}")),
        other => (Some(other), format!("ln τ = {v:e}")),
    };
    DataError::at(
        path,
        Some((raw.row, raw.line)),
        column,
        format!("{who} {}", d.problem),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes `text` to a file of its own (tests run in parallel) and reads it.
    fn read(name: &str, text: &str, defaults: Defaults) -> Result<Dataset, DataError> {
        static FILES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = FILES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("thermofrac-data-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        read_csv(&path, defaults)
    }

    const GOOD: &str = "# a comment\nporosity,stress,temperature,lifetime\n0.36,2.8e7,298.15,120\n0.47,8e6,298.15,3000\n";

    fn with_law() -> Defaults {
        Defaults {
            solid_modulus: Some(2e10),
            strength_law: Some(StrengthLaw::Logarithmic { a: -5e7, b: -8e7 }),
        }
    }

    #[test]
    fn reads_si_rows_and_fills_modulus_and_strength() {
        let d = read("good.csv", GOOD, with_law()).unwrap();
        assert_eq!(d.units, Units::Si);
        let o = d.observations[0];
        assert!((o.modulus - 0.28 * 2e10).abs() < 1.0);
        assert!((o.kt - BOLTZMANN * 298.15).abs() < 1e-30);
        assert!((o.strength - (-5e7 - 8e7 * 0.36f64.ln())).abs() < 1e-6);
    }

    fn problem(text: &str, defaults: Defaults) -> String {
        read("bad.csv", text, defaults).unwrap_err().to_string()
    }

    #[test]
    fn bad_data_names_row_and_column() {
        let e = problem(&GOOD.replace("lifetime", "life"), with_law());
        assert!(e.contains("column `lifetime`: missing column"), "{e}");
        let e = problem(&GOOD.replace(",3000", ",-3"), with_law());
        assert!(
            e.contains("row 2 (line 4), column `lifetime`: -3 is not allowed"),
            "{e}"
        );
        let e = problem(&GOOD.replace("298.15,120", "0,120"), with_law());
        assert!(e.contains("row 1 (line 3), column `temperature`"), "{e}");
        let e = problem(&GOOD.replace(",120", ",NaN"), with_law());
        assert!(
            e.contains("row 1 (line 3), column `lifetime`: NaN is not a finite number"),
            "{e}"
        );
        let e = problem(&GOOD.replace("0.47,", "0.5,"), with_law());
        assert!(
            e.contains("row 2 (line 4), column `porosity`: 0.5 is not allowed"),
            "{e}"
        );
        let e = problem(&GOOD.replace(",120", ",abc"), with_law());
        assert!(e.contains("'abc' is not a number"), "{e}");
        let e = problem(GOOD, Defaults::default());
        assert!(e.contains("column `strength`: missing column"), "{e}");
        let e = problem(&GOOD.replace("2.8e7", "9e7"), with_law());
        assert!(
            e.contains("row 1 (line 3), column `porosity`: the strength"),
            "{e}"
        );
    }

    #[test]
    fn other_columns_and_a_trailing_comma_are_ignored() {
        let plain = read("plain.csv", GOOD, with_law()).unwrap();
        let noted = GOOD
            .replace("lifetime\n", "lifetime,note\n")
            .replace(",120\n", ",120,cracked early\n")
            .replace(",3000\n", ",3000,\n");
        assert_eq!(read("noted.csv", &noted, with_law()).unwrap(), plain);
        let trailing = GOOD.replace(",120\n", ",120,\n");
        assert_eq!(read("trailing.csv", &trailing, with_law()).unwrap(), plain);
        // A value past the header's columns has no name: refused.
        let e = problem(&GOOD.replace(",120\n", ",120,7\n"), with_law());
        assert!(
            e.contains("row 1 (line 3): '7' lies past the header's 4 columns"),
            "{e}"
        );
        let e = problem(&GOOD.replace(",120\n", "\n"), with_law());
        assert!(
            e.contains("row 1 (line 3): 3 cells, but the header names 4"),
            "{e}"
        );
    }

    #[test]
    fn a_column_named_twice_is_refused() {
        let e = problem(
            &GOOD
                .replace("lifetime\n", "lifetime,stress\n")
                .replace(",120\n", ",120,1\n")
                .replace(",3000\n", ",3000,1\n"),
            with_law(),
        );
        assert!(
            e.contains("column `stress`: named twice in the header (columns 2 and 5)"),
            "{e}"
        );
    }

    #[test]
    fn crlf_files_report_the_lines_an_editor_shows() {
        let crlf = GOOD.replace('\n', "\r\n").replace(",3000", ",-3");
        let e = problem(&crlf, with_law());
        assert!(e.contains("row 2 (line 4), column `lifetime`"), "{e}");
        let e = problem(&crlf.replace(",120", ","), with_law());
        assert!(
            e.contains("row 1 (line 3), column `lifetime`: empty cell"),
            "{e}"
        );
    }

    #[test]
    fn strength_laws_parse() {
        assert_eq!(
            "log:1,-2".parse::<StrengthLaw>(),
            Ok(StrengthLaw::Logarithmic { a: 1.0, b: -2.0 })
        );
        assert_eq!(
            "exp:1,4.4".parse::<StrengthLaw>(),
            Ok(StrengthLaw::Exponential { f0: 1.0, nu: 4.4 })
        );
        assert!("log:1".parse::<StrengthLaw>().is_err());
        assert!("pow:1,2".parse::<StrengthLaw>().is_err());
        assert!("exp:nan,2".parse::<StrengthLaw>().is_err());
    }
}
