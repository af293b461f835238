//! A controlled walk: the simulation, the controller at its fixed rate with zero-order hold, the
//! metrics of section 4, fall detection and the trace hash, advanced one control sample at a time.
//!
//! Within one control period: read the sensors at `t_k`, compute the torques, hold them over
//! `control_dt / dt` physics steps, then check for a fall. The sample recorded for `t_k` holds the
//! state at `t_k` and the torques applied from `t_k` on.

use crate::contact::ContactParams;
use crate::control::{Controller, ControllerParams, Plant, Sensors};
use crate::dynamics::RoleTorques;
use crate::error::Error;
use crate::metrics::{Metrics, Summary};
use crate::model::{BodyParams, Model, Side, NL, NQ, TABLE2_ANGLES};
use crate::sample::Sample;
use crate::sim::{actuator_torque, Divergence, JointTorques, Sim, SimParams, State, StepEvent};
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
        /// Why (serialised as its message, as when it was text).
        reason: FallReason,
    },
}

/// A point of the body that must stay above the ground (the fall criteria's last test).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyPoint {
    /// The support leg's knee.
    SupportKnee,
    /// The swing leg's knee.
    SwingKnee,
    /// The top of the torso.
    Torso,
}

impl BodyPoint {
    /// The point as the fall message names it.
    pub fn name(self) -> &'static str {
        match self {
            BodyPoint::SupportKnee => "support knee",
            BodyPoint::SwingKnee => "swing knee",
            BodyPoint::Torso => "torso",
        }
    }
}

/// Why a walk ended: one of [`Walker`]'s fall criteria (on the true state), or a numerical
/// divergence of the physics. `Display` gives the message users read (and the summaries'
/// `fall_reason`); [`FallReason::kind`] the class `cells.csv` counts, so rewording a message
/// cannot move a fall to another column.
#[derive(Clone, Debug, PartialEq)]
pub enum FallReason {
    /// The hip came closer to the terrain under it than [`FallParams::min_hip_height`].
    HipLow {
        /// Hip height above the terrain, m.
        clearance_m: f64,
        /// The limit, m.
        limit_m: f64,
    },
    /// The torso leaned beyond [`FallParams::max_torso`].
    Torso {
        /// The torso angle from the vertical, rad.
        angle_rad: f64,
        /// The limit, rad.
        limit_rad: f64,
    },
    /// No touchdown for longer than [`FallParams::max_step_time`].
    Stopped {
        /// Time since the last touchdown, s.
        since_s: f64,
        /// The limit, s.
        limit_s: f64,
    },
    /// A knee or the torso's top went below the ground.
    GroundContact {
        /// Which point.
        point: BodyPoint,
        /// Where, m.
        x_m: f64,
    },
    /// The physics step refused a non-finite or runaway state.
    Diverged {
        /// What the step found (the quantity and its value).
        what: String,
    },
}

/// The classes of [`FallReason`] that `cells.csv` counts, in its column order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FallKind {
    /// [`FallReason::HipLow`].
    HipLow,
    /// [`FallReason::Torso`].
    Torso,
    /// [`FallReason::Stopped`].
    Stopped,
    /// [`FallReason::GroundContact`].
    GroundContact,
    /// [`FallReason::Diverged`].
    Diverged,
    /// No reason of this version: kept so that `cells.csv` keeps its `falls_other` column (it
    /// counted reasons whose text matched no class, which typed reasons rule out).
    Other,
}

impl FallKind {
    /// Every kind, in `cells.csv`'s column order.
    pub const ALL: [FallKind; 6] = [
        FallKind::HipLow,
        FallKind::Torso,
        FallKind::Stopped,
        FallKind::GroundContact,
        FallKind::Diverged,
        FallKind::Other,
    ];

    /// The name rows (`fall_kind`) and `cells.csv` (`falls_NAME`) write.
    pub const fn name(self) -> &'static str {
        match self {
            FallKind::HipLow => "hip_low",
            FallKind::Torso => "torso",
            FallKind::Stopped => "stopped",
            FallKind::GroundContact => "ground_contact",
            FallKind::Diverged => "diverged",
            FallKind::Other => "other",
        }
    }

    /// Position in [`FallKind::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

