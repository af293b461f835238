//! What section 4 reports about a walk, measured on the true state: steps and their durations,
//! the hip speed at each middle support moment (MSM), torso excursions, contact-force peaks,
//! torques, landing rebounds and slips.
//!
//! Storage is bounded: per-step records stop after [`MAX_STEP_RECORDS`] (counters go on), and the
//! torso window of the last seconds is a fixed ring, so a walk may run for hours.

use crate::dynamics::RoleTorques;
use crate::model::NQ;
use crate::sample::Sample;
use crate::sim::Sim;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Per-step records kept (about 25 minutes of walking).
pub const MAX_STEP_RECORDS: usize = 4096;
/// MSMs of the first steps are left out of the settled-speed statistics.
pub const SETTLE_STEPS: usize = 5;
/// A landing foot that loses contact this soon after touchdown rebounded, s.
pub const REBOUND_WINDOW: f64 = 0.1;
/// The paper's bound on the measured vertical force, N (section 4: "less than 2000 N").
pub const FY_BOUND: f64 = 2000.0;
/// Length of the window over which the final torso oscillation is measured, s (section 4
/// reports the oscillation "in the end"; five seconds is a dozen steps).
pub const TORSO_WINDOW_S: f64 = 5.0;

/// One step: from a touchdown (or the start) to the next.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StepRecord {
    /// Touchdown that started this step (0 for the first), s.
    pub start: f64,
    /// Duration until the next touchdown (NaN while the step lasts), s.
    pub duration: f64,
    /// Time of this step's MSM (NaN if none), s.
    pub msm_time: f64,
    /// Hip horizontal speed at the MSM, m/s (NaN if none).
    pub msm_speed: f64,
    /// Distance from the previous support foot to the landing foot, m (NaN while the step lasts).
    pub length: f64,
    /// Touchdown angle the controller used, rad.
    pub alpha: f64,
    /// α was clipped by eq. (6).
    pub alpha_saturated: bool,
    /// Largest vertical force on either foot during the step, N.
    pub fy_peak: f64,
    /// Hip position relative to the old support foot when this step's foot landed, m.
    pub td_x_hip: f64,
    /// Velocity of the landing foot just before it landed (world), m/s.
    pub td_foot_vel: [f64; 2],
}

/// Running metrics of a walk.
#[derive(Clone, Debug)]
pub struct Metrics {
    /// Control samples taken.
    pub samples: u64,
    /// Touchdowns (role exchanges).
    pub touchdowns: u32,
    /// Per-step records (bounded).
    pub steps: Vec<StepRecord>,
    /// Largest vertical force on either foot over all physics steps, N.
    pub fy_max: f64,
    /// Largest vertical force on the support foot at the control samples (what a force sensor
    /// logged at the control rate would show), N.
    pub fy_max_sampled: f64,
    /// When it happened, s.
    pub fy_max_time: f64,
    /// Time spent with a vertical force above [`FY_BOUND`], s.
    pub fy_over_bound_time: f64,
    /// Largest applied torque magnitude, N·m.
    pub tau_max_abs: f64,
    /// Largest |θtor|, rad.
    pub torso_max_abs: f64,
    /// Index of the step with the largest |θtor|.
    pub torso_max_step: usize,
    /// Landing feet that lost contact within [`REBOUND_WINDOW`] of touchdown.
    pub rebounds: u32,
    /// Times the support foot lost contact.
    pub support_liftoffs: u32,
    /// Time the support foot spent slipping, s.
    pub slip_time: f64,
    /// Hip x at the start, m.
    pub hip_x_start: f64,
    /// Hip x now, m.
    pub hip_x: f64,
    /// The largest |θtor| of the last `torso_window` samples, as a monotone queue: (sample, value)
    /// with values decreasing from the front, so the front is the window's maximum. It holds
    /// only the values that can still become the maximum (a few hundred at most in a gait, where
    /// a ring of the whole window would hold 5000), which keeps a copy of the metrics small.
    torso_recent: VecDeque<(u64, f64)>,
    torso_window: u64,
    prev: Option<(f64, f64, f64, crate::model::Side)>,
    rebound_until: f64,
    rebound_counted: bool,
    support_in_contact: bool,
    last_foot_x: f64,
    last_touchdown: f64,
    dt: f64,
    /// Positive actuator work since the start, J ([`positive_actuator_power`] integrated).
    work_positive: f64,
    /// The work and support-foot x at the touchdown that ends the unsettled steps
    /// ([`SETTLE_STEPS`] touchdowns in), and at the latest touchdown after it.
    work_settled: Option<[f64; 2]>,
    work_last: Option<[f64; 2]>,
    /// Weight m g of the walker, N.
    weight: f64,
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

impl Metrics {
    /// Metrics for a walk starting from `sim`'s state, sampled every `control_dt`, with the torso
    /// window of [`TORSO_WINDOW_S`].
    pub fn new(sim: &Sim, control_dt: f64) -> Self {
        let hip = sim.data.pose.point(&sim.model.hip);
        let n = (TORSO_WINDOW_S / control_dt).round().max(1.0) as usize;
        let mut steps = Vec::with_capacity(MAX_STEP_RECORDS);
        steps.push(StepRecord {
            start: sim.state.time,
            duration: f64::NAN,
            msm_time: f64::NAN,
            msm_speed: f64::NAN,
            length: f64::NAN,
            ..StepRecord::default()
        });
        Self {
            samples: 0,
            touchdowns: 0,
            steps,
            fy_max: 0.0,
            fy_max_sampled: 0.0,
            fy_max_time: 0.0,
            fy_over_bound_time: 0.0,
            tau_max_abs: 0.0,
            torso_max_abs: 0.0,
            torso_max_step: 0,
            rebounds: 0,
            support_liftoffs: 0,
            slip_time: 0.0,
            hip_x_start: hip[0],
            hip_x: hip[0],
            torso_recent: VecDeque::new(),
            torso_window: n as u64,
            prev: None,
            rebound_until: f64::NEG_INFINITY,
            rebound_counted: true,
            support_in_contact: sim.data.contact_st.in_contact,
            last_foot_x: sim.state.q[0],
            last_touchdown: sim.state.time,
            dt: sim.params.dt,
            work_positive: 0.0,
            work_settled: None,
            work_last: None,
            weight: sim.model.m_total * sim.model.body.gravity,
        }
    }

