//! The walker's Poincaré section at the middle support moment (MSM): the hip passing over the
//! support foot, `x_hip = 0`. The step-to-step map `P` takes a state on the section to the state
//! at the next MSM, one step (one touchdown) later.
//!
//! # Reduced coordinates
//! On the section the walker's state is `q, q̇` (seven each) and the ground's tangential
//! deformation under each foot. Of these, the support foot's `x_c` is a translation the map does
//! not depend on (flat ground, or along a slope) and `θst0` follows from the section's equation
//! `x_hip = −L_sh sin φ1 − L_th sin(φ1 + θst1) = 0`, i.e.
//! `φ1 = atan2(−L_th sin θst1, L_sh + L_th cos θst1)`. The swing foot's deformation has relaxed
//! to 10⁻⁴ of its lift-off value by the MSM (time constant D_t/K_t, a fifth of a step at the
//! defaults) and is set to zero. That leaves the [`DIM`] = 13 coordinates of [`COORDS`]:
//!
//! | # | name | meaning | scale |
//! |---|---|---|---|
//! | 0 | `y_c` | support-foot height above the terrain under it (negative: in the ground), m | 10⁻³ |
//! | 1–4 | `th_st1` … `th_sw1` | the relative joint angles θst1, θst2, θsw2, θsw1, rad | 0.1 |
//! | 5–6 | `xd_c`, `yd_c` | the support foot's velocity in the ground, m/s | 10⁻² |
//! | 7–11 | `thd_st0` … `thd_sw1` | the rates of θst0 … θsw1, rad/s | 1 |
//! | 12 | `u_st` | the ground's tangential deformation under the support foot, m | 10⁻⁴ |
//!
//! The scales ([`SCALES`]) are each coordinate's typical size in a step; finite-difference steps
//! and Newton residuals are measured in them.
//!
//! # Setting a state on the section consistently
//! [`Section::walker`] builds a walker at a section point `z`: the joint state above, the support
//! foot at `x_c` on the terrain (`y_c` above its height there) with the deformation `u_st` on the
//! face under it, the swing foot in the air; the simulation derives the pose and both contact
//! forces from that state, so the sensors read a consistent force. The controller carries one
//! step's memory ([`crate::control::Controller::resume_at_msm`]): the swing path and the landing
//! of eqs. (4)–(7), which are decided at the MSM from the MSM speed. It is set as the
//! controller's own MSM leaves it, from the speed it measures in `z`, with the landing branch
//! from the apex under the hip; its zero-order hold starts with the torques of `z`, at a control
//! sample. (In a continuous walk the MSM falls anywhere between two control samples; this map
//! starts every step on a sample. The difference is a few tenths of a millisecond of held
//! torque, and it is what limits how small a finite-difference step can be: see
//! [`super::stability`].)
//!
//! The next crossing is found at the physics step's resolution: after the step's touchdown, the
//! first physics step with `x_hip ≥ 0`, with the state interpolated linearly to `x_hip = 0`
//! between it and the step before.

use crate::batch;
use crate::contact::FootContact;
use crate::control::Controller;
use crate::control::Plant;
use crate::error::Error;
use crate::metrics::Metrics;
use crate::model::{absolute_rates, Model, Pose, Side, NQ};
use crate::sim::{Sim, State, StepEvent};
use crate::walk::{WalkSetup, Walker};
use serde::Serialize;

/// Dimension of the reduced state on the section.
pub const DIM: usize = 13;

/// Names of the reduced coordinates (`trace.csv`'s column names where there is one).
pub const COORDS: [&str; DIM] = [
    "y_c", "th_st1", "th_st2", "th_sw2", "th_sw1", "xd_c", "yd_c", "thd_st0", "thd_st1", "thd_st2",
    "thd_sw2", "thd_sw1", "u_st",
];

/// Typical size of each coordinate in a step (see the module docs).
pub const SCALES: [f64; DIM] = [
    1e-3, 0.1, 0.1, 0.1, 0.1, 1e-2, 1e-2, 1.0, 1.0, 1.0, 1.0, 1.0, 1e-4,
];

/// Gait indicators evaluated with each step of the map: the step time (MSM to MSM, s) and the
/// step length (the distance between the support feet of the two MSMs, m).
pub const INDICATORS: [&str; 2] = ["step_time_s", "step_length_m"];

