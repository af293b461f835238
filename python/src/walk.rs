//! `Walk`: a run stepped one control period at a time from Python, by the paper's controller,
//! by outside torques or by a residual on the controller's (the Gymnasium environment's core).

use crate::run::preset_of;
use crate::{json_text, value_error};
use biped_core::model::absolute_rates;
use biped_core::run::{self, Run};
use biped_core::walk::{Actuation, Status};
use pyo3::prelude::*;

/// A walk in progress: a built-in preset or share link with its events, stepped one control
/// period (`control_dt`) at a time.
#[pyclass(module = "biped._biped")]
pub struct Walk {
    run: Run,
    duration: f64,
    n_end: u64,
}

fn four(v: &[f64]) -> PyResult<[f64; 4]> {
    match v {
        [a, b, c, d] if v.iter().all(|x| x.is_finite()) => Ok([*a, *b, *c, *d]),
        [_, _, _, _] => Err(value_error("action: every torque must be a finite number")),
        _ => Err(value_error(format!(
            "action: 4 torques [τst1, τst2, τsw2, τsw1] (N·m), got {}",
            v.len()
        ))),
    }
}

#[pymethods]
impl Walk {
    /// Starts the walk of `link` with `sets`; it lasts `duration` s (default: the link's stop
    /// time, else 20), and its events must fall within it.
    #[new]
    #[pyo3(signature = (link="paper", sets=Vec::new(), duration=None))]
    fn new(link: &str, sets: Vec<String>, duration: Option<f64>) -> PyResult<Self> {
        let p = preset_of(link, &sets)?;
        let duration = run::duration(&p, duration).map_err(value_error)?;
        run::events_within(&p, duration).map_err(value_error)?;
        let r = Run::new(&p).map_err(value_error)?;
        let n_end = (duration / p.control.control_dt).round() as u64;
        Ok(Self {
            run: r,
            duration,
            n_end,
        })
    }

    /// One control period. Without `action`, the paper's controller; with it, four role-order
    /// torques `[τst1, τst2, τsw2, τsw1]` (N·m) instead of the controller's, or added to them
    /// when `residual` is true (each limited to ±τ_max). Returns False once fallen (nothing
    /// was stepped).
    #[pyo3(signature = (action=None, residual=false))]
    fn step(&mut self, action: Option<Vec<f64>>, residual: bool) -> PyResult<bool> {
        let act = match action {
            None => Actuation::Controller,
            Some(v) if residual => Actuation::Residual(four(&v)?),
            Some(v) => Actuation::Torques(four(&v)?),
        };
        Ok(self.run.advance_actuated(act).is_some())
    }

    /// Up to `periods` control periods with one action held (as [`Walk::step`]), stopping at a
    /// fall or at the end of the duration; then the observation for `ahead`. Returns
    /// `(observation, hip travel in x (m), time stepped (s), mean of (τ/τ_max)² over the
    /// periods and joints, periods stepped)`: one call per environment step.
    #[pyo3(signature = (action=None, residual=false, periods=1, ahead=Vec::new()))]
    fn advance(
        &mut self,
        action: Option<Vec<f64>>,
        residual: bool,
        periods: usize,
        ahead: Vec<f64>,
    ) -> PyResult<(Vec<f64>, f64, f64, f64, usize)> {
        let act = match action {
            None => Actuation::Controller,
            Some(v) if residual => Actuation::Residual(four(&v)?),
            Some(v) => Actuation::Torques(four(&v)?),
        };
        let (x0, t0) = (self.hip().0, self.run.time());
        let lim = self.torque_limit();
        let mut cost = 0.0;
        let mut done = 0;
        while done < periods && self.run.samples() < self.n_end {
            if self.run.advance_actuated(act).is_none() {
                break;
            }
            done += 1;
            cost += self
                .applied_torques()
                .iter()
                .map(|t| (t / lim) * (t / lim))
                .sum::<f64>()
                / 4.0;
            if self.run.walker().fallen() {
                break;
            }
        }
        let mean = if done > 0 { cost / done as f64 } else { 0.0 };
        Ok((
            self.observation(ahead),
            self.hip().0 - x0,
            self.run.time() - t0,
            mean,
            done,
        ))
    }

