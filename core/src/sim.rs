//! The physics step: contact (eq. 2), forward dynamics (eq. 1), integration, and the events of
//! eq. (3) — role exchange on touchdown — in the order of a staged pipeline:
//!
//! 1. `derivatives`: pose → both contacts → forward dynamics, with the external force on the
//!    torso when one is set (the first stage reuses the contact evaluation cached at the end of
//!    the previous step);
//! 2. integrate one fixed step (semi-implicit Euler or RK4);
//! 3. `post_step`: re-evaluate pose and contacts at the new state, start a fresh tangential
//!    deformation on a new face, check for divergence, detect touchdown and exchange roles.
//!
//! A step that would produce a non-finite or absurd state is refused: the state stays at the last
//! good value and [`Sim::step`] returns the reason.

use crate::contact::{self, ContactEval, ContactParams, FootContact};
use crate::dynamics::{solve, ModelLanes, RoleTorques};
use crate::error::Error;
use crate::lanes::{Lanes, Real};
use crate::model::{absolute_rates, Model, Pose, Side, NQ};
use crate::terrain::{Heights, Terrain};
use serde::{Deserialize, Serialize};

/// Fixed-step integration scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Integrator {
    /// Semi-implicit (symplectic) Euler: velocities first, then positions with the new
    /// velocities. One force evaluation per step; bounded energy error on conservative motion.
    SemiImplicitEuler,
    /// Classical fourth-order Runge–Kutta on the whole state (q, q̇, deformations).
    Rk4,
}

impl Integrator {
    /// Name used in presets and traces.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::SemiImplicitEuler => "euler",
            Integrator::Rk4 => "rk4",
        }
    }
}

/// Settings of the physics step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimParams {
    /// Integration step, s. Default 1e-4 s: see the README's integrator table for the
    /// measurements behind it (energy drift, contact force error).
    pub dt: f64,
    /// Integration scheme.
    pub integrator: Integrator,
    /// Actuator limit on every joint, N·m (paper section 4: ±150).
    pub torque_limit: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            dt: 1e-4,
            integrator: Integrator::SemiImplicitEuler,
            torque_limit: 150.0,
        }
    }
}

impl SimParams {
    /// Checks the settings; the error names the offending one.
    pub fn validate(&self) -> Result<(), Error> {
        if !self.dt.is_finite() || !(1e-6..=2e-3).contains(&self.dt) {
            return Err(Error::Invalid {
                what: "dt",
                message: format!("must be in 1e-6..2e-3 s (got {})", self.dt),
            });
        }
        if !self.torque_limit.is_finite() || self.torque_limit <= 0.0 {
            return Err(Error::Invalid {
                what: "taumax",
                message: format!("must be positive (got {})", self.torque_limit),
            });
        }
        Ok(())
    }
}

/// What an actuator limited to ±`limit` applies for a commanded torque: the command clipped to
/// the limit, and nothing for a command that is not a number (a controller bug must not become a
/// NaN in the physics). The one place the actuator limit is applied; the controller reports its
/// torques through it too.
#[inline]
pub fn actuator_torque(command: f64, limit: f64) -> f64 {
    if command.is_finite() {
        command.clamp(-limit, limit)
    } else {
        0.0
    }
}

/// Joint torques per physical actuator, N·m, in one sign convention for both legs: the hip
/// torque acts on η = φ_torso − φ_thigh, the knee torque on κ = φ_thigh − φ_shank (for the support
/// leg these are θst2 and θst1). Index with [`Side::index`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct JointTorques {
    /// Hip torques `[right, left]`.
    pub hip: [f64; 2],
    /// Knee torques `[right, left]`.
    pub knee: [f64; 2],
}

impl JointTorques {
    /// Converts role-order torques `[τst1, τst2, τsw2, τsw1]` with `support` as the support leg.
    pub fn from_roles(tau: &RoleTorques, support: Side) -> Self {
        let (st, sw) = (support.index(), support.other().index());
        let mut t = Self::default();
        t.knee[st] = tau[0];
        t.hip[st] = tau[1];
        // θsw2 = φ4 − φ3 = −η_sw and θsw1 = φ5 − φ4 = −κ_sw.
        t.hip[sw] = -tau[2];
        t.knee[sw] = -tau[3];
        t
    }

