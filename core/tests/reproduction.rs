//! The paper's section 4, reproduced (README, "Results against the paper"): the `paper` preset's figures, the controller's
//! defaults beyond the single case (terrains, speeds), the integrator cross-check, and the
//! paper's ablation and the switching-function and τ0 questions as measured findings.
//!
//! Every walk is 20 s of simulated time; the whole file runs in a few seconds in release mode.

use biped_core::metrics::Summary;
use biped_core::preset::{apply_set, builtin, Preset};
use biped_core::walk::Walker;

fn preset(name: &str, sets: &[&str]) -> Preset {
    let mut p = builtin(name).unwrap();
    for s in sets {
        apply_set(&mut p, s).unwrap();
    }
    p
}

fn walk(p: &Preset, t: f64) -> (Summary, Walker) {
    let mut w = Walker::new(&p.setup()).unwrap();
    w.run_until(t, |_| {});
    (w.summary(), w)
}

/// Every settled MSM speed (from the sixth on) within `band` of the target.
fn msm_band(w: &Walker, target: f64) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in w.metrics.settled_msm_speeds() {
        lo = lo.min(v - target);
        hi = hi.max(v - target);
    }
    (lo, hi)
}

/// The controller's commands beyond the actuator limit over a walk of `t` seconds.
struct Clipped {
    /// Control samples with a command beyond the limit.
    samples: usize,
    /// Touchdowns in the walk.
    touchdowns: usize,
    /// The latest such sample after the touchdown before it, s.
    max_after_touchdown_s: f64,
    /// The largest command, N·m.
    largest_nm: f64,
}

fn clipped_commands(p: &Preset, t: f64) -> Clipped {
    let limit = p.sim.torque_limit;
    let mut c = Clipped {
        samples: 0,
        touchdowns: 0,
        max_after_touchdown_s: 0.0,
        largest_nm: 0.0,
    };
    let (mut support, mut touchdown) = (None, 0.0);
    let mut w = Walker::new(&p.setup()).unwrap();
    w.run_until(t, |s| {
        if support.is_some_and(|x| x != s.support) {
            touchdown = s.time;
            c.touchdowns += 1;
        }
        support = Some(s.support);
        let largest = s.ctrl.tau_raw.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
        c.largest_nm = c.largest_nm.max(largest);
        if largest > limit {
            c.samples += 1;
            c.max_after_touchdown_s = c.max_after_touchdown_s.max(s.time - touchdown);
        }
    });
    assert!(!w.fallen());
    c
}

#[test]
fn paper_preset_reproduces_section_4() {
    let (s, w) = walk(&preset("paper", &[]), 20.0);
    println!("{s:#?}");
    assert!(!s.fell, "fell: {:?}", s.fall_reason);
    assert!((s.t_end_s - 20.0).abs() < 1e-6);
    // Paper: 52 steps in 20 s.
    assert!(s.steps >= 50, "steps {}", s.steps);
    // Paper: MSM hip speed 0.7 m/s — every settled MSM within ±0.05 m/s.
    assert!(
        (s.msm_speed_mean_mps.unwrap_or(f64::NAN) - 0.7).abs() <= 0.05,
        "MSM mean {}",
        s.msm_speed_mean_mps.unwrap_or(f64::NAN)
    );
    let (lo, hi) = msm_band(&w, 0.7);
    assert!(lo >= -0.05 && hi <= 0.05, "MSM band [{lo}, {hi}]");
    // Paper: torso oscillation below 0.003 rad at the end, largest 0.012 rad.
    assert!(
        s.torso_max_abs_recent_rad < 0.003,
        "{}",
        s.torso_max_abs_recent_rad
    );
    assert!(s.torso_max_abs_rad <= 0.012, "{}", s.torso_max_abs_rad);
    // Paper: torques within ±150 N·m. What the walker records is after the actuator's clip, so
    // the claim is about the command: within the limit but for the first few milliseconds after
    // a landing, when the support hip takes the torso over (a few samples per step).
    let c = clipped_commands(&preset("paper", &[]), 20.0);
    assert!(
        c.max_after_touchdown_s <= 0.006,
        "a command beyond the limit {} s after a touchdown",
        c.max_after_touchdown_s
    );
    assert!(
        c.samples <= 3 * c.touchdowns,
        "{} clipped samples in {} steps",
        c.samples,
        c.touchdowns
    );
    assert!(c.largest_nm < 250.0, "largest command {} N·m", c.largest_nm);
    // A regular gait, not a limp.
    assert!(
        s.step_length_cv.unwrap_or(f64::NAN) < 0.1,
        "step length CV {}",
        s.step_length_cv.unwrap_or(f64::NAN)
    );
    // Paper: vertical force below 2000 N throughout. Met on the default ground, the one the
    // ground study found (README, "The ground behind the 2000 N"); on the earlier, harder
    // ground every landing peaked at 3–4 kN (below).
    assert!(s.fy_max_n < 2000.0, "peak F_y {}", s.fy_max_n);
    assert_eq!(s.fy_over_bound_s, 0.0);
    // The desired force stays inside its clip, and the force loop tracks it between landings.
    assert!(s.rebounds <= 5, "rebounds {}", s.rebounds);
}

