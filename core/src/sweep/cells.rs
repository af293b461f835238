//! Per-cell aggregates of a sweep's rows, the metrics a map is coloured by, the colour ramp
//! both front ends draw with, and the success boundary both draw around the cells that mostly
//! succeed.
//!
//! A cell's numbers are computed once all its runs are in, summing in run order, so they do
//! not depend on the order rows arrive in (threads, shards, Web Workers).

use super::{RunRow, Sweep};
use crate::walk::FallKind;
use thiserror::Error;

/// The kinds of fall a row's `fall_kind` takes, in the order `cells.csv` counts them (the names
/// of [`FallKind::ALL`]).
pub const FALL_KINDS: &[&str] = &fall_kind_names();

const fn fall_kind_names() -> [&'static str; FallKind::ALL.len()] {
    let mut names = [""; FallKind::ALL.len()];
    let mut i = 0;
    while i < names.len() {
        names[i] = FallKind::ALL[i].name();
        i += 1;
    }
    names
}

/// Success rate at and above which a cell lies inside a map's success boundary.
pub const BOUNDARY_RATE: f64 = 0.5;

/// Is a cell with this success rate inside the success boundary? (No valid run: outside.)
pub fn inside_boundary(success_rate: Option<f64>) -> bool {
    success_rate.is_some_and(|r| r >= BOUNDARY_RATE)
}

/// A side of a grid cell; the grid's first index runs across (left to right), its second up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Towards a smaller first index.
    Left,
    /// Towards a larger first index.
    Right,
    /// Towards a smaller second index.
    Bottom,
    /// Towards a larger second index.
    Top,
}

/// One edge of a success boundary: a side of cell `(i, j)`, which is inside, whose neighbour
/// there is outside (or beyond the grid's border).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edge {
    /// The cell's first index.
    pub i: usize,
    /// The cell's second index.
    pub j: usize,
    /// Which side.
    pub side: Side,
}

impl Edge {
    /// The edge as a segment between two grid corners `(x, y)`, x in `0..=nx`, y in `0..=ny`
    /// (corner `(i, j)` is the lower left of cell `(i, j)`): what a painter maps to pixels.
    pub fn corners(&self) -> [(usize, usize); 2] {
        let (i, j) = (self.i, self.j);
        match self.side {
            Side::Left => [(i, j), (i, j + 1)],
            Side::Right => [(i + 1, j), (i + 1, j + 1)],
            Side::Bottom => [(i, j), (i + 1, j)],
            Side::Top => [(i, j + 1), (i + 1, j + 1)],
        }
    }
}

/// The success boundary of an `nx` × `ny` grid: every side of an inside cell that borders an
/// outside cell or the grid's border. `inside(i, j)` says whether cell `(i, j)` is inside
/// (usually [`inside_boundary`] of its success rate).
pub fn boundary_edges(nx: usize, ny: usize, inside: impl Fn(usize, usize) -> bool) -> Vec<Edge> {
    let mut edges = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            if !inside(i, j) {
                continue;
            }
            let open = [
                (Side::Right, i + 1 == nx || !inside(i + 1, j)),
                (Side::Left, i == 0 || !inside(i - 1, j)),
                (Side::Top, j + 1 == ny || !inside(i, j + 1)),
                (Side::Bottom, j == 0 || !inside(i, j - 1)),
            ];
            edges.extend(
                open.iter()
                    .filter(|(_, o)| *o)
                    .map(|&(side, _)| Edge { i, j, side }),
            );
        }
    }
    edges
}

