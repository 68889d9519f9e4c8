//! Every learning option described once: [`option_struct!`] declares a
//! configuration struct (its fields, doc comments and defaults) and, from
//! the same lines, its options table ([`OptionSpec`]: the TOML key, the
//! command-line flag, the help text, the kind of value and the default) and
//! a setter that parses an option's text ([`OptionValue`]). The front ends
//! build their flags and keyword arguments from the table, so that adding
//! an option is one line in the struct (and its use). A leaf module.

use crate::options::{
    Algo, BaselinePer, BaselineScope, Credit, Exploration, Init, LastStage, Mask, Normalize, RewardOrigin, StageEnd,
    StageRestart,
};

/// What kind of value an option takes (the flag's parser, Python's type check).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OptionKind {
    /// A real number.
    Float,
    /// A whole number in `0..=max`.
    UInt {
        /// The largest value.
        max: u64,
    },
    /// Whole numbers, written `2,3,4`.
    UIntList,
    /// One of a few names.
    Choice(&'static [&'static str]),
    /// Free text (e.g. `policy:FILE`).
    Text,
}

/// One option of a configuration struct.
#[derive(Clone, Debug)]
pub struct OptionSpec {
    /// The TOML key, with its table: `alpha`, `q.epsilon`, `convergence.block`.
    pub key: String,
    /// The command-line flag without its dashes (`alpha`, `q-alpha`), or
    /// `None` for an option set only in a config file.
    pub flag: Option<&'static str>,
    /// What it does (the field's doc comment, lines joined).
    pub doc: String,
    /// Its kind of value.
    pub kind: OptionKind,
    /// Its default, as text (`0.02`, `none`).
    pub default: String,
    /// Whether its text parses (for a flag's parser).
    pub check: fn(&str) -> Result<(), String>,
}

impl OptionSpec {
    /// The keyword argument of the Python package: the flag with `_` for `-`.
    pub fn keyword(&self) -> Option<String> {
        self.flag.map(|f| f.replace('-', "_"))
    }

    /// The doc's first paragraph, on one line, without Markdown backticks
    /// (the short help text).
    pub fn summary(&self) -> String {
        let first = self.doc.split("\n\n").next().unwrap_or("");
        first.split_whitespace().collect::<Vec<_>>().join(" ").replace('`', "")
    }

    /// Whether the doc states the default itself (then help does not add one).
    pub fn says_default(&self) -> bool {
        self.doc.contains("[default:")
    }
}

/// A value an option can hold: how its text parses and prints.
pub trait OptionValue: Sized {
    /// Its kind.
    const KIND: OptionKind;
    /// Parses the text of a flag or keyword argument.
    fn parse_text(text: &str) -> Result<Self, String>;
    /// The value as text (the default in help).
    fn to_text(&self) -> String;
}

impl OptionValue for f64 {
    const KIND: OptionKind = OptionKind::Float;
    fn parse_text(text: &str) -> Result<f64, String> {
        text.trim().parse().map_err(|_| format!("`{text}` is not a number"))
    }
    fn to_text(&self) -> String {
        self.to_string()
    }
}

macro_rules! unsigned {
    ($($t:ty),*) => {$(
        impl OptionValue for $t {
            const KIND: OptionKind = OptionKind::UInt { max: <$t>::MAX as u64 };
            fn parse_text(text: &str) -> Result<$t, String> {
                text.trim().parse().map_err(|_| format!("`{text}` is not a whole number in 0..={}", <$t>::MAX))
            }
            fn to_text(&self) -> String {
                self.to_string()
            }
        }
    )*};
}
unsigned!(u32, u64, usize);

impl OptionValue for Option<Vec<usize>> {
    const KIND: OptionKind = OptionKind::UIntList;
    fn parse_text(text: &str) -> Result<Option<Vec<usize>>, String> {
        let parsed: Result<Vec<usize>, _> = text.split(',').map(|x| x.trim().parse::<usize>()).collect();
        parsed.map(Some).map_err(|_| format!("`{text}` is not a list of whole numbers (write e.g. 2,3,4)"))
    }
    fn to_text(&self) -> String {
        match self {
            Some(v) => v.iter().map(usize::to_string).collect::<Vec<_>>().join(","),
            None => "none".into(),
        }
    }
}

macro_rules! choices {
    ($($t:ty),*) => {$(
        impl OptionValue for $t {
            const KIND: OptionKind = OptionKind::Choice(<$t>::NAMES);
            fn parse_text(text: &str) -> Result<$t, String> {
                text.parse().map_err(|e: modlearn_sim::UnknownValue| e.to_string())
            }
            fn to_text(&self) -> String {
                self.name().to_string()
            }
        }
    )*};
}
choices!(
    Mask,
    Normalize,
    Credit,
    BaselinePer,
    BaselineScope,
    StageEnd,
    StageRestart,
    LastStage,
    Exploration,
    RewardOrigin
);

