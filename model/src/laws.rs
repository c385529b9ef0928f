//! The text form shared by the per-spring disorder laws ([`crate::ThresholdLaw`],
//! [`crate::StiffnessLaw`]): `homogeneous` or `name:v1,v2,…`, read and written through
//! `FromStr` and `Display`, and serde through the same text.

/// `name:v1,v2,…` split into the name and its numbers; `None` when there is no `:` or
/// a value is not a number.
pub(crate) fn split(text: &str) -> Option<(&str, Vec<f64>)> {
    let (name, values) = text.split_once(':')?;
    let numbers = values
        .split(',')
        .map(|v| v.trim().parse::<f64>().ok())
        .collect::<Option<Vec<f64>>>()?;
    Some((name.trim(), numbers))
}

/// Serde for a type through its `Display` and `FromStr` forms (a plan's and a store's
/// text for a law).
macro_rules! serde_as_text {
    ($ty:ty) => {
        impl serde::Serialize for $ty {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_str(self)
            }
        }

        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let text = String::deserialize(d)?;
                text.parse().map_err(serde::de::Error::custom)
            }
        }
    };
}
pub(crate) use serde_as_text;