    fn current(&mut self) -> Option<&mut StepRecord> {
        if self.touchdowns as usize + 1 == self.steps.len() {
            self.steps.last_mut()
        } else {
            None
        }
    }

    /// Called at every control sample.
    pub fn on_sample(&mut self, s: &Sample, sim: &Sim) {
        self.samples += 1;
        self.hip_x = s.hip_world[0];
        self.fy_max_sampled = self.fy_max_sampled.max(s.f_st[1]);
        let a = s.torso.abs();
        if a > self.torso_max_abs {
            self.torso_max_abs = a;
            self.torso_max_step = self.touchdowns as usize;
        }
        self.push_recent(a);
        for t in s.torques.hip.iter().chain(s.torques.knee.iter()) {
            self.tau_max_abs = self.tau_max_abs.max(t.abs());
        }
        // MSM on the true state: the hip passes over the support foot.
        let x_rel = s.hip_world[0] - sim.state.q[0];
        let hip_vx = s.hip_vel[0];
        if let Some((t0, x0, v0, side)) = self.prev {
            if side == s.support && x0 < 0.0 && x_rel >= 0.0 {
                let f = -x0 / (x_rel - x0);
                let (alpha, sat) = (s.ctrl.alpha, s.ctrl.alpha_saturated);
                if let Some(rec) = self.current() {
                    if rec.msm_time.is_nan() {
                        rec.msm_time = t0 + f * (s.time - t0);
                        rec.msm_speed = v0 + f * (hip_vx - v0);
                        rec.alpha = alpha;
                        rec.alpha_saturated = sat;
                    }
                }
            }
        }
        if let Some(rec) = self.current() {
            if rec.msm_time.is_nan() {
                rec.alpha = s.ctrl.alpha;
                rec.alpha_saturated = s.ctrl.alpha_saturated;
            }
        }
        self.prev = Some((s.time, x_rel, hip_vx, s.support));
    }

