//! The output schema, declared once: every field a sample reports (its name, its SQL
//! type, whether it is summarised or is a timing, its documentation) stands in one
//! [`record!`](crate::record) declaration, from which the struct, the JSON and CSV
//! writers, the store's columns and the export's summaries all follow. A new output
//! field is one line there.

use rusqlite::types::Value as Sql;
use serde_json::Value as Json;

/// A field is summarised (mean, std, stderr) in run summaries and exports.
pub const SUMMARY: u8 = 1;
/// A field measures time, not results: two runs of one sample may differ in it.
pub const TIMING: u8 = 2;
/// A field describes a sweep point: it heads the point's row in a summary export.
pub const POINT: u8 = 4;
/// A field with no flag.
pub const PLAIN: u8 = 0;

/// One declared output field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldSpec {
    /// Its name, in JSON, CSV and the store.
    pub name: &'static str,
    /// Its column type in the store (`REAL`, `INTEGER NOT NULL`, …); empty when it is
    /// not stored.
    pub sql: &'static str,
    /// [`SUMMARY`], [`TIMING`] and [`POINT`] flags.
    pub flags: u8,
    /// The store's schema version that added its column (1: the first), from which the
    /// store's migrations are derived.
    pub since: i64,
    /// What it is.
    pub doc: &'static str,
}

impl FieldSpec {
    /// Summarised in run summaries and exports.
    pub const fn summarised(&self) -> bool {
        self.flags & SUMMARY != 0
    }

    /// A timing.
    pub const fn timing(&self) -> bool {
        self.flags & TIMING != 0
    }

    /// Describes a sweep point.
    pub const fn describes_point(&self) -> bool {
        self.flags & POINT != 0
    }

    /// Stored in the sweep store.
    pub const fn stored(&self) -> bool {
        !self.sql.is_empty()
    }
}

/// A value as one field of a record reports it: `None` when the field does not apply
/// (left out of JSON), `Some(Json::Null)` when it applies but has no value.
pub trait Cell {
    /// The value.
    fn cell(&self) -> Option<Json>;
}

macro_rules! plain_cells {
    ($($ty:ty),*) => {$(
        impl Cell for $ty {
            fn cell(&self) -> Option<Json> {
                Some(Json::from(*self))
            }
        }
        impl Cell for Option<$ty> {
            fn cell(&self) -> Option<Json> {
                self.map(Json::from)
            }
        }
    )*};
}
plain_cells!(u64, usize, bool, f64, &'static str);

impl Cell for String {
    fn cell(&self) -> Option<Json> {
        Some(Json::from(self.as_str()))
    }
}

macro_rules! nullable_cells {
    ($($ty:ty),*) => {$(
        impl Cell for Option<Option<$ty>> {
            fn cell(&self) -> Option<Json> {
                self.map(|v| v.map_or(Json::Null, Json::from))
            }
        }
    )*};
}
nullable_cells!(f64, u64);

/// The value of a JSON cell as the store holds it in a column of type `sql`: booleans as
/// integers, whole numbers in `TEXT` columns (seeds, which are u64) as decimal text.
pub fn to_sql(value: Option<&Json>, sql: &str) -> Sql {
    match value {
        None | Some(Json::Null) => Sql::Null,
        Some(Json::Bool(b)) => Sql::Integer(i64::from(*b)),
        Some(Json::Number(n)) if sql.starts_with("TEXT") => Sql::Text(n.to_string()),
        Some(Json::Number(n)) => match n.as_i64() {
            Some(i) => Sql::Integer(i),
            None => Sql::Real(n.as_f64().unwrap_or(f64::NAN)),
        },
        Some(Json::String(s)) => Sql::Text(s.clone()),
        Some(other) => Sql::Text(other.to_string()),
    }
}

/// A stored value as JSON.
pub fn from_sql(value: &Sql) -> Json {
    match value {
        Sql::Null => Json::Null,
        Sql::Integer(i) => Json::from(*i),
        Sql::Real(x) => Json::from(*x),
        Sql::Text(s) => Json::from(s.as_str()),
        Sql::Blob(b) => Json::from(b.clone()),
    }
}

/// Declares a record struct whose every field is also an entry of its `FIELDS`
/// schema: `name: Type => ("SQL TYPE", FLAGS)`, each with a doc comment; a stored column
/// added after the store's first schema says which version added it:
/// `name: Type => ("SQL TYPE", FLAGS, since 3)` (its SQL type then carries the default
/// that older samples get).
#[macro_export]
macro_rules! record {
    (
        $(#[$meta:meta])*
        pub struct $record:ident {
            $(
                #[doc = $doc:literal]
                $field:ident : $ty:ty => ($sql:literal, $flags:expr $(, since $since:literal)?)
            ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        pub struct $record {
            $(
                #[doc = $doc]
                pub $field: $ty,
            )+
        }

        impl $record {
            /// The schema: one entry per field, in output order.
            pub const FIELDS: &'static [$crate::schema::FieldSpec] = &[$(
                $crate::schema::FieldSpec {
                    name: stringify!($field),
                    sql: $sql,
                    flags: $flags,
                    since: 1 $(+ $since - 1)?,
                    doc: $doc,
                }
            ),+];

            /// Every field's value, in the order of [`Self::FIELDS`].
            pub fn cells(&self) -> Vec<Option<serde_json::Value>> {
                vec![$($crate::schema::Cell::cell(&self.$field)),+]
            }

            /// The fields that apply, as a JSON object in schema order.
            pub fn to_json(&self) -> serde_json::Map<String, serde_json::Value> {
                Self::FIELDS
                    .iter()
                    .zip(self.cells())
                    .filter_map(|(f, v)| v.map(|v| (f.name.to_string(), v)))
                    .collect()
            }
        }

        impl serde::Serialize for $record {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                self.to_json().serialize(s)
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn cells_distinguish_absent_null_and_values() {
        assert_eq!(None::<f64>.cell(), None);
        assert_eq!(Some(None::<f64>).cell(), Some(Json::Null));
        assert_eq!(Some(Some(2.5)).cell(), Some(json!(2.5)));
        assert_eq!(f64::INFINITY.cell(), Some(Json::Null));
        assert_eq!(true.cell(), Some(json!(true)));
    }

    #[test]
    fn sql_values_follow_the_column_type() {
        assert_eq!(to_sql(Some(&json!(true)), "INTEGER"), Sql::Integer(1));
        assert_eq!(
            to_sql(Some(&json!(u64::MAX)), "TEXT NOT NULL"),
            Sql::Text(u64::MAX.to_string())
        );
        assert_eq!(to_sql(Some(&json!(0.5)), "REAL"), Sql::Real(0.5));
        assert_eq!(to_sql(Some(&json!(3)), "REAL"), Sql::Integer(3));
        assert_eq!(to_sql(None, "REAL"), Sql::Null);
        assert_eq!(from_sql(&Sql::Text("x".into())), json!("x"));
    }
}