impl OptionValue for Algo {
    const KIND: OptionKind = OptionKind::Choice(&["gaps", "dgaps", "igaps", "qlearn"]);
    fn parse_text(text: &str) -> Result<Algo, String> {
        text.parse().map_err(|e: modlearn_sim::UnknownValue| e.to_string())
    }
    fn to_text(&self) -> String {
        self.name().to_string()
    }
}

impl OptionValue for Init {
    const KIND: OptionKind = OptionKind::Text;
    fn parse_text(text: &str) -> Result<Init, String> {
        text.parse().map_err(|e: modlearn_sim::UnknownValue| e.to_string())
    }
    fn to_text(&self) -> String {
        self.name()
    }
}

/// Why an option could not be set: an unknown key, or a value that does not parse.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{key}: {problem}")]
pub struct OptionError {
    /// The key given.
    pub key: String,
    /// What is wrong.
    pub problem: String,
}

/// Declares a configuration struct and its options table.
///
/// ```text
/// option_struct! {
///     #[derive(...)]
///     pub struct Name {
///         /// What the option does.
///         field: Type = default, [flag "name"];   // a flag and a TOML key
///         field: Type = default, [toml];          // a TOML key only
///         field: Type = default, [nested];        // a table of its own options
///     }
/// }
/// ```
///
/// It generates the struct with those fields and docs, `Default`,
/// `Name::options()` (the [`OptionSpec`]s, nested tables' keys prefixed
/// with `field.`) and `Name::set(key, text)`.
macro_rules! option_struct {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $(
                $(#[doc = $doc:literal])+
                $field:ident : $ty:ty = $default:expr, $how:tt;
            )*
        }
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $( $(#[doc = $doc])+ pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> $name {
                $name { $( $field: $default, )* }
            }
        }

        impl $name {
            /// Every option of this struct (nested tables' keys prefixed with
            /// their field's name), in declaration order.
            // One push per field, written by the macro.
            #[allow(clippy::vec_init_then_push)]
            pub fn options() -> Vec<$crate::option_table::OptionSpec> {
                let mut out = Vec::new();
                $(
                    $crate::option_table::option_struct!(@spec out, $how, stringify!($field), $ty, $default,
                        [$($doc),+]);
                )*
                out
            }

            /// Sets the option `key` (a TOML key, `q.epsilon` for a nested
            /// one) from its text, as a flag or keyword argument gives it.
            pub fn set(&mut self, key: &str, text: &str) -> Result<(), $crate::option_table::OptionError> {
                $(
                    $crate::option_table::option_struct!(@set self, key, text, $how, $field, $ty);
                )*
                Err($crate::option_table::OptionError { key: key.to_string(), problem: "unknown option".into() })
            }
        }
    };

    (@spec $out:ident, [nested], $key:expr, $ty:ty, $default:expr, [$($doc:literal),+]) => {
        for mut spec in <$ty>::options() {
            spec.key = format!("{}.{}", $key, spec.key);
            $out.push(spec);
        }
    };
    (@spec $out:ident, [$($how:tt)*], $key:expr, $ty:ty, $default:expr, [$($doc:literal),+]) => {
        $out.push($crate::option_table::OptionSpec {
            key: $key.to_string(),
            flag: $crate::option_table::option_struct!(@flag $($how)*),
            doc: [$($doc),+].iter().map(|l| l.trim()).collect::<Vec<_>>().join("\n").replace("\n\n", "\u{0}").replace('\n', " ").replace('\u{0}', "\n\n"),
            kind: <$ty as $crate::option_table::OptionValue>::KIND,
            default: <$ty as $crate::option_table::OptionValue>::to_text(&$default),
            check: |t| <$ty as $crate::option_table::OptionValue>::parse_text(t).map(drop),
        });
    };
    (@flag flag $f:literal) => { Some($f) };
    (@flag toml) => { None };

    (@set $self:ident, $key:ident, $text:ident, [nested], $field:ident, $ty:ty) => {
        if let Some(rest) = $key.strip_prefix(concat!(stringify!($field), ".")) {
            return $self.$field.set(rest, $text).map_err(|mut e| {
                e.key = $key.to_string();
                e
            });
        }
    };
    (@set $self:ident, $key:ident, $text:ident, [$($how:tt)*], $field:ident, $ty:ty) => {
        if $key == stringify!($field) {
            $self.$field = <$ty as $crate::option_table::OptionValue>::parse_text($text)
                .map_err(|problem| $crate::option_table::OptionError { key: $key.to_string(), problem })?;
            return Ok(());
        }
    };
}
pub(crate) use option_struct;
