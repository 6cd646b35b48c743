//! Names of the configuration enums, written once: each enum lists its variants and
//! their names, and `Display`, `FromStr` and (with the `serde` feature) serde all go
//! through that one list, so a TOML key, a CSV field and a legend spell a value the
//! same way.

/// An enum whose variants have fixed names (the TOML, CSV and legend text).
pub trait Named: Copy + Sized + 'static {
    /// What one value is, for messages: `"fit"`, `"memory"`, ...
    const WHAT: &'static str;
    /// Every variant, in the order their names are listed in messages.
    const ALL: &'static [Self];

    /// The variant's name.
    fn name(self) -> &'static str;

    /// The variant called `name`.
    ///
    /// # Errors
    /// [`UnknownName`], listing the valid names.
    fn from_name(name: &str) -> Result<Self, UnknownName> {
        Self::ALL.iter().copied().find(|v| v.name() == name).ok_or_else(|| UnknownName {
            what: Self::WHAT,
            given: name.to_string(),
            valid: Self::ALL.iter().map(|v| v.name()).collect::<Vec<_>>().join(", "),
        })
    }
}

/// A name that is not one of an enum's.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} {given:?}: expected one of {valid}")]
pub struct UnknownName {
    /// What kind of value was asked for.
    pub what: &'static str,
    /// The name given.
    pub given: String,
    /// The valid names, comma separated.
    pub valid: String,
}

/// Implements [`Named`] from a list of variants and their names, in the order of
/// [`Named::ALL`], then [`impl_named!`](crate::impl_named):
/// `named!(Fit, "fit", { None => "none", Circumcircle => "circumcircle" });`
#[macro_export]
macro_rules! named {
    ($t:ident, $what:literal, { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $crate::Named for $t {
            const WHAT: &'static str = $what;
            const ALL: &'static [$t] = &[$($t::$variant),+];

            fn name(self) -> &'static str {
                match self {
                    $($t::$variant => $name),+
                }
            }
        }

        $crate::impl_named!($t);
    };
}

/// Implements `Display` and `FromStr` (and, with the `serde` feature, `Serialize` and
/// `Deserialize` as the name) for a [`Named`] enum.
#[macro_export]
macro_rules! impl_named {
    ($t:ty) => {
        impl ::std::fmt::Display for $t {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str($crate::Named::name(*self))
            }
        }

        impl ::std::str::FromStr for $t {
            type Err = $crate::UnknownName;

            fn from_str(s: &str) -> Result<Self, Self::Err> {
                <$t as $crate::Named>::from_name(s)
            }
        }

        $crate::impl_named_serde!($t);
    };
}

/// The serde half of [`impl_named!`].
#[cfg(feature = "serde")]
#[macro_export]
#[doc(hidden)]
macro_rules! impl_named_serde {
    ($t:ty) => {
        impl $crate::serde::Serialize for $t {
            fn serialize<S: $crate::serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str($crate::Named::name(*self))
            }
        }

        impl<'de> $crate::serde::Deserialize<'de> for $t {
            fn deserialize<D: $crate::serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let name = <String as $crate::serde::Deserialize>::deserialize(d)?;
                <$t as $crate::Named>::from_name(&name).map_err($crate::serde::de::Error::custom)
            }
        }
    };
}

/// The serde half of [`impl_named!`] (the `serde` feature is off).
#[cfg(not(feature = "serde"))]
#[macro_export]
#[doc(hidden)]
macro_rules! impl_named_serde {
    ($t:ty) => {};
}