    /// Role-order torques for the given support leg.
    pub fn to_roles(&self, support: Side) -> RoleTorques {
        let (st, sw) = (support.index(), support.other().index());
        [self.knee[st], self.hip[st], -self.hip[sw], -self.knee[sw]]
    }
}

/// The state that evolves (MuJoCo's mjData, the integrated part).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct State {
    /// Simulated time, s.
    pub time: f64,
    /// Paper coordinates `[x_c, y_c, θst0, θst1, θst2, θsw2, θsw1]`.
    pub q: [f64; NQ],
    /// Their rates.
    pub qd: [f64; NQ],
    /// Which leg is the support leg (whose foot is the base of `q`).
    pub support: Side,
    /// Contact state of the support foot.
    pub contact_st: FootContact,
    /// Contact state of the swing foot.
    pub contact_sw: FootContact,
    /// The swing foot has been out of contact since the last role exchange, so its next contact
    /// is a touchdown.
    pub swing_airborne: bool,
}

impl State {
    /// A state at rest in configuration `q` with the given support leg.
    pub fn at_rest(q: [f64; NQ], support: Side) -> Self {
        Self {
            time: 0.0,
            q,
            qd: [0.0; NQ],
            support,
            contact_st: FootContact::default(),
            contact_sw: FootContact::default(),
            swing_airborne: true,
        }
    }
}

/// Quantities derived from the state at the end of the last step (recomputed, never integrated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Data {
    /// Pose of the current configuration.
    pub pose: Pose,
    /// Contact of the support foot.
    pub contact_st: ContactEval,
    /// Contact of the swing foot.
    pub contact_sw: ContactEval,
    /// Swing foot position, m.
    pub foot_sw: [f64; 2],
    /// Swing foot velocity, m/s.
    pub foot_sw_vel: [f64; 2],
    /// Accelerations of the last step's first force evaluation.
    pub qdd: [f64; NQ],
}

/// What happened during one step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepEvent {
    /// Nothing discrete.
    None,
    /// The swing foot landed and the legs exchanged roles (eq. 3).
    Touchdown,
}

/// Why the simulation cannot continue.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// Time of the refused step, s.
    pub time: f64,
    /// What was wrong.
    pub reason: String,
}

/// What [`Sim::step`] found wrong with the state it reached (the text of [`Divergence::reason`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
enum Breakdown {
    /// A coordinate (or its rate) that is not finite or beyond [`MAX_POSITION`] ([`MAX_RATE`]).
    #[error("{}{coordinate} became {value} (numerical divergence)", if *rate { "rate of " } else { "" })]
    Diverged {
        /// Its name in `q`'s order.
        coordinate: &'static str,
        /// Whether it is the rate.
        rate: bool,
        /// What it became.
        value: f64,
    },
    /// A tangential ground deformation that is not finite.
    #[error("ground deformation became non-finite (numerical divergence)")]
    Deformation,
    /// A foot deeper in the ground than [`MAX_DEPTH`].
    #[error("{foot} foot {depth:.3} m inside the ground: the contact model no longer applies")]
    TooDeep {
        /// "support" or "swing".
        foot: &'static str,
        /// How deep, m.
        depth: f64,
    },
}

/// Speeds and positions beyond these are no longer a walker but a numerical blow-up.
const MAX_RATE: f64 = 1.0e3;
const MAX_POSITION: f64 = 1.0e6;
const MAX_DEPTH: f64 = 0.25;

/// One simulated walker: constant model and environment, evolving state, derived data.
#[derive(Clone, Debug)]
pub struct Sim {
    /// Body constants.
    pub model: Model,
    /// Ground profile.
    pub terrain: Terrain,
    /// Ground model constants.
    pub contact: ContactParams,
    /// Step settings.
    pub params: SimParams,
    /// Evolving state.
    pub state: State,
    /// Derived quantities at `state`.
    pub data: Data,
    torques: JointTorques,
    /// External force on the torso COM (world frame, N), held like the torques; None when
    /// nothing pushes, so the dynamics runs exactly the unpushed solver.
    external: Option<[f64; 2]>,
    /// The plateau heights the feet press on (a cache: the same numbers as the terrain's).
    pub(crate) heights: Heights,
}

struct Deriv {
    qdd: [f64; NQ],
    u_st: f64,
    u_sw: f64,
}

