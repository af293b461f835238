//! What four choices and flags do, said as behaviour rather than pinned as a trace hash: the
//! initial support leg (`side`), the swing leg's gravity compensation (`sgrav`), the first step's
//! landing (`first`) and the position ablation's feed-forward (`pff`). Each test fails when the
//! option stops doing what its registry text says. A few seconds of walking in all.

use biped_core::dynamics::gravity;
use biped_core::model::Side;
use biped_core::preset::{apply_set, builtin, Preset};
use biped_core::sample::Sample;
use biped_core::walk::Walker;

fn preset(name: &str, sets: &[&str]) -> Preset {
    let mut p = builtin(name).unwrap();
    for s in sets {
        apply_set(&mut p, s).unwrap();
    }
    p
}

/// Every control sample of `t` seconds of `p`, and the walker after them.
fn walk(p: &Preset, t: f64) -> (Vec<Sample>, Walker) {
    let mut w = Walker::new(&p.setup()).unwrap();
    let mut out = Vec::new();
    w.run_until(t, |s| out.push(*s));
    (out, w)
}

/// The first control sample of `p` (the controller's first output, from Table 2's state).
fn first_sample(p: &Preset) -> (Sample, Walker) {
    let mut w = Walker::new(&p.setup()).unwrap();
    let s = w.advance().unwrap();
    (s, w)
}

/// `side=left`: the left leg starts as the support leg. The legs are identical, so the walk is
/// the mirror of the right-leg start: the same state in role order, sample for sample and bit for
/// bit, with the support side and the legs' torques swapped.
#[test]
fn starting_on_the_left_leg_mirrors_the_right_leg_walk() {
    let (right, wr) = walk(&preset("paper", &["side=right"]), 6.0);
    let (left, wl) = walk(&preset("paper", &["side=left"]), 6.0);
    assert_eq!(
        (right[0].support, left[0].support),
        (Side::Right, Side::Left)
    );
    assert_eq!(right.len(), left.len());
    assert!(wr.metrics.touchdowns >= 14, "{}", wr.metrics.touchdowns);
    assert_eq!(wr.metrics.touchdowns, wl.metrics.touchdowns);
    for (r, l) in right.iter().zip(&left) {
        let t = r.time;
        assert_eq!((r.q, r.qd), (l.q, l.qd), "state at {t} s");
        assert_eq!(r.support, l.support.other(), "support at {t} s");
        assert_eq!(r.torques.hip, [l.torques.hip[1], l.torques.hip[0]], "{t} s");
        assert_eq!(
            r.torques.knee,
            [l.torques.knee[1], l.torques.knee[0]],
            "{t} s"
        );
    }
    // The support leg changes at every touchdown.
    let changes = left
        .windows(2)
        .filter(|w| w[0].support != w[1].support)
        .count();
    assert_eq!(changes as u32, wl.metrics.touchdowns);
}

/// `sgrav=on`: the swing leg's PD gets the leg's static gravity torques added. They are the
/// swing hip's and knee's entries of the model's gravity vector G(q) of eq. (1) (∂V/∂θsw2 holds
/// the whole swing leg about the hip, ∂V/∂θsw1 the shank about the knee), computed here by the
/// dynamics, not by the controller's own formula.
#[test]
fn swing_gravity_compensation_adds_the_swing_legs_gravity_torques() {
    for (name, sets) in [("paper", &[][..]), ("flat", &["vdes=0.9"][..])] {
        let off: Vec<&str> = sets.iter().copied().chain(["sgrav=off"]).collect();
        let on: Vec<&str> = sets.iter().copied().chain(["sgrav=on"]).collect();
        let (a, w) = first_sample(&preset(name, &off));
        let (b, _) = first_sample(&preset(name, &on));
        assert_eq!(a.q, b.q);
        let g = gravity(&w.sim.model, &a.q);
        // Role order [st1, st2, sw2, sw1]; q's swing joints are θsw2 = q[5], θsw1 = q[6].
        let hip = b.ctrl.tau_raw[2] - a.ctrl.tau_raw[2];
        let knee = b.ctrl.tau_raw[3] - a.ctrl.tau_raw[3];
        assert!(g[5].abs() > 1.0 && g[6].abs() > 0.1, "{g:?}");
        assert!(
            (hip - g[5]).abs() < 1e-9 * g[5].abs(),
            "{name}: hip {hip} vs {}",
            g[5]
        );
        assert!(
            (knee - g[6]).abs() < 1e-9 * g[6].abs(),
            "{name}: knee {knee} vs {}",
            g[6]
        );
        // The support leg's torques are not touched.
        assert_eq!(a.ctrl.tau_raw[..2], b.ctrl.tau_raw[..2]);
    }
}

