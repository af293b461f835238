//! `biped sweep`: a robustness sweep on all cores (rayon), or one shard of it for a cluster
//! engine, and `biped sweep merge` of shard outputs.
//!
//! Files in `--out DIR`:
//! - `results.jsonl`: one row per run, in run order (`biped_core::sweep::RunRow`);
//! - `sweep.json`: the expanded definition, its fingerprint and which shard the rows are;
//! - `cells.csv` and `map.png`: per-cell aggregates and the map, for a complete sweep only
//!   (a single process, or a merge), computed from the rows as `results.jsonl` holds them.
//!
//! The rows stream into `results.jsonl` as runs finish (in run order, whatever thread ran
//! what), inside a staging directory beside `--out` that replaces it when the sweep is done
//! (`output::Staged`); a killed sweep leaves `--out` as it was, and `--resume` continues the
//! staged rows to the same bytes an uninterrupted sweep writes. `cells.csv` and `map.png` are
//! derived from the finished `results.jsonl` in one pass (`sweep_files::derive`).

use super::error::{CliError, ShardProblem};
use super::output::{self, check_space, Journal, Staged};
use super::sweep_files::{self, parse_row, read_info, row_line, SWEEP_FILES};
use super::{merge_cmd, ordered, preset_arg};
use biped_core::preset::fragment;
use biped_core::sweep::{AxisDef, Metric, SeedsDef, Sweep, SweepDef, TieDef};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    sub: Option<SweepSub>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(clap::Subcommand, Debug)]
enum SweepSub {
    /// Merge shard outputs into exactly the files a single-process sweep writes (every shard
    /// and row checked first; nothing is written if one is refused).
    Merge(merge_cmd::MergeArgs),
}

#[derive(clap::Args, Debug)]
struct RunArgs {
    /// The base: a built-in preset or a share link / its fragment.
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Override a parameter of the base, KEY=VALUE (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// An axis: KEY=LO:HI:N (N values, ends included; add :log or :lin to choose the spacing)
    /// or KEY=V1,V2,… (repeatable, up to 3; the last varies fastest).
    #[arg(long = "axis", value_name = "KEY=LO:HI:N", required = true)]
    axis: Vec<String>,
    /// Make KEY follow OTHER in every run, KEY=OTHER (repeatable): `--tie kt=kn --tie dtan=dn`
    /// carries the ground's tangential constants with normal-constant axes.
    #[arg(long = "tie", value_name = "KEY=OTHER")]
    tie: Vec<String>,
    /// Seeds of random-step terrain: N (seeds 1..N) or a list S1,S2,… (other terrains: one run
    /// per cell).
    #[arg(long)]
    seeds: Option<String>,
    /// Length of every run, s (default: the link's stop time, else 20).
    #[arg(long, allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Success tolerance on the mean MSM speed, m/s.
    #[arg(long, allow_negative_numbers = true)]
    tolerance: Option<f64>,
    /// The metric map.png is coloured by (success, msm_error, peak_fy, torso, rebounds,
    /// distance, time_to_fall, slip, cot).
    #[arg(long, default_value = "success")]
    metric: String,
    /// Worker threads (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only shard I of N (0-based); default from SLURM_ARRAY_TASK_ID/_COUNT, or from
    /// JOB_COMPLETION_INDEX with --shards.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// The number of shards, with the index from the environment (Kubernetes Indexed Jobs:
    /// JOB_COMPLETION_INDEX; Slurm: SLURM_ARRAY_TASK_ID).
    #[arg(long, value_name = "N")]
    shards: Option<usize>,
    /// Output directory (replaced as a whole when the sweep is done).
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// Continue the interrupted sweep of --out (the same definition and shard) from its last
    /// complete row, instead of starting afresh.
    #[arg(long)]
    resume: bool,
}

pub fn run(a: SweepArgs) -> Result<(), CliError> {
    match a.sub {
        Some(SweepSub::Merge(m)) => merge_cmd::merge(m),
        None => sweep(a.run),
    }
}

/// Which shard this process runs: `--shard`, else Slurm's array variables, else
/// `JOB_COMPLETION_INDEX` with `--shards`; `None` for the whole sweep.
fn shard_of(
    shard: Option<&str>,
    shards: Option<usize>,
    env: impl Fn(&str) -> Option<String>,
) -> Result<Option<(usize, usize)>, CliError> {
    let bad = |m: String| CliError::flag("--shard", m);
    let int = |name: &str, v: &str| {
        v.trim()
            .parse::<usize>()
            .map_err(|_| bad(format!("{name} '{v}' is not a whole number ≥ 0")))
    };
    if let Some(s) = shard {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| bad(format!("'{s}' is not I/N")))?;
        return Ok(Some((int("I", i)?, int("N", n)?)));
    }
    if let (Some(id), count) = (env("SLURM_ARRAY_TASK_ID"), env("SLURM_ARRAY_TASK_COUNT")) {
        let min = env("SLURM_ARRAY_TASK_MIN")
            .map(|m| int("SLURM_ARRAY_TASK_MIN", &m))
            .transpose()?
            .unwrap_or(0);
        let id = int("SLURM_ARRAY_TASK_ID", &id)?;
        let n = match (shards, count) {
            (Some(n), _) => n,
            (None, Some(c)) => int("SLURM_ARRAY_TASK_COUNT", &c)?,
            (None, None) => {
                return Err(bad(
                    "SLURM_ARRAY_TASK_ID is set but not the count: give --shards N".into(),
                ))
            }
        };
        let i = id.checked_sub(min).ok_or_else(|| {
            bad(format!(
                "SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}"
            ))
        })?;
        return Ok(Some((i, n)));
    }
    if let Some(n) = shards {
        let Some(i) = env("JOB_COMPLETION_INDEX") else {
            return Err(CliError::Usage(
                "--shards N needs the shard index from the environment (JOB_COMPLETION_INDEX or SLURM_ARRAY_TASK_ID), or use --shard I/N",
            ));
        };
        return Ok(Some((int("JOB_COMPLETION_INDEX", &i)?, n)));
    }
    Ok(None)
}