/// The ground question (README, "The ground behind the 2000 N"): on the earlier default ground
/// (`paper-hard-ground`, K = 1e7, D = 2e5) the walk is the same but the landing impacts peak at
/// about 4 kN; the damping of the ground, not the controller, sets the peak.
#[test]
fn the_hard_ground_meets_all_of_section_4_but_the_force() {
    let (s, _) = walk(&preset("paper-hard-ground", &[]), 20.0);
    let t = biped_core::analysis::ground::section4(&s, 0.7);
    assert_eq!(t.failed, vec!["peak_force"], "{s:#?}");
    assert!(s.fy_max_n > 3500.0 && s.fy_max_n < 4500.0, "{}", s.fy_max_n);
    let (d, _) = walk(&preset("paper", &[]), 20.0);
    assert!(
        biped_core::analysis::ground::section4(&d, 0.7).all,
        "{d:#?}"
    );
}

#[test]
fn paper_preset_agrees_across_integrators_and_steps() {
    // The same conclusions with RK4 and with half the step: the gait is not a numerical artefact.
    for sets in [
        &["integ=rk4"][..],
        &["dt=5e-5"][..],
        &["integ=rk4", "dt=2e-4"][..],
    ] {
        let (s, w) = walk(&preset("paper", sets), 20.0);
        assert!(!s.fell, "{sets:?}: {:?}", s.fall_reason);
        assert!(s.steps >= 49, "{sets:?}: steps {}", s.steps);
        assert!(
            (s.msm_speed_mean_mps.unwrap_or(f64::NAN) - 0.7).abs() <= 0.05,
            "{sets:?}"
        );
        let (lo, hi) = msm_band(&w, 0.7);
        assert!(lo >= -0.06 && hi <= 0.06, "{sets:?}: [{lo}, {hi}]");
        assert!(s.torso_max_abs_recent_rad < 0.003, "{sets:?}");
    }
}

#[test]
fn defaults_generalise_beyond_the_single_case() {
    let cases = biped_core::scenarios::generalisation();
    let mut failures = Vec::new();
    for case in &cases {
        let (name, v) = (&case.name, case.v_des);
        let (s, _) = walk(&case.preset(&[]).unwrap(), 20.0);
        if s.fell {
            failures.push(format!("{name}: fell ({:?})", s.fall_reason));
            continue;
        }
        // A walk with no settled MSM or no step length has no speed or regularity to pass.
        match s.msm_speed_mean_mps {
            Some(m) if (m - v).abs() <= 0.05 => {}
            m => failures.push(format!("{name}: settled MSM speed {m:?} for {v}")),
        }
        match s.step_length_cv {
            Some(cv) if cv <= 0.15 => {}
            cv => failures.push(format!("{name}: irregular gait, step CV {cv:?}")),
        }
        // The paper's 0.003 rad is for its own case; elsewhere the torso stays within 0.01 rad.
        if s.torso_max_abs_recent_rad > 0.01 {
            failures.push(format!(
                "{name}: torso {:.4} rad in the last 5 s",
                s.torso_max_abs_recent_rad
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// Section 4's ablation: "once the hip's height controller is replaced by a pure position
/// controller, the vertical contact force will be much too large, which results in a rebound of
/// the landing foot and a failure in walking". What we find (README, "The paper's ablation"): it
/// depends on the servo's gains. The typical case walks, with more landing rebounds than the
/// force loop; a stiff servo falls, its force above the paper's 2000 N where the force loop's
/// stays below.
#[test]
fn position_control_ablation_finding() {
    let (force, _) = walk(&preset("paper", &[]), 20.0);
    let (pos, _) = walk(&preset("paper-position-control", &[]), 20.0);
    assert!(!force.fell);
    assert!(
        !pos.fell,
        "the typical position servo walks: {:?}",
        pos.fall_reason
    );
    assert!(
        pos.rebounds > force.rebounds,
        "rebounds {} vs {}",
        pos.rebounds,
        force.rebounds
    );
    let (stiff, _) = walk(&preset("paper-position-control", &["pkp=10000"]), 20.0);
    assert!(stiff.fell, "the stiff servo falls");
    assert!(
        stiff.fy_max_n > 2000.0 && stiff.fy_max_n > force.fy_max_n,
        "{} vs {}",
        stiff.fy_max_n,
        force.fy_max_n
    );
}

/// docs/model.md, "Controller findings": τ0 read literally as the fourth row of eq. (1) without dynamic terms is only G_4(q),
/// which cannot carry the foot force; the walker falls within two steps.
#[test]
fn literal_tau0_falls() {
    let (s, _) = walk(&preset("paper", &["tau0=gravity-row"]), 20.0);
    assert!(s.fell && s.t_end_s < 3.0, "{s:?}");
}

/// docs/model.md, "Controller findings": pure sign() at 1 kHz. In our implementation the walker still walks, but the support
/// hip torque switches between ±Γst2, the support foot lifts off after landings and the torso
/// sways more than with the boundary layers.
#[test]
fn pure_sign_walks_but_chatters() {
    let (layer, _) = walk(&preset("paper", &[]), 20.0);
    let (sign, _) = walk(&preset("paper-pure-sign", &[]), 20.0);
    assert!(!sign.fell, "{:?}", sign.fall_reason);
    assert!(
        sign.rebounds >= 5 && sign.rebounds > 3 * layer.rebounds.max(1),
        "rebounds {} vs {}",
        sign.rebounds,
        layer.rebounds
    );
    assert!(layer.rebounds <= 5);
    assert!(sign.torso_max_abs_rad > layer.torso_max_abs_rad);
}