/// `first`: the first step from Table 2 starts at the MSM at rest. `eq4` reads eq. (4) with the
/// hip speed then (0), so α is clipped to α_min = atan(0.5 X_n / y_des) by eq. (6); `nominal`
/// plans α_n = atan(X_n / y_des) of eq. (5); X_n = 0.5 μ y_des (eq. 4). The step then lands
/// with that angle, the nominal one farther ahead.
#[test]
fn the_first_steps_landing_angle_is_eq4s_clip_or_the_nominal_angle() {
    let p = preset("paper", &["first=eq4"]);
    let (mu, y) = (p.contact.mu, p.control.y_des);
    let x_n = 0.5 * mu * y;
    let cases = [
        ("eq4", (0.5 * x_n / y).atan(), true),
        ("nominal", (x_n / y).atan(), false),
    ];
    let mut lengths = Vec::new();
    for (first, alpha, saturated) in cases {
        let p = preset("paper", &[&format!("first={first}")]);
        let (s, w) = walk(&p, 1.5);
        let c = &s[0].ctrl;
        assert!((c.x_n - x_n).abs() < 1e-12, "{first}: X_n {}", c.x_n);
        assert!(
            (c.alpha - alpha).abs() < 1e-12,
            "{first}: α {} vs {alpha}",
            c.alpha
        );
        assert_eq!(c.alpha_saturated, saturated, "{first}");
        assert!(
            (c.x_c - y * alpha.tan()).abs() < 1e-12,
            "{first}: X_c {}",
            c.x_c
        );
        // The first step lands with it.
        let step = &w.metrics.steps[0];
        assert!(
            w.metrics.touchdowns >= 1 && step.length.is_finite(),
            "{first}"
        );
        assert_eq!(step.alpha, c.alpha, "{first}");
        lengths.push(step.length);
    }
    assert!(
        lengths[1] > lengths[0] + 0.02,
        "first step lengths {lengths:?}"
    );
}

/// `pff` (position ablation, `hctl=position`): with it the knee servo adds the static knee torque
/// that carries the whole weight on the support foot; without it (`pff=off`) the servo is a pure
/// PD, so it must sag to hold the weight: the hip walks lower.
#[test]
fn the_position_servos_feed_forward_carries_the_weight() {
    let on = preset("paper-position-control", &["pff=on"]);
    let off = preset("paper-position-control", &["pff=off"]);
    let (a, w) = first_sample(&on);
    let (b, _) = first_sample(&off);
    // The moment balance of the support shank about its knee, from the model's points: the
    // whole weight pushing up at the foot, the shank's own weight at its centre of mass (a
    // fraction com/length of the way from the foot), in the convention where extending the knee
    // is a negative torque.
    let body = &on.body;
    let pts = w.sim.model.points(&a.q);
    let lever = pts.knee_st[0] - pts.foot_st[0];
    let com_lever = lever * (1.0 - body.shank.com / body.shank.length);
    let g = body.gravity;
    let expected = -(body.total_mass() * g * lever - body.shank.mass * g * com_lever);
    let ff = a.ctrl.tau_raw[0] - b.ctrl.tau_raw[0];
    assert!(expected.abs() > 50.0, "{expected}");
    assert!(
        (ff - expected).abs() < 1e-9 * expected.abs(),
        "{ff} vs {expected}"
    );
    assert_eq!(a.ctrl.tau_raw[1..], b.ctrl.tau_raw[1..]);
    // Walking, the servo without it holds the hip lower.
    let mean_hip = |p: &Preset| {
        let (s, w) = walk(p, 20.0);
        assert!(!w.fallen(), "{:?}", w.status);
        s.iter().map(|s| s.ctrl.hip[1]).sum::<f64>() / s.len() as f64
    };
    let (y_on, y_off) = (mean_hip(&on), mean_hip(&off));
    assert!(
        y_on - y_off > 2e-3,
        "mean hip height {y_on} with, {y_off} without"
    );
}
