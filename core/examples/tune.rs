//! Evolution-strategy search over the controller's free parameters on a scenario set.
//! `tune [gens=N] [seed=S] [fix KEY=V …]` — prints the best parameter set as --set arguments.
mod search_space;

use biped_core::preset::{builtin, Preset};
use biped_core::run;
use rayon::prelude::*;
use search_space::{dim, from_units, show, unit_start, Dim, Rng};

thread_local! {
    static W_FY: std::cell::RefCell<f64> = const { std::cell::RefCell::new(4.0) };
    static W_STEPS: std::cell::RefCell<f64> = const { std::cell::RefCell::new(2.0) };
}
static WEIGHTS: std::sync::OnceLock<(f64, f64)> = std::sync::OnceLock::new();

const DIMS: &[Dim] = &[
    dim("mu", 0.35, 0.6, false),
    dim("ydes", 0.72, 0.86, false),
    dim("kv", 0.3, 5.0, true),
    dim("h1", 0.03, 0.25, false),
    dim("h2", 0.003, 0.05, false),
    dim("premin", 0.1, 1.0, false),
    dim("skph", 150.0, 3000.0, true),
    dim("skdh", 5.0, 200.0, true),
    dim("skpk", 50.0, 2000.0, true),
    dim("skdk", 2.0, 100.0, true),
    dim("ktor", 5.0, 150.0, true),
    dim("g2", 20.0, 150.0, true),
    dim("tlayer", 0.02, 3.0, true),
    dim("kp", 500.0, 20000.0, true),
    dim("kd", 30.0, 3000.0, true),
    dim("g1", 2.0, 80.0, true),
    dim("flayer", 5.0, 1000.0, true),
];

fn cost_of(p: &Preset, name: &str, t: f64) -> f64 {
    if let Some((wf, ws)) = WEIGHTS.get() {
        W_FY.with(|w| *w.borrow_mut() = *wf);
        W_STEPS.with(|w| *w.borrow_mut() = *ws);
    }
    let Ok(w) = run::walk(p, t, |_| {}) else {
        return 100.0;
    };
    let s = w.summary();
    if s.fell {
        return 60.0 + 3.0 * (t - s.t_end_s);
    }
    let v = p.control.v_des;
    let mut c = 0.0;
    let em = (s.msm_speed_mean_mps.unwrap_or(f64::NAN) - v).abs();
    let ed = (s.msm_speed_max_mps.unwrap_or(f64::NAN) - v)
        .abs()
        .max((s.msm_speed_min_mps.unwrap_or(f64::NAN) - v).abs());
    if em.is_nan() {
        return 50.0;
    }
    c += 10.0 * (em - 0.02).max(0.0) / 0.05;
    c += 8.0 * (ed - 0.05).max(0.0) / 0.05;
    c += 8.0 * (s.step_length_cv.unwrap_or(f64::NAN) - 0.08).max(0.0) / 0.1;
    c += W_FY.with(|w| *w.borrow()) * (s.fy_max_n - 1800.0).max(0.0) / 1000.0;
    c += 2.0 * (s.torso_max_abs_rad - 0.012).max(0.0) / 0.01;
    c += 4.0 * (s.torso_max_abs_recent_rad - 0.0025).max(0.0) / 0.003;
    c += 0.3 * s.rebounds as f64 + 1.0 * s.slip_time_s;
    if name == "paper" && s.steps < 51 {
        c += W_STEPS.with(|w| *w.borrow()) * (51 - s.steps) as f64;
    }
    c
}

fn evaluate(x: &[f64], fixed: &[String], t: f64) -> (f64, Vec<f64>) {
    let sc = biped_core::scenarios::tuning();
    let mut extra: Vec<String> = DIMS
        .iter()
        .zip(x)
        .map(|(d, v)| format!("{}={}", d.key, v))
        .collect();
    extra.extend(fixed.iter().cloned());
    let costs: Vec<f64> = sc
        .par_iter()
        .map(|c| {
            // The scenario's own settings (its speed, its terrain) win over the searched ones.
            let mut all = extra.clone();
            all.extend(c.sets.iter().cloned());
            cost_of(&c.preset(&all).unwrap(), &c.name, t)
        })
        .collect();
    (costs.iter().sum(), costs)
}

fn main() {
    let mut gens = 100;
    let mut seed = 7u64;
    let mut fixed = Vec::new();
    let mut t = 20.0;
    let mut start: Vec<(String, f64)> = Vec::new();
    for a in std::env::args().skip(1) {
        let (k, v) = a.split_once('=').unwrap();
        match k {
            "wfy" => {
                let ws = WEIGHTS.get().map(|w| w.1).unwrap_or(2.0);
                let _ = WEIGHTS.set((v.parse().unwrap(), ws));
            }
            "wsteps" => {
                let wf = WEIGHTS.get().map(|w| w.0).unwrap_or(4.0);
                let _ = WEIGHTS.set((wf, v.parse().unwrap()));
            }
            "gens" => gens = v.parse().unwrap(),
            "seed" => seed = v.parse().unwrap(),
            "T" => t = v.parse().unwrap(),
            _ if DIMS.iter().any(|d| d.key == k) => start.push((k.to_string(), v.parse().unwrap())),
            _ => fixed.push(a.clone()),
        }
    }
    let base = builtin("paper").unwrap();
    let mut mean = unit_start(DIMS, &start, &base);
    let mut rng = Rng::seeded(seed);
    let mut sigma = 0.12;
    let lambda = 10;
    let mu = 3;
    let x0 = from_units(DIMS, &mean);
    let (mut best_c, mut best_parts) = evaluate(&x0, &fixed, t);
    let mut best = x0.clone();
    println!(
        "start cost {best_c:.2} {:?}",
        best_parts
            .iter()
            .map(|c| format!("{c:.1}"))
            .collect::<Vec<_>>()
    );
    for g in 0..gens {
        let mut pop: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
        for _ in 0..lambda {
            let u: Vec<f64> = mean
                .iter()
                .map(|m| (m + sigma * rng.gauss()).clamp(0.0, 1.0))
                .collect();
            let x = from_units(DIMS, &u);
            let (c, parts) = evaluate(&x, &fixed, t);
            pop.push((c, u, parts));
        }
        pop.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
        let improved = pop[0].0 < best_c;
        if improved {
            best_c = pop[0].0;
            best_parts = pop[0].2.clone();
            best = from_units(DIMS, &pop[0].1);
        }
        for i in 0..mean.len() {
            mean[i] = pop[..mu].iter().map(|p| p.1[i]).sum::<f64>() / mu as f64;
        }
        sigma *= if improved { 1.05 } else { 0.97 };
        sigma = sigma.clamp(0.01, 0.3);
        if improved || g % 10 == 0 {
            println!(
                "gen {g} best {best_c:.2} sigma {sigma:.3} parts {:?}",
                best_parts
                    .iter()
                    .map(|c| format!("{c:.1}"))
                    .collect::<Vec<_>>()
            );
            println!("  {}", show(DIMS, &best));
        }
    }
}
