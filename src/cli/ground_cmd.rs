//! `biped ground`: section 4's table over the ground's K_n × D_n (`biped_core::analysis::ground`)
//! — a sweep with `kt`, `dtan` tied to `kn`, `dn`, each cell with its static penetration,
//! damping ratio and landing restitution, and the generalisation cases on every sensible ground
//! that meets the table. One JSON object on stdout; with `--out`, `results.jsonl` (the sweep's
//! rows), `ground.csv`, `ground.json` and `ground.png`.

use super::output::{self, Staged};
use super::{preset_arg, CliError};
use crate::analysis_figures;
use biped_core::analysis::ground::{self, Generalisation, GroundCell, GroundGrid};
use biped_core::preset::fragment;
use biped_core::run;
use biped_core::sweep::Sweep;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct GroundArgs {
    /// The base: a built-in preset or a share link / its fragment (its ground is replaced).
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Override a parameter of the base, KEY=VALUE (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// K_n (= K_t) axis, LO:HI:N on a log scale, N/m^1.5.
    #[arg(long, default_value = "1e5:1e8:13")]
    kn: String,
    /// D_n (= D_t) axis, LO:HI:N on a log scale, N·s/m^1.5.
    #[arg(long, default_value = "1e3:1e6:13")]
    dn: String,
    /// Do not run the generalisation cases on the grounds that meet the table.
    #[arg(long)]
    no_generalise: bool,
    /// Worker threads (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Output directory.
    #[arg(long)]
    out: Option<PathBuf>,
}

fn axis(flag: &'static str, t: &str) -> Result<(f64, f64, u64), CliError> {
    let bad = || {
        CliError::flag(
            flag,
            format!("'{t}' is not LO:HI:N with 0 < LO < HI and N ≥ 2"),
        )
    };
    let f: Vec<&str> = t.split(':').map(str::trim).collect();
    if f.len() != 3 {
        return Err(bad());
    }
    let lo: f64 = f[0].parse().map_err(|_| bad())?;
    let hi: f64 = f[1].parse().map_err(|_| bad())?;
    let n: u64 = f[2].parse().map_err(|_| bad())?;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo && n >= 2) {
        return Err(bad());
    }
    Ok((lo, hi, n))
}

pub fn run(a: GroundArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let mut base = preset_arg::resolve(&a.preset, &a.set)?;
    base.until = None;
    if !base.events.is_empty() {
        return Err(CliError::Usage(
            "--preset: the ground study runs section 4's table; remove the timed events (e=…)",
        ));
    }
    let grid = GroundGrid {
        kn: axis("--kn", &a.kn)?,
        dn: axis("--dn", &a.dn)?,
    };
    let sweep = Sweep::new(&ground::sweep_def(&fragment(&base), &grid))
        .map_err(|e| CliError::input("ground: ", e))?;
    let td = ground::touchdown(&base, ground::TABLE_DURATION_S)
        .map_err(|e| CliError::input("ground: ", e))?;
    let pool = super::thread_pool(a.jobs)?;
    let progress = std::io::stderr().is_terminal().then(|| {
        indicatif::ProgressBar::new(sweep.runs() as u64).with_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} ground [{bar:30}] {pos}/{len} runs ({eta} left)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        )
    });
    let rows: Vec<_> = pool.install(|| {
        (0..sweep.runs())
            .into_par_iter()
            .map(|r| {
                let row = sweep.run(r);
                if let Some(pb) = &progress {
                    pb.inc(1);
                }
                row
            })
            .collect()
    });
    if let Some(pb) = progress {
        pb.finish_and_clear();
    }
    let cells: Vec<GroundCell> = rows
        .iter()
        .map(|row| ground::cell(row, &sweep.preset(row.run), &td))
        .collect();
    // The generalisation cases on every sensible ground that meets the table.
    let chosen: Vec<usize> = if a.no_generalise {
        Vec::new()
    } else {
        (0..cells.len())
            .filter(|&i| cells[i].sensible && cells[i].table.as_ref().is_some_and(|t| t.all))
            .collect()
    };
    let generalisation: Vec<(usize, Generalisation)> = pool.install(|| {
        chosen
            .par_iter()
            .map(|&i| generalise(&cells[i]).map(|g| (i, g)))
            .collect::<Result<Vec<_>, CliError>>()
    })?;
    let summary = ground::summarise(&base, &grid, &td, &cells, &generalisation);
    let json = serde_json::to_value(&summary)?;
    let mut written = None;
    if let Some(dir) = &a.out {
        let s = Staged::begin(dir, "ground", GROUND_FILES)?;
        let mut files = Vec::new();
        let mut write = |name: &str, bytes: &[u8]| -> Result<(), CliError> {
            output::write_file(s.dir(), name, bytes)?;
            files.push(s.final_path(name));
            Ok(())
        };
        let mut jsonl = String::new();
        for r in &rows {
            jsonl.push_str(&super::sweep_files::row_line(r)?);
            jsonl.push('\n');
        }
        write("results.jsonl", jsonl.as_bytes())?;
        write("ground.csv", csv(&cells).as_bytes())?;
        let full = serde_json::json!({ "summary": &summary, "cells": &cells });
        write(
            "ground.json",
            (serde_json::to_string_pretty(&full)? + "\n").as_bytes(),
        )?;
        analysis_figures::ground(&s.dir().join("ground.png"), &summary, &cells)?;
        files.push(s.final_path("ground.png"));
        s.commit()?;
        written = Some(files);
    }
    super::print_report(json, written, t0)
}