impl Sim {
    /// Builds a simulation; refuses invalid parameters or a non-finite initial state.
    pub fn new(
        model: Model,
        terrain: Terrain,
        contact: ContactParams,
        params: SimParams,
        state: State,
    ) -> Result<Self, Error> {
        terrain.validate()?;
        contact.validate()?;
        params.validate()?;
        if state
            .q
            .iter()
            .chain(state.qd.iter())
            .any(|v| !v.is_finite())
        {
            return Err(Error::Invalid {
                what: "initial state",
                message: "must be finite".into(),
            });
        }
        let data = Data {
            pose: Pose::new(&state.q),
            contact_st: ContactEval::default(),
            contact_sw: ContactEval::default(),
            foot_sw: [0.0; 2],
            foot_sw_vel: [0.0; 2],
            qdd: [0.0; NQ],
        };
        let mut sim = Self {
            model,
            terrain,
            contact,
            params,
            state,
            data,
            torques: JointTorques::default(),
            external: None,
            heights: Heights::default(),
        };
        sim.derive();
        sim.adopt_faces();
        Ok(sim)
    }

    /// Sets the actuator torques, held until the next call; each is clipped to ±torque_limit.
    pub fn set_torques(&mut self, t: JointTorques) {
        let lim = self.params.torque_limit;
        let clip = |v: f64| actuator_torque(v, lim);
        self.torques = JointTorques {
            hip: [clip(t.hip[0]), clip(t.hip[1])],
            knee: [clip(t.knee[0]), clip(t.knee[1])],
        };
    }

    /// The torques being applied (after the actuator limit).
    pub fn torques(&self) -> JointTorques {
        self.torques
    }

    /// Sets the external force on the torso's centre of mass (world frame, N), held until the
    /// next call, like the torques; `None` (or a force that is not finite) is no force at all.
    pub fn set_external_force(&mut self, f: Option<[f64; 2]>) {
        self.external = f.filter(|f| f[0].is_finite() && f[1].is_finite());
    }

    /// The external force being applied, N (zero when there is none).
    pub fn external_force(&self) -> [f64; 2] {
        self.external.unwrap_or([0.0; 2])
    }

    /// Advances one step of `params.dt`.
    pub fn step(&mut self) -> Result<StepEvent, Divergence> {
        // Only the integrated variables are kept for a refused step; its derived data is
        // recomputed then.
        let saved = Integrated::of(&self.state);
        let tau = self.torques.to_roles(self.state.support);
        let dt = self.params.dt;
        match self.params.integrator {
            Integrator::SemiImplicitEuler => {
                // Stage 1 from the contacts cached by the last step's stage 3.
                let d = &self.data;
                let f_ext = self.external.map(|f| (f, true));
                let (f_st, f_sw) = (d.contact_st.force, d.contact_sw.force);
                let st = &mut self.state;
                let qdd = solve(
                    &self.model,
                    &d.pose.sin,
                    &d.pose.cos,
                    &st.qd,
                    &tau,
                    f_st,
                    f_sw,
                    f_ext,
                );
                let u_dot = [d.contact_st.u_dot, d.contact_sw.u_dot];
                let mut u = [st.contact_st.u, st.contact_sw.u];
                integrate(dt, &qdd, &u_dot, &mut st.q, &mut st.qd, &mut u);
                [st.contact_st.u, st.contact_sw.u] = u;
                self.finish_step(&saved, qdd)
            }
            Integrator::Rk4 => {
                let s = &self.state.clone();
                let k1 = self.derivatives_cached(&tau);
                let y0 = Y::of(s);
                let y1 = y0.advance(&y0, &k1, 0.5 * dt);
                let k2 = self.derivatives(&y1, &tau);
                let y2 = y0.advance(&y1, &k2, 0.5 * dt);
                let k3 = self.derivatives(&y2, &tau);
                let y3 = y0.advance(&y2, &k3, dt);
                let k4 = self.derivatives(&y3, &tau);
                let st = &mut self.state;
                let w = dt / 6.0;
                for i in 0..NQ {
                    st.q[i] = s.q[i] + w * (y0.qd[i] + 2.0 * y1.qd[i] + 2.0 * y2.qd[i] + y3.qd[i]);
                    st.qd[i] =
                        s.qd[i] + w * (k1.qdd[i] + 2.0 * k2.qdd[i] + 2.0 * k3.qdd[i] + k4.qdd[i]);
                }
                st.contact_st.u =
                    s.contact_st.u + w * (k1.u_st + 2.0 * k2.u_st + 2.0 * k3.u_st + k4.u_st);
                st.contact_sw.u =
                    s.contact_sw.u + w * (k1.u_sw + 2.0 * k2.u_sw + 2.0 * k3.u_sw + k4.u_sw);
                self.finish_step(&saved, k1.qdd)
            }
        }
    }

