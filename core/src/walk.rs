//! A controlled walk: the simulation, the controller at its fixed rate with zero-order hold, the
//! metrics of section 4, fall detection and the trace hash, advanced one control sample at a time.
//!
//! Within one control period: read the sensors at `t_k`, compute the torques, hold them over
//! `control_dt / dt` physics steps, then check for a fall. The sample recorded for `t_k` holds the
//! state at `t_k` and the torques applied from `t_k` on.

use crate::contact::ContactParams;
use crate::control::{Controller, ControllerParams, Plant, Sensors};
use crate::error::Error;
use crate::metrics::{Metrics, Summary};
use crate::model::{BodyParams, Model, Side, NL, NQ, TABLE2_ANGLES};
use crate::sample::Sample;
use crate::sim::{Divergence, JointTorques, Sim, SimParams, State, StepEvent};
use crate::terrain::Terrain;
use crate::trace::TraceHash;
use serde::{Deserialize, Serialize};

/// When the walker counts as fallen (checked on the true state, not the robot's estimate).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FallParams {
    /// Hip height above the terrain under it below which the walker has collapsed, m.
    pub min_hip_height: f64,
    /// Torso inclination beyond which it has toppled, rad.
    pub max_torso: f64,
    /// A walker that takes no step for this long has stopped walking (standing still in double
    /// support is not walking), s.
    pub max_step_time: f64,
}

impl Default for FallParams {
    /// 0.5 m is 55 % of the leg length (0.91 m): no gait of this controller goes that low. 0.6 rad
    /// (34°) is far outside anything eq. (20) lets through while it still works. Steps last about
    /// 0.4 s; 3 s without one means the walker has come to a stop.
    fn default() -> Self {
        Self {
            min_hip_height: 0.5,
            max_torso: 0.6,
            max_step_time: 3.0,
        }
    }
}

/// The initial state: Table 2 by default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InitialState {
    /// `[θst0, θst1, θst2, θsw2, θsw1]`, rad.
    pub angles: [f64; NL],
    /// Their rates, rad/s.
    pub rates: [f64; NL],
    /// Support-foot x, m (its y is the terrain height there).
    pub x0: f64,
    /// Initial horizontal velocity of the whole body (added to the support-foot velocity), m/s.
    pub vx0: f64,
    /// The support leg (Table 2: the right leg).
    pub support: Side,
}

impl Default for InitialState {
    fn default() -> Self {
        Self {
            angles: TABLE2_ANGLES,
            rates: [0.0; NL],
            x0: 0.0,
            vx0: 0.0,
            support: Side::Right,
        }
    }
}

/// Everything that defines a walk.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WalkSetup {
    /// Body (Table 1).
    pub body: BodyParams,
    /// Ground profile.
    pub terrain: Terrain,
    /// Ground model.
    pub contact: ContactParams,
    /// Physics step.
    pub sim: SimParams,
    /// Controller.
    pub control: ControllerParams,
    /// Fall detection.
    pub fall: FallParams,
    /// Initial state.
    pub initial: InitialState,
}

impl WalkSetup {
    /// The paper's case: Table 1, Table 2, eq. (25), 0.7 m/s, with the defaults of every
    /// constant the paper leaves open. The `paper` preset is built from this (the one place it is
    /// written).
    pub fn paper() -> Self {
        Self {
            body: BodyParams::table1(),
            terrain: Terrain::paper(),
            contact: ContactParams::default(),
            sim: SimParams::default(),
            control: ControllerParams::default(),
            fall: FallParams::default(),
            initial: InitialState::default(),
        }
    }
}

/// Where the walk stands.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Status {
    /// Still walking.
    Walking,
    /// Fell (or the numerics gave up) at `time` for `reason`.
    Fallen {
        /// When, s.
        time: f64,
        /// Why.
        reason: String,
    },
}

/// A walk in progress.
#[derive(Clone, Debug)]
pub struct Walker {
    /// The physics.
    pub sim: Sim,
    /// The controller.
    pub ctrl: Controller,
    /// Running metrics.
    pub metrics: Metrics,
    /// What defined this walk.
    pub setup: WalkSetup,
    /// Walking or fallen.
    pub status: Status,
    /// The latest sample.
    pub last: Option<Sample>,
    hash: TraceHash,
    substeps: usize,
}

impl Walker {
    /// Builds a walk; the error names the first invalid setting.
    pub fn new(setup: &WalkSetup) -> Result<Self, Error> {
        let model = Model::new(setup.body)?;
        let c = &setup.control;
        let substeps = substeps(c.control_dt, setup.sim.dt)?;
        let init = &setup.initial;
        let mut q = [0.0; NQ];
        q[0] = init.x0;
        q[1] = setup.terrain.height(init.x0);
        q[2..].copy_from_slice(&init.angles);
        let mut state = State::at_rest(q, init.support);
        state.qd[0] = init.vx0;
        state.qd[2..].copy_from_slice(&init.rates);
        let sim = Sim::new(model, setup.terrain, setup.contact, setup.sim, state)?;
        let ctrl = Controller::new(*c);
        let metrics = Metrics::new(&sim, c.control_dt);
        Ok(Self {
            sim,
            ctrl,
            metrics,
            setup: *setup,
            status: Status::Walking,
            last: None,
            hash: TraceHash::new(),
            substeps,
        })
    }