/// One cell's aggregate over its runs (seeds).
#[derive(Clone, Debug, PartialEq)]
pub struct CellStats {
    /// Cell index.
    pub cell: usize,
    /// Runs in the cell.
    pub runs: usize,
    /// Runs that passed the constraints.
    pub valid: usize,
    /// Runs that succeeded.
    pub successes: usize,
    /// Runs that fell.
    pub falls: usize,
    /// Falls by kind, in [`FALL_KINDS`] order.
    pub falls_by_kind: [usize; FallKind::ALL.len()],
    /// Successes over valid runs (None: no valid run).
    pub success_rate: Option<f64>,
    /// Mean |MSM speed error| over the runs with a settled MSM, m/s.
    pub msm_error_mean: Option<f64>,
    /// Largest |MSM speed error|, m/s.
    pub msm_error_max: Option<f64>,
    /// Largest vertical contact force over the runs, N.
    pub fy_max: Option<f64>,
    /// Largest |θtor| over the runs, rad.
    pub torso_max: Option<f64>,
    /// Mean landing rebounds per run.
    pub rebounds_mean: Option<f64>,
    /// Mean hip travel, m.
    pub distance_mean: Option<f64>,
    /// Mean time walked before falling (the duration for runs that did not fall), s.
    pub time_to_fall_mean: Option<f64>,
    /// Mean time the support foot slipped, s.
    pub slip_mean: Option<f64>,
    /// Link of the cell's first run.
    pub link: String,
    /// Trace hash of the cell's first valid run.
    pub trace_hash: Option<String>,
    /// Why the first invalid run was invalid.
    pub error: Option<String>,
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn max(v: &[f64]) -> Option<f64> {
    v.iter().copied().reduce(f64::max)
}

impl CellStats {
    /// The aggregate of one cell's rows, in run order.
    pub fn of(cell: usize, rows: &[&RunRow]) -> Self {
        let mut falls_by_kind = [0; FallKind::ALL.len()];
        let mut errs = Vec::new();
        let (mut fy, mut torso, mut reb, mut dist, mut walked, mut slip) =
            (vec![], vec![], vec![], vec![], vec![], vec![]);
        let mut valid = 0;
        let mut successes = 0;
        let mut falls = 0;
        for r in rows {
            let Some(s) = &r.summary else { continue };
            valid += 1;
            successes += r.outcome.success as usize;
            if s.fell {
                falls += 1;
                let k = r.outcome.fall_kind.unwrap_or(FallKind::Other);
                falls_by_kind[k.index()] += 1;
            }
            if let Some(e) = r.outcome.msm_error_mps {
                errs.push(e.abs());
            }
            fy.push(s.fy_max_n);
            torso.push(s.torso_max_abs_rad);
            reb.push(s.rebounds as f64);
            dist.push(s.distance_m);
            walked.push(s.t_end_s);
            slip.push(s.slip_time_s);
        }
        Self {
            cell,
            runs: rows.len(),
            valid,
            successes,
            falls,
            falls_by_kind,
            success_rate: (valid > 0).then(|| successes as f64 / valid as f64),
            msm_error_mean: mean(&errs),
            msm_error_max: max(&errs),
            fy_max: max(&fy),
            torso_max: max(&torso),
            rebounds_mean: mean(&reb),
            distance_mean: mean(&dist),
            time_to_fall_mean: mean(&walked),
            slip_mean: mean(&slip),
            link: rows.first().map(|r| r.link.clone()).unwrap_or_default(),
            trace_hash: rows
                .iter()
                .find_map(|r| r.summary.as_ref().map(|s| s.trace_hash.clone())),
            error: rows.iter().find_map(|r| r.outcome.error.clone()),
        }
    }
}

impl CellStats {
    /// Is the cell inside the success boundary?
    pub fn inside_boundary(&self) -> bool {
        inside_boundary(self.success_rate)
    }
}

/// Rows that arrive in run order, aggregated cell by cell: the streaming twin of [`Cells`] for
/// a writer that sees the rows in order (the CLI's sweep and merge), holding one cell's rows at
/// a time however large the sweep.
#[derive(Clone, Debug, Default)]
pub struct CellStream {
    rows: Vec<RunRow>,
}

impl CellStream {
    /// Nothing in yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the next row (rows must come in run order, as [`Sweep::check_row`]ed rows of one
    /// sweep); returns the cell's aggregate when this was its last run.
    pub fn push(&mut self, sweep: &Sweep, row: RunRow) -> Option<CellStats> {
        let c = sweep.cell_of(row.run);
        if self.rows.first().is_some_and(|r| r.cell != c) {
            // Rows out of order: start the cell afresh rather than mix two cells.
            self.rows.clear();
        }
        self.rows.push(row);
        if self.rows.len() < sweep.cell_runs(c).len() {
            return None;
        }
        let rows: Vec<&RunRow> = self.rows.iter().collect();
        let stats = CellStats::of(c, &rows);
        self.rows.clear();
        Some(stats)
    }
}

/// Rows gathered in any order; each cell is aggregated when its last run arrives.
#[derive(Clone, Debug)]
pub struct Cells {
    rows: Vec<Option<RunRow>>,
    stats: Vec<Option<CellStats>>,
    missing: Vec<usize>,
    done: usize,
}

impl Cells {
    /// Empty, for the runs and cells of `sweep`.
    pub fn new(sweep: &Sweep) -> Self {
        Self {
            rows: vec![None; sweep.runs()],
            stats: vec![None; sweep.cells()],
            missing: (0..sweep.cells())
                .map(|c| sweep.cell_runs(c).len())
                .collect(),
            done: 0,
        }
    }

