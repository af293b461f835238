//! Stepping a walk with outside torques (`Actuation`, the Gymnasium environment's core): a zero
//! residual is the paper's controller bit for bit, replaying the controller's own torques as
//! outside torques is too, and a residual changes what is applied by exactly itself.

use biped_core::preset::builtin;
use biped_core::run::Run;
use biped_core::walk::Actuation;

const SAMPLES: usize = 1500;

fn run(name: &str) -> Run {
    Run::new(&builtin(name).unwrap()).unwrap()
}

#[test]
fn a_zero_residual_is_the_controller_bit_for_bit() {
    for name in ["paper", "rough-steps"] {
        let mut a = run(name);
        let mut b = run(name);
        for _ in 0..SAMPLES {
            let sa = a.advance();
            let sb = b.advance_actuated(Actuation::Residual([0.0; 4]));
            // Debug text, since NaN (v_msm before the MSM) is not equal to itself.
            assert_eq!(format!("{sa:?}"), format!("{sb:?}"));
        }
        assert_eq!(a.walker().trace_hash(), b.walker().trace_hash(), "{name}");
        assert!(!a.walker().fallen());
    }
}

#[test]
fn the_controllers_torques_given_from_outside_reproduce_its_walk() {
    let mut a = run("paper");
    let mut taus = Vec::new();
    for _ in 0..SAMPLES {
        taus.push(a.advance().unwrap().ctrl.tau);
    }
    let mut b = run("paper");
    for t in &taus {
        b.advance_actuated(Actuation::Torques(*t)).unwrap();
    }
    assert_eq!(a.walker().trace_hash(), b.walker().trace_hash());
}

#[test]
fn a_residual_adds_to_the_controllers_torques_within_the_limit() {
    let mut a = run("paper");
    let mut b = run("paper");
    let r = [5.0, -3.0, 0.0, 1e6];
    let sa = a.advance().unwrap();
    let sb = b.advance_actuated(Actuation::Residual(r)).unwrap();
    let lim = builtin("paper").unwrap().sim.torque_limit;
    let applied = sb.torques.to_roles(sb.support);
    for i in 0..4 {
        let want = (sa.ctrl.tau[i] + r[i]).clamp(-lim, lim);
        assert_eq!(applied[i], want, "τ[{i}]");
    }
    // The controller's own record is unchanged; what was applied differs, and so does the hash.
    assert_eq!(format!("{:?}", sa.ctrl), format!("{:?}", sb.ctrl));
    assert_ne!(a.walker().trace_hash(), b.walker().trace_hash());
    // Outside torques that are not numbers apply nothing (never a NaN in the physics).
    let mut c = run("paper");
    let s = c
        .advance_actuated(Actuation::Torques([f64::NAN; 4]))
        .unwrap();
    assert_eq!(s.torques.to_roles(s.support), [0.0; 4]);
}