    /// The summary of the walk so far: section 4's numbers.
    pub fn summary(&self) -> Summary {
        let reason = match &self.status {
            Status::Fallen { reason, .. } => Some(reason.clone()),
            Status::Walking => None,
        };
        Summary::new(&self.metrics, self.time(), reason, self.trace_hash())
    }

    /// Has the walker fallen?
    pub fn fallen(&self) -> bool {
        matches!(self.status, Status::Fallen { .. })
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.sim.state.time
    }

    /// FNV-1a hash of every sample so far (state, deformations, torques at full precision).
    pub fn trace_hash(&self) -> u64 {
        self.hash.value()
    }

    /// Control samples taken so far: the index of the next one.
    pub fn samples(&self) -> u64 {
        self.metrics.samples
    }

    /// Sets the external force on the torso's centre of mass from the next control sample on
    /// (world frame, N; `None` for none), held over the period like the torques.
    pub fn set_external_force(&mut self, f: Option<[f64; 2]>) {
        self.sim.set_external_force(f);
    }

    /// Adds an event applied at the next control sample to the trace hash (see
    /// [`TraceHash::add_event`]).
    pub fn hash_event(&mut self, label: &str, values: &[f64]) {
        let k = self.metrics.samples;
        self.hash.add_event(k, label, values);
    }

    /// What the robot's sensors read now.
    pub fn sensors(&self) -> Sensors {
        let s = &self.sim.state;
        let d = &self.sim.data;
        let torso = s.q[2] + s.q[3] + s.q[4];
        let torso_rate = s.qd[2] + s.qd[3] + s.qd[4];
        Sensors {
            time: s.time,
            support: s.support,
            joints: [s.q[3], s.q[4], s.q[5], s.q[6]],
            joint_rates: [s.qd[3], s.qd[4], s.qd[5], s.qd[6]],
            torso,
            torso_rate,
            f_st: d.contact_st.force,
            f_sw: d.contact_sw.force,
        }
    }

    /// One control period. Returns the sample of its start, or `None` once fallen.
    pub fn advance(&mut self) -> Option<Sample> {
        self.advance_observed(|_, _| {})
    }

    /// [`Walker::advance`], calling `on_step` after every physics step of the period (for
    /// studies at the physics step's resolution: impacts, impulses).
    pub fn advance_observed(&mut self, mut on_step: impl FnMut(&Sim, StepEvent)) -> Option<Sample> {
        let sample = self.begin_period()?;
        for _ in 0..self.substeps {
            let step = self.sim.step();
            match self.after_step(step) {
                Some(ev) => on_step(&self.sim, ev),
                None => break,
            }
        }
        self.end_period(sample);
        Some(sample)
    }

    /// Physics steps per control period.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// The start of a control period (the part before its physics steps): the controller's
    /// torques from the sensors, the sample with its hash and metrics. `None` once fallen.
    pub(crate) fn begin_period(&mut self) -> Option<Sample> {
        let sample = self.begin_period_unhashed()?;
        self.hash.add_sample(&sample, &self.sim.state);
        Some(sample)
    }

    /// [`Walker::begin_period`] but for the trace hash, which the caller adds (a batch hashes
    /// its walkers' samples together: [`TraceHash::add_samples`]).
    pub(crate) fn begin_period_unhashed(&mut self) -> Option<Sample> {
        if self.fallen() {
            return None;
        }
        let sensors = self.sensors();
        let plant = Plant {
            model: &self.sim.model,
            mu: self.sim.contact.mu,
            torque_limit: self.sim.params.torque_limit,
        };
        let tau = self.ctrl.update(&sensors, &plant);
        let support = self.sim.state.support;
        self.sim
            .set_torques(JointTorques::from_roles(&tau, support));
        let sample = self.sample(&sensors);
        self.metrics.on_sample(&sample, &self.sim);
        Some(sample)
    }

    /// The trace hash with the state it hashes (for the batch's [`TraceHash::add_samples`]).
    pub(crate) fn hash_parts(&mut self) -> (&mut TraceHash, &State) {
        (&mut self.hash, &self.sim.state)
    }

