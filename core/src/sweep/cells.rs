//! Per-cell aggregates of a sweep's rows, the metrics a map is coloured by, and the colour ramp
//! both front ends draw with.
//!
//! A cell's numbers are computed once all its runs are in, summing in run order, so they do
//! not depend on the order rows arrive in (threads, shards, Web Workers).

use super::{RunRow, Sweep};

/// The kinds of fall a row's `fall_kind` takes, in the order `cells.csv` counts them.
pub const FALL_KINDS: &[&str] = &[
    "hip_low",
    "torso",
    "stopped",
    "ground_contact",
    "diverged",
    "other",
];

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
    pub falls_by_kind: [usize; 6],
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
        let mut falls_by_kind = [0; 6];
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
                let k = r.outcome.fall_kind.as_deref().unwrap_or("other");
                let i = FALL_KINDS.iter().position(|f| *f == k).unwrap_or(5);
                falls_by_kind[i] += 1;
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

    /// Looks a metric up by name, or lists the names.
    pub fn by_name(name: &str) -> Result<&'static Metric, String> {
        METRICS.iter().find(|m| m.name == name).ok_or_else(|| {
            format!(
                "unknown metric '{}' (allowed: {})",
                super::short(name),
                METRICS
                    .iter()
                    .map(|m| m.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            )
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
        if let Some(r) = self.range {
            return r;
        }
        let (lo, hi) = cells
            .filter_map(|c| self.value(c))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if lo.is_finite() {
            (lo, hi)
        } else {
            (0.0, 1.0)
        }
    }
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
    fn metric_names_are_unique_and_found() {
        for (i, m) in METRICS.iter().enumerate() {
            assert!(METRICS[i + 1..].iter().all(|n| n.name != m.name));
            assert_eq!(Metric::by_name(m.name).unwrap().name, m.name);
        }
        assert!(Metric::by_name("zz").unwrap_err().contains("success"));
        let m = Metric::by_name("peak_fy").unwrap();
        assert_eq!(m.position(4000.0, 3000.0, 5000.0), 0.5);
        assert_eq!(m.position(3000.0, 3000.0, 5000.0), 1.0);
    }
}