    /// Runs the controller alone until the end of the duration or a fall, without the GIL.
    fn finish(&mut self, py: Python<'_>) {
        let run = &mut self.run;
        let d = self.duration;
        py.detach(|| run.run_until(d, |_| {}));
    }

    /// The state now: q (7), q̇ (7), the support and swing foot contact forces (world, N:
    /// fx_st, fy_st, fx_sw, fy_sw), then the terrain height at each distance of `ahead` (m)
    /// in front of the hip, relative to the support foot's height.
    #[pyo3(signature = (ahead=Vec::new()))]
    fn observation(&self, ahead: Vec<f64>) -> Vec<f64> {
        let sim = &self.run.walker().sim;
        let s = &sim.state;
        let d = &sim.data;
        let hip = d.pose.point(&sim.model.hip);
        let mut o = Vec::with_capacity(18 + ahead.len());
        o.extend_from_slice(&s.q);
        o.extend_from_slice(&s.qd);
        o.extend_from_slice(&d.contact_st.force);
        o.extend_from_slice(&d.contact_sw.force);
        o.extend(
            ahead
                .iter()
                .map(|a| sim.terrain.height(hip[0] + a) - s.q[1]),
        );
        o
    }

    /// Hip position in the world, m.
    #[getter]
    fn hip(&self) -> (f64, f64) {
        let sim = &self.run.walker().sim;
        let p = sim.data.pose.point(&sim.model.hip);
        (p[0], p[1])
    }

    /// Hip velocity in the world, m/s.
    #[getter]
    fn hip_velocity(&self) -> (f64, f64) {
        let sim = &self.run.walker().sim;
        let s = &sim.state;
        let v = sim.data.pose.point_velocity(
            &sim.model.hip,
            [s.qd[0], s.qd[1]],
            &absolute_rates(&s.qd),
        );
        (v[0], v[1])
    }

    /// The torques applied in the last period, role order `[τst1, τst2, τsw2, τsw1]`, N·m.
    #[getter]
    fn applied_torques(&self) -> [f64; 4] {
        let sim = &self.run.walker().sim;
        sim.torques().to_roles(sim.state.support)
    }

    /// The support leg: "right" or "left".
    #[getter]
    fn support(&self) -> &'static str {
        self.run.walker().sim.state.support.name()
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> f64 {
        self.run.time()
    }

    /// Control samples taken.
    #[getter]
    fn samples(&self) -> u64 {
        self.run.samples()
    }

    /// Control samples the duration holds.
    #[getter]
    fn samples_end(&self) -> u64 {
        self.n_end
    }

    /// The walk's length, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.duration
    }

    /// Has the walker fallen?
    #[getter]
    fn fallen(&self) -> bool {
        self.run.walker().fallen()
    }

    /// Why it fell (None while walking).
    #[getter]
    fn fall_reason(&self) -> Option<String> {
        match &self.run.walker().status {
            Status::Fallen { reason, .. } => Some(reason.to_string()),
            Status::Walking => None,
        }
    }

    /// The trace hash so far, as `biped run` writes it (16 hex digits).
    #[getter]
    fn trace_hash(&self) -> String {
        format!("{:016x}", self.run.walker().trace_hash())
    }

    /// The actuator limit τ_max, N·m.
    #[getter]
    fn torque_limit(&self) -> f64 {
        self.run.walker().sim.params.torque_limit
    }

    /// The control period, s.
    #[getter]
    fn control_dt(&self) -> f64 {
        self.run.live().control.control_dt
    }

    /// The desired MSM speed now (events may change it), m/s.
    #[getter]
    fn v_des(&self) -> f64 {
        self.run.live().control.v_des
    }

    /// The summary so far, as the JSON of `biped run` (without the link).
    fn summary(&self) -> String {
        let mut json = serde_json::to_value(self.run.walker().summary()).unwrap_or_default();
        if let Some(o) = json.as_object_mut() {
            o.insert("duration_s".into(), self.duration.into());
        }
        json_text(&json)
    }
}
