//! Names of the project's choice enums (lateral boundary, dynamics, porosity ensemble,
//! backend, …): one table per enum, from which its `Display`, `FromStr` and serde forms
//! all come, so the command line, plans, stores and reports spell every choice alike.

/// An enum whose values have one name each (kebab-case), listed in [`Named::ALL`].
pub trait Named: Copy + Eq + 'static {
    /// Every value, in the order they are documented.
    const ALL: &'static [Self];
    /// Every name, in the order of [`Named::ALL`].
    const NAMES: &'static [&'static str];
    /// The value's name.
    fn name(self) -> &'static str;
}

/// A name that is none of an enum's.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("'{given}' is not one of: {}", .allowed.join(", "))]
pub struct UnknownName {
    /// What was given.
    pub given: String,
    /// The names allowed.
    pub allowed: &'static [&'static str],
}

/// Implements [`Named`], `Display`, `FromStr` and serde (as the name) for a fieldless
/// enum from one table of `Variant => "name"`.
#[macro_export]
macro_rules! named_enum {
    ($ty:ident { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// The name on the command line, in plans, stores and reports.
            pub const fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }
        impl $crate::names::Named for $ty {
            const ALL: &'static [Self] = &[$($ty::$variant),+];
            const NAMES: &'static [&'static str] = &[$($name),+];
            fn name(self) -> &'static str {
                <$ty>::name(self)
            }
        }
        impl ::std::fmt::Display for $ty {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }
        impl ::std::str::FromStr for $ty {
            type Err = $crate::names::UnknownName;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                match s {
                    $($name => Ok($ty::$variant),)+
                    _ => Err($crate::names::UnknownName {
                        given: s.to_string(),
                        allowed: <$ty as $crate::names::Named>::NAMES,
                    }),
                }
            }
        }
        impl ::serde::Serialize for $ty {
            fn serialize<S: ::serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.name())
            }
        }
        impl<'de> ::serde::Deserialize<'de> for $ty {
            fn deserialize<D: ::serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct Names;
                impl ::serde::de::Visitor<'_> for Names {
                    type Value = $ty;
                    fn expecting(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                        write!(f, "one of {:?}", <$ty as $crate::names::Named>::NAMES)
                    }
                    fn visit_str<E: ::serde::de::Error>(self, text: &str) -> Result<$ty, E> {
                        text.parse().map_err(|_| {
                            E::unknown_variant(text, <$ty as $crate::names::Named>::NAMES)
                        })
                    }
                }
                d.deserialize_str(Names)
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::Named;
    use crate::{Dynamics, LateralBoundary, PorosityEnsemble};

    fn round_trips<T: Named + std::fmt::Display + std::str::FromStr + std::fmt::Debug>() {
        for (&value, &name) in T::ALL.iter().zip(T::NAMES) {
            assert_eq!(value.name(), name);
            assert_eq!(value.to_string(), name);
            assert_eq!(name.parse::<T>().ok(), Some(value));
        }
        assert!("no-such-name".parse::<T>().is_err());
    }

    #[test]
    fn names_parse_print_and_serialise_alike() {
        round_trips::<LateralBoundary>();
        round_trips::<Dynamics>();
        round_trips::<PorosityEnsemble>();
        assert_eq!(
            serde_json::to_string(&PorosityEnsemble::Fixed).unwrap(),
            "\"fixed\""
        );
        let d: Dynamics = serde_json::from_str("\"stepped\"").unwrap();
        assert_eq!(d, Dynamics::Stepped);
        let e = serde_json::from_str::<LateralBoundary>("\"open\"").unwrap_err();
        assert!(
            e.to_string()
                .contains("unknown variant `open`, expected `periodic` or `free`"),
            "{e}"
        );
        let e = "open".parse::<LateralBoundary>().unwrap_err();
        assert_eq!(e.to_string(), "'open' is not one of: periodic, free");
    }
}
