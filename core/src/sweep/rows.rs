//! A run of a sweep walked into its row of `results.jsonl`, and the checks a merge makes of a
//! row read back: everything the definition fixes must be what the expansion gives, and the
//! outcome must agree with the summary.

use super::expansion::Sweep;
use super::spec::AxisValue;
use crate::batch;
use crate::error::Error as CoreError;
use crate::metrics::Summary;
use crate::preset::{fragment, Preset};
use crate::run;
use crate::walk::{FallKind, FallReason, Walker};
use serde::{Deserialize, Serialize};
use thiserror::Error;

impl Sweep {
    /// Walks run `r` and returns its row (a constraint failure gives an invalid row).
    pub fn run(&self, r: usize) -> RunRow {
        let p = self.preset(r);
        let result = p
            .validate()
            .and_then(|_| run::walk(&p, self.duration, |_| {}));
        self.row(r, &p, result)
    }

    /// The rows of `runs`, in that order: what [`Sweep::run`] gives for each, the walks taken
    /// together in batches ([`crate::batch`]).
    pub fn run_many(&self, runs: &[usize]) -> Vec<RunRow> {
        let mut rows: Vec<Option<RunRow>> = runs.iter().map(|_| None).collect();
        let mut next = runs.iter().copied().enumerate();
        self.run_stream(|| next.next(), |i, row| rows[i] = Some(row));
        rows.into_iter()
            .map(|r| r.expect("every run comes back from the batch"))
            .collect()
    }

    /// [`Sweep::run_many`] as a stream: `next()` gives `(id, run index)` until there are no
    /// more (a thread's share of a queue it pulls from), `row(id, row)` receives each row as
    /// its walk ends (not in order). The walks are taken together in batches; each row is what
    /// [`Sweep::run`] gives.
    pub fn run_stream(
        &self,
        mut next: impl FnMut() -> Option<(usize, usize)>,
        mut row: impl FnMut(usize, RunRow),
    ) {
        // (id, run) of the walks under way: the stream hands back ids only.
        let walking = std::cell::RefCell::new(Vec::new());
        let mut refused = Vec::new();
        batch::walk_stream(
            || loop {
                let (id, r) = next()?;
                let p = self.preset(r);
                match p.validate() {
                    Ok(()) => {
                        walking.borrow_mut().push((id, r));
                        return Some((id, p, self.duration));
                    }
                    Err(e) => refused.push((id, self.row(r, &p, Err(e)))),
                }
            },
            |_, _| {},
            |id, result| {
                let mut w = walking.borrow_mut();
                let k = w.iter().position(|j| j.0 == id).expect("a walk under way");
                let (_, r) = w.swap_remove(k);
                drop(w);
                row(id, self.row(r, &self.preset(r), result));
            },
        );
        for (id, rw) in refused {
            row(id, rw);
        }
    }

    /// The row of run `r` of preset `p` from its walk (or why it could not be walked).
    fn row(&self, r: usize, p: &Preset, result: Result<Walker, CoreError>) -> RunRow {
        let slot = self.slots[r];
        let (outcome, summary) = match result {
            Ok(w) => {
                let s = w.summary();
                let o = Outcome::of(&s, w.fall_reason(), p.control.v_des, self.tolerance);
                (o, Some(s))
            }
            Err(e) => (
                Outcome {
                    valid: false,
                    error: Some(e.to_string()),
                    success: false,
                    v_des_mps: p.control.v_des,
                    msm_error_mps: None,
                    fall_kind: None,
                },
                None,
            ),
        };
        let index = self.cell_index(slot.cell);
        RunRow {
            run: r,
            cell: slot.cell,
            axes: self.axis_point(&index),
            cell_index: index,
            seed: slot.seed,
            link: fragment(p),
            duration_s: self.duration,
            outcome,
            summary,
        }
    }