/// Bytes a row of `results.jsonl` takes, about (1.0–1.2 kB measured; errs high).
const ROW_BYTES: u64 = 1_600;
/// Bytes a line of `cells.csv` takes, about.
const CELL_BYTES: u64 = 500;
/// Room for `map.png` and `sweep.json`.
const FIXED_BYTES: u64 = 4_000_000;

/// The definition from the flags.
fn definition(a: &RunArgs) -> Result<(Sweep, Metric), CliError> {
    let metric = *Metric::by_name(&a.metric)?;
    let base = preset_arg::resolve(&a.preset, &a.set)?;
    let def = SweepDef {
        preset: Some(fragment(&base)),
        axes: a
            .axis
            .iter()
            .map(|t| AxisDef::parse(t))
            .collect::<Result<_, _>>()
            .map_err(|e| CliError::input("--axis ", e))?,
        seeds: a
            .seeds
            .as_deref()
            .map(SeedsDef::parse)
            .transpose()
            .map_err(|e| CliError::input("--", e))?,
        duration: a.duration.or(base.until),
        tolerance: a.tolerance,
        metric: None,
        ties: a
            .tie
            .iter()
            .map(|t| TieDef::parse(t))
            .collect::<Result<_, _>>()
            .map_err(|e| CliError::input("--tie ", e))?,
    };
    let sweep = Sweep::new(&def).map_err(|e| CliError::input("sweep: ", e))?;
    Ok((sweep, metric))
}