    /// Stage 3 after the integration has written the new state: the time, then the new state's
    /// data and events, or the refusal of a step that diverged (the state goes back to `saved`).
    #[inline]
    fn finish_step(&mut self, saved: &Integrated, qdd: [f64; NQ]) -> Result<StepEvent, Divergence> {
        let time = saved.time + self.params.dt;
        self.state.time = time;
        match self.post_step() {
            Ok(ev) => {
                self.data.qdd = qdd;
                Ok(ev)
            }
            Err(reason) => {
                saved.restore(&mut self.state);
                self.derive();
                Err(Divergence {
                    time,
                    reason: reason.to_string(),
                })
            }
        }
    }

    /// Derivatives at the current state, reusing the contact evaluation of `post_step`.
    fn derivatives_cached(&self, tau: &RoleTorques) -> Deriv {
        let d = &self.data;
        let qdd = self.dynamics(
            &d.pose,
            &self.state.qd,
            tau,
            d.contact_st.force,
            d.contact_sw.force,
        );
        Deriv {
            qdd,
            u_st: d.contact_st.u_dot,
            u_sw: d.contact_sw.u_dot,
        }
    }

    fn derivatives(&self, y: &Y, tau: &RoleTorques) -> Deriv {
        let pose = Pose::new(&y.q);
        let (c_st, c_sw, _, _) = contacts(
            &self.model,
            &self.terrain,
            &self.contact,
            &pose,
            &y.qd,
            &FootContact {
                u: y.u_st,
                face: self.state.contact_st.face,
            },
            &FootContact {
                u: y.u_sw,
                face: self.state.contact_sw.face,
            },
        );
        let qdd = self.dynamics(&pose, &y.qd, tau, c_st.force, c_sw.force);
        Deriv {
            qdd,
            u_st: c_st.u_dot,
            u_sw: c_sw.u_dot,
        }
    }

    /// Eq. (1) for `q̈`, with the external force when there is one (without one the solver
    /// skips the term, which keeps every bit of an unpushed run).
    #[inline]
    fn dynamics(
        &self,
        pose: &Pose,
        qd: &[f64; NQ],
        tau: &RoleTorques,
        f_st: [f64; 2],
        f_sw: [f64; 2],
    ) -> [f64; NQ] {
        let f_ext = self.external.map(|f| (f, true));
        solve(
            &self.model,
            &pose.sin,
            &pose.cos,
            qd,
            tau,
            f_st,
            f_sw,
            f_ext,
        )
    }

    /// Recomputes the derived data of the current state in place (pose, both contacts, the
    /// swing foot), keeping the last step's accelerations.
    fn derive(&mut self) {
        let s = &self.state;
        let d = &mut self.data;
        d.pose = Pose::new(&s.q);
        let base_vel = [s.qd[0], s.qd[1]];
        d.foot_sw = d.pose.point(&self.model.foot_sw);
        d.foot_sw_vel =
            d.pose
                .point_velocity(&self.model.foot_sw, base_vel, &absolute_rates(&s.qd));
        // Written in place (each evaluation is a few hundred bytes).
        let h = &mut self.heights;
        d.contact_st = contact::evaluate_cached(
            &self.contact,
            &self.terrain,
            h,
            d.pose.base,
            base_vel,
            &s.contact_st,
        );
        d.contact_sw = contact::evaluate_cached(
            &self.contact,
            &self.terrain,
            h,
            d.foot_sw,
            d.foot_sw_vel,
            &s.contact_sw,
        );
    }