    /// Adds a row; returns the cell it completed, if it did. A row for a run already in (or
    /// out of range) is ignored.
    pub fn add(&mut self, sweep: &Sweep, row: RunRow) -> Option<usize> {
        let r = row.run;
        if r >= self.rows.len() || self.rows[r].is_some() {
            return None;
        }
        let c = sweep.cell_of(r);
        self.rows[r] = Some(row);
        self.done += 1;
        self.missing[c] -= 1;
        if self.missing[c] > 0 {
            return None;
        }
        let rows: Vec<&RunRow> = sweep
            .cell_runs(c)
            .filter_map(|i| self.rows[i].as_ref())
            .collect();
        self.stats[c] = Some(CellStats::of(c, &rows));
        Some(c)
    }

    /// Runs in.
    pub fn done(&self) -> usize {
        self.done
    }

    /// The aggregate of cell `c`, once complete.
    pub fn stats(&self, c: usize) -> Option<&CellStats> {
        self.stats.get(c).and_then(|s| s.as_ref())
    }

    /// Every cell's aggregate (None where runs are missing).
    pub fn all(&self) -> &[Option<CellStats>] {
        &self.stats
    }

    /// The row of run `r`, if in.
    pub fn row(&self, r: usize) -> Option<&RunRow> {
        self.rows.get(r).and_then(|x| x.as_ref())
    }

    /// The rows in, in run order.
    pub fn rows(&self) -> impl Iterator<Item = &RunRow> {
        self.rows.iter().flatten()
    }
}

/// A quantity a map can be coloured by.
#[derive(Clone, Copy, Debug)]
pub struct Metric {
    /// Name in `--metric`, links and the JS API.
    pub name: &'static str,
    /// Label with unit.
    pub label: &'static str,
    /// Larger values are better (the colour ramp runs from bad to good).
    pub higher_is_better: bool,
    /// Fixed colour range, where the quantity has a natural one.
    pub range: Option<(f64, f64)>,
    get: fn(&CellStats) -> Option<f64>,
}

impl Metric {
    /// The cell's value (None: nothing to show, e.g. no valid run).
    pub fn value(&self, c: &CellStats) -> Option<f64> {
        (self.get)(c)
    }