fn sweep(a: RunArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let out = a
        .out
        .clone()
        .ok_or(CliError::Usage("--out DIR is required"))?;
    let (sweep, metric) = definition(&a)?;
    let shard = shard_of(a.shard.as_deref(), a.shards, |k| std::env::var(k).ok())?;
    let runs: Vec<usize> = match shard {
        Some((i, n)) => sweep.shard(i, n).map_err(|e| CliError::input("--", e))?,
        None => (0..sweep.runs()).collect(),
    };
    let jobs = super::jobs(a.jobs)?;
    let complete = shard.is_none().then_some(&metric);
    let need = runs.len() as u64 * ROW_BYTES
        + complete.map_or(0, |_| sweep.cells() as u64 * CELL_BYTES)
        + FIXED_BYTES;
    check_space(&out, need, format!("{} rows of results.jsonl", runs.len()))?;
    if a.resume {
        if let Some(done) = already_done(&out, &sweep, shard, &runs, complete)? {
            return report(&sweep, shard, jobs, &out, done, runs.len(), t0);
        }
    } else if output::staging_path(&out).is_dir() {
        super::notice(&format!(
            "discarding the interrupted sweep in {} (continue one with --resume)",
            output::staging_path(&out).display()
        ));
    }
    let (mut staged, found) = if a.resume {
        Staged::resume(&out, "sweep", SWEEP_FILES)?
    } else {
        (Staged::begin(&out, "sweep", SWEEP_FILES)?, false)
    };
    let dir = staged.dir().to_path_buf();
    if found && dir.join("sweep.json").exists() {
        let info = read_info(&dir)?;
        let theirs = (!info.whole).then_some((info.shard.0 as usize, info.shard.1 as usize));
        if info.sweep.fingerprint() != sweep.fingerprint() || theirs != shard {
            return Err(CliError::shard(
                dir.join("sweep.json"),
                None,
                ShardProblem::OtherSweep {
                    found: format!("{}, shard {theirs:?}", info.sweep.fingerprint()),
                    expected: format!("{}, shard {shard:?}", sweep.fingerprint()),
                },
            ));
        }
    } else {
        sweep_files::write_info(&dir, &sweep, shard)?;
    }
    let results = dir.join("results.jsonl");
    let mut journal = Journal::open(&results, |n, line| {
        let row = parse_row(&sweep, &results, n, line)?;
        match runs.get(n - 1) {
            Some(&r) if r == row.run => Ok(()),
            expected => Err(order_error(&results, n, row.run, expected, shard)),
        }
    })?;
    let done = journal.lines();
    staged.keep_on_failure();
    run_rows(&sweep, &runs[done..], jobs, &mut journal).map_err(|e| CliError::Interrupted {
        source: Box::new(e),
        dir: out.clone(),
    })?;
    journal.finish()?;
    let (counts, derived) = sweep_files::derive(&dir, &sweep, &runs, complete)?;
    staged.commit()?;
    let mut files: Vec<&str> = vec!["results.jsonl", "sweep.json"];
    files.extend(derived);
    let mut v = summary(&sweep, shard, jobs, &out, &counts, t0);
    v["files"] = files
        .iter()
        .map(|f| out.join(f).display().to_string())
        .collect::<Vec<_>>()
        .into();
    v["resumed_runs"] = done.into();
    output::print_json(&v)
}

/// The runs walked on `jobs` threads, their rows appended to the journal in run order.
fn run_rows(
    sweep: &Sweep,
    runs: &[usize],
    jobs: usize,
    journal: &mut Journal,
) -> Result<(), CliError> {
    let progress = std::io::stderr().is_terminal().then(|| {
        let pb = indicatif::ProgressBar::new(runs.len() as u64);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} sweep [{bar:30}] {pos}/{len} runs ({per_sec}, {eta} left)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        pb
    });
    // Each thread walks its runs in batches (biped_core::batch), taking them from the shared
    // queue as lanes free up; the rows come back in run order.
    let result = ordered::run_ordered_stream(
        runs,
        jobs,
        |next, put| sweep.run_stream(next, put),
        |_, row| {
            // Each row to the file system as it comes (one write per run, which takes
            // milliseconds at least): a kill loses no finished run.
            journal.append(&row_line(&row)?)?;
            journal.flush()?;
            if let Some(pb) = &progress {
                pb.inc(1);
            }
            Ok(())
        },
    );
    if let Some(pb) = progress {
        pb.finish_and_clear();
    }
    result
}

