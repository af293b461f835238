//! The search behind the `robust` preset: an evolution strategy over the extensions' settings
//! and the gains they interact with, scored on the hardest cases of the reach targets (the
//! roughest terrains, the steepest slopes, the speed and friction ends, two live changes).
//!
//! `RAYON_NUM_THREADS=1 nice -n 19 cargo run --release -p biped-core --example reach_search --
//!  [gens=N] [seed=S] [KEY=V …]`
//! `KEY=V` for a searched key sets its starting value, for any other key fixes it. Prints the
//! best point as `--set` arguments whenever it improves. The full grids are then checked with
//! `--example reach` (the search set is a small part of them).
mod search_space;

use biped_core::preset::builtin;
use biped_core::run;
use biped_core::scenarios::{live_changes, reach, Scenario, REACH_MSM_TOLERANCE};
use rayon::prelude::*;
use search_space::{dim, from_units, show, unit_start, Dim, Rng};

const DIMS: &[Dim] = &[
    dim("kv", 0.05, 1.5, true),
    dim("ki", 0.01, 0.5, true),
    dim("amin", 0.0, 0.5, false),
    dim("vault", 0.2, 1.0, false),
    dim("xn", 0.10, 0.22, false),
    dim("xnexp", 0.0, 1.0, false),
    dim("landr", 0.2, 0.85, false),
    dim("landh", 0.01, 0.08, false),
    dim("retract", 0.0, 0.6, false),
    dim("harc", 0.3, 1.0, false),
    dim("slopen", 0.0, 8.0, false),
    dim("h1", 0.06, 0.2, false),
    dim("h2", 0.005, 0.05, false),
    dim("skph", 200.0, 2000.0, true),
    dim("skdh", 15.0, 150.0, true),
    dim("skpk", 300.0, 3000.0, true),
    dim("skdk", 10.0, 80.0, true),
];

/// The cases scored: a few per target, the hardest of each grid.
fn search_set() -> Vec<Scenario> {
    let pick: &[(&str, &[&str])] = &[
        (
            "rough",
            &[
                "eq25 A=0.02 w=5",
                "eq25 A=0.02 w=10",
                "eq25 A=0.02 w=15",
                "eq25 A=0.02 w=30",
            ],
        ),
        (
            "steps",
            &[
                "steps h=0.04 w=0.03 seed=2",
                "steps h=0.04 w=0.05 seed=1",
                "steps h=0.04 w=0.1 seed=5",
                "steps h=0.04 w=0.2 seed=4",
                "steps h=0.04 w=0.3 seed=1",
            ],
        ),
        (
            "slope",
            &[
                "slope -0.1",
                "slope 0.1",
                "slope -0.05",
                "incline -0.1 + eq25 A=0.02 w=10",
                "incline 0.1 + eq25 A=0.02 w=10",
                "incline -0.05 + eq25 A=0.01 w=15",
            ],
        ),
        (
            "speed",
            &[
                "flat v=0.3",
                "paper v=0.3",
                "flat v=1",
                "paper v=1.1",
                "flat v=1.3",
                "paper v=1.3",
            ],
        ),
        (
            "friction",
            &["flat mu=0.25", "paper mu=0.25", "paper mu=0.8"],
        ),
    ];
    let targets = reach();
    let mut out = Vec::new();
    for (t, names) in pick {
        let target = targets.iter().find(|x| x.name == *t).unwrap();
        for n in *names {
            out.push(target.cases.iter().find(|c| c.name == *n).unwrap().clone());
        }
    }
    out
}

/// Cost of one walk: a fall costs most (less the later it comes), then the distance of the mean
/// MSM speed outside the ±0.05 m/s band, then (small) the speed error inside it and the torso
/// excursion.
fn cost(fell: bool, t_end: f64, msm: f64, v: f64, torso: f64) -> f64 {
    if fell {
        return 60.0 + 2.0 * (20.0 - t_end);
    }
    if msm.is_nan() {
        return 50.0;
    }
    let e = (msm - v).abs();
    let outside = (e - REACH_MSM_TOLERANCE).max(0.0);
    let over = if outside > 0.0 { 10.0 } else { 0.0 };
    over + 100.0 * outside + 20.0 * e + 10.0 * (torso - 0.02).max(0.0)
}

