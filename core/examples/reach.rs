//! The controller-reach study behind the README's "Extensions" section: every target grid of
//! `scenarios::reach()` (rough terrain, random steps, slopes, speeds, friction) and the live
//! changes, 20-s walks, counted as "walks" (no fall, mean settled MSM speed within ±0.05 m/s of
//! the desired one) or by why not (falls by reason, too slow, too fast).
//!
//! ```text
//! cargo run --release -p biped-core --example reach -- [P=paper,robust] [only=rough,slope,live]
//!     [D=1] [ablate=1] [KEY=V …]
//! ```
//! * `P` — the presets compared (default `paper,robust`), one table row each;
//! * `only` — some targets (`rough`, `steps`, `slope`, `speed`, `friction`, `live`);
//! * `D=1` — list every case that is not reached, with its fall time and figures;
//! * `ablate=1` — the ablation: `robust`, then `robust` with each extension in turn set back to
//!   the paper's value (every parameter of the registry's `ext` group);
//! * `KEY=V` — overrides applied to every walk after the case's own settings.
//!
//! On a shared machine: `RAYON_NUM_THREADS=1 nice -n 19 cargo run --release …`.
use biped_core::metrics::Summary;
use biped_core::preset::{builtin, PARAMS};
use biped_core::run;
use biped_core::scenarios::{live_changes, reach, Target, REACH_MSM_TOLERANCE};
use rayon::prelude::*;
use std::collections::BTreeMap;

/// The outcome of one walk: "walks", or why not.
fn verdict(fall: &Option<String>, msm: Option<f64>, v_des: f64) -> String {
    if let Some(r) = fall {
        // The reason without its numbers ("torso beyond its bound", "hip too low", …).
        return format!("fell: {}", r.split(':').next().unwrap_or(r));
    }
    match msm {
        Some(m) if (m - v_des).abs() <= REACH_MSM_TOLERANCE => "walks".into(),
        Some(m) if m.is_finite() && m > v_des => "too fast".into(),
        Some(m) if m.is_finite() => "too slow".into(),
        _ => "no MSM".into(),
    }
}

/// One target's results on one preset: (case, verdict, summary).
type Rows = Vec<(String, String, Summary)>;

fn run_target(t: &Target, base: &'static str, extra: &[String]) -> Rows {
    t.cases
        .par_iter()
        .map(|c| {
            let c = c.on(base);
            let s = run::walk(&c.preset(extra).unwrap(), 20.0, |_| {})
                .unwrap()
                .summary();
            (
                c.name.clone(),
                verdict(&s.fall_reason, s.msm_speed_mean_mps, c.v_des),
                s,
            )
        })
        .collect()
}

fn run_live(base: &'static str, extra: &[String]) -> Rows {
    live_changes()
        .par_iter()
        .map(|l| {
            let o = l.walk(base, extra).unwrap();
            let s = o.walker.summary();
            let msm = Some(o.late_msm_mean);
            (
                l.name.to_string(),
                verdict(&s.fall_reason, msm, l.v_final),
                s,
            )
        })
        .collect()
}

/// "n/N" and the reasons of the others.
fn count(rows: &Rows) -> (String, String) {
    let mut by: BTreeMap<&str, usize> = BTreeMap::new();
    for (_, v, _) in rows {
        *by.entry(v.as_str()).or_default() += 1;
    }
    let walks = by.remove("walks").unwrap_or(0);
    let why = by
        .iter()
        .map(|(k, n)| format!("{n} {k}"))
        .collect::<Vec<_>>()
        .join(", ");
    (format!("{walks}/{}", rows.len()), why)
}

fn main() {
    let mut presets: Vec<String> = vec!["paper".into(), "robust".into()];
    let mut only: Option<Vec<String>> = None;
    let (mut detail, mut ablate) = (false, false);
    let mut extra: Vec<String> = Vec::new();
    for a in std::env::args().skip(1) {
        match a.split_once('=') {
            Some(("P", v)) => presets = v.split(',').map(String::from).collect(),
            Some(("only", v)) => only = Some(v.split(',').map(String::from).collect()),
            Some(("D", v)) => detail = v == "1",
            Some(("ablate", v)) => ablate = v == "1",
            Some(_) => extra.push(a),
            None => panic!("arguments are KEY=VALUE: {a}"),
        }
    }
    let wanted = |name: &str| only.as_ref().is_none_or(|o| o.iter().any(|n| n == name));
    let targets: Vec<Target> = reach().into_iter().filter(|t| wanted(t.name)).collect();
    // Rows of the table: (label, base preset, overrides).
    let mut rows: Vec<(String, &'static str, Vec<String>)> = Vec::new();
    if ablate {
        let paper = builtin("paper").unwrap();
        let robust = builtin("robust").unwrap();
        rows.push(("robust".into(), "robust", extra.clone()));
        for p in PARAMS.iter().filter(|p| p.group == "ext") {
            if robust.get(p) == paper.get(p) {
                continue;
            }
            let off = format!("{}={}", p.key, p.format(paper.get(p)));
            let mut sets = extra.clone();
            sets.push(off.clone());
            rows.push((format!("robust, {off}"), "robust", sets));
        }
    } else {
        for b in &presets {
            let b: &'static str = Box::leak(b.clone().into_boxed_str());
            rows.push((b.to_string(), b, extra.clone()));
        }
    }
    let mut head = vec!["controller".to_string()];
    head.extend(targets.iter().map(|t| t.name.to_string()));
    if wanted("live") {
        head.push("live".into());
    }
    println!("| {} |", head.join(" | "));
    println!("|{}", "---|".repeat(head.len()));
    for (label, base, sets) in &rows {
        let mut cells = vec![format!("`{label}`")];
        let mut missed: Vec<(String, String, Summary)> = Vec::new();
        let mut results: Vec<Rows> = targets.iter().map(|t| run_target(t, base, sets)).collect();
        if wanted("live") {
            results.push(run_live(base, sets));
        }
        for r in &results {
            let (n, why) = count(r);
            cells.push(if why.is_empty() {
                n
            } else {
                format!("{n} ({why})")
            });
            missed.extend(r.iter().filter(|x| x.1 != "walks").cloned());
        }
        println!("| {} |", cells.join(" | "));
        if detail {
            for (n, v, s) in &missed {
                println!(
                    "    {n:<48} {v:<30} t {:>5.2} steps {:>3} msm {:.3} peak {:.0} N torso {:.3}",
                    s.t_end_s,
                    s.steps,
                    s.msm_speed_mean_mps.unwrap_or(f64::NAN),
                    s.fy_max_n,
                    s.torso_max_abs_rad
                );
            }
        }
    }
}