fn order_error(
    path: &Path,
    n: usize,
    found: usize,
    expected: Option<&usize>,
    shard: Option<(usize, usize)>,
) -> CliError {
    let (index, count) = shard.unwrap_or((0, 1));
    let problem = match expected {
        Some(&expected) => ShardProblem::Order {
            found,
            expected,
            index,
            count,
        },
        None => ShardProblem::Extra {
            found,
            index,
            count,
        },
    };
    CliError::shard(path, Some(n), problem)
}

/// With `--resume` and no interrupted sweep: `--out` already holding this sweep, complete,
/// gives its counts (nothing is run or written).
fn already_done(
    out: &Path,
    sweep: &Sweep,
    shard: Option<(usize, usize)>,
    runs: &[usize],
    complete: Option<&Metric>,
) -> Result<Option<sweep_files::Counts>, CliError> {
    if output::staging_path(out).is_dir() || !out.join("sweep.json").is_file() {
        return Ok(None);
    }
    let Ok(info) = read_info(out) else {
        return Ok(None);
    };
    let theirs = (!info.whole).then_some((info.shard.0 as usize, info.shard.1 as usize));
    if info.sweep.fingerprint() != sweep.fingerprint() || theirs != shard {
        return Ok(None);
    }
    if complete.is_some() && !SWEEP_FILES.iter().all(|f| out.join(f).is_file()) {
        return Ok(None);
    }
    let (counts, _) = sweep_files::derive(out, sweep, runs, None)?;
    Ok((counts.rows == runs.len()).then_some(counts))
}

/// The report of a sweep already complete in `out`.
fn report(
    sweep: &Sweep,
    shard: Option<(usize, usize)>,
    jobs: usize,
    out: &Path,
    counts: sweep_files::Counts,
    runs: usize,
    t0: Instant,
) -> Result<(), CliError> {
    super::notice(&format!(
        "nothing to resume: {} holds this sweep's {runs} runs",
        out.display()
    ));
    let mut v = summary(sweep, shard, jobs, out, &counts, t0);
    let names: &[&str] = if shard.is_some() {
        &SWEEP_FILES[..2]
    } else {
        SWEEP_FILES
    };
    v["files"] = names
        .iter()
        .map(|f| out.join(f).display().to_string())
        .collect::<Vec<_>>()
        .into();
    v["resumed_runs"] = runs.into();
    output::print_json(&v)
}

/// The report's numbers (files added by the caller).
fn summary(
    sweep: &Sweep,
    shard: Option<(usize, usize)>,
    jobs: usize,
    out: &Path,
    c: &sweep_files::Counts,
    t0: Instant,
) -> serde_json::Value {
    serde_json::json!({
        "runs": sweep.runs(),
        "runs_written": c.rows,
        "cells": sweep.cells(),
        "valid": c.valid,
        "successes": c.successes,
        "success_fraction": (c.valid > 0).then(|| c.successes as f64 / c.valid as f64),
        "wall_s": t0.elapsed().as_secs_f64(),
        "jobs": jobs,
        "shard": shard.map(|(i, n)| format!("{i}/{n}")),
        "fingerprint": sweep.fingerprint(),
        "out": out.display().to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::shard_of;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn shard_comes_from_the_flag_slurm_or_kubernetes() {
        assert_eq!(shard_of(None, None, env(&[])).unwrap(), None);
        assert_eq!(shard_of(Some("2/5"), None, env(&[])).unwrap(), Some((2, 5)));
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(shard_of(None, None, env(&slurm)).unwrap(), Some((3, 4)));
        let slurm1 = [
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ];
        assert_eq!(shard_of(None, None, env(&slurm1)).unwrap(), Some((0, 4)));
        let k8s = [("JOB_COMPLETION_INDEX", "6")];
        assert_eq!(shard_of(None, Some(8), env(&k8s)).unwrap(), Some((6, 8)));
        assert!(shard_of(None, Some(8), env(&[])).is_err());
        assert!(shard_of(Some("x/2"), None, env(&[])).is_err());
        // The flag wins over the environment.
        assert_eq!(
            shard_of(Some("0/1"), None, env(&slurm)).unwrap(),
            Some((0, 1))
        );
    }
}