    /// Stage 3 of the pipeline (see the module docs).
    fn post_step(&mut self) -> Result<StepEvent, Breakdown> {
        check_finite(&self.state)?;
        self.derive();
        // Refused before anything but the integrated variables has changed (see `Integrated`).
        for (foot, c) in [
            ("support", &self.data.contact_st),
            ("swing", &self.data.contact_sw),
        ] {
            if c.depth > MAX_DEPTH {
                return Err(Breakdown::TooDeep {
                    foot,
                    depth: c.depth,
                });
            }
        }
        self.adopt_faces();
        if !self.data.contact_sw.in_contact {
            self.state.swing_airborne = true;
            return Ok(StepEvent::None);
        }
        // The switching surface Q of eq. (3): the swing foot lands — it comes into contact after
        // having been in the air — ahead of the support foot. A trailing foot that scuffs the
        // ground behind the support foot right after lifting off is not a landing.
        if self.state.swing_airborne && self.data.foot_sw[0] > self.state.q[0] {
            self.exchange_roles();
            return Ok(StepEvent::Touchdown);
        }
        Ok(StepEvent::None)
    }

    /// A foot pressing on a face other than the one its deformation was built on starts afresh
    /// (the evaluation already used `u = 0` for it).
    fn adopt_faces(&mut self) {
        for (c, e) in [
            (&mut self.state.contact_st, &self.data.contact_st),
            (&mut self.state.contact_sw, &self.data.contact_sw),
        ] {
            if e.face.is_some() && e.face != c.face {
                c.face = e.face;
                c.u = 0.0;
            }
        }
    }

    /// Paper eq. (3), `(q, q̇)⁺ = Δ(q, q̇)⁻`: the swing leg becomes the support leg. The base moves
    /// to the landing foot and the angles are re-expressed; no point of the walker moves or changes
    /// velocity.
    pub fn exchange_roles(&mut self) {
        let s = &mut self.state;
        let pose = &self.data.pose;
        let phi = pose.phi;
        let phid = absolute_rates(&s.qd);
        let p = self.data.foot_sw;
        let v = self.data.foot_sw_vel;
        // New absolute angles [φ5, φ4, φ3, φ2, φ1]: the swing shank becomes the support shank.
        s.q = [
            p[0],
            p[1],
            phi[4],
            phi[3] - phi[4],
            phi[2] - phi[3],
            phi[1] - phi[2],
            phi[0] - phi[1],
        ];
        s.qd = [
            v[0],
            v[1],
            phid[4],
            phid[3] - phid[4],
            phid[2] - phid[3],
            phid[1] - phid[2],
            phid[0] - phid[1],
        ];
        std::mem::swap(&mut s.contact_st, &mut s.contact_sw);
        s.support = s.support.other();
        self.derive();
        self.state.swing_airborne = !self.data.contact_sw.in_contact;
    }
}

/// Advances the walkers of a batch by one step each, as [`Sim::step`] advances one: eq. (1) of
/// the semi-implicit Euler walkers in lanes (one lane per walker, `body` holding lane `i`'s
/// model), then for each its integration and stage 3. Lane `i`'s result is what `step` would
/// have returned for `sims[i]`, bit for bit; `None` lanes are skipped (and so are their
/// results). An RK4 walker takes its own scalar step.
pub fn step_lanes<const N: usize>(
    body: &ModelLanes<N>,
    mut sims: [Option<&mut Sim>; N],
) -> [Option<Result<StepEvent, Divergence>>; N] {
    let mut out = [const { None }; N];
    // A lone walker takes the scalar step itself: the lanes cost the same for one as for N.
    let euler = |s: &Option<&mut Sim>| {
        s.as_ref()
            .is_some_and(|s| s.params.integrator == Integrator::SemiImplicitEuler)
    };
    let alone = sims.iter().filter(|s| euler(s)).count() <= 1;
    for (slot, o) in sims.iter_mut().zip(out.iter_mut()) {
        if let Some(sim) = slot {
            if alone || sim.params.integrator != Integrator::SemiImplicitEuler {
                *o = Some(sim.step());
                *slot = None;
            }
        }
    }
    let Some(first) = sims.iter().position(Option::is_some) else {
        return out;
    };
    let qdd = {
        // Idle lanes compute a copy of a walker's step (well-conditioned numbers), then are
        // dropped. Each lane vector is built from the walkers' own fields (no narrow stores
        // read back as vectors).
        let src: [&Sim; N] = std::array::from_fn(|i| match &sims[i] {
            Some(s) => &**s,
            None => sims[first].as_deref().expect("the first walker"),
        });
        let tau: [[f64; 4]; N] =
            std::array::from_fn(|i| src[i].torques.to_roles(src[i].state.support));
        let sn = std::array::from_fn(|k| lane(&src, |s| s.data.pose.sin[k]));
        let cs = std::array::from_fn(|k| lane(&src, |s| s.data.pose.cos[k]));
        let qd = std::array::from_fn(|k| lane(&src, |s| s.state.qd[k]));
        let t = std::array::from_fn(|k| Lanes(std::array::from_fn(|i| tau[i][k])));
        let f_st = std::array::from_fn(|k| lane(&src, |s| s.data.contact_st.force[k]));
        let f_sw = std::array::from_fn(|k| lane(&src, |s| s.data.contact_sw.force[k]));
        let pushed: [bool; N] = std::array::from_fn(|i| src[i].external.is_some());
        let f_ext = pushed.contains(&true).then(|| {
            let f = std::array::from_fn(|k| lane(&src, |s| s.external.map_or(0.0, |f| f[k])));
            (f, pushed)
        });
        solve(body, &sn, &cs, &qd, &t, f_st, f_sw, f_ext)
    };
    for (i, (slot, o)) in sims.iter_mut().zip(out.iter_mut()).enumerate() {
        let Some(sim) = slot else { continue };
        let saved = Integrated::of(&sim.state);
        let a = qdd.map(|v| v.0[i]);
        let d = &sim.data;
        let u_dot = [d.contact_st.u_dot, d.contact_sw.u_dot];
        let st = &mut sim.state;
        let mut u = [st.contact_st.u, st.contact_sw.u];
        integrate(sim.params.dt, &a, &u_dot, &mut st.q, &mut st.qd, &mut u);
        [st.contact_st.u, st.contact_sw.u] = u;
        *o = Some(sim.finish_step(&saved, a));
    }
    out
}