    /// Called after every physics step.
    pub fn on_physics_step(&mut self, sim: &Sim, touchdown: bool) {
        let d = &sim.data;
        let t = sim.state.time;
        let fy = d.contact_st.force[1].max(d.contact_sw.force[1]);
        if fy > self.fy_max {
            self.fy_max = fy;
            self.fy_max_time = t;
        }
        if fy > FY_BOUND {
            self.fy_over_bound_time += self.dt;
        }
        if let Some(rec) = self.current() {
            rec.fy_peak = rec.fy_peak.max(fy);
        }
        if d.contact_st.slipping {
            self.slip_time += self.dt;
        }
        // The torques were held over the step; the rates are the step's new ones (the ones
        // the positions advanced with).
        let tau = sim.torques().to_roles(sim.state.support);
        self.work_positive += positive_actuator_power(&tau, &sim.state.qd) * self.dt;
        if touchdown {
            let foot_x = sim.state.q[0];
            let last_foot_x = self.last_foot_x;
            if let Some(rec) = self.current() {
                rec.duration = t - rec.start;
                rec.length = foot_x - last_foot_x;
            }
            // After the exchange the landed foot is the base: its velocity is the landing
            // velocity, and the hip's offset from the old support foot is the touchdown point.
            let hip = sim.data.pose.point(&sim.model.hip);
            let td_x_hip = hip[0] - last_foot_x;
            let td_foot_vel = [sim.state.qd[0], sim.state.qd[1]];
            self.last_foot_x = foot_x;
            self.last_touchdown = t;
            self.touchdowns += 1;
            let mark = [self.work_positive, foot_x];
            if self.touchdowns as usize == SETTLE_STEPS {
                self.work_settled = Some(mark);
            } else if self.touchdowns as usize > SETTLE_STEPS {
                self.work_last = Some(mark);
            }
            if self.steps.len() < MAX_STEP_RECORDS {
                self.steps.push(StepRecord {
                    start: t,
                    duration: f64::NAN,
                    msm_time: f64::NAN,
                    msm_speed: f64::NAN,
                    length: f64::NAN,
                    td_x_hip,
                    td_foot_vel,
                    ..StepRecord::default()
                });
            }
            self.rebound_until = t + REBOUND_WINDOW;
            self.rebound_counted = false;
            self.support_in_contact = d.contact_st.in_contact;
            self.prev = None;
            return;
        }
        let in_contact = d.contact_st.in_contact;
        if self.support_in_contact && !in_contact {
            self.support_liftoffs += 1;
            if t <= self.rebound_until && !self.rebound_counted {
                self.rebounds += 1;
                self.rebound_counted = true;
            }
        }
        self.support_in_contact = in_contact;
    }

    /// Hip speed at the most recent MSM, m/s (None before the first).
    pub fn last_msm_speed(&self) -> Option<f64> {
        self.steps
            .iter()
            .rev()
            .find(|r| !r.msm_speed.is_nan())
            .map(|r| r.msm_speed)
    }

    /// Time of the last touchdown (the start time before the first), s.
    pub fn last_touchdown(&self) -> f64 {
        self.last_touchdown
    }

    /// Largest |θtor| over the last window (the whole walk if shorter), rad.
    pub fn torso_max_recent(&self) -> f64 {
        self.torso_recent.front().map_or(0.0, |&(_, v)| v)
    }

    /// Adds |θtor| of sample `self.samples` to the window of [`Metrics::torso_max_recent`].
    fn push_recent(&mut self, a: f64) {
        let i = self.samples;
        if !a.is_nan() {
            while self.torso_recent.back().is_some_and(|&(_, v)| v <= a) {
                self.torso_recent.pop_back();
            }
            self.torso_recent.push_back((i, a));
        }
        while self
            .torso_recent
            .front()
            .is_some_and(|&(j, _)| j + self.torso_window <= i)
        {
            self.torso_recent.pop_front();
        }
    }

    /// Bytes these metrics hold on the heap (the step log and the torso window).
    pub fn heap_bytes(&self) -> usize {
        self.steps.capacity() * std::mem::size_of::<StepRecord>()
            + self.torso_recent.capacity() * std::mem::size_of::<(u64, f64)>()
    }

    /// Mechanical cost of transport over the settled steps: the positive actuator work from
    /// the touchdown that ends step [`SETTLE_STEPS`] to the latest touchdown, over the weight
    /// m g times the distance between those two footholds (whole steps, so the hip's travel
    /// equals the feet's). Dimensionless; None before a settled step is complete, or without
    /// gravity or forward travel.
    pub fn cot_mech(&self) -> Option<f64> {
        let (a, b) = (self.work_settled?, self.work_last?);
        let d = b[1] - a[1];
        (d > 0.0 && self.weight > 0.0).then(|| (b[0] - a[0]) / (self.weight * d))
    }

    /// Positive actuator work since the start of the walk, J.
    pub fn work_positive(&self) -> f64 {
        self.work_positive
    }

    /// MSM speeds of the settled steps (from step [`SETTLE_STEPS`] on).
    pub fn settled_msm_speeds(&self) -> impl Iterator<Item = f64> + '_ {
        self.steps
            .iter()
            .filter(|r| !r.msm_speed.is_nan())
            .skip(SETTLE_STEPS)
            .map(|r| r.msm_speed)
    }
}

