//! The controller's reach (README, "Extensions"): the `robust` preset — the paper's controller
//! with the opt-in extensions on — walks the hardest cases of each target grid of
//! `scenarios::reach()` for 20 s without falling, its mean MSM speed within ±0.05 m/s of the
//! desired one, and survives the live changes a tuner user makes. The `paper` preset is pinned
//! elsewhere (`pinned.rs`, `reproduction.rs`); here it shows what the extensions buy: it falls on
//! most of these cases.
//!
//! About 40 walks of 20 s; a few seconds in release mode.

use biped_core::preset::{builtin, param, PARAMS};
use biped_core::run;
use biped_core::scenarios::{live_changes, reach, Scenario, REACH_MSM_TOLERANCE};
use rayon::prelude::*;

/// The case called `name` of target `target`.
fn case(target: &str, name: &str) -> Scenario {
    let t = reach().into_iter().find(|t| t.name == target).unwrap();
    t.cases.into_iter().find(|c| c.name == name).unwrap()
}

/// Walks each case on `base` and returns, for each, `None` when it walks, else why not.
fn failures(base: &'static str, cases: &[(&str, &str)]) -> Vec<(String, Option<String>)> {
    cases
        .par_iter()
        .map(|(t, n)| {
            let c = case(t, n).on(base);
            let s = run::walk(&c.preset(&[]).unwrap(), 20.0, |_| {})
                .unwrap()
                .summary();
            let why = match (&s.fall_reason, s.msm_speed_mean_mps) {
                (Some(r), _) => Some(format!("fell at {:.2} s: {r}", s.t_end_s)),
                (None, Some(m)) if (m - c.v_des).abs() <= REACH_MSM_TOLERANCE => None,
                (None, m) => Some(format!("MSM mean {m:?} for {}", c.v_des)),
            };
            (c.name, why)
        })
        .collect()
}

fn assert_all_walk(cases: &[(&str, &str)]) {
    let bad: Vec<String> = failures("robust", cases)
        .into_iter()
        .filter_map(|(n, w)| w.map(|w| format!("{n}: {w}")))
        .collect();
    assert!(bad.is_empty(), "robust does not reach:\n{}", bad.join("\n"));
}

const ROUGH: &[(&str, &str)] = &[
    ("rough", "eq25 A=0.02 w=5"),
    ("rough", "eq25 A=0.02 w=10"),
    ("rough", "eq25 A=0.02 w=15"),
    ("rough", "eq25 A=0.02 w=30"),
    ("steps", "steps h=0.04 w=0.03 seed=2"),
    ("steps", "steps h=0.04 w=0.05 seed=1"),
    ("steps", "steps h=0.04 w=0.1 seed=5"),
    ("steps", "steps h=0.04 w=0.2 seed=4"),
    ("steps", "steps h=0.04 w=0.3 seed=1"),
];

const SLOPES: &[(&str, &str)] = &[
    ("slope", "slope -0.1"),
    ("slope", "slope 0.1"),
    ("slope", "slope -0.05"),
    ("slope", "incline 0.1 + eq25 A=0.01 w=15"),
    ("slope", "incline -0.05 + eq25 A=0.01 w=15"),
];

const SPEEDS_AND_FRICTION: &[(&str, &str)] = &[
    ("speed", "flat v=0.3"),
    ("speed", "paper v=0.3"),
    ("speed", "flat v=1.1"),
    ("speed", "paper v=1.1"),
    ("friction", "flat mu=0.25"),
    ("friction", "paper mu=0.25"),
    ("friction", "flat mu=0.8"),
    ("friction", "paper mu=0.8"),
];

#[test]
fn robust_walks_twice_the_papers_roughness() {
    assert_all_walk(ROUGH);
}

#[test]
fn robust_walks_slopes_and_inclined_roughness() {
    assert_all_walk(SLOPES);
}

#[test]
fn robust_walks_the_speed_and_friction_ends() {
    assert_all_walk(SPEEDS_AND_FRICTION);
}

#[test]
fn live_changes_do_not_make_robust_fall() {
    let bad: Vec<String> = live_changes()
        .par_iter()
        .filter_map(|l| {
            let o = l.walk("robust", &[]).unwrap();
            let s = o.walker.summary();
            if let Some(r) = s.fall_reason {
                return Some(format!("{}: fell at {:.2} s: {r}", l.name, s.t_end_s));
            }
            // NaN (no MSM in the window) fails too.
            let reached = (o.late_msm_mean - l.v_final).abs() <= REACH_MSM_TOLERANCE;
            (!reached).then(|| {
                format!(
                    "{}: MSM mean {:.3} over the last 5 s for {}",
                    l.name, o.late_msm_mean, l.v_final
                )
            })
        })
        .collect();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn the_paper_controller_does_not_reach_these_cases() {
    // What the extensions buy: the paper's controller falls on most of the cases above.
    let all: Vec<(&str, &str)> = ROUGH
        .iter()
        .chain(SLOPES)
        .chain(SPEEDS_AND_FRICTION)
        .copied()
        .collect();
    let missed = failures("paper", &all)
        .iter()
        .filter(|(_, w)| w.is_some())
        .count();
    assert!(
        missed * 4 >= all.len() * 3,
        "paper misses only {missed} of {}",
        all.len()
    );
}

#[test]
fn every_extension_defaults_to_the_paper() {
    // Each extension's registry default (its value in `paper`) is the paper's behaviour, and
    // `robust` differs from `paper` only in the controller.
    let paper = builtin("paper").unwrap();
    let robust = builtin("robust").unwrap();
    let defaults = biped_core::control::ControllerParams::default();
    assert_eq!(paper.control, defaults);
    assert_eq!(robust.body, paper.body);
    assert_eq!(robust.terrain, paper.terrain);
    assert_eq!(robust.contact, paper.contact);
    assert_eq!(robust.initial, paper.initial);
    let ext: Vec<_> = PARAMS.iter().filter(|p| p.group == "ext").collect();
    assert!(ext.len() >= 10, "{} extension parameters", ext.len());
    for p in &ext {
        assert!(!p.doc.is_empty() && p.live, "{}", p.key);
        assert!(
            p.doc.to_lowercase().contains("default"),
            "{}: the doc names the default",
            p.key
        );
    }
    // With every extension key set back to the paper's value, robust's controller is the paper's
    // but for the gains the search retuned.
    let mut back = robust.clone();
    for p in &ext {
        back.set(p, paper.get(p)).unwrap();
    }
    assert_eq!(back.control.ext, paper.control.ext);
    let _ = param("xn").unwrap();
}