    /// Checks a row read back against this sweep: the run exists, every field the definition
    /// fixes (cell, its position, the axis values, the seed, the link, the duration, the
    /// speed goal) is the expansion's, and the outcome agrees with the summary (valid runs have
    /// one, a fall has a kind, success follows from the fall and the speed error). What only
    /// the walk knows (the summary's numbers) is the checksum's to guard.
    pub fn check_row(&self, row: &RunRow) -> Result<(), RowError> {
        let r = row.run;
        if r >= self.runs() {
            return Err(RowError::NoSuchRun {
                run: r,
                runs: self.runs(),
            });
        }
        let slot = self.slots[r];
        let p = self.preset(r);
        let index = self.cell_index(slot.cell);
        let mismatch = |field: &'static str, found: String, expected: String| {
            Err(RowError::Mismatch {
                run: r,
                field,
                found,
                expected,
            })
        };
        if row.cell != slot.cell {
            return mismatch("cell", row.cell.to_string(), slot.cell.to_string());
        }
        if row.cell_index != index {
            return mismatch(
                "cell_index",
                format!("{:?}", row.cell_index),
                format!("{index:?}"),
            );
        }
        let axes = self.axis_point(&index);
        if row.axes != axes {
            return mismatch("axes", format!("{:?}", row.axes.0), format!("{:?}", axes.0));
        }
        if row.seed != slot.seed {
            return mismatch(
                "seed",
                format!("{:?}", row.seed),
                format!("{:?}", slot.seed),
            );
        }
        let link = fragment(&p);
        if row.link != link {
            return mismatch("link", row.link.clone(), link);
        }
        if row.duration_s.to_bits() != self.duration.to_bits() {
            return mismatch(
                "duration_s",
                row.duration_s.to_string(),
                self.duration.to_string(),
            );
        }
        if row.outcome.v_des_mps.to_bits() != p.control.v_des.to_bits() {
            return mismatch(
                "v_des_mps",
                row.outcome.v_des_mps.to_string(),
                p.control.v_des.to_string(),
            );
        }
        row.outcome
            .check(row.summary.as_ref(), self.tolerance)
            .map_err(|what| RowError::Inconsistent { run: r, what })
    }

    /// The axis values at a cell's position, as a row writes them.
    fn axis_point(&self, index: &[usize]) -> AxisPoint {
        AxisPoint(
            self.axes
                .iter()
                .zip(index)
                .map(|(a, i)| (a.param.key.to_string(), a.value(*i)))
                .collect(),
        )
    }
}

/// Why a row read back is not one of this sweep's.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum RowError {
    /// A run index past the sweep's runs.
    #[error("run {run} is out of range (the sweep has runs 0..{runs})")]
    NoSuchRun {
        /// The row's run.
        run: usize,
        /// The sweep's number of runs.
        runs: usize,
    },
    /// A field the definition fixes, with another value.
    #[error("run {run}: {field} is {found}, the sweep's run {run} has {expected}")]
    Mismatch {
        /// The row's run.
        run: usize,
        /// The field.
        field: &'static str,
        /// What the row says.
        found: String,
        /// What the expansion gives.
        expected: String,
    },
    /// An outcome that contradicts the row's summary.
    #[error("run {run}: {what}")]
    Inconsistent {
        /// The row's run.
        run: usize,
        /// The contradiction.
        what: &'static str,
    },
}

/// What a run came to, besides its summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The run's preset passed every constraint between parameters.
    pub valid: bool,
    /// Why not, if it did not.
    pub error: Option<String>,
    /// See the module docs.
    pub success: bool,
    /// The run's desired MSM speed, m/s.
    pub v_des_mps: f64,
    /// Mean settled MSM speed minus `v_des_mps`, m/s (null without a settled MSM).
    pub msm_error_mps: Option<f64>,
    /// The kind of fall ([`FALL_KINDS`](super::FALL_KINDS)), if it fell.
    pub fall_kind: Option<FallKind>,
}

impl Outcome {
    /// The outcome of a valid run (see the module docs for success).
    fn of(s: &Summary, fall: Option<&FallReason>, v_des: f64, tolerance: f64) -> Self {
        let err = s.msm_speed_mean_mps.map(|m| m - v_des);
        Self {
            valid: true,
            error: None,
            success: !s.fell && err.is_some_and(|e| e.abs() <= tolerance),
            v_des_mps: v_des,
            msm_error_mps: err,
            fall_kind: fall.map(FallReason::kind),
        }
    }

    /// The contradiction between this outcome and the summary, if there is one: what
    /// [`Outcome::of`] would not have written.
    fn check(&self, summary: Option<&Summary>, tolerance: f64) -> Result<(), &'static str> {
        let Some(s) = summary else {
            return match self {
                Outcome { valid: true, .. } => Err("valid, but without a summary"),
                Outcome { error: None, .. } => Err("invalid, but without the reason"),
                Outcome { success: true, .. } => Err("invalid, but a success"),
                Outcome {
                    msm_error_mps: Some(_),
                    ..
                } => Err("invalid, but with an MSM speed error"),
                Outcome {
                    fall_kind: Some(_), ..
                } => Err("invalid, but with a fall"),
                _ => Ok(()),
            };
        };
        if !self.valid || self.error.is_some() {
            return Err("invalid, but with a summary");
        }
        if s.fell != s.fall_reason.is_some() || s.fell != self.fall_kind.is_some() {
            return Err("fell, fall_reason and fall_kind disagree");
        }
        let err = s.msm_speed_mean_mps.map(|m| m - self.v_des_mps);
        if err.map(f64::to_bits) != self.msm_error_mps.map(f64::to_bits) {
            return Err("msm_error_mps is not msm_speed_mean_mps - v_des_mps");
        }
        if self.success != (!s.fell && err.is_some_and(|e| e.abs() <= tolerance)) {
            return Err("success does not follow from the fall and the speed error");
        }
        Ok(())
    }
}