/// Longest a step of the map may take, s (the walker's own "stopped walking" limit is 3 s).
pub const MAX_STEP_TIME: f64 = 3.0;

fn err(part: &str, message: impl Into<String>) -> Error {
    Error::Analysis {
        part: part.into(),
        message: message.into(),
    }
}

/// One crossing of the section by a walker.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Crossing {
    /// When, s (the walk's time).
    pub time: f64,
    /// The reduced state there.
    pub z: [f64; DIM],
    /// The support foot's x, m.
    pub x_c: f64,
    /// The hip's horizontal speed in the world: the MSM speed, m/s.
    pub msm_speed: f64,
    /// Time since the previous crossing (or the walk's start), s.
    pub step_time: f64,
    /// Distance from the previous crossing's support foot (or the start's) to this one, m.
    pub step_length: f64,
}

/// The section of one walk setup: where a state on it is built and how a step of the map runs.
#[derive(Clone, Debug)]
pub struct Section {
    setup: WalkSetup,
    model: Model,
    x_c: f64,
}

impl Section {
    /// The section of `setup` with the support foot at `x_c` (the terrain decides its height).
    pub fn new(setup: &WalkSetup, x_c: f64) -> Result<Self, Error> {
        Walker::new(setup)?;
        Ok(Self {
            setup: *setup,
            model: Model::new(setup.body)?,
            x_c,
        })
    }

    /// The walk setup.
    pub fn setup(&self) -> &WalkSetup {
        &self.setup
    }

    /// Where the support foot stands, m.
    pub fn x_c(&self) -> f64 {
        self.x_c
    }

    /// The same section with the support foot at `x_c` on `terrain` (the gait sensitivity
    /// norm's ledge).
    pub fn on(&self, terrain: crate::terrain::Terrain, x_c: f64) -> Result<Self, Error> {
        let mut setup = self.setup;
        setup.terrain = terrain;
        Self::new(&setup, x_c)
    }

    /// θst0 on the section for a given support knee angle (the section's equation, see the
    /// module docs).
    pub fn stance_angle(&self, th_st1: f64) -> f64 {
        let (l_sh, l_th) = (self.setup.body.shank.length, self.setup.body.thigh.length);
        let (s, c) = libm::sincos(th_st1);
        libm::atan2(-l_th * s, l_sh + l_th * c)
    }

    /// The simulation state at section point `z` (time 0, right leg supporting: both legs are
    /// alike, so the side is a label).
    pub fn state(&self, z: &[f64]) -> Result<State, Error> {
        if z.len() != DIM || z.iter().any(|v| !v.is_finite()) {
            return Err(err(
                "section",
                format!("a state needs {DIM} finite numbers"),
            ));
        }
        let t = &self.setup.terrain;
        let y_c = t.height(self.x_c) + z[0];
        let q = [
            self.x_c,
            y_c,
            self.stance_angle(z[1]),
            z[1],
            z[2],
            z[3],
            z[4],
        ];
        let mut qd = [0.0; NQ];
        qd.copy_from_slice(&z[5..12]);
        let face = t
            .surface([self.x_c, y_c], self.setup.contact.geometry)
            .map(|s| s.face);
        let mut s = State::at_rest(q, Side::Right);
        s.qd = qd;
        s.contact_st = FootContact { u: z[12], face };
        s.contact_sw = FootContact::default();
        s.swing_airborne = true;
        Ok(s)
    }

    /// A walker at section point `z`, its controller just past the MSM (see the module docs).
    pub fn walker(&self, z: &[f64]) -> Result<Walker, Error> {
        let mut w = Walker::new(&self.setup)?;
        let sim = Sim::new(
            w.sim.model.clone(),
            w.sim.terrain,
            w.sim.contact,
            w.sim.params,
            self.state(z)?,
        )?;
        w.sim = sim;
        w.metrics = Metrics::new(&w.sim, self.setup.control.control_dt);
        w.ctrl = Controller::new(self.setup.control);
        let sensors = w.sensors();
        let plant = Plant {
            model: &w.sim.model,
            mu: w.sim.contact.mu,
            torque_limit: w.sim.params.torque_limit,
        };
        w.ctrl.resume_at_msm(&sensors, &plant);
        Ok(w)
    }