impl FallReason {
    /// The class of this fall.
    pub fn kind(&self) -> FallKind {
        match self {
            FallReason::HipLow { .. } => FallKind::HipLow,
            FallReason::Torso { .. } => FallKind::Torso,
            FallReason::Stopped { .. } => FallKind::Stopped,
            FallReason::GroundContact { .. } => FallKind::GroundContact,
            FallReason::Diverged { .. } => FallKind::Diverged,
        }
    }
}

impl std::fmt::Display for FallReason {
    // The texts are those of the string reasons before the enum: summaries and trace hashes
    // of every preset stay the same.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FallReason::HipLow {
                clearance_m,
                limit_m,
            } => write!(
                f,
                "hip too low: {clearance_m:.3} m above the ground (limit {limit_m} m)"
            ),
            FallReason::Torso {
                angle_rad,
                limit_rad,
            } => write!(
                f,
                "torso beyond its bound: {angle_rad:.3} rad (limit ±{limit_rad} rad)"
            ),
            FallReason::Stopped { since_s, limit_s } => write!(
                f,
                "stopped walking: no step for {since_s:.1} s (limit {limit_s} s)"
            ),
            FallReason::GroundContact { point, x_m } => {
                write!(f, "{} touched the ground at x = {x_m:.3} m", point.name())
            }
            FallReason::Diverged { what } => write!(f, "numerical divergence: {what}"),
        }
    }
}