    /// One physics step of the period taken: its metrics, and the event for an observer; a
    /// refused step is a fall (`None`: the period's remaining steps are not taken).
    pub(crate) fn after_step(&mut self, step: Result<StepEvent, Divergence>) -> Option<StepEvent> {
        match step {
            Ok(ev) => {
                self.metrics
                    .on_physics_step(&self.sim, ev == StepEvent::Touchdown);
                Some(ev)
            }
            Err(div) => {
                self.status = Status::Fallen {
                    time: div.time,
                    reason: format!("numerical divergence: {}", div.reason),
                };
                None
            }
        }
    }

    /// The end of a control period: the fall criteria on the state reached.
    pub(crate) fn end_period(&mut self, sample: Sample) {
        if !self.fallen() {
            if let Some(reason) = self.fall_check() {
                self.status = Status::Fallen {
                    time: self.sim.state.time,
                    reason,
                };
            }
        }
        self.last = Some(sample);
    }

    /// Runs until `t_end` or a fall, handing each sample to `sink`.
    pub fn run_until(&mut self, t_end: f64, mut sink: impl FnMut(&Sample)) {
        // Compare sample counts, not accumulated times, so the end is exact.
        let n_end = libm::round(t_end / self.setup.control.control_dt) as u64;
        while self.metrics.samples < n_end {
            match self.advance() {
                Some(s) => sink(&s),
                None => break,
            }
        }
    }

    fn sample(&self, sensors: &Sensors) -> Sample {
        let s = &self.sim.state;
        let d = &self.sim.data;
        let hip = d.pose.point(&self.sim.model.hip);
        let phid = crate::model::absolute_rates(&s.qd);
        let hip_vel = d
            .pose
            .point_velocity(&self.sim.model.hip, [s.qd[0], s.qd[1]], &phid);
        Sample {
            time: s.time,
            q: s.q,
            qd: s.qd,
            support: s.support,
            f_st: d.contact_st.force,
            f_sw: d.contact_sw.force,
            contact_st: d.contact_st.in_contact,
            contact_sw: d.contact_sw.in_contact,
            slip_st: d.contact_st.slipping,
            ctrl: self.ctrl.out,
            torques: self.sim.torques(),
            hip_world: hip,
            hip_vel,
            torso: sensors.torso,
            torso_rate: sensors.torso_rate,
            // The cached pose is the state's (every step re-derives it).
            energy: self.sim.model.energy_at(&d.pose, &s.qd).total,
            f_ext: self.sim.external_force(),
        }
    }

    /// The fall criteria, on the true state.
    fn fall_check(&mut self) -> Option<String> {
        let pose = &self.sim.data.pose;
        let m = &self.sim.model;
        let t = &self.sim.terrain;
        let heights = &mut self.sim.heights;
        let hip = pose.point(&m.hip);
        let clearance = hip[1] - t.height_cached(hip[0], heights);
        if clearance < self.setup.fall.min_hip_height {
            return Some(format!(
                "hip too low: {clearance:.3} m above the ground (limit {} m)",
                self.setup.fall.min_hip_height
            ));
        }
        let torso = pose.phi[2];
        if torso.abs() > self.setup.fall.max_torso {
            return Some(format!(
                "torso beyond its bound: {torso:.3} rad (limit ±{} rad)",
                self.setup.fall.max_torso
            ));
        }
        let since = self.sim.state.time - self.metrics.last_touchdown();
        if since > self.setup.fall.max_step_time {
            return Some(format!(
                "stopped walking: no step for {since:.1} s (limit {} s)",
                self.setup.fall.max_step_time
            ));
        }
        for (name, c) in [
            ("support knee", &m.knee_st),
            ("swing knee", &m.knee_sw),
            ("torso", &m.torso_top),
        ] {
            let p = pose.point(c);
            if p[1] < t.height_cached(p[0], heights) {
                return Some(format!("{name} touched the ground at x = {:.3} m", p[0]));
            }
        }
        None
    }
}

/// Physics steps per control period: the period must be a whole multiple of the step (to within
/// rounding of the decimal values people type).
pub fn substeps(control_dt: f64, dt: f64) -> Result<usize, Error> {
    let conflict = |message| Error::Conflict {
        first: "cdt",
        second: "dt",
        message,
    };
    if !control_dt.is_finite() || control_dt <= 0.0 || !dt.is_finite() || dt <= 0.0 {
        return Err(conflict(format!(
            "control period {control_dt} s and physics step {dt} s must be positive"
        )));
    }
    let ratio = control_dt / dt;
    let n = libm::round(ratio);
    if n < 1.0 || (ratio - n).abs() > SUBSTEP_TOLERANCE * ratio {
        return Err(conflict(format!(
            "control period {control_dt} s must be a whole multiple of the physics step {dt} s"
        )));
    }
    Ok(n as usize)
}

/// Relative tolerance of "whole multiple" in [`substeps`] (1e-3 / 1e-4 is 9.999999999999998).
const SUBSTEP_TOLERANCE: f64 = 1e-6;
