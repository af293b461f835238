//! `biped push-recovery`: the largest forward and backward push the walker survives at N phases
//! of a settled step (`biped_core::analysis::push`), every phase and direction on its own core;
//! one JSON object on stdout, with `--out` also `push.json` and `push.png`.

use super::output::{self, Staged};
use super::{preset_arg, CliError};
use crate::analysis_figures;
use biped_core::analysis::push::{self, Direction, PushOptions};
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct PushArgs {
    /// A built-in preset or a share link / its fragment (its own events stay in every run).
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Override a parameter, KEY=VALUE (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Phases of the step tested (touchdown to touchdown).
    #[arg(long, default_value_t = PushOptions::default().phases)]
    phases: usize,
    /// How long each push lasts, s (whole control periods).
    #[arg(long, default_value_t = PushOptions::default().duration_s, allow_negative_numbers = true)]
    duration: f64,
    /// Band around the walk's own MSM speed the walker must come back into, m/s.
    #[arg(long, default_value_t = PushOptions::default().tolerance_mps, allow_negative_numbers = true)]
    tolerance: f64,
    /// The step pushed: this many touchdowns after the start.
    #[arg(long, default_value_t = PushOptions::default().settle_steps)]
    settle_steps: usize,
    /// How long the walker must walk on after the push, s.
    #[arg(long, default_value_t = PushOptions::default().walk_after_s, allow_negative_numbers = true)]
    walk_after: f64,
    /// The last part of that time in which every MSM speed must be in the band, s.
    #[arg(long, default_value_t = PushOptions::default().settled_window_s, allow_negative_numbers = true)]
    settled_window: f64,
    /// Resolution of the bisection, N·s.
    #[arg(long, default_value_t = PushOptions::default().resolution_ns, allow_negative_numbers = true)]
    resolution: f64,
    /// Worker threads (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Write push.json and push.png into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: PushArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let p = preset_arg::resolve(&a.preset, &a.set)?;
    let opts = PushOptions {
        phases: a.phases,
        duration_s: a.duration,
        tolerance_mps: a.tolerance,
        settle_steps: a.settle_steps,
        walk_after_s: a.walk_after,
        settled_window_s: a.settled_window,
        resolution_ns: a.resolution,
    };
    opts.validate().map_err(|e| match e {
        // The option's name as the flag spells it.
        biped_core::Error::Analysis { part, message } => CliError::input(
            "--",
            biped_core::Error::Analysis {
                part: part.replace('_', "-"),
                message,
            },
        ),
        e => CliError::input("--", e),
    })?;
    let pool = super::thread_pool(a.jobs)?;
    let prep = push::prepare(&p, &opts).map_err(|e| CliError::input("push-recovery: ", e))?;
    let jobs: Vec<(usize, Direction)> = (0..opts.phases)
        .flat_map(|i| [(i, Direction::Forward), (i, Direction::Backward)])
        .collect();
    // A batch of searches per thread (biped_core::batch: their walks stepped together).
    let share = jobs.len().div_ceil(pool.current_num_threads()).max(1);
    let searches: Vec<_> = pool
        .install(|| {
            jobs.par_chunks(share)
                .map(|c| push::search_many(&prep, c))
                .collect::<Result<Vec<_>, _>>()
        })
        .map_err(|e| CliError::input("push-recovery: ", e))?
        .into_iter()
        .flatten()
        .collect();
    let report =
        push::report(&prep, &searches).map_err(|e| CliError::input("push-recovery: ", e))?;
    let json = serde_json::to_value(&report)?;
    let mut files = None;
    if let Some(dir) = &a.out {
        let s = Staged::begin(dir, "push-recovery", &["push.json", "push.png"])?;
        analysis_figures::push(&s.dir().join("push.png"), &report)?;
        output::write_file(
            s.dir(),
            "push.json",
            (serde_json::to_string_pretty(&json)? + "\n").as_bytes(),
        )?;
        files = Some(vec![s.final_path("push.json"), s.final_path("push.png")]);
        s.commit()?;
    }
    super::print_report(json, files, t0)
}