fn evaluate(x: &[f64], fixed: &[String], cases: &[Scenario]) -> (f64, usize) {
    let mut extra: Vec<String> = DIMS
        .iter()
        .zip(x)
        .map(|(d, v)| {
            if d.key == "slopen" {
                // A whole-number key: the nearest value.
                format!("{}={}", d.key, v.round())
            } else {
                format!("{}={v}", d.key)
            }
        })
        .collect();
    extra.extend(fixed.iter().cloned());
    let walks: Vec<f64> = cases
        .par_iter()
        .map(
            |c| match c.preset(&extra).and_then(|p| run::walk(&p, 20.0, |_| {})) {
                Ok(w) => {
                    let s = w.summary();
                    let msm = s.msm_speed_mean_mps.unwrap_or(f64::NAN);
                    cost(s.fell, s.t_end_s, msm, c.v_des, s.torso_max_abs_rad)
                }
                Err(_) => 100.0,
            },
        )
        .collect();
    let live: Vec<f64> = live_changes()
        .par_iter()
        .take(3)
        .map(|l| match l.walk("paper", &extra) {
            Ok(o) => {
                let s = o.walker.summary();
                cost(s.fell, s.t_end_s, o.late_msm_mean, l.v_final, 0.0)
            }
            Err(_) => 100.0,
        })
        .collect();
    let all: Vec<f64> = walks.into_iter().chain(live).collect();
    let reached = all.iter().filter(|c| **c < 10.0).count();
    (all.iter().sum(), reached)
}

fn main() {
    let (mut gens, mut seed) = (60, 11u64);
    let mut fixed = Vec::new();
    let mut start: Vec<(String, f64)> = Vec::new();
    for a in std::env::args().skip(1) {
        let (k, v) = a.split_once('=').expect("arguments are KEY=VALUE");
        match k {
            "gens" => gens = v.parse().unwrap(),
            "seed" => seed = v.parse().unwrap(),
            _ if DIMS.iter().any(|d| d.key == k) => start.push((k.into(), v.parse().unwrap())),
            _ => fixed.push(a.clone()),
        }
    }
    let cases = search_set();
    let base = builtin("paper").unwrap();
    let mut mean = unit_start(DIMS, &start, &base);
    let x0 = from_units(DIMS, &mean);
    let (mut best_c, n0) = evaluate(&x0, &fixed, &cases);
    let total = cases.len() + 3;
    println!(
        "start cost {best_c:.1}, {n0}/{total} reached\n  {}",
        show(DIMS, &x0)
    );
    let mut best = x0;
    let mut rng = Rng::seeded(seed);
    let (lambda, parents) = (8, 3);
    let mut sigma = 0.1;
    for g in 0..gens {
        let mut pop: Vec<(f64, usize, Vec<f64>)> = (0..lambda)
            .map(|_| {
                let u: Vec<f64> = mean
                    .iter()
                    .map(|m| (m + sigma * rng.gauss()).clamp(0.0, 1.0))
                    .collect();
                let x = from_units(DIMS, &u);
                let (c, n) = evaluate(&x, &fixed, &cases);
                (c, n, u)
            })
            .collect();
        pop.sort_by(|a, b| a.0.total_cmp(&b.0));
        let improved = pop[0].0 < best_c;
        if improved {
            best_c = pop[0].0;
            best = from_units(DIMS, &pop[0].2);
            println!(
                "gen {g}: cost {best_c:.1}, {}/{total} reached\n  {}",
                pop[0].1,
                show(DIMS, &best)
            );
        }
        for (i, m) in mean.iter_mut().enumerate() {
            *m = pop[..parents].iter().map(|p| p.2[i]).sum::<f64>() / parents as f64;
        }
        sigma = (sigma * if improved { 1.05 } else { 0.97 }).clamp(0.02, 0.3);
    }
    println!("best cost {best_c:.1}\n  {}", show(DIMS, &best));
}
