//! The command line's one error type. The core's errors travel in it unchanged (as the source of
//! [`CliError::Input`]) and are formatted only at the edge, in `main`, as the one line (one per
//! notice of a link) after `biped: ` that a user reads; exit code 2.

use crate::figures::FigureError;
use biped_core::sweep::{RowError, UnknownMetric};
use std::path::PathBuf;

/// Why a command did not do what was asked.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The core refused an input; `at` names where it came from (`--set `, `A: invalid
    /// preset: `, `--axis `…), written before the core's own message.
    #[error("{at}{source}")]
    Input {
        /// The prefix naming the flag or run.
        at: String,
        /// The core's refusal (boxed: it is large, and errors travel by value).
        source: Box<biped_core::Error>,
    },
    /// A flag's value the command cannot use.
    #[error("{flag}: {message}")]
    Flag {
        /// The flag (`--jobs`, `--state`…).
        flag: &'static str,
        /// Why, with the value.
        message: String,
    },
    /// `biped model --state` that is not the state's JSON.
    #[error("--state is not valid: {source}{hint}")]
    StateJson {
        /// The parser's reason.
        source: serde_json::Error,
        /// What the user may have meant.
        hint: &'static str,
    },
    /// A state whose dynamics are beyond the range of f64.
    #[error("--state: the dynamics overflow at this state: {quantity} is not a finite number (positions and rates this large are beyond double precision)")]
    Overflow {
        /// The first quantity that overflowed (`bias[2]`, `energy.kinetic`…).
        quantity: String,
    },
    /// Flags that do not go together, or an input a command does not take.
    #[error("{0}")]
    Usage(&'static str),
    /// A metric name that is not one.
    #[error("--metric: {0}")]
    Metric(#[from] UnknownMetric),
    /// A file or folder that could not be read, written, created or renamed.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// `read`, `write`, `create`, `rename`…
        action: &'static str,
        /// The path.
        path: PathBuf,
        /// The system's reason.
        source: std::io::Error,
    },
    /// The reader of standard output went away (a closed pipe): the command stops quietly.
    #[error("standard output was closed")]
    StdoutClosed,
    /// Standard output cannot take the report (a full disk).
    #[error("cannot write to standard output: {0}")]
    Stdout(std::io::Error),
    /// A figure that could not be drawn or written.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// The video could not be made.
    #[error(transparent)]
    Video(#[from] crate::video::VideoError),
    /// A bug: the work on one item panicked (its message is on stderr already).
    #[error("internal error in item {item} (please report this)")]
    Internal {
        /// The run (or other item) whose work panicked.
        item: usize,
    },
    /// A value of ours that did not serialise (a bug, reported rather than a panic).
    #[error("cannot serialise the report: {0}")]
    Json(#[from] serde_json::Error),
    /// The thread pool could not start.
    #[error("cannot start {jobs} threads: {source}")]
    Threads {
        /// Threads asked for.
        jobs: usize,
        /// Rayon's reason.
        source: rayon::ThreadPoolBuildError,
    },
    /// The output would not fit on its disk.
    #[error(
        "--out: {} needs about {} ({what}) but {} has only {} free",
        path.display(), bytes(*need), volume.display(), bytes(*free)
    )]
    DiskSpace {
        /// The output directory.
        path: PathBuf,
        /// What the estimate counts.
        what: String,
        /// Bytes needed (estimated).
        need: u64,
        /// The existing folder whose file system was measured.
        volume: PathBuf,
        /// Bytes free there.
        free: u64,
    },
    /// An output directory that holds files of something else.
    #[error(
        "--out: {} holds {entry}, which biped {command} does not write: give a new directory, or one of its own earlier outputs",
        path.display()
    )]
    ForeignOutput {
        /// The directory.
        path: PathBuf,
        /// The command writing.
        command: &'static str,
        /// The first entry that is not its own.
        entry: String,
    },
    /// A sweep output (shard, results file, interrupted sweep) that cannot be used, with the
    /// file and line.
    #[error("{}{}: {problem}", path.display(), line.map(|l| format!(" line {l}")).unwrap_or_default())]
    Shard {
        /// The file (`sweep.json`, `results.jsonl`) or directory.
        path: PathBuf,
        /// The line of a results file, from 1.
        line: Option<usize>,
        /// What is wrong.
        problem: ShardProblem,
    },
    /// A sweep stopped by a failure after it had started writing rows: they are kept for
    /// `--resume`.
    #[error("{source}; the rows written so far are kept: continue with biped sweep … --out {} --resume", dir.display())]
    Interrupted {
        /// The failure.
        source: Box<CliError>,
        /// The sweep's `--out`.
        dir: PathBuf,
    },
    /// A merge without every shard of the split.
    #[error("missing shard(s) {missing} of {count}")]
    MissingShards {
        /// The missing indices, comma-separated (the first few).
        missing: String,
        /// The split's shard count.
        count: u64,
    },
    /// The same shard given twice to a merge.
    #[error("shard {index}/{count} given twice ({} and {})", first.display(), second.display())]
    ShardTwice {
        /// Index.
        index: u64,
        /// Count.
        count: u64,
        /// One directory.
        first: PathBuf,
        /// The other.
        second: PathBuf,
    },
    /// Shards of different splits given to one merge.
    #[error("{} is shard {index} of {count}, {} one of {first_count}: shards of one split only", dir.display(), first.display())]
    MixedSplits {
        /// The directory that differs.
        dir: PathBuf,
        /// Its index.
        index: u64,
        /// Its count.
        count: u64,
        /// The first directory.
        first: PathBuf,
        /// Its count.
        first_count: u64,
    },
}