/// What a step changes before its stage 3 can refuse it (the time, `q`, `q̇` and the ground
/// deformations): what a refused step puts back. Faces, roles and the swing foot's flag change
/// only once the step is accepted.
#[derive(Clone, Copy)]
struct Integrated {
    time: f64,
    q: [f64; NQ],
    qd: [f64; NQ],
    u: [f64; 2],
}

impl Integrated {
    #[inline(always)]
    fn of(s: &State) -> Self {
        Self {
            time: s.time,
            q: s.q,
            qd: s.qd,
            u: [s.contact_st.u, s.contact_sw.u],
        }
    }

    fn restore(&self, s: &mut State) {
        s.time = self.time;
        s.q = self.q;
        s.qd = self.qd;
        [s.contact_st.u, s.contact_sw.u] = self.u;
    }
}

/// One number of each walker, as a lane vector.
#[inline(always)]
fn lane<const N: usize>(src: &[&Sim; N], f: impl Fn(&Sim) -> f64) -> Lanes<N> {
    Lanes(std::array::from_fn(|i| f(src[i])))
}

/// Integrated variables, for the RK4 stages.
#[derive(Clone, Copy)]
struct Y {
    q: [f64; NQ],
    qd: [f64; NQ],
    u_st: f64,
    u_sw: f64,
}

impl Y {
    fn of(s: &State) -> Self {
        Self {
            q: s.q,
            qd: s.qd,
            u_st: s.contact_st.u,
            u_sw: s.contact_sw.u,
        }
    }
    /// `self + h · f(at)`, where `f(at) = (at.qd, k)`.
    fn advance(&self, at: &Y, k: &Deriv, h: f64) -> Y {
        let mut y = *self;
        for i in 0..NQ {
            y.q[i] += h * at.qd[i];
            y.qd[i] += h * k.qdd[i];
        }
        y.u_st += h * k.u_st;
        y.u_sw += h * k.u_sw;
        y
    }
}

/// Stage 2 of the semi-implicit Euler step, for one walker or the lanes of a batch: velocities
/// first, then positions with the new velocities, `q̇ += dt q̈`, `q += dt q̇`, and the ground
/// deformations `u += dt u̇`.
#[inline(always)]
pub fn integrate<R: Real>(
    dt: R,
    qdd: &[R; NQ],
    u_dot: &[R; 2],
    q: &mut [R; NQ],
    qd: &mut [R; NQ],
    u: &mut [R; 2],
) {
    for i in 0..NQ {
        qd[i] = qd[i] + dt * qdd[i];
        q[i] = q[i] + dt * qd[i];
    }
    for k in 0..2 {
        u[k] = u[k] + dt * u_dot[k];
    }
}

