//! `biped stability`: the step-to-step analysis at the middle support moment
//! (`biped_core::analysis::stability`); one JSON object on stdout, with `--out` also
//! `stability.json`, `return_map.png` and `floquet.png`.

use super::output::{self, Staged};
use super::{preset_arg, CliError};
use crate::analysis_figures;
use biped_core::analysis::stability::{self, StabilityOptions};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct StabilityArgs {
    /// A built-in preset or a share link / its fragment (without timed events). A fixed point
    /// exists on flat ground and slopes; on rough terrain the step-to-step spread is reported.
    #[arg(long, default_value = "flat")]
    preset: String,
    /// Override a parameter, KEY=VALUE (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// MSMs walked from the initial state before Newton's method starts.
    #[arg(long, default_value_t = StabilityOptions::default().settle_steps)]
    settle_steps: usize,
    /// Steps of each basin walk.
    #[arg(long, default_value_t = StabilityOptions::default().basin_steps)]
    basin_steps: usize,
    /// A basin walk has returned when its last five MSM speeds are this close to the fixed
    /// point's, m/s.
    #[arg(long, default_value_t = StabilityOptions::default().basin_tol_mps, allow_negative_numbers = true)]
    basin_tolerance: f64,
    /// Length of the walk whose step-to-step spread is reported, s.
    #[arg(long, default_value_t = StabilityOptions::default().spread_duration_s, allow_negative_numbers = true)]
    duration: f64,
    /// Write stability.json, return_map.png and floquet.png into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: StabilityArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let p = preset_arg::resolve(&a.preset, &a.set)?;
    let opts = StabilityOptions {
        settle_steps: a.settle_steps,
        basin_steps: a.basin_steps,
        basin_tol_mps: a.basin_tolerance,
        spread_duration_s: a.duration,
        ..StabilityOptions::default()
    };
    let report = stability::analyse(&p, &opts).map_err(|e| match e {
        biped_core::Error::Analysis { part, message } => {
            let flag = match part.as_str() {
                "settle_steps" => "--settle-steps",
                "basin_steps" => "--basin-steps",
                "basin_tol_mps" => "--basin-tolerance",
                "spread_duration_s" => "--duration",
                "preset" => "--preset",
                _ => "stability",
            };
            CliError::Flag { flag, message }
        }
        e => CliError::input("stability: ", e),
    })?;
    let json = serde_json::to_value(&report)?;
    let mut written = None;
    if let Some(dir) = &a.out {
        let s = Staged::begin(
            dir,
            "stability",
            &["stability.json", "return_map.png", "floquet.png"],
        )?;
        let mut files = Vec::new();
        analysis_figures::return_map(&s.dir().join("return_map.png"), &report)?;
        files.push(s.final_path("return_map.png"));
        if !report.floquet.is_empty()
            || report
                .two_step
                .as_ref()
                .is_some_and(|t| !t.floquet.is_empty())
        {
            analysis_figures::floquet(&s.dir().join("floquet.png"), &report)?;
            files.push(s.final_path("floquet.png"));
        }
        output::write_file(
            s.dir(),
            "stability.json",
            (serde_json::to_string_pretty(&json)? + "\n").as_bytes(),
        )?;
        files.insert(0, s.final_path("stability.json"));
        s.commit()?;
        written = Some(files);
    }
    super::print_report(json, written, t0)
}