/// The axis values of a run, in axis order (a JSON object whose keys keep that order).
#[derive(Clone, Debug, PartialEq)]
pub struct AxisPoint(pub Vec<(String, AxisValue)>);

impl Serialize for AxisPoint {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for AxisPoint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = AxisPoint;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object of axis values")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut a: A,
            ) -> Result<AxisPoint, A::Error> {
                let mut v = Vec::new();
                while let Some(e) = a.next_entry::<String, AxisValue>()? {
                    v.push(e);
                }
                Ok(AxisPoint(v))
            }
        }
        d.deserialize_map(V)
    }
}

/// One line of `results.jsonl`: which run, where in the grid, its link, what it came to, and
/// (for a valid run) every field of `biped run`'s summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// Run index (see the module docs for the order).
    pub run: usize,
    /// Cell index.
    pub cell: usize,
    /// Position of the cell on each axis.
    pub cell_index: Vec<usize>,
    /// The axis values.
    pub axes: AxisPoint,
    /// The terrain seed the sweep set (null where it set none).
    pub seed: Option<u64>,
    /// The run's share-link fragment, with the duration as its stop time.
    pub link: String,
    /// Duration of the run, s.
    pub duration_s: f64,
    /// What it came to.
    #[serde(flatten)]
    pub outcome: Outcome,
    /// `biped run`'s summary (absent for an invalid run).
    #[serde(flatten)]
    pub summary: Option<Summary>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::{AxisDef, SweepDef};

    fn def(axes: &[&str]) -> SweepDef {
        SweepDef {
            axes: axes.iter().map(|a| AxisDef::parse(a).unwrap()).collect(),
            duration: Some(1.0),
            ..SweepDef::default()
        }
    }

    #[test]
    fn an_axis_that_breaks_a_constraint_gives_an_invalid_row() {
        let s = Sweep::new(&def(&["fmin=100,2000"])).unwrap();
        let bad = s.run(1);
        assert!(!bad.outcome.valid);
        assert!(
            bad.outcome.error.as_deref().unwrap().contains("fmin"),
            "{bad:?}"
        );
        assert!(bad.summary.is_none());
        let ok = s.run(0);
        assert!(ok.outcome.valid, "{ok:?}");
        // A run's link replays it.
        let replay = run::summary(&ok.link, None).unwrap();
        assert_eq!(Some(replay), ok.summary);
    }

    #[test]
    fn a_fall_has_its_kind_and_rows_are_checked_against_the_expansion() {
        // A hip limit above the hip: fallen at the first check.
        let s = Sweep::new(&SweepDef {
            duration: Some(3.0),
            ..def(&["fallh=1.5,0.5", "fmin=100,2000"])
        })
        .unwrap();
        let fell = s.run(0);
        let summary = fell.summary.as_ref().unwrap();
        assert!(summary.fell, "{fell:?}");
        assert_eq!(fell.outcome.fall_kind, Some(FallKind::HipLow));
        assert!(summary
            .fall_reason
            .as_deref()
            .unwrap()
            .starts_with("hip too low"));
        assert!(!fell.outcome.success);
        let ok = s.run(2);
        let invalid = s.run(3);
        for row in [&fell, &ok, &invalid] {
            s.check_row(row).unwrap();
        }
        let bad = |edit: &dyn Fn(&mut RunRow)| {
            let mut r = ok.clone();
            edit(&mut r);
            s.check_row(&r).unwrap_err().to_string()
        };
        assert!(bad(&|r| r.run = 99).contains("out of range"));
        assert!(bad(&|r| r.cell = 0).contains("cell is 0"));
        assert!(bad(&|r| r.cell_index = vec![9, 9]).contains("cell_index"));
        assert!(bad(&|r| r.axes.0[0].1 = AxisValue::Num(7.0)).contains("axes"));
        assert!(bad(&|r| r.seed = Some(3)).contains("seed"));
        assert!(bad(&|r| r.link.push_str("&kv=1")).contains("link"));
        assert!(bad(&|r| r.duration_s = 2.0).contains("duration_s"));
        assert!(bad(&|r| r.outcome.v_des_mps = 0.5).contains("v_des_mps"));
        assert!(bad(&|r| r.outcome.success = !r.outcome.success).contains("success"));
        assert!(bad(&|r| r.outcome.fall_kind = Some(FallKind::Torso)).contains("disagree"));
        assert!(bad(&|r| r.outcome.msm_error_mps = Some(0.0)).contains("msm_error"));
        assert!(bad(&|r| r.summary = None).contains("without a summary"));
        let mut r = invalid.clone();
        r.outcome.success = true;
        assert!(s
            .check_row(&r)
            .unwrap_err()
            .to_string()
            .contains("a success"));
    }
}
