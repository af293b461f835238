//! One control sample of a walk: the state at the sample time, what the controller computed and
//! the torques applied from then on. A row of `trace.csv` ([`crate::trace`]), the input of the
//! running metrics ([`crate::metrics`]) and of the app's plots.

use crate::control::ControlOutput;
use crate::dynamics::RoleTorques;
use crate::model::{Side, NQ};
use crate::sim::JointTorques;
use serde::Serialize;

/// One control sample of a walk (a row of `trace.csv`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Sample {
    /// Time, s.
    pub time: f64,
    /// Paper coordinates.
    pub q: [f64; NQ],
    /// Their rates.
    pub qd: [f64; NQ],
    /// Support leg.
    pub support: Side,
    /// Support-foot contact force (world), N.
    pub f_st: [f64; 2],
    /// Swing-foot contact force (world), N.
    pub f_sw: [f64; 2],
    /// Support foot in contact.
    pub contact_st: bool,
    /// Swing foot in contact.
    pub contact_sw: bool,
    /// Support foot slipping.
    pub slip_st: bool,
    /// What the controller computed (torques, desired values, x_hip …).
    pub ctrl: ControlOutput,
    /// Torques applied by the actuators, per physical joint.
    pub torques: JointTorques,
    /// Hip in the world, m.
    pub hip_world: [f64; 2],
    /// Hip velocity in the world, m/s.
    pub hip_vel: [f64; 2],
    /// Torso angle θtor, rad.
    pub torso: f64,
    /// Torso rate, rad/s.
    pub torso_rate: f64,
    /// Total mechanical energy, J.
    pub energy: f64,
    /// External force on the torso's centre of mass (world frame, N) applied from this sample
    /// on: pushes and the tuner's mouse; zero without them.
    pub f_ext: [f64; 2],
}

/// Mechanical power the actuators put in, W: Σ_j max(0, τ_j q̇_j) over the four joints, with
/// τ the torque applied (after the actuator limit) in role order `[τst1, τst2, τsw2, τsw1]` and
/// q̇_j the rate of the relative angle it acts on (`q[3..7]`: a torque on the joint between
/// links k and k+1 does the work τ (δφ_{k+1} − δφ_k), eq. 1's Bᵀτ). Only positive parts count:
/// the actuators are taken not to recover energy when they brake (the usual definition of the
/// mechanical cost of transport, e.g. Collins et al., Science 2005).
pub fn positive_actuator_power(tau: &RoleTorques, qd: &[f64; NQ]) -> f64 {
    let mut p = 0.0;
    for j in 0..4 {
        p += (tau[j] * qd[j + 3]).max(0.0);
    }
    p
}