impl Serialize for FallReason {
    /// As its message: what `Status` serialised when the reason was text.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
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
        Summary::new(
            &self.metrics,
            self.time(),
            self.fall_reason().map(|r| r.to_string()),
            self.trace_hash(),
        )
    }

    /// Why the walk ended, if it has.
    pub fn fall_reason(&self) -> Option<&FallReason> {
        match &self.status {
            Status::Fallen { reason, .. } => Some(reason),
            Status::Walking => None,
        }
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
    pub fn advance_observed(&mut self, on_step: impl FnMut(&Sim, StepEvent)) -> Option<Sample> {
        self.period(Actuation::Controller, on_step)
    }

    /// One control period with the torques set by `act` instead of (or on top of) the
    /// controller's: the step/reset API of reinforcement-learning environments. With
    /// [`Actuation::Controller`], or a residual of exact zeros, this is bit for bit
    /// [`Walker::advance`]. Returns the sample of its start, or `None` once fallen.
    pub fn advance_actuated(&mut self, act: Actuation) -> Option<Sample> {
        self.period(act, |_, _| {})
    }

    /// One control period in its three parts (the batch calls them per walker around its
    /// lanes' physics steps).
    fn period(
        &mut self,
        act: Actuation,
        mut on_step: impl FnMut(&Sim, StepEvent),
    ) -> Option<Sample> {
        let sample = self.begin_period(act)?;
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

    /// The start of a control period (the part before its physics steps): the torques of `act`
    /// from the sensors, the sample with its hash and metrics. `None` once fallen.
    pub(crate) fn begin_period(&mut self, act: Actuation) -> Option<Sample> {
        let sample = self.begin_period_unhashed(act)?;
        self.hash.add_sample(&sample, &self.sim.state);
        Some(sample)
    }

    /// [`Walker::begin_period`] but for the trace hash, which the caller adds (a batch hashes
    /// its walkers' samples together: [`TraceHash::add_samples`]).
    pub(crate) fn begin_period_unhashed(&mut self, act: Actuation) -> Option<Sample> {
        if self.fallen() {
            return None;
        }
        let sensors = self.sensors();
        let plant = Plant {
            model: &self.sim.model,
            mu: self.sim.contact.mu,
            torque_limit: self.sim.params.torque_limit,
        };
        let tau = act.torques(self.ctrl.update(&sensors, &plant), plant.torque_limit);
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
                    reason: FallReason::Diverged { what: div.reason },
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
    fn fall_check(&mut self) -> Option<FallReason> {
        let pose = &self.sim.data.pose;
        let m = &self.sim.model;
        let t = &self.sim.terrain;
        let heights = &mut self.sim.heights;
        let hip = pose.point(&m.hip);
        let clearance = hip[1] - t.height_cached(hip[0], heights);
        if clearance < self.setup.fall.min_hip_height {
            return Some(FallReason::HipLow {
                clearance_m: clearance,
                limit_m: self.setup.fall.min_hip_height,
            });
        }
        let torso = pose.phi[2];
        if torso.abs() > self.setup.fall.max_torso {
            return Some(FallReason::Torso {
                angle_rad: torso,
                limit_rad: self.setup.fall.max_torso,
            });
        }
        let since = self.sim.state.time - self.metrics.last_touchdown();
        if since > self.setup.fall.max_step_time {
            return Some(FallReason::Stopped {
                since_s: since,
                limit_s: self.setup.fall.max_step_time,
            });
        }
        for (point, c) in [
            (BodyPoint::SupportKnee, &m.knee_st),
            (BodyPoint::SwingKnee, &m.knee_sw),
            (BodyPoint::Torso, &m.torso_top),
        ] {
            let p = pose.point(c);
            if p[1] < t.height_cached(p[0], heights) {
                return Some(FallReason::GroundContact { point, x_m: p[0] });
            }
        }
        None
    }
}

/// Who sets the joint torques of one control period ([`Walker::advance_actuated`]). The
/// controller runs in every case, so its state and the trace's controller columns (x_hip, α,
/// F_des, the commanded τ …) are what the paper's controller computed; the trace's applied
/// torques and the trace hash are of what was applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Actuation {
    /// The paper's controller alone.
    Controller,
    /// The controller's torques plus these, role order `[τst1, τst2, τsw2, τsw1]`, N·m; each sum
    /// is limited to ±τ_max. A component that is exactly zero leaves the controller's torque
    /// untouched (not even `−0 + 0`), so a zero residual is the controller bit for bit.
    Residual(RoleTorques),
    /// These torques instead of the controller's, role order, N·m, limited to ±τ_max.
    Torques(RoleTorques),
}

impl Actuation {
    /// The role-order torques applied, from the controller's `tau` (already limited).
    fn torques(self, tau: RoleTorques, limit: f64) -> RoleTorques {
        match self {
            Actuation::Controller => tau,
            Actuation::Residual(r) => std::array::from_fn(|i| {
                if r[i] == 0.0 {
                    tau[i]
                } else {
                    actuator_torque(tau[i] + r[i], limit)
                }
            }),
            Actuation::Torques(t) => t.map(|v| actuator_torque(v, limit)),
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fall_messages_read_as_before_and_name_their_kind() {
        let cases = [
            (
                FallReason::HipLow {
                    clearance_m: 0.4,
                    limit_m: 0.5,
                },
                "hip too low: 0.400 m above the ground (limit 0.5 m)",
                "hip_low",
            ),
            (
                FallReason::Torso {
                    angle_rad: -0.7,
                    limit_rad: 0.6,
                },
                "torso beyond its bound: -0.700 rad (limit ±0.6 rad)",
                "torso",
            ),
            (
                FallReason::Stopped {
                    since_s: 3.12,
                    limit_s: 3.0,
                },
                "stopped walking: no step for 3.1 s (limit 3 s)",
                "stopped",
            ),
            (
                FallReason::GroundContact {
                    point: BodyPoint::SwingKnee,
                    x_m: 1.0,
                },
                "swing knee touched the ground at x = 1.000 m",
                "ground_contact",
            ),
            (
                FallReason::Diverged {
                    what: "x_c became NaN (numerical divergence)".into(),
                },
                "numerical divergence: x_c became NaN (numerical divergence)",
                "diverged",
            ),
        ];
        for (reason, text, kind) in cases {
            assert_eq!(reason.to_string(), text);
            assert_eq!(reason.kind().name(), kind);
            assert_eq!(FallKind::ALL[reason.kind().index()], reason.kind());
            // Serialised as its message, as the text reason was.
            let status = Status::Fallen { time: 1.5, reason };
            let json = serde_json::to_string(&status).unwrap();
            assert_eq!(
                json,
                format!("{{\"Fallen\":{{\"time\":1.5,\"reason\":\"{text}\"}}}}")
            );
        }
    }
}
