//! Names declared once: a struct's fields with their names ([`named_fields!`]), the settings
//! a table sets by field name ([`settings!`]) and the names of a fieldless enum
//! ([`named_enum!`]).

/// `[("a", x.a), ("b", x.b), …]`: the fields `a, b, …` of `x` with their names.
macro_rules! named_fields {
    ($x:expr; $($field:ident),+ $(,)?) => {
        [$((stringify!($field), $x.$field)),+]
    };
}
pub(crate) use named_fields;

/// `NAMES`, `values` and `set` of a struct of `f64` settings, from the list of the fields
/// that are set by name: `set` writes a field of `NAMES` (unchecked: the struct's `validate`
/// checks), an unknown name is an error naming `$prefix.<name>` ("unknown $what; expected …").
/// Doc comments before the type go to `NAMES`.
macro_rules! settings {
    ($(#[$doc:meta])* $ty:ident, $prefix:literal, $what:literal: $($field:ident),+ $(,)?) => {
        impl $ty {
            $(#[$doc])*
            pub const NAMES: [&'static str; [$(stringify!($field)),+].len()] = [$(stringify!($field)),+];

            /// The fields of `NAMES` by name, in that order.
            pub fn values(&self) -> [(&'static str, f64); [$(stringify!($field)),+].len()] {
                $crate::names::named_fields!(self; $($field),+)
            }

            #[doc = concat!("Sets the field `name` (checked by `validate`, not here); an unknown name is an error naming `", $prefix, ".<name>`.")]
            pub fn set(&mut self, name: &str, value: f64) -> $crate::error::Result<()> {
                let field = match name {
                    $(stringify!($field) => &mut self.$field,)+
                    _ => {
                        return Err($crate::error::Error::invalid(
                            format!(concat!($prefix, ".{}"), name),
                            format!(concat!("unknown ", $what, "; expected {}"), Self::NAMES.join(", ")),
                        ))
                    }
                };
                *field = value;
                Ok(())
            }
        }
    };
}
pub(crate) use settings;

/// For a fieldless enum, from one table of its variants and their names: `ALL` (the
/// variants in the table's order; doc comments before the type go to it), `name`,
/// `Display` (the name) and `FromStr`, which reads a name with `$parse`
/// ([`by_name`](crate::error::by_name) or
/// [`by_name_ignoring_case`](crate::error::by_name_ignoring_case)) given `$args` first.
macro_rules! named_enum {
    (
        $(#[$doc:meta])*
        $ty:ident, from_str: $parse:ident($($args:literal),*) {
            $($variant:ident => $name:literal),+ $(,)?
        }
    ) => {
        impl $ty {
            $(#[$doc])*
            pub const ALL: [$ty; [$($name),+].len()] = [$($ty::$variant),+];

            /// The name that `FromStr` reads and `Display` writes.
            pub fn name(&self) -> &'static str {
                match self {
                    $($ty::$variant => $name,)+
                }
            }
        }

        impl std::str::FromStr for $ty {
            type Err = $crate::error::Error;
            fn from_str(s: &str) -> $crate::error::Result<Self> {
                $crate::error::$parse($($args,)* s, &Self::ALL, Self::name)
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}
pub(crate) use named_enum;