/// What is wrong with a sweep output a merge or `--resume` reads.
#[derive(Debug, thiserror::Error)]
pub enum ShardProblem {
    /// Not readable as JSON / as the expected shape.
    #[error("not {what}: {source}")]
    Unreadable {
        /// What was expected.
        what: &'static str,
        /// The parser's reason.
        source: serde_json::Error,
    },
    /// A field missing or of the wrong type.
    #[error("no valid {0}")]
    Field(&'static str),
    /// The definition does not expand.
    #[error("definition: {0}")]
    Definition(Box<biped_core::Error>),
    /// The recorded fingerprint is not the definition's.
    #[error("the definition gives fingerprint {computed}, not the {recorded} it records (edited, or written by another version of biped?)")]
    Fingerprint {
        /// From the definition.
        computed: String,
        /// In the file.
        recorded: String,
    },
    /// The file is not what this biped writes for its own definition.
    #[error("differs from what biped writes for its definition (edited, or written by another version of biped?)")]
    Rewritten,
    /// Another sweep's (or another shard's) output.
    #[error("is from another sweep (fingerprint {found}, expected {expected})")]
    OtherSweep {
        /// Its fingerprint.
        found: String,
        /// The one expected.
        expected: String,
    },
    /// A shard index or count that cannot be.
    #[error("shard {index} of {count} is not a shard (0 ≤ index < count)")]
    BadShard {
        /// Index.
        index: u64,
        /// Count.
        count: u64,
    },
    /// A line that is not a complete row with its checksum.
    #[error("not a sweep row ({0})")]
    NotARow(&'static str),
    /// A row whose checksum is not its content's (an edit).
    #[error("the row's checksum {found} is not its content's {computed} (the row was edited)")]
    Checksum {
        /// In the row.
        found: String,
        /// Of its text.
        computed: String,
    },
    /// A row that is not in its canonical form (a field of the wrong type, dropped or
    /// reordered).
    #[error("the row does not read back as it was written (a field of the wrong type, missing or moved)")]
    NotCanonical,
    /// A row that contradicts the sweep.
    #[error("{0}")]
    Row(RowError),
    /// A journaled tune evaluation that is not the candidate the search asks for.
    #[error("evaluation {found} where the search's candidate {expected} belongs (another spec or seed?)")]
    OtherCandidate {
        /// The journal's evaluation index.
        found: usize,
        /// The candidate's.
        expected: usize,
    },
    /// A row where another run belongs.
    #[error(
        "run {found} where run {expected} belongs (rows of shard {index}/{count} in run order)"
    )]
    Order {
        /// The row's run.
        found: usize,
        /// The run expected at this line.
        expected: usize,
        /// Shard index.
        index: usize,
        /// Shard count.
        count: usize,
    },
    /// A row after the last run of the shard.
    #[error("a row (run {found}) after the last run of shard {index}/{count}")]
    Extra {
        /// The row's run.
        found: usize,
        /// Shard index.
        index: usize,
        /// Shard count.
        count: usize,
    },
    /// Fewer or more rows than the shard has runs.
    #[error("{found} rows, shard {index}/{count} has {expected} runs (an unfinished shard? continue it with biped sweep --resume)")]
    Count {
        /// Rows in the file.
        found: usize,
        /// Runs of the shard.
        expected: usize,
        /// Shard index.
        index: usize,
        /// Shard count.
        count: usize,
    },
}

impl CliError {
    /// A core refusal with the prefix naming where it came from.
    pub fn input(at: impl Into<String>, source: biped_core::Error) -> Self {
        CliError::Input {
            at: at.into(),
            source: Box::new(source),
        }
    }

    /// A flag's value the command cannot use.
    pub fn flag(flag: &'static str, message: impl Into<String>) -> Self {
        CliError::Flag {
            flag,
            message: message.into(),
        }
    }

    /// A failed file operation.
    pub fn io(action: &'static str, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        CliError::Io {
            action,
            path: path.into(),
            source,
        }
    }

    /// A problem at a line of a sweep file (or of the file, `line` None).
    pub fn shard(path: impl Into<PathBuf>, line: Option<usize>, problem: ShardProblem) -> Self {
        CliError::Shard {
            path: path.into(),
            line,
            problem,
        }
    }
}

/// A byte count for people: `812 kB`, `80.1 GB` (decimal units, as `df -H` prints them).
pub fn bytes(n: u64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut v = n as f64;
    let mut u = 0;
    while v >= 1000.0 && u + 1 < units.len() {
        v /= 1000.0;
        u += 1;
    }
    if u == 0 {
        format!("{n} B")
    } else if v < 10.0 {
        format!("{v:.1} {}", units[u])
    } else {
        format!("{v:.0} {}", units[u])
    }
}

#[cfg(test)]
mod tests {
    use super::bytes;

    #[test]
    fn byte_counts_read_as_df_prints_them() {
        assert_eq!(bytes(0), "0 B");
        assert_eq!(bytes(999), "999 B");
        assert_eq!(bytes(812_000), "812 kB");
        assert_eq!(bytes(80_100_000_000), "80 GB");
        assert_eq!(bytes(8_010_000_000), "8.0 GB");
    }
}