    /// Looks a metric up by name; the error lists the names.
    pub fn by_name(name: &str) -> Result<&'static Metric, UnknownMetric> {
        METRICS
            .iter()
            .find(|m| m.name == name)
            .ok_or_else(|| UnknownMetric {
                name: super::spec::short(name),
                allowed: METRICS
                    .iter()
                    .map(|m| m.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Where `v` falls on the colour ramp, 0 (bad) … 1 (good), over the range `lo..hi`.
    pub fn position(&self, v: f64, lo: f64, hi: f64) -> f64 {
        let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
        let t = t.clamp(0.0, 1.0);
        if self.higher_is_better {
            t
        } else {
            1.0 - t
        }
    }

    /// The colour range over the complete cells: the fixed range, else the values' extent.
    pub fn extent<'a>(&self, cells: impl Iterator<Item = &'a CellStats>) -> (f64, f64) {
        self.extent_of(cells.filter_map(|c| self.value(c)))
    }

    /// The colour range over these values of the metric: the fixed range, else their extent
    /// (0..1 when there are none).
    pub fn extent_of(&self, values: impl Iterator<Item = f64>) -> (f64, f64) {
        if let Some(r) = self.range {
            return r;
        }
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        if lo.is_finite() {
            (lo, hi)
        } else {
            (0.0, 1.0)
        }
    }
}

/// A metric name that is not one of [`METRICS`].
#[derive(Clone, Debug, PartialEq, Eq, Error)]
#[error("unknown metric '{name}' (allowed: {allowed})")]
pub struct UnknownMetric {
    /// What was given (shortened to one readable line).
    pub name: String,
    /// The metric names, comma-separated.
    pub allowed: String,
}

/// Every metric, success rate first (the default).
pub static METRICS: &[Metric] = &[
    Metric {
        name: "success",
        label: "success rate",
        higher_is_better: true,
        range: Some((0.0, 1.0)),
        get: |c| c.success_rate,
    },
    Metric {
        name: "msm_error",
        label: "|MSM speed − desired| (m/s), mean over seeds",
        higher_is_better: false,
        // Twice the default tolerance: the colours resolve the errors that matter, a fall's
        // wild speeds saturate.
        range: Some((0.0, 0.1)),
        get: |c| c.msm_error_mean,
    },
    Metric {
        name: "peak_fy",
        label: "peak vertical force F_y (N)",
        higher_is_better: false,
        range: None,
        get: |c| c.fy_max,
    },
    Metric {
        name: "torso",
        label: "max |torso angle| (rad)",
        higher_is_better: false,
        range: None,
        get: |c| c.torso_max,
    },
    Metric {
        name: "rebounds",
        label: "landing rebounds per run",
        higher_is_better: false,
        range: None,
        get: |c| c.rebounds_mean,
    },
    Metric {
        name: "distance",
        label: "distance walked (m)",
        higher_is_better: true,
        range: None,
        get: |c| c.distance_mean,
    },
    Metric {
        name: "time_to_fall",
        label: "time walked before a fall (s)",
        higher_is_better: true,
        range: None,
        get: |c| c.time_to_fall_mean,
    },
    Metric {
        name: "slip",
        label: "support-foot slip time (s)",
        higher_is_better: false,
        range: None,
        get: |c| c.slip_mean,
    },
];

/// The colour ramp of the maps, from bad (t = 0, red) through pale yellow to good (t = 1,
/// blue): a diverging scale that reads without a legend and stays distinct for the common
/// red-green colour blindness. Piecewise linear between five stops.
pub fn ramp(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [215.0, 48.0, 39.0],
        [252.0, 141.0, 89.0],
        [255.0, 255.0, 191.0],
        [145.0, 191.0, 219.0],
        [69.0, 117.0, 180.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let mut out = [0u8; 3];
    for k in 0..3 {
        let v = STOPS[i][k] + (STOPS[i + 1][k] - STOPS[i][k]) * f;
        out[k] = v.round().clamp(0.0, 255.0) as u8;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_ends_and_middle() {
        assert_eq!(ramp(0.0), [215, 48, 39]);
        assert_eq!(ramp(0.5), [255, 255, 191]);
        assert_eq!(ramp(1.0), [69, 117, 180]);
        assert_eq!(ramp(f64::NAN), ramp(0.0));
    }

    #[test]
    fn the_boundary_encloses_the_cells_that_mostly_succeed() {
        // A 3 × 3 grid; inside: the centre and its right neighbour (an L's foot would add more).
        let inside = |i: usize, j: usize| (i, j) == (1, 1) || (i, j) == (2, 1);
        let mut e = boundary_edges(3, 3, inside);
        e.sort_by_key(|e| (e.i, e.j, e.side as u8));
        let sides: Vec<(usize, usize, Side)> = e.iter().map(|e| (e.i, e.j, e.side)).collect();
        assert_eq!(
            sides,
            vec![
                (1, 1, Side::Left),
                (1, 1, Side::Bottom),
                (1, 1, Side::Top),
                // (2, 1) touches the right border: that side counts.
                (2, 1, Side::Right),
                (2, 1, Side::Bottom),
                (2, 1, Side::Top),
            ]
        );
        // The segments close a loop: every corner is met by exactly two edges.
        let mut corners: Vec<(usize, usize)> = e.iter().flat_map(|e| e.corners()).collect();
        corners.sort();
        for c in corners.chunks(2) {
            assert_eq!(c[0], c[1], "{corners:?}");
        }
        assert_eq!(boundary_edges(2, 2, |_, _| false), vec![]);
        assert_eq!(boundary_edges(2, 2, |_, _| true).len(), 8);
        assert!(inside_boundary(Some(0.5)) && !inside_boundary(Some(0.49)));
        assert!(!inside_boundary(None));
        assert_eq!(
            FALL_KINDS,
            [
                "hip_low",
                "torso",
                "stopped",
                "ground_contact",
                "diverged",
                "other"
            ]
        );
    }

    #[test]
    fn metric_names_are_unique_and_found() {
        for (i, m) in METRICS.iter().enumerate() {
            assert!(METRICS[i + 1..].iter().all(|n| n.name != m.name));
            assert_eq!(Metric::by_name(m.name).unwrap().name, m.name);
        }
        assert!(Metric::by_name("zz")
            .unwrap_err()
            .to_string()
            .contains("success"));
        let m = Metric::by_name("peak_fy").unwrap();
        assert_eq!(m.position(4000.0, 3000.0, 5000.0), 0.5);
        assert_eq!(m.position(3000.0, 3000.0, 5000.0), 1.0);
    }
}