    /// One step of the map from `z`: the next crossing, or why there is none (a fall, no step
    /// within [`MAX_STEP_TIME`]).
    pub fn step(&self, z: &[f64]) -> Result<Crossing, Error> {
        let mut w = self.walker(z)?;
        let (c, fall) = crossings(&mut w, 1, MAX_STEP_TIME);
        first_crossing(&c, fall)
    }

    /// The map's value as the machinery of [`super::maps`] takes it: the next state, then the
    /// gait indicators ([`INDICATORS`]).
    pub fn map(&self, z: &[f64]) -> Result<Vec<f64>, Error> {
        self.step(z).map(|c| value(&c))
    }

    /// [`Section::step`] at each of `zs`, in their order, the walks taken together in a batch
    /// ([`crate::batch`]): the same crossings, bit for bit.
    pub fn step_many(&self, zs: &[Vec<f64>]) -> Vec<Result<Crossing, Error>> {
        let jobs: Vec<_> = zs.iter().map(|z| (self, z.as_slice())).collect();
        step_many(&jobs)
    }

    /// [`Section::map`] at each of `zs`, as [`Section::step_many`] walks them.
    pub fn map_many(&self, zs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, Error>> {
        self.step_many(zs)
            .into_iter()
            .map(|c| c.map(|c| value(&c)))
            .collect()
    }

    /// The MSM speed of section point `z`: the hip's horizontal speed in the world, m/s.
    pub fn msm_speed(&self, z: &[f64]) -> Result<f64, Error> {
        let s = self.state(z)?;
        let pose = Pose::new(&s.q);
        let v = pose.point_velocity(&self.model.hip, [s.qd[0], s.qd[1]], &absolute_rates(&s.qd));
        Ok(v[0])
    }

    /// `z` with the hip and everything above it moving `dv` faster forward: the torso's and the
    /// swing leg's absolute rates are kept, the support leg's shank and thigh rotate so that the
    /// hip's velocity changes by `(dv, 0)` over the foot. This is the perturbation along the MSM
    /// speed of the basin.
    pub fn with_msm_speed(&self, z: &[f64], dv: f64) -> Result<[f64; DIM], Error> {
        let s = self.state(z)?;
        let pose = Pose::new(&s.q);
        let (l_sh, l_th) = (self.setup.body.shank.length, self.setup.body.thigh.length);
        // Hip velocity from (φ̇1, φ̇2): [−L_sh cos φ1, −L_th cos φ2; −L_sh sin φ1, −L_th sin φ2].
        let (c1, s1, c2, s2) = (pose.cos[0], pose.sin[0], pose.cos[1], pose.sin[1]);
        let det = l_sh * l_th * (c1 * s2 - c2 * s1);
        if det.abs() < 1e-9 {
            return Err(err(
                "section",
                "the support knee is straight: the hip speed cannot be changed at the joints",
            ));
        }
        // Solve [−L_sh c1, −L_th c2; −L_sh s1, −L_th s2] [a; b] = [dv; 0].
        let a = -l_th * s2 * dv / det;
        let b = l_sh * s1 * dv / det;
        let mut out = [0.0; DIM];
        out.copy_from_slice(z);
        out[7] += a; // θ̇st0 = φ̇1
        out[8] += b - a; // θ̇st1 = φ̇2 − φ̇1
        out[9] -= b; // θ̇st2 = φ̇3 − φ̇2 with φ̇3 kept
        Ok(out)
    }
}

/// The map's value of a crossing: its state, then the gait indicators.
pub fn value(c: &Crossing) -> Vec<f64> {
    let mut v = c.z.to_vec();
    v.push(c.step_time);
    v.push(c.step_length);
    v
}

/// A step of the map from its walk's crossings: the first, or why there is none.
fn first_crossing(c: &[Crossing], fall: Option<String>) -> Result<Crossing, Error> {
    match (c.first(), fall) {
        (Some(c), _) => Ok(*c),
        (None, Some(reason)) => Err(err("step", format!("the walker fell: {reason}"))),
        (None, None) => Err(err(
            "step",
            format!("no MSM within {MAX_STEP_TIME} s after the section"),
        )),
    }
}

/// [`Section::step`] of each `(section, z)`, in their order, the walks taken together in a
/// batch (the sections may differ: the gait sensitivity norm's ledges).
pub fn step_many(jobs: &[(&Section, &[f64])]) -> Vec<Result<Crossing, Error>> {
    let mut out: Vec<Option<Result<Crossing, Error>>> = (0..jobs.len()).map(|_| None).collect();
    let mut walkers = Vec::with_capacity(jobs.len());
    for (i, (sec, z)) in jobs.iter().enumerate() {
        match sec.walker(z) {
            Ok(w) => walkers.push((i, w)),
            Err(e) => out[i] = Some(Err(e)),
        }
    }
    let ids: Vec<usize> = walkers.iter().map(|w| w.0).collect();
    let found = crossings_many(walkers.into_iter().map(|w| w.1).collect(), 1, MAX_STEP_TIME);
    for (i, (c, fall)) in ids.into_iter().zip(found) {
        out[i] = Some(first_crossing(&c, fall));
    }
    out.into_iter()
        .map(|r| r.expect("every job has its result"))
        .collect()
}

/// The reduced state of simulation state `s` (support foot at `x_c = s.q[0]`).
pub fn reduce(s: &State, terrain: &crate::terrain::Terrain) -> [f64; DIM] {
    let mut z = [0.0; DIM];
    z[0] = s.q[1] - terrain.height(s.q[0]);
    z[1..5].copy_from_slice(&s.q[3..7]);
    z[5..12].copy_from_slice(&s.qd);
    z[12] = s.contact_st.u;
    z
}

/// Tracks a walk's crossings of the section at the physics step's resolution.
#[derive(Clone, Debug)]
struct Detector {
    prev: Option<(State, f64, f64)>,
    touched: bool,
    last_time: f64,
    last_x_c: f64,
}

impl Detector {
    fn new(sim: &Sim) -> Self {
        Self {
            prev: None,
            touched: false,
            last_time: sim.state.time,
            last_x_c: sim.state.q[0],
        }
    }

