//! Robustness sweeps: one walk for every point of a grid of parameters (and every seed of a
//! random terrain), each an ordinary preset with its own share link, and per grid cell the
//! aggregate over its seeds.
//!
//! # Definition
//! A sweep is a base preset (a built-in or any share link), one to [`MAX_AXES`] axes over
//! registry keys, optional seeds, a duration and a success tolerance ([`SweepDef`]).
//!
//! - An axis is `KEY=LO:HI:N` (N values from LO to HI, both included; spacing `lin`, or `log`
//!   for keys whose registry scale is [`Scale::Log`](crate::preset::Scale) — gains, contact
//!   constants — when both ends are positive; `:lin`/`:log` overrides) or `KEY=V1,V2,…` (a list;
//!   names for choice parameters). Whole-number keys round a range's values. Every value must be
//!   in the key's registry range; a value that breaks a constraint *between* parameters (an
//!   axis of `fmin` above the base's `fmax`) is not an input error: that run is recorded as
//!   invalid, with the constraint's message. A range's inner values are rounded to 12
//!   significant digits, so its links read `vdes=0.6`, not `vdes=0.6000000000000001`.
//! - Seeds (`N` = seeds 1..N, or a list) apply to runs whose terrain is random steps
//!   (`terrain=steps`, key `seed`); the seed replaces the base's. On every other terrain the
//!   seed changes nothing, so such a cell has exactly one run (its `seed` is null). Without
//!   seeds, every cell has one run with the base's seed.
//! - Ties (`kt=kn`) make a parameter follow another in every run, so an axis over the ground's
//!   normal stiffness can carry the tangential one with it. The tied key must not be an axis,
//!   both keys must be numbers in the same unit, and every value the tied key takes must be in
//!   its range (checked when the sweep is built). A run's link writes the tied value, so it
//!   replays without the sweep.
//! - The duration is the one given, else the base link's `until`, else 20 s. Every run's link
//!   carries it as `until`, so `biped run --preset LINK` (and the browser) replays the run and
//!   stops where the sweep did, with the same trace hash.
//!
//! # Order
//! Cells are numbered in row-major order over the axes as given: the *last* axis varies
//! fastest (cell index `c = Σ_k i_k · Π_{j>k} n_j`). Runs are numbered cell by cell, and within
//! a cell seed by seed in the order given. This order is the order of `results.jsonl`, whatever
//! the number of threads or shards.
//!
//! # Success
//! A run succeeds when it is valid, walked the whole duration without falling, and its mean
//! MSM hip speed (from the sixth MSM on, as `biped run` reports it) is within ±tolerance
//! (default 0.05 m/s) of its own desired speed `vdes`. A cell's success rate is its successes
//! over its valid runs.
//!
//! # Sharding
//! Shard `i` of `N` holds the runs whose index `r` has `r mod N = i` (neighbouring cells, which
//! cost about the same, go to different shards). Every shard of one sweep has the same
//! [`Sweep::fingerprint`], a hash of the expanded definition, so a merge can refuse shards of
//! another sweep.
//!
//! # Rows
//! A row of `results.jsonl` ([`RunRow`]) ends in a `checksum` ([`row_checksum`]): the FNV-1a
//! hash of the row's text before it, so an edit of any field (a success flipped, a trace hash
//! changed, a number retyped) is found when the file is read back; [`Sweep::check_row`]
//! compares what the definition fixes (cell, axis values, seed, link, duration, speed goal)
//! with the expansion. The checksum finds edits, it is no signature: someone who recomputes
//! it can forge a row whose derived fields still agree.
//!
//! The modules: the definition as written (`spec.rs`), its checked expansion into ordered runs
//! with shards and fingerprint (`expansion.rs`), a run's row and its checks (`rows.rs`), the
//! per-cell aggregates, map metrics, colour ramp and success boundary (`cells.rs`).
//!
//! No I/O, no threads, no clocks: a run is a pure function of the definition and its index,
//! bit for bit the same on every platform.

mod cells;
mod expansion;
mod rows;
mod spec;

pub use cells::{
    boundary_edges, inside_boundary, ramp, CellStats, CellStream, Cells, Edge, Metric, Side,
    UnknownMetric, BOUNDARY_RATE, FALL_KINDS, METRICS,
};
pub use expansion::{Axis, AxisInfo, Sweep, SweepInfo};
pub use rows::{AxisPoint, Outcome, RowError, RunRow};
pub use spec::{
    AxisDef, AxisValue, SeedsDef, SweepDef, TieDef, DEFAULT_TOLERANCE, MAX_AXES, MAX_AXIS_VALUES,
    MAX_RUNS, MAX_SEEDS,
};

use crate::error::Error;

/// Version of the sweep definition's hash and of the row format; bumped when either changes
/// meaning, so shards of an older build are refused rather than mixed.
pub const SWEEP_FORMAT: u32 = 1;

/// Version of the key sets of `sweep.json` and of the rows, written as `schema` in
/// `sweep.json`. Keys are only ever added (a new version adds keys, none is renamed or
/// dropped), so a reader that needs a key checks `schema >=` the version that brought it.
/// 1: the first with `schema` and the rows' `checksum`.
pub const SWEEP_SCHEMA: u32 = 1;

fn sweep_err(part: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Sweep {
        part: part.into(),
        message: message.into(),
    }
}

/// The checksum a row of `results.jsonl` ends in: FNV-1a of the row's text before it, as 16
/// hex digits (see the module docs).
pub fn row_checksum(text: &str) -> String {
    format!("{:016x}", fnv1a(text.as_bytes()))
}

/// A row's line of `results.jsonl` from its JSON object `body` (one line, no newline): the
/// object with its [`row_checksum`] as the last field. The CLI writes these; the tuner's
/// "Download results" makes the same lines from its workers' rows.
pub fn with_checksum(body: &str) -> String {
    let sum = row_checksum(body);
    let open = body.strip_suffix('}').unwrap_or(body);
    format!("{open},\"checksum\":\"{sum}\"}}")
}

/// FNV-1a, 64 bit.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}
