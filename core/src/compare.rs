//! Comparing two runs: the A/B table of their summaries that `biped run --compare` prints and
//! the tuner shows beside its pinned run. One function builds it, so both show the same numbers
//! for the same two links.

use crate::metrics::Summary;
use serde::Serialize;

/// One value of the table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Cell {
    /// A number (a count is a whole number).
    Num(f64),
    /// Yes or no.
    Flag(bool),
}

/// One row: a quantity of both runs and their difference.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// Key of the quantity (the summary field it comes from, or `msm_spread_mps`).
    pub key: &'static str,
    /// What it is, for the table.
    pub label: &'static str,
    /// Unit ("" for none).
    pub unit: &'static str,
    /// Run A's value (None where it has none yet, e.g. no settled MSM).
    pub a: Option<Cell>,
    /// Run B's value.
    pub b: Option<Cell>,
    /// B − A for numbers where both have one.
    pub diff: Option<f64>,
}

/// The A/B table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// The rows, in display order.
    pub rows: Vec<Row>,
    /// Trace hash of A.
    pub a_trace_hash: String,
    /// Trace hash of B.
    pub b_trace_hash: String,
}

fn num(
    key: &'static str,
    label: &'static str,
    unit: &'static str,
    a: Option<f64>,
    b: Option<f64>,
) -> Row {
    Row {
        key,
        label,
        unit,
        a: a.map(Cell::Num),
        b: b.map(Cell::Num),
        diff: a.zip(b).map(|(a, b)| b - a),
    }
}

/// Spread of the settled MSM speeds (largest − smallest), m/s.
fn msm_spread(s: &Summary) -> Option<f64> {
    s.msm_speed_max_mps
        .zip(s.msm_speed_min_mps)
        .map(|(hi, lo)| hi - lo)
}

/// How a numeric row reads its value from a summary.
type Pick = fn(&Summary) -> Option<f64>;

/// The numeric rows of the table, in order: key, label, unit, value.
const NUMERIC_ROWS: &[(&str, &str, &str, Pick)] = &[
    ("t_end_s", "time", "s", |s| Some(s.t_end_s)),
    ("steps", "steps", "", |s| Some(s.steps as f64)),
    ("distance_m", "distance", "m", |s| Some(s.distance_m)),
    ("msm_speed_mean_mps", "MSM speed, mean", "m/s", |s| {
        s.msm_speed_mean_mps
    }),
    (
        "msm_spread_mps",
        "MSM speed, spread (max − min)",
        "m/s",
        msm_spread,
    ),
    ("fy_max_n", "peak F_y", "N", |s| Some(s.fy_max_n)),
    ("torso_max_abs_rad", "torso, max |θ|", "rad", |s| {
        Some(s.torso_max_abs_rad)
    }),
    (
        "torso_max_abs_recent_rad",
        "torso, max |θ| last 5 s",
        "rad",
        |s| Some(s.torso_max_abs_recent_rad),
    ),
    ("rebounds", "rebounds", "", |s| Some(s.rebounds as f64)),
    ("cot_mech", "mechanical cost of transport", "", |s| {
        s.cot_mech
    }),
];

/// The table of run A against run B: time reached, steps, distance, MSM speed mean and spread,
/// peak vertical force, torso excursion (whole walk and last window), rebounds, mechanical cost
/// of transport, fell.
pub fn compare(a: &Summary, b: &Summary) -> Comparison {
    let mut rows: Vec<Row> = NUMERIC_ROWS
        .iter()
        .map(|&(key, label, unit, pick)| num(key, label, unit, pick(a), pick(b)))
        .collect();
    rows.push(Row {
        key: "fell",
        label: "fell",
        unit: "",
        a: Some(Cell::Flag(a.fell)),
        b: Some(Cell::Flag(b.fell)),
        diff: None,
    });
    Comparison {
        rows,
        a_trace_hash: a.trace_hash.clone(),
        b_trace_hash: b.trace_hash.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::builtin;
    use crate::run;

    #[test]
    fn the_table_subtracts_a_from_b_and_a_run_against_itself_differs_by_nothing() {
        let a = run::walk(&builtin("slow").unwrap(), 6.0, |_| {})
            .unwrap()
            .summary();
        let b = run::walk(&builtin("fast").unwrap(), 6.0, |_| {})
            .unwrap()
            .summary();
        let c = compare(&a, &b);
        let steps = c.rows.iter().find(|r| r.key == "steps").unwrap();
        assert_eq!(steps.diff, Some(b.steps as f64 - a.steps as f64));
        let spread = c.rows.iter().find(|r| r.key == "msm_spread_mps").unwrap();
        assert_eq!(spread.a, msm_spread(&a).map(Cell::Num));
        assert!(a.msm_speed_mean_mps.is_some(), "6 s give settled MSMs");
        let same = compare(&a, &a);
        for r in &same.rows {
            if let Some(d) = r.diff {
                assert_eq!(d, 0.0, "{}", r.key);
            }
        }
        assert_ne!(c.a_trace_hash, c.b_trace_hash);
    }
}
