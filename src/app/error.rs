//! The tuner's one error type. Every refusal the user can meet — a link that cannot start, an
//! event the link could not replay, a map or push test that cannot be built, a file that cannot
//! be saved — is one of these, so the status line, the notices and the JS API (which answers ""
//! or the message) all say the same thing. The core's own errors pass through unchanged.

use biped_core::jobs::JobKind;

/// Why something the user asked for was not done.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The core refused (a bad value, link, preset, event, analysis option …).
    #[error(transparent)]
    Core(#[from] biped_core::Error),
    /// Pinning before the walk has taken a sample.
    #[error("nothing to pin yet: let the walk run first")]
    NothingToPin,
    /// An event at or after the run's stop time.
    #[error("the run is at its stop time (until = {until} s)")]
    AtStopTime {
        /// The stop time, s.
        until: f64,
    },
    /// An edit of one parameter was refused (the key, then the reason).
    #[error("{key}: {source}")]
    Edit {
        /// The parameter's registry key.
        key: &'static str,
        /// Why.
        source: Box<AppError>,
    },
    /// A background job of `kind` refused its settings, or could not be read back.
    #[error("{}: {message}", job_label(*kind))]
    Job {
        /// Which job.
        kind: JobKind,
        /// Why, in one line.
        message: String,
    },
    /// A JSON argument of the JS API that does not parse.
    #[error("{what}: not {expected}: {message}")]
    Json {
        /// The call.
        what: &'static str,
        /// What it should have been.
        expected: &'static str,
        /// serde's reason.
        message: String,
    },
    /// A file could not be written or offered for download.
    #[error("could not save {name}: {message}")]
    Save {
        /// The file's name.
        name: String,
        /// Why.
        message: String,
    },
    /// The map has no cell of this index.
    #[error("map: no cell {0}")]
    NoCell(usize),
    /// The run library refused (no name, full, no such run).
    #[error("run library: {0}")]
    Library(String),
    /// The push test has no result for this phase yet.
    #[error("push test: no result for phase {0} yet")]
    NoPhase(usize),
    /// A theme that is not one of the choices.
    #[error("theme: '{0}' is not light, dark or system")]
    Theme(String),
}

/// How a job kind is named in messages.
pub fn job_label(kind: JobKind) -> &'static str {
    match kind {
        JobKind::Fixed => "fixed point",
        JobKind::Push => "push test",
        JobKind::Map => "map",
        JobKind::Tune => "auto-tune",
    }
}

impl AppError {
    /// A job's refusal from any error (the core's message, without a repeated prefix).
    pub fn job(kind: JobKind, e: impl std::fmt::Display) -> Self {
        let text = e.to_string();
        let prefix = format!("{}: ", job_label(kind));
        let message = text.strip_prefix(&prefix).unwrap_or(&text).to_string();
        AppError::Job { kind, message }
    }
}

/// The tuner's results.
pub type AppResult<T> = Result<T, AppError>;