    fn on_step(&mut self, sim: &Sim, ev: StepEvent) -> Option<Crossing> {
        let s = sim.state;
        let pose = &sim.data.pose;
        let hip = pose.point(&sim.model.hip);
        let x_hip = hip[0] - s.q[0];
        let v = pose.point_velocity(&sim.model.hip, [s.qd[0], s.qd[1]], &absolute_rates(&s.qd))[0];
        if ev == StepEvent::Touchdown {
            // The base moved to the landed foot: x_hip jumped; start afresh.
            self.touched = true;
            self.prev = Some((s, x_hip, v));
            return None;
        }
        let mut out = None;
        if let Some((p, x0, v0)) = self.prev {
            if self.touched && x0 < 0.0 && x_hip >= 0.0 && p.support == s.support {
                let f = -x0 / (x_hip - x0);
                let mut m = p;
                let lerp = |a: f64, b: f64| a + f * (b - a);
                for i in 0..NQ {
                    m.q[i] = lerp(p.q[i], s.q[i]);
                    m.qd[i] = lerp(p.qd[i], s.qd[i]);
                }
                m.contact_st.u = lerp(p.contact_st.u, s.contact_st.u);
                m.time = lerp(p.time, s.time);
                let c = Crossing {
                    time: m.time,
                    z: reduce(&m, &sim.terrain),
                    x_c: m.q[0],
                    msm_speed: lerp(v0, v),
                    step_time: m.time - self.last_time,
                    step_length: m.q[0] - self.last_x_c,
                };
                self.last_time = c.time;
                self.last_x_c = c.x_c;
                self.touched = false;
                out = Some(c);
            }
        }
        self.prev = Some((s, x_hip, v));
        out
    }
}

/// Walks `w` until it has crossed the section `n` times (each after a touchdown), for at most
/// `max_time` seconds of walk, or until it falls. Returns the crossings and the reason of a
/// fall, if it fell.
pub fn crossings(w: &mut Walker, n: usize, max_time: f64) -> (Vec<Crossing>, Option<String>) {
    let mut det = Detector::new(&w.sim);
    let mut out = Vec::with_capacity(n.min(256));
    let t_end = w.time() + max_time;
    while out.len() < n && w.time() < t_end {
        if w.advance_observed(|sim, ev| {
            if let Some(c) = det.on_step(sim, ev) {
                out.push(c);
            }
        })
        .is_none()
        {
            break;
        }
        // A period holds at most one crossing: the next one is a step away.
    }
    (out, fall_reason(w))
}

/// [`crossings`] of each walker, in their order, the walks taken together in a batch
/// ([`crate::batch`]): the same crossings and falls, bit for bit.
pub fn crossings_many(
    walkers: Vec<Walker>,
    n: usize,
    max_time: f64,
) -> Vec<(Vec<Crossing>, Option<String>)> {
    struct Many {
        queue: std::iter::Enumerate<std::vec::IntoIter<Walker>>,
        n: usize,
        max_time: f64,
        watch: Vec<Option<(Detector, f64)>>,
        out: Vec<(Vec<Crossing>, Option<String>)>,
    }
    impl batch::Driver for Many {
        type Walk = Walker;
        fn next(&mut self) -> Option<(usize, Walker)> {
            let (i, w) = self.queue.next()?;
            self.watch[i] = Some((Detector::new(&w.sim), w.time() + self.max_time));
            Some((i, w))
        }
        fn proceed(&mut self, id: usize, w: &Walker) -> bool {
            let t_end = self.watch[id].as_ref().map_or(0.0, |d| d.1);
            self.out[id].0.len() < self.n && w.time() < t_end
        }
        fn on_step(&mut self, id: usize, sim: &Sim, ev: StepEvent) {
            if let Some((det, _)) = &mut self.watch[id] {
                if let Some(c) = det.on_step(sim, ev) {
                    self.out[id].0.push(c);
                }
            }
        }
        fn done(&mut self, id: usize, w: Walker) {
            self.out[id].1 = fall_reason(&w);
        }
    }
    let k = walkers.len();
    let mut d = Many {
        queue: walkers.into_iter().enumerate(),
        n,
        max_time,
        watch: (0..k).map(|_| None).collect(),
        out: (0..k)
            .map(|_| (Vec::with_capacity(n.min(256)), None))
            .collect(),
    };
    batch::drive::<_, { batch::LANES }>(&mut d);
    d.out
}

/// Why a walker fell, if it did.
fn fall_reason(w: &Walker) -> Option<String> {
    match &w.status {
        crate::walk::Status::Fallen { reason, .. } => Some(reason.to_string()),
        crate::walk::Status::Walking => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_built_on_the_section_is_on_it_and_reduces_back() {
        let setup = crate::walk::WalkSetup::paper();
        let flat = crate::walk::WalkSetup {
            terrain: crate::terrain::Terrain::Flat,
            ..setup
        };
        let sec = Section::new(&flat, 0.3).unwrap();
        let mut z = [0.0; DIM];
        z[0] = -1.2e-3;
        z[1..5].copy_from_slice(&[0.4, -0.35, 0.9, -0.8]);
        z[7] = -1.1;
        z[9] = 0.6;
        z[12] = 2e-5;
        let s = sec.state(&z).unwrap();
        let m = Model::table1();
        let hip = Pose::new(&s.q).point(&m.hip);
        assert!((hip[0] - 0.3).abs() < 1e-15, "x_hip {}", hip[0] - 0.3);
        assert_eq!(reduce(&s, &flat.terrain), z);
        // The walker's sim and controller agree with it.
        let w = sec.walker(&z).unwrap();
        assert_eq!(w.sim.state.q, s.q);
        assert!(w.sim.data.contact_st.in_contact);
        assert_eq!(w.sim.state.contact_st.u, 2e-5);
        // A speed perturbation changes the hip speed by exactly dv, nothing else of the hip.
        let v0 = sec.msm_speed(&z).unwrap();
        let zp = sec.with_msm_speed(&z, 0.05).unwrap();
        assert!((sec.msm_speed(&zp).unwrap() - v0 - 0.05).abs() < 1e-12);
        let rates = |z: &[f64]| {
            let s = sec.state(z).unwrap();
            let phid = absolute_rates(&s.qd);
            let pose = Pose::new(&s.q);
            (
                pose.point_velocity(&m.hip, [s.qd[0], s.qd[1]], &phid)[1],
                phid,
            )
        };
        let (vy0, p0) = rates(&z);
        let (vy1, p1) = rates(&zp);
        assert!((vy1 - vy0).abs() < 1e-12);
        assert!((p1[2] - p0[2]).abs() < 1e-12 && (p1[3] - p0[3]).abs() < 1e-12);
        assert!(sec.state(&z[..5]).is_err());
    }
}
