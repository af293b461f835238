//! `biped score`: an auto-tune objective's score of one preset, with its held-out split and
//! every scenario's grade. Scoring a tune's `best_link` (with the tune's `--duration`, if it
//! gave one) gives its `best_score` exactly: both walk the same link through the same
//! function.

use super::{preset_arg, CliError};
use biped_core::preset::fragment;
use biped_core::tune::{Objective, ScenarioResult, Split, MAP_PREFIX};
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct ScoreArgs {
    /// The preset scored: a built-in preset or a share link / its fragment.
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Override a parameter, KEY=VALUE (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// The objective: reach, rough, speed-range, push, efficiency, or map=<map text>.
    #[arg(long, required_unless_present = "objective_file")]
    objective: Option<String>,
    /// A file holding the objective (its text, or a sweep definition as JSON).
    #[arg(long, value_name = "FILE", conflicts_with = "objective")]
    objective_file: Option<PathBuf>,
    /// Length of every walk, s (default: the objective's).
    #[arg(long)]
    duration: Option<f64>,
    /// Worker threads (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
}

pub fn run(a: ScoreArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let preset = preset_arg::resolve(&strip_parts(&a.preset), &a.set)?;
    let text = match (&a.objective, &a.objective_file) {
        (Some(o), _) => o.trim().to_string(),
        (None, Some(f)) => super::tune_cmd::objective_file(f)?,
        (None, None) => return Err(CliError::flag("--objective", "give an objective")),
    };
    let objective =
        Objective::new(&text, &preset, a.duration).map_err(|e| CliError::input("", e))?;
    let pool = super::thread_pool(a.jobs)?;
    // The scenarios in batches of the core's lanes (biped_core::batch), the batches on the pool.
    let split = |s: Split| -> Vec<ScenarioResult> {
        let jobs: Vec<_> = (0..objective.cases(s).len())
            .map(|i| (&preset, s, i))
            .collect();
        let chunk = super::tune_cmd::chunk_for(jobs.len(), pool.current_num_threads());
        pool.install(|| {
            jobs.par_chunks(chunk)
                .flat_map_iter(|c| objective.scenarios_many(c))
                .collect()
        })
    };
    let train = split(Split::Train);
    let held = split(Split::Heldout);
    let json = serde_json::json!({
        "score": objective.combine(Split::Train, &train),
        "heldout_score": objective.combine(Split::Heldout, &held),
        "objective": objective.name(),
        "duration_s": objective.duration(),
        "preset": fragment(&preset),
        "scenarios": train,
        "heldout_scenarios": held,
        "seconds": t0.elapsed().as_secs_f64(),
    });
    println!("{}", serde_json::to_string(&json)?);
    Ok(())
}

/// A link without its `tune=` and `map=` parts (a tune's own link scores its start).
fn strip_parts(text: &str) -> String {
    let t = text.trim();
    let (head, frag) = match t.find('#') {
        Some(i) => (&t[..=i], &t[i + 1..]),
        None => ("", t),
    };
    if !frag.contains('=') {
        return t.to_string();
    }
    let kept: Vec<&str> = frag
        .split('&')
        .filter(|p| {
            let k = p.split_once('=').map(|(k, _)| k);
            k != Some("tune") && k != Some(MAP_PREFIX.trim_end_matches('='))
        })
        .collect();
    format!("{head}{}", kept.join("&"))
}