/// The summary `biped run` prints: section 4's numbers for one walk (read back by the sweeps'
/// merge and the browser's map from `results.jsonl`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Touchdowns (role exchanges) in the walk.
    pub steps: u32,
    /// Did it fall (or diverge)?
    pub fell: bool,
    /// Why, if it did.
    pub fall_reason: Option<String>,
    /// Simulated time reached, s.
    pub t_end_s: f64,
    /// Hip travel, m.
    pub distance_m: f64,
    /// Mean hip speed over the walk, m/s.
    pub mean_speed_mps: f64,
    /// Mean MSM hip speed from the sixth MSM on, m/s (None before there is one).
    pub msm_speed_mean_mps: Option<f64>,
    /// Smallest settled MSM speed, m/s.
    pub msm_speed_min_mps: Option<f64>,
    /// Largest settled MSM speed, m/s.
    pub msm_speed_max_mps: Option<f64>,
    /// MSMs in the settled statistics.
    pub msm_count: usize,
    /// Largest |θtor| over the walk, rad.
    pub torso_max_abs_rad: f64,
    /// The step in which it happened (0 = first).
    pub torso_max_step: usize,
    /// Largest |θtor| over the last `torso_window_s` of the walk, rad.
    pub torso_max_abs_recent_rad: f64,
    /// The window of `torso_max_abs_recent_rad` ([`TORSO_WINDOW_S`]), s.
    pub torso_window_s: f64,
    /// Largest vertical contact force on either foot, at the physics step's resolution, N.
    pub fy_max_n: f64,
    /// Largest support-foot vertical force at the control samples (1 kHz by default), N.
    pub fy_max_sampled_n: f64,
    /// When, s.
    pub fy_max_time_s: f64,
    /// Time with a vertical force above `fy_bound_n`, s.
    pub fy_over_bound_s: f64,
    /// The paper's bound on the vertical force ([`FY_BOUND`]), N.
    pub fy_bound_n: f64,
    /// Largest applied torque magnitude, N·m.
    pub tau_max_abs_nm: f64,
    /// Landing rebounds.
    pub rebounds: u32,
    /// Support-foot lift-offs.
    pub support_liftoffs: u32,
    /// Time slipping, s.
    pub slip_time_s: f64,
    /// Steps whose touchdown angle hit the clip of eq. (6).
    pub alpha_saturated_steps: usize,
    /// Mean step length, m (None before the first step ends).
    pub step_length_mean_m: Option<f64>,
    /// Coefficient of variation of the settled step lengths (std / mean): 0 for a regular gait,
    /// large for a limp (alternating long and short steps). None before there are settled steps.
    pub step_length_cv: Option<f64>,
    /// Mean step duration, s.
    pub step_duration_mean_s: Option<f64>,
    /// Hash of the whole trajectory (16 hex digits).
    pub trace_hash: String,
    /// Mechanical cost of transport over the settled steps (positive actuator work / (m g
    /// distance), [`Metrics::cot_mech`]); None before a settled step is complete.
    #[serde(default)]
    pub cot_mech: Option<f64>,
}

/// The mean, or None for no values.
fn mean(v: impl Iterator<Item = f64>) -> Option<f64> {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    (n > 0).then(|| s / n as f64)
}

/// Shortest walk the mean speed is taken over, s (a summary at t = 0 divides by this).
const MIN_SPAN: f64 = 1e-9;