fn check_finite(s: &State) -> Result<(), Breakdown> {
    // One pass without branches for the usual case (`abs() <= limit` is false for NaN too); the
    // offender is looked for only when there is one.
    let fine =
        s.q.iter()
            .fold(true, |ok, v| ok & (v.abs() <= MAX_POSITION))
            & s.qd.iter().fold(true, |ok, v| ok & (v.abs() <= MAX_RATE))
            & s.contact_st.u.is_finite()
            & s.contact_sw.u.is_finite();
    if fine {
        return Ok(());
    }
    const NAMES: [&str; NQ] = ["x_c", "y_c", "θst0", "θst1", "θst2", "θsw2", "θsw1"];
    for i in 0..NQ {
        let diverged = |rate, value| Breakdown::Diverged {
            coordinate: NAMES[i],
            rate,
            value,
        };
        if !s.q[i].is_finite() || s.q[i].abs() > MAX_POSITION {
            return Err(diverged(false, s.q[i]));
        }
        if !s.qd[i].is_finite() || s.qd[i].abs() > MAX_RATE {
            return Err(diverged(true, s.qd[i]));
        }
    }
    Err(Breakdown::Deformation)
}

fn contacts(
    model: &Model,
    terrain: &Terrain,
    params: &ContactParams,
    pose: &Pose,
    qd: &[f64; NQ],
    st: &FootContact,
    sw: &FootContact,
) -> (ContactEval, ContactEval, [f64; 2], [f64; 2]) {
    let phid = absolute_rates(qd);
    let base_vel = [qd[0], qd[1]];
    let p_sw = pose.point(&model.foot_sw);
    let v_sw = pose.point_velocity(&model.foot_sw, base_vel, &phid);
    let c_st = contact::evaluate(params, terrain, pose.base, base_vel, st);
    let c_sw = contact::evaluate(params, terrain, p_sw, v_sw, sw);
    (c_st, c_sw, p_sw, v_sw)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::TABLE2_Q;

    fn sim(terrain: Terrain) -> Sim {
        Sim::new(
            Model::table1(),
            terrain,
            ContactParams::default(),
            SimParams::default(),
            State::at_rest(TABLE2_Q, Side::Right),
        )
        .unwrap()
    }

    #[test]
    fn torque_mapping_round_trips() {
        let tau = [1.0, 2.0, 3.0, 4.0];
        for side in [Side::Right, Side::Left] {
            assert_eq!(JointTorques::from_roles(&tau, side).to_roles(side), tau);
        }
        // The same physical torques seen after the roles swap.
        let phys = JointTorques::from_roles(&tau, Side::Right);
        assert_eq!(phys.to_roles(Side::Left), [-4.0, -3.0, -2.0, -1.0]);
    }

    #[test]
    fn actuator_limit_and_non_finite_torques() {
        let mut s = sim(Terrain::Flat);
        s.set_torques(JointTorques {
            hip: [400.0, f64::NAN],
            knee: [-900.0, 10.0],
        });
        let t = s.torques();
        assert_eq!(t.hip, [150.0, 0.0]);
        assert_eq!(t.knee, [-150.0, 10.0]);
    }

    #[test]
    fn divergence_keeps_the_last_good_state() {
        let mut s = sim(Terrain::Flat);
        s.state.qd[0] = 1.5e3; // an absurd base speed
        let before = s.state;
        let err = s.step().unwrap_err();
        assert!(err.reason.contains("x_c"), "{}", err.reason);
        assert!(err.reason.contains("divergence"), "{}", err.reason);
        assert_eq!(s.state, before);
        assert!((err.time - 1e-4).abs() < 1e-15);
    }

    /// The reasons read as they always have (a sweep sorts falls by their text).
    #[test]
    fn breakdown_messages() {
        let d = |coordinate, rate, value| Breakdown::Diverged {
            coordinate,
            rate,
            value,
        };
        assert_eq!(
            d("x_c", false, f64::NAN).to_string(),
            "x_c became NaN (numerical divergence)"
        );
        assert_eq!(
            d("θsw1", true, -1e4).to_string(),
            "rate of θsw1 became -10000 (numerical divergence)"
        );
        let deep = Breakdown::TooDeep {
            foot: "swing",
            depth: 0.31251,
        };
        assert_eq!(
            deep.to_string(),
            "swing foot 0.313 m inside the ground: the contact model no longer applies"
        );
        assert_eq!(
            Breakdown::Deformation.to_string(),
            "ground deformation became non-finite (numerical divergence)"
        );
    }
}
