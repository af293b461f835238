//! The controller's reach (README, "Extensions"): the `robust` preset — the paper's controller
//! with the opt-in extensions on — walks the hardest cases of each target grid of
//! `scenarios::reach()` for 20 s without falling, its mean MSM speed within ±0.05 m/s of the
//! desired one, and survives the live changes a tuner user makes. The `paper` preset is pinned
//! elsewhere (`pinned.rs`, `reproduction.rs`); here it shows what the extensions buy: it falls on
//! most of these cases.
//!
//! The records of docs/records.md (blind drops, slopes, speed, cost of transport, pushes) are
//! asserted on their fixed cases below.
//!
//! About 70 walks of 20 s and 16 pushed walks; a few seconds in release mode.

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

/// Walks each share link for 20 s; `None` when it lasts with its mean MSM speed within
/// ±0.05 m/s of its `vdes`, else why not.
fn link_failures(links: &[&str]) -> Vec<String> {
    links
        .par_iter()
        .filter_map(|l| {
            let p = biped_core::preset::parse_link(l).preset;
            let s = run::walk(&p, 20.0, |_| {}).unwrap().summary();
            match (&s.fall_reason, s.msm_speed_mean_mps) {
                (Some(r), _) => Some(format!("{l}: fell at {:.2} s: {r}", s.t_end_s)),
                (None, Some(m)) if (m - p.control.v_des).abs() <= REACH_MSM_TOLERANCE => None,
                (None, m) => Some(format!("{l}: MSM mean {m:?}")),
            }
        })
        .collect()
}

#[test]
fn robust_reaches_its_recorded_blind_drops_and_slopes() {
    // docs/records.md: the largest blind step up (droph < 0) and down that walk at every speed
    // of the record, and the slope range (the step-down reach carries the downhill end).
    let bad = link_failures(&[
        "v=1&preset=robust&terrain=drop&droph=-0.12&vdes=0.5",
        "v=1&preset=robust&terrain=drop&droph=-0.1&vdes=0.75",
        "v=1&preset=robust&terrain=drop&droph=-0.12&vdes=1",
        "v=1&preset=robust&terrain=drop&droph=0.06&vdes=0.5",
        "v=1&preset=robust&terrain=drop&droph=0.04&vdes=0.75",
        "v=1&preset=robust&terrain=drop&droph=0.04&vdes=1",
        "v=1&preset=robust&terrain=slope&slope=-0.15",
        "v=1&preset=robust&terrain=slope&slope=0.18",
    ]);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn the_step_down_reach_is_what_walks_the_step_up_and_the_steeper_downhill() {
    // The same cases with the step-down reach off (robust before it) fall.
    let off = "&sdfollow=0&sdrate=0&sdsink=0";
    let cases = [
        "v=1&preset=robust&terrain=drop&droph=-0.12&vdes=0.5",
        "v=1&preset=robust&terrain=slope&slope=-0.15",
    ];
    let links: Vec<String> = cases.iter().map(|c| format!("{c}{off}")).collect();
    let links: Vec<&str> = links.iter().map(String::as_str).collect();
    assert_eq!(link_failures(&links).len(), cases.len());
}

#[test]
fn the_fast_setting_regulates_1_6_m_per_s_and_robust_is_frugal() {
    // docs/records.md's speed record: robust with the α clip open, X_n 0.2 m scheduled in
    // proportion to the speed and a looser vault limit regulates 0.5–1.6 m/s (Froude 0.29) on
    // flat ground, here its ends, and the paper's terrain up to 1.6 m/s, here 1.3.
    let fast = "v=1&preset=robust&amin=0&xn=0.2&xnexp=1&vault=0.85";
    let links = [
        format!("{fast}&terrain=flat&vdes=1.6"),
        format!("{fast}&terrain=flat&vdes=0.5"),
        format!("{fast}&vdes=1.3"),
    ];
    let links: Vec<&str> = links.iter().map(String::as_str).collect();
    let bad = link_failures(&links);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    // robust itself does not: it settles near 1.13 m/s.
    assert_eq!(
        link_failures(&["v=1&preset=robust&terrain=flat&vdes=1.6"]).len(),
        1
    );
    // The mechanical cost of transport at 0.7 m/s on flat ground: 0.169, a third of the target.
    let p = biped_core::preset::parse_link("v=1&preset=robust&terrain=flat").preset;
    let s = run::walk(&p, 20.0, |_| {}).unwrap().summary();
    let cot = s.cot_mech.unwrap();
    assert!((0.15..0.19).contains(&cot), "cot_mech {cot}");
}

#[test]
fn robust_survives_its_recorded_pushes_at_every_phase() {
    // docs/records.md: `biped push-recovery --preset robust --set terrain=flat` finds at least
    // 22 N·s forward and 15.5 N·s backward at each of its 8 phases; each is survived (the walk
    // lasts and its MSM speed comes back into the band) as the analysis judges it.
    use biped_core::analysis::push::{prepare, PushOptions};
    let p = biped_core::preset::parse_link("v=1&preset=robust&terrain=flat").preset;
    let prep = prepare(&p, &PushOptions::default()).unwrap();
    let n = prep.options().phases;
    let bad: Vec<String> = (0..n)
        .into_par_iter()
        .flat_map(|i| {
            let (v_ref, _) = prep.reference(i).unwrap();
            [22.0, -15.5]
                .into_iter()
                .map(|imp| prep.trial(i, imp, v_ref))
                .filter(|t| !t.survived)
                .map(|t| format!("phase {i}, {} N·s: {:?}", t.impulse_ns, t.why))
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    // Judged as a kick is (no fall in the 10 s after it, the band opened to ±1 m/s), it survives
    // 40 N·s forward (0.85 N·s/kg) at every phase (the first falls come at 41–53 N·s): the
    // band, not a fall, sets the 22 N·s.
    let open = PushOptions {
        tolerance_mps: 1.0,
        ..PushOptions::default()
    };
    let prep = prepare(&p, &open).unwrap();
    let fell: Vec<String> = (0..n)
        .into_par_iter()
        .filter_map(|i| {
            let (v_ref, _) = prep.reference(i).unwrap();
            let t = prep.trial(i, 40.0, v_ref);
            (!t.survived).then(|| format!("phase {i}: {:?}", t.why))
        })
        .collect();
    assert!(fell.is_empty(), "{}", fell.join("\n"));
}
