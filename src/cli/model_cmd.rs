//! `biped model`: the dynamics of one state as JSON.

use super::{output, CliError};
use biped_core::dynamics::{bias, gravity, mass_matrix};
use biped_core::model::{Model, NQ};
use serde::Deserialize;
use serde_json::json;

#[derive(clap::Args, Debug)]
pub struct ModelArgs {
    /// The state as JSON: {"q":[x_c, y_c, θst0, θst1, θst2, θsw2, θsw1], "qd":[7 rates]}
    /// (m, rad, m/s, rad/s; conventions of docs/model.md). "qd" may be omitted (zero).
    #[arg(long, required_unless_present = "mjcf")]
    state: Option<String>,
    /// Write the walker (Table 1, the paper's ±150 N·m motors) as MuJoCo XML to this file
    /// (docs/python.md: MuJoCo's qpos is q; its contact is not eq. 2).
    #[arg(long, value_name = "FILE")]
    mjcf: Option<std::path::PathBuf>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StateJson {
    q: Vec<f64>,
    #[serde(default)]
    qd: Option<Vec<f64>>,
}

fn seven(name: &str, v: &[f64]) -> Result<[f64; NQ], CliError> {
    if v.len() != NQ {
        return Err(CliError::flag(
            "--state",
            format!("\"{name}\" must have 7 numbers, got {}", v.len()),
        ));
    }
    let mut out = [0.0; NQ];
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(CliError::flag(
                "--state",
                format!("\"{name}\"[{i}] is not a finite number"),
            ));
        }
        out[i] = *x;
    }
    Ok(out)
}

/// Parses `--state`; every problem is named.
fn parse_state(text: &str) -> Result<([f64; NQ], [f64; NQ]), CliError> {
    let s: StateJson = serde_json::from_str(text).map_err(|e| {
        let lower = text.to_ascii_lowercase();
        let hint = if lower.contains("nan")
            || lower.contains("inf")
            || e.to_string().contains("out of range")
        {
            " (NaN and infinity are not allowed: every value must be a finite number)"
        } else if e.classify() == serde_json::error::Category::Data {
            ""
        } else {
            " (expected {\"q\":[7 numbers],\"qd\":[7 numbers]})"
        };
        CliError::StateJson { source: e, hint }
    })?;
    let q = seven("q", &s.q)?;
    let qd = match s.qd {
        Some(v) => seven("qd", &v)?,
        None => [0.0; NQ],
    };
    Ok((q, qd))
}

pub fn run(a: ModelArgs) -> Result<(), CliError> {
    let mut out = match &a.state {
        Some(state) => {
            let (q, qd) = parse_state(state)?;
            let out = model_json(&Model::table1(), &q, &qd);
            if let Some(quantity) = first_non_finite(&out, String::new()) {
                return Err(CliError::Overflow { quantity });
            }
            out
        }
        None => json!({}),
    };
    if let Some(path) = &a.mjcf {
        let p = biped_core::preset::builtin("paper").expect("the paper preset is built in");
        let text = biped_core::mjcf::mjcf(&p.body, p.sim.torque_limit, p.sim.dt)
            .map_err(|e| CliError::input("--mjcf: ", e))?;
        std::fs::write(path, &text).map_err(|e| {
            CliError::flag("--mjcf", format!("cannot write {}: {e}", path.display()))
        })?;
        out["mjcf"] = path.display().to_string().into();
        out["mjcf_bytes"] = text.len().into();
    }
    output::print_json(&out)
}

/// The path (`bias[2]`, `energy.kinetic`) of the first value of `v` that is not a finite
/// number: serde_json writes NaN and the infinities as `null`, so a null is one.
fn first_non_finite(v: &serde_json::Value, at: String) -> Option<String> {
    use serde_json::Value;
    match v {
        Value::Null => Some(at),
        Value::Number(n) => (!n.as_f64().is_some_and(f64::is_finite)).then_some(at),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, x)| first_non_finite(x, format!("{at}[{i}]"))),
        Value::Object(o) => o.iter().find_map(|(k, x)| {
            let path = if at.is_empty() {
                k.clone()
            } else {
                format!("{at}.{k}")
            };
            first_non_finite(x, path)
        }),
        _ => None,
    }
}

/// The JSON object printed by `biped model`.
pub fn model_json(model: &Model, q: &[f64; NQ], qd: &[f64; NQ]) -> serde_json::Value {
    let m = mass_matrix(model, q);
    let rows: Vec<Vec<f64>> = (0..NQ)
        .map(|i| (0..NQ).map(|j| m[(i, j)]).collect())
        .collect();
    let p = model.points(q);
    let e = model.energy(q, qd);
    let j_sw = model.jacobian_foot_sw(q);
    let j_st = model.jacobian_foot_st();
    json!({
        "M": rows,
        "bias": bias(model, q, qd),
        "gravity": gravity(model, q),
        "points": {
            "foot_st": p.foot_st,
            "knee_st": p.knee_st,
            "hip": p.hip,
            "torso_com": p.torso_com,
            "torso_top": p.torso_top,
            "knee_sw": p.knee_sw,
            "foot_sw": p.foot_sw,
        },
        "com": p.com,
        "J_st": j_st,
        "J_sw": j_sw,
        "energy": { "kinetic": e.kinetic, "potential": e.potential, "total": e.total },
    })
}