impl Summary {
    /// Summarises metrics `m` of a walk that started at t = 0 and reached `t_end`.
    pub fn new(m: &Metrics, t_end: f64, fall_reason: Option<String>, hash: u64) -> Self {
        let settled: Vec<f64> = m.settled_msm_speeds().collect();
        let done = |r: &&StepRecord| !r.duration.is_nan();
        let dist = m.hip_x - m.hip_x_start;
        Summary {
            steps: m.touchdowns,
            fell: fall_reason.is_some(),
            fall_reason,
            t_end_s: t_end,
            distance_m: dist,
            mean_speed_mps: dist / t_end.max(MIN_SPAN),
            msm_speed_mean_mps: mean(settled.iter().copied()),
            msm_speed_min_mps: settled.iter().copied().reduce(f64::min),
            msm_speed_max_mps: settled.iter().copied().reduce(f64::max),
            msm_count: settled.len(),
            torso_max_abs_rad: m.torso_max_abs,
            torso_max_step: m.torso_max_step,
            torso_max_abs_recent_rad: m.torso_max_recent(),
            torso_window_s: TORSO_WINDOW_S,
            fy_max_n: m.fy_max,
            fy_max_sampled_n: m.fy_max_sampled,
            fy_max_time_s: m.fy_max_time,
            fy_over_bound_s: m.fy_over_bound_time,
            fy_bound_n: FY_BOUND,
            tau_max_abs_nm: m.tau_max_abs,
            rebounds: m.rebounds,
            support_liftoffs: m.support_liftoffs,
            slip_time_s: m.slip_time,
            alpha_saturated_steps: m
                .steps
                .iter()
                .filter(|r| !r.msm_speed.is_nan() && r.alpha_saturated)
                .count(),
            step_length_mean_m: mean(m.steps.iter().filter(done).map(|r| r.length)),
            step_length_cv: {
                let l: Vec<f64> = m
                    .steps
                    .iter()
                    .filter(done)
                    .skip(SETTLE_STEPS)
                    .map(|r| r.length)
                    .collect();
                mean(l.iter().copied()).and_then(|mu| {
                    let var = mean(l.iter().map(|x| (x - mu) * (x - mu)))?;
                    Some(var.sqrt() / mu.abs().max(MIN_SPAN))
                })
            },
            step_duration_mean_s: mean(m.steps.iter().filter(done).map(|r| r.duration)),
            trace_hash: format!("{hash:016x}"),
            cot_mech: m.cot_mech(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::ContactParams;
    use crate::model::{Model, Side, NQ, TABLE2_Q};
    use crate::sim::{SimParams, State};
    use crate::terrain::Terrain;

    #[test]
    fn cot_mech_is_the_positive_work_over_weight_and_distance_of_the_settled_steps() {
        use crate::sim::JointTorques;
        let mut sim = Sim::new(
            Model::table1(),
            Terrain::Flat,
            ContactParams::default(),
            SimParams::default(),
            State::at_rest(TABLE2_Q, Side::Right),
        )
        .unwrap();
        let tau = [10.0, -20.0, 5.0, 3.0];
        sim.set_torques(JointTorques::from_roles(&tau, sim.state.support));
        let mut qd = [0.0; NQ];
        qd[3] = 2.0; // +20 W
        qd[4] = 1.0; // −20 W: braking, not counted
        qd[5] = -1.0; // −5 W: braking
        qd[6] = 0.5; // +1.5 W
        sim.state.qd = qd;
        assert_eq!(positive_actuator_power(&tau, &qd), 21.5);
        let dt = sim.params.dt;
        let mut m = Metrics::new(&sim, 1e-3);
        let (per_step, length) = (400, 0.3);
        for step in 0..12 {
            for i in 0..per_step {
                let touchdown = i == per_step - 1;
                if touchdown {
                    sim.state.q[0] += length;
                }
                m.on_physics_step(&sim, touchdown);
            }
            // Not before a whole settled step.
            assert_eq!(m.cot_mech().is_some(), step >= SETTLE_STEPS, "step {step}");
        }
        let weight = sim.model.m_total * sim.model.body.gravity;
        let want = 21.5 * per_step as f64 * dt / (weight * length);
        let got = m.cot_mech().unwrap();
        assert!((got - want).abs() <= 1e-9 * want, "{got} vs {want}");
        assert!((m.work_positive() - 21.5 * 12.0 * per_step as f64 * dt).abs() < 1e-9);
    }

    #[test]
    fn the_recent_torso_maximum_is_the_maximum_of_the_last_window() {
        let sim = Sim::new(
            Model::table1(),
            Terrain::Flat,
            ContactParams::default(),
            SimParams::default(),
            State::at_rest(TABLE2_Q, Side::Right),
        )
        .unwrap();
        // A window of 50 samples, fed a decaying oscillation with plateaus and repeats.
        let mut m = Metrics::new(&sim, TORSO_WINDOW_S / 50.0);
        let mut all = Vec::new();
        let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
        for i in 0..3000u64 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let noise = (s >> 40) as f64 / (1u64 << 24) as f64;
            let v = if i % 97 < 5 {
                0.25
            } else {
                (0.3 * (-(i as f64) / 900.0).exp() * ((i as f64) * 0.07).sin() + 0.01 * noise).abs()
            };
            m.samples += 1;
            m.push_recent(v);
            all.push(v);
            let lo = all.len().saturating_sub(50);
            let want = all[lo..].iter().fold(0.0, |a: f64, b| a.max(*b));
            assert_eq!(m.torso_max_recent().to_bits(), want.to_bits(), "sample {i}");
            assert!(m.torso_recent.len() <= 50);
        }
    }
}
