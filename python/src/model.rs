//! The walker's dynamics at one state (what `biped model` prints) and its MJCF export, for
//! cross-checking against MuJoCo or any other tool.

use crate::run::preset_of;
use crate::{json_text, value_error};
use biped_core::dynamics::{bias, gravity, mass_matrix};
use biped_core::mjcf::mjcf;
use biped_core::model::{Model, NQ};
use pyo3::prelude::*;

fn seven(name: &str, v: &[f64]) -> PyResult<[f64; NQ]> {
    if v.len() != NQ {
        return Err(value_error(format!(
            "{name} must have 7 numbers [x_c, y_c, θst0, θst1, θst2, θsw2, θsw1], got {}",
            v.len()
        )));
    }
    let mut out = [0.0; NQ];
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(value_error(format!("{name}[{i}] is not a finite number")));
        }
        out[i] = *x;
    }
    Ok(out)
}

/// M(q), C(q,q̇)q̇ + G(q), G(q), the points, the COM, the foot Jacobians and the energy at one
/// state of the walker of `link` (its body: Table 1 for the built-in presets), as the JSON of
/// `biped model`.
#[pyfunction]
#[pyo3(signature = (q, qd=None, link="paper", sets=Vec::new()))]
pub fn dynamics(
    q: Vec<f64>,
    qd: Option<Vec<f64>>,
    link: &str,
    sets: Vec<String>,
) -> PyResult<String> {
    let q = seven("q", &q)?;
    let qd = match qd {
        Some(v) => seven("qd", &v)?,
        None => [0.0; NQ],
    };
    let p = preset_of(link, &sets)?;
    let model = Model::new(p.body).map_err(value_error)?;
    let m = mass_matrix(&model, &q);
    let rows: Vec<Vec<f64>> = (0..NQ)
        .map(|i| (0..NQ).map(|j| m[(i, j)]).collect())
        .collect();
    let pts = model.points(&q);
    let e = model.energy(&q, &qd);
    let json = serde_json::json!({
        "M": rows,
        "bias": bias(&model, &q, &qd),
        "gravity": gravity(&model, &q),
        "points": {
            "foot_st": pts.foot_st,
            "knee_st": pts.knee_st,
            "hip": pts.hip,
            "torso_com": pts.torso_com,
            "torso_top": pts.torso_top,
            "knee_sw": pts.knee_sw,
            "foot_sw": pts.foot_sw,
        },
        "com": pts.com,
        "J_st": model.jacobian_foot_st(),
        "J_sw": model.jacobian_foot_sw(&q),
        "energy": { "kinetic": e.kinetic, "potential": e.potential, "total": e.total },
    });
    Ok(json_text(&json))
}

/// The MJCF (MuJoCo XML) of the walker of `link`: its body, its actuator limit `taumax` and its
/// physics step as MuJoCo's timestep.
#[pyfunction]
#[pyo3(signature = (link="paper", sets=Vec::new()))]
pub fn export_mjcf(link: &str, sets: Vec<String>) -> PyResult<String> {
    let p = preset_of(link, &sets)?;
    mjcf(&p.body, p.sim.torque_limit, p.sim.dt).map_err(value_error)
}
