//! The core's one error type. Every refusal names what was wrong as data (the parameter key, the
//! text or value given, the allowed range or choices), so the CLI, the page and the tests can
//! format it, match on it, or attach it to the key in the panel; `Display` gives the one-line
//! message users read.

use serde::Serialize;
use thiserror::Error;

/// Why part of a link (or of an edit) was not applied: the key concerned and a one-line
/// message. Links are read leniently — everything valid applies — so their problems are
/// gathered as notices rather than returned as the first error.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Notice {
    /// The key concerned ("" for the link as a whole).
    pub key: String,
    /// What was wrong, in one line.
    pub message: String,
}

impl std::fmt::Display for Notice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// Why the core refused an input.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum Error {
    /// A number outside the parameter's range.
    #[error("{key}: {value} is out of range {min}..{max}{unit}")]
    OutOfRange {
        /// Registry key.
        key: &'static str,
        /// The value, as links write it.
        value: String,
        /// Smallest allowed value, as links write it.
        min: String,
        /// Largest allowed value.
        max: String,
        /// " unit", or empty.
        unit: String,
    },
    /// NaN or an infinity.
    #[error("{key}: value must be a finite number")]
    NotFinite {
        /// Registry key.
        key: &'static str,
    },
    /// A fraction where a whole number (an integer, a flag or a choice index) is needed.
    #[error("{key}: value must be a whole number")]
    NotWhole {
        /// Registry key.
        key: &'static str,
    },
    /// Text that does not read as a value of the parameter's kind.
    #[error("{key}: '{text}' is not {expected}")]
    Unreadable {
        /// Registry key.
        key: &'static str,
        /// What was given (shortened to one readable line).
        text: String,
        /// What was expected ("a number", "a whole number", "on/off (…)", "a finite number").
        expected: &'static str,
    },
    /// A name that is not one of a choice parameter's options.
    #[error("{key}: unknown value '{text}' (allowed: {allowed})")]
    UnknownChoice {
        /// Registry key.
        key: &'static str,
        /// What was given.
        text: String,
        /// The options, comma-separated.
        allowed: String,
    },
    /// A key the registry does not have.
    #[error("unknown key '{key}' (allowed: {allowed})")]
    UnknownKey {
        /// What was given.
        key: String,
        /// Every key, comma-separated.
        allowed: String,
    },
    /// `--set` text without an `=`.
    #[error("'{text}' is not KEY=VALUE")]
    NotAnAssignment {
        /// What was given.
        text: String,
    },
    /// A preset name that is not a built-in.
    #[error("unknown preset '{name}' (allowed: {allowed})")]
    UnknownPreset {
        /// What was given.
        name: String,
        /// The built-in names, comma-separated.
        allowed: String,
    },
    /// Two parameters, each valid alone, that cannot be used together.
    #[error("{first} and {second}: {message}")]
    Conflict {
        /// The key whose value is refused (the one just set, when there is one).
        first: &'static str,
        /// The key it conflicts with.
        second: &'static str,
        /// Why, with both values.
        message: String,
    },
    /// A model constant or setting that is not physical (checked again where it is used, as
    /// the last line of defence behind the registry).
    #[error("{what}: {message}")]
    Invalid {
        /// The quantity ("thigh", "kn", "dt", "initial state" …).
        what: &'static str,
        /// Why.
        message: String,
    },
    /// A share link with parts that could not be applied, where the caller runs exactly what
    /// was asked or nothing (the CLI, the WASM core API). One line per notice.
    #[error("{}", .0.iter().map(|n| format!("link: {}", n.message)).collect::<Vec<_>>().join("\n"))]
    Link(Vec<Notice>),
    /// A sweep definition that cannot be expanded: the part at fault (`axis amp`, `seeds`,
    /// `shard` …) and why.
    #[error("{part}: {message}")]
    Sweep {
        /// The part of the definition.
        part: String,
        /// Why, in one line.
        message: String,
    },
    /// A tune definition that cannot be searched: the part at fault (`free`, `objective`,
    /// `budget` …) and why.
    #[error("{part}: {message}")]
    Tune {
        /// The part of the definition.
        part: String,
        /// Why, in one line.
        message: String,
    },
    /// A registry key that a search cannot make free, and why (it is the objective's, the
    /// world's, or not a number).
    #[error("{key} cannot be tuned: {reason}")]
    NotTunable {
        /// Registry key.
        key: &'static str,
        /// Why not.
        reason: String,
    },
    /// A timed event that cannot apply: its key, value, time or push numbers.
    #[error("event e={event}: {message}")]
    Event {
        /// The event as links write it (`T:KEY=VALUE`, `T:push=IX,IY,DUR`), shortened.
        event: String,
        /// Why.
        message: String,
    },
    /// An analysis (push recovery, step-to-step stability, ground study) that cannot be done
    /// as asked: the option or stage at fault (`phases`, `section`, `terrain` …) and why.
    #[error("{part}: {message}")]
    Analysis {
        /// The option or stage.
        part: String,
        /// Why, in one line.
        message: String,
    },
    /// A push's impulse beyond the limit, or a duration outside (0, limit].
    #[error("{}", push_message(part, *value, *limit))]
    Push {
        /// Which number: `IX`, `IY` (N·s) or `DUR` (s).
        part: &'static str,
        /// What was given.
        value: f64,
        /// Its limit: ± the largest impulse, N·s, or the longest duration, s.
        limit: f64,
    },
    /// A simulation length that is not a positive number of seconds within the limit.
    #[error("duration must be a number of seconds in (0, {max}], got {value}")]
    Duration {
        /// What was given.
        value: f64,
        /// The longest run allowed, s.
        max: f64,
    },
}

fn push_message(part: &str, value: f64, limit: f64) -> String {
    if part == "DUR" {
        format!("DUR = {value} s is not a duration in (0, {limit}] s")
    } else {
        format!("{part} = {value} N·s is not a finite impulse within ±{limit} N·s")
    }
}

impl Error {
    /// The registry key the error is about, if it is about one.
    pub fn key(&self) -> Option<&str> {
        match self {
            Error::OutOfRange { key, .. }
            | Error::NotFinite { key }
            | Error::NotWhole { key }
            | Error::Unreadable { key, .. }
            | Error::UnknownChoice { key, .. } => Some(key),
            Error::UnknownKey { key, .. } => Some(key),
            Error::Conflict { first, .. } => Some(first),
            Error::NotTunable { key, .. } => Some(key),
            _ => None,
        }
    }
}