/// The generalisation cases (the README's, on the built-in presets whatever the base) on one
/// ground, one after the other: the grounds run in parallel.
fn generalise(c: &GroundCell) -> Result<Generalisation, CliError> {
    let cases = ground::generalisation_cases(c.kn, c.dn);
    let mut failures = Vec::new();
    for (case, sets) in &cases {
        let p = case
            .preset(sets)
            .map_err(|e| CliError::input(format!("ground: {}: ", case.name), e))?;
        let s = run::walk(&p, ground::TABLE_DURATION_S, |_| {})
            .map_err(|e| CliError::input(format!("ground: {}: ", case.name), e))?
            .summary();
        if let Some(why) = ground::generalisation_failure(&s, case.v_des) {
            failures.push(format!("{}: {why}", case.name));
        }
    }
    Ok(Generalisation {
        cases: cases.len(),
        passed: cases.len() - failures.len(),
        failures,
    })
}

/// Every name the ground study's `--out` holds.
const GROUND_FILES: &[&str] = &["results.jsonl", "ground.csv", "ground.json", "ground.png"];

fn csv(cells: &[GroundCell]) -> String {
    let mut s = String::from(
        "kn,dn,penetration_mm,damping_ratio,restitution,impact_peak_n,hertz_modulus_mpa,resolved,sensible,fell,steps,msm_mean_mps,msm_min_mps,msm_max_mps,torso_recent_rad,fy_max_n,tau_max_nm,rebounds,meets_table,failed,link\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
    for c in cells {
        let sm = c.summary.as_ref();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            c.kn,
            c.dn,
            c.penetration_mm,
            c.damping_ratio,
            c.impact.restitution,
            c.impact.peak_n,
            c.hertz_modulus_mpa,
            c.resolved,
            c.sensible,
            sm.map_or(String::new(), |s| s.fell.to_string()),
            sm.map_or(String::new(), |s| s.steps.to_string()),
            opt(sm.and_then(|s| s.msm_speed_mean_mps)),
            opt(sm.and_then(|s| s.msm_speed_min_mps)),
            opt(sm.and_then(|s| s.msm_speed_max_mps)),
            opt(sm.map(|s| s.torso_max_abs_recent_rad)),
            opt(sm.map(|s| s.fy_max_n)),
            opt(sm.map(|s| s.tau_max_abs_nm)),
            sm.map_or(String::new(), |s| s.rebounds.to_string()),
            c.table.as_ref().is_some_and(|t| t.all),
            c.table
                .as_ref()
                .map_or("invalid".to_string(), |t| t.failed.join(" ")),
            c.link
        );
    }
    s
}
