//! `biped sweep`: a robustness sweep on all cores (rayon), or one shard of it for a cluster
//! engine, and `biped sweep merge` of shard outputs.
//!
//! Files in `--out DIR`:
//! - `results.jsonl`: one row per run, in run order (`biped_core::sweep::RunRow`);
//! - `sweep.json`: the expanded definition, its fingerprint and which shard the rows are;
//! - `cells.csv` and `map.png`: per-cell aggregates and the map, for a complete sweep only
//!   (a single process, or a merge), computed from the rows as `results.jsonl` holds them.
//!
//! Every file is written to a temporary name and renamed, so a retried shard rewrites the same
//! bytes and a killed one leaves no half-written file behind.

use super::{preset_arg, CliError};
use crate::sweep_map;
use biped_core::preset::fragment;
use biped_core::sweep::{
    AxisDef, CellStats, Cells, Metric, RunRow, SeedsDef, Sweep, SweepDef, TieDef, FALL_KINDS,
};
use std::fmt::Write as _;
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
    /// Merge shard outputs into exactly the files a single-process sweep writes.
    Merge(MergeArgs),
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
    /// distance, time_to_fall, slip).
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
    /// Output directory.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
struct MergeArgs {
    /// Output directory of the merged sweep.
    #[arg(long)]
    out: PathBuf,
    /// The metric map.png is coloured by.
    #[arg(long, default_value = "success")]
    metric: String,
    /// The shard directories (each written by `biped sweep --shard I/N`).
    #[arg(required = true, value_name = "SHARD_DIR")]
    dirs: Vec<PathBuf>,
}

pub fn run(a: SweepArgs) -> Result<(), CliError> {
    match a.sub {
        Some(SweepSub::Merge(m)) => merge(m),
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
    let bad = |m: String| CliError(format!("--shard: {m}"));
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
            return Err(CliError(
                "--shards N needs the shard index from the environment (JOB_COMPLETION_INDEX or SLURM_ARRAY_TASK_ID), or use --shard I/N".into(),
            ));
        };
        return Ok(Some((int("JOB_COMPLETION_INDEX", &i)?, n)));
    }
    Ok(None)
}

fn sweep(a: RunArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let out = a.out.clone().expect("clap requires --out");
    let metric = Metric::by_name(&a.metric).map_err(|e| CliError(format!("--metric: {e}")))?;
    let base = preset_arg::resolve(&a.preset, &a.set)?;
    let def = SweepDef {
        preset: Some(fragment(&base)),
        axes: a
            .axis
            .iter()
            .map(|t| AxisDef::parse(t))
            .collect::<Result<_, _>>()
            .map_err(|e| CliError(format!("--axis {e}")))?,
        seeds: a
            .seeds
            .as_deref()
            .map(SeedsDef::parse)
            .transpose()
            .map_err(|e| CliError(format!("--{e}")))?,
        duration: a.duration.or(base.until),
        tolerance: a.tolerance,
        metric: None,
        ties: a
            .tie
            .iter()
            .map(|t| TieDef::parse(t))
            .collect::<Result<_, _>>()
            .map_err(|e| CliError(format!("--tie {e}")))?,
    };
    let sweep = Sweep::new(&def).map_err(|e| CliError(format!("sweep: {e}")))?;
    let shard = shard_of(a.shard.as_deref(), a.shards, |k| std::env::var(k).ok())?;
    let runs: Vec<usize> = match shard {
        Some((i, n)) => sweep.shard(i, n).map_err(|e| CliError(format!("--{e}")))?,
        None => (0..sweep.runs()).collect(),
    };
    let jobs = match a.jobs {
        Some(0) => return Err(CliError("--jobs: N = 0: give at least one thread".into())),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    std::fs::create_dir_all(&out)
        .map_err(|e| CliError(format!("cannot create {}: {e}", out.display())))?;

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
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError(format!("cannot start {jobs} threads: {e}")))?;
    // Each thread walks batches (biped_core::batch) taking runs from one shared queue, so the
    // threads stay busy to the end; the lines are put back in run order.
    let queue = std::sync::atomic::AtomicUsize::new(0);
    let parts: Vec<Vec<(usize, String)>> = pool.broadcast(|_| {
        let mut mine = Vec::new();
        sweep.run_stream(
            || {
                let k = queue.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                runs.get(k).map(|&r| (k, r))
            },
            |k, row| {
                mine.push((k, row_line(&row)));
                if let Some(pb) = &progress {
                    pb.inc(1);
                }
            },
        );
        mine
    });
    let mut lines = vec![String::new(); runs.len()];
    for (k, line) in parts.into_iter().flatten() {
        lines[k] = line;
    }
    if let Some(pb) = progress {
        pb.finish_and_clear();
    }
    let rows = parse_rows(&lines, Path::new("results.jsonl"))?;
    let mut files = vec![write_results(&out, &lines)?];
    files.push(write_info(&out, &sweep, shard)?);
    if shard.is_none() {
        files.extend(write_complete(&out, &sweep, rows.iter().cloned(), metric)?);
    } else {
        // A shard directory holds rows only; a complete sweep's files from an earlier run
        // there would not describe them.
        for f in ["cells.csv", "map.png"] {
            let _ = std::fs::remove_file(out.join(f));
        }
    }
    let valid = rows.iter().filter(|r| r.outcome.valid).count();
    let successes = rows.iter().filter(|r| r.outcome.success).count();
    let summary = serde_json::json!({
        "runs": sweep.runs(),
        "runs_written": rows.len(),
        "cells": sweep.cells(),
        "valid": valid,
        "successes": successes,
        "success_fraction": (valid > 0).then(|| successes as f64 / valid as f64),
        "wall_s": t0.elapsed().as_secs_f64(),
        "jobs": jobs,
        "shard": shard.map(|(i, n)| format!("{i}/{n}")),
        "fingerprint": sweep.fingerprint(),
        "out": out.display().to_string(),
        "files": files,
    });
    println!("{summary}");
    Ok(())
}

/// A row as `results.jsonl` holds it (one line, no trailing newline).
fn row_line(r: &RunRow) -> String {
    serde_json::to_string(r).expect("a row serialises")
}

fn parse_rows(lines: &[String], from: &Path) -> Result<Vec<RunRow>, CliError> {
    lines
        .iter()
        .enumerate()
        .map(|(i, l)| {
            serde_json::from_str::<RunRow>(l).map_err(|e| {
                CliError(format!(
                    "{} line {}: not a sweep row: {e}",
                    from.display(),
                    i + 1
                ))
            })
        })
        .collect()
}

/// Writes `name` in `dir` through a temporary file and a rename.
fn write_atomic(dir: &Path, name: &str, bytes: &[u8]) -> Result<String, CliError> {
    let path = dir.join(name);
    let tmp = dir.join(format!(".{name}.tmp"));
    std::fs::write(&tmp, bytes)
        .and_then(|_| std::fs::rename(&tmp, &path))
        .map_err(|e| CliError(format!("cannot write {}: {e}", path.display())))?;
    Ok(path.display().to_string())
}

fn write_results(dir: &Path, lines: &[String]) -> Result<String, CliError> {
    let mut text = String::with_capacity(lines.iter().map(|l| l.len() + 1).sum());
    for l in lines {
        text.push_str(l);
        text.push('\n');
    }
    write_atomic(dir, "results.jsonl", text.as_bytes())
}

fn write_info(
    dir: &Path,
    sweep: &Sweep,
    shard: Option<(usize, usize)>,
) -> Result<String, CliError> {
    let mut v = serde_json::to_value(sweep.info())?;
    if let Some(o) = v.as_object_mut() {
        o.insert(
            "shard".into(),
            match shard {
                Some((i, n)) => serde_json::json!({ "index": i, "count": n }),
                None => serde_json::Value::Null,
            },
        );
    }
    write_atomic(
        dir,
        "sweep.json",
        (serde_json::to_string_pretty(&v)? + "\n").as_bytes(),
    )
}

/// `cells.csv` and `map.png` of a complete sweep, from its rows.
fn write_complete(
    dir: &Path,
    sweep: &Sweep,
    rows: impl Iterator<Item = RunRow>,
    metric: &Metric,
) -> Result<Vec<String>, CliError> {
    let mut cells = Cells::new(sweep);
    for r in rows {
        cells.add(sweep, r);
    }
    let csv = write_atomic(dir, "cells.csv", cells_csv(sweep, &cells).as_bytes())?;
    let png_path = dir.join("map.png");
    let tmp = dir.join(".map.png.tmp.png");
    sweep_map::write(&tmp, sweep, &cells, metric).map_err(CliError)?;
    std::fs::rename(&tmp, &png_path)
        .map_err(|e| CliError(format!("cannot write {}: {e}", png_path.display())))?;
    Ok(vec![csv, png_path.display().to_string()])
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x}")).unwrap_or_default()
}

/// One row per cell: its axis values, counts, success rate and the metrics' aggregates.
pub fn cells_csv(sweep: &Sweep, cells: &Cells) -> String {
    let mut s = String::from("cell");
    for a in sweep.axes() {
        let _ = write!(s, ",{}", a.param.key);
    }
    s.push_str(",runs,valid,successes,success_rate,falls");
    for k in FALL_KINDS {
        let _ = write!(s, ",falls_{k}");
    }
    s.push_str(",msm_error_mean_mps,msm_error_max_mps,fy_max_n,torso_max_rad,rebounds_mean,distance_mean_m,time_to_fall_mean_s,slip_mean_s,trace_hash,link,error\n");
    for c in 0..sweep.cells() {
        let idx = sweep.cell_index(c);
        let _ = write!(s, "{c}");
        for (a, i) in sweep.axes().iter().zip(&idx) {
            let _ = write!(s, ",{}", a.label(*i));
        }
        match cells.stats(c) {
            Some(st) => write_stats(&mut s, st),
            None => s.push_str(&",".repeat(5 + FALL_KINDS.len() + 11)),
        }
        s.push('\n');
    }
    s
}

fn write_stats(s: &mut String, st: &CellStats) {
    let _ = write!(
        s,
        ",{},{},{},{},{}",
        st.runs,
        st.valid,
        st.successes,
        opt(st.success_rate),
        st.falls
    );
    for n in st.falls_by_kind {
        let _ = write!(s, ",{n}");
    }
    let _ = write!(
        s,
        ",{},{},{},{},{},{},{},{},{},{},{}",
        opt(st.msm_error_mean),
        opt(st.msm_error_max),
        opt(st.fy_max),
        opt(st.torso_max),
        opt(st.rebounds_mean),
        opt(st.distance_mean),
        opt(st.time_to_fall_mean),
        opt(st.slip_mean),
        st.trace_hash.clone().unwrap_or_default(),
        st.link,
        csv_text(st.error.as_deref().unwrap_or(""))
    );
}

/// A CSV field: quoted when it holds a comma or a quote.
fn csv_text(t: &str) -> String {
    if t.contains([',', '"', '\n']) {
        format!("\"{}\"", t.replace('"', "\"\"").replace('\n', " "))
    } else {
        t.to_string()
    }
}

/// What a shard directory's `sweep.json` says.
struct ShardDir {
    dir: PathBuf,
    fingerprint: String,
    definition: SweepDef,
    shard: Option<(usize, usize)>,
}

fn read_shard_dir(dir: &Path) -> Result<ShardDir, CliError> {
    let p = dir.join("sweep.json");
    let text = std::fs::read_to_string(&p).map_err(|e| {
        CliError(format!(
            "{}: cannot read ({e}); is it a sweep's output directory?",
            p.display()
        ))
    })?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| CliError(format!("{}: not JSON: {e}", p.display())))?;
    let bad = |what: &str| CliError(format!("{}: no valid {what}", p.display()));
    let fingerprint = v["fingerprint"]
        .as_str()
        .ok_or_else(|| bad("fingerprint"))?
        .to_string();
    let definition: SweepDef = serde_json::from_value(v["definition"].clone())
        .map_err(|e| CliError(format!("{}: definition: {e}", p.display())))?;
    let shard = match &v["shard"] {
        serde_json::Value::Null => None,
        s => Some((
            s["index"].as_u64().ok_or_else(|| bad("shard.index"))? as usize,
            s["count"].as_u64().ok_or_else(|| bad("shard.count"))? as usize,
        )),
    };
    Ok(ShardDir {
        dir: dir.to_path_buf(),
        fingerprint,
        definition,
        shard,
    })
}

fn merge(a: MergeArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let metric = Metric::by_name(&a.metric).map_err(|e| CliError(format!("--metric: {e}")))?;
    let shards = a
        .dirs
        .iter()
        .map(|d| read_shard_dir(d))
        .collect::<Result<Vec<_>, _>>()?;
    let first = &shards[0];
    for s in &shards[1..] {
        if s.fingerprint != first.fingerprint {
            return Err(CliError(format!(
                "{} is from another sweep (fingerprint {}, {} has {})",
                s.dir.display(),
                s.fingerprint,
                first.dir.display(),
                first.fingerprint
            )));
        }
    }
    let sweep = Sweep::new(&first.definition)
        .map_err(|e| CliError(format!("{}: sweep.json: {e}", first.dir.display())))?;
    if sweep.fingerprint() != first.fingerprint {
        return Err(CliError(format!(
            "{}: sweep.json's definition gives fingerprint {}, not the {} it records (written by another version of biped?)",
            first.dir.display(),
            sweep.fingerprint(),
            first.fingerprint
        )));
    }
    let count = first.shard.map_or(1, |s| s.1);
    let mut seen = vec![None::<&Path>; count];
    for s in &shards {
        let (i, n) = s.shard.unwrap_or((0, 1));
        if n != count {
            return Err(CliError(format!(
                "{} is shard {i} of {n}, {} one of {count}: shards of one split only",
                s.dir.display(),
                first.dir.display()
            )));
        }
        if let Some(other) = seen[i] {
            return Err(CliError(format!(
                "shard {i}/{count} given twice ({} and {})",
                other.display(),
                s.dir.display()
            )));
        }
        seen[i] = Some(&s.dir);
    }
    let missing: Vec<String> = (0..count)
        .filter(|i| seen[*i].is_none())
        .map(|i| i.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(CliError(format!(
            "missing shard(s) {} of {count}",
            missing.join(", ")
        )));
    }
    let mut lines: Vec<Option<(String, RunRow)>> = vec![None; sweep.runs()];
    for s in &shards {
        let path = s.dir.join("results.jsonl");
        let text = std::fs::read_to_string(&path)
            .map_err(|e| CliError(format!("{}: cannot read ({e})", path.display())))?;
        let (i, n) = s.shard.unwrap_or((0, 1));
        let expected = sweep.shard(i, n).map_err(|e| CliError(e.to_string()))?;
        let mut got = 0;
        for (k, l) in text.lines().enumerate() {
            let row: RunRow = serde_json::from_str(l).map_err(|e| {
                CliError(format!(
                    "{} line {}: not a sweep row: {e}",
                    path.display(),
                    k + 1
                ))
            })?;
            let r = row.run;
            if r >= sweep.runs() || r % n != i {
                return Err(CliError(format!(
                    "{} line {}: run {r} does not belong to shard {i}/{n}",
                    path.display(),
                    k + 1
                )));
            }
            if lines[r].is_some() {
                return Err(CliError(format!(
                    "{}: run {r} appears twice",
                    path.display()
                )));
            }
            lines[r] = Some((l.to_string(), row));
            got += 1;
        }
        if got != expected.len() {
            return Err(CliError(format!(
                "{}: {got} rows, shard {i}/{n} has {} runs (an unfinished shard?)",
                path.display(),
                expected.len()
            )));
        }
    }
    let (texts, rows): (Vec<String>, Vec<RunRow>) = lines.into_iter().flatten().unzip();
    std::fs::create_dir_all(&a.out)
        .map_err(|e| CliError(format!("cannot create {}: {e}", a.out.display())))?;
    let mut files = vec![write_results(&a.out, &texts)?];
    files.push(write_info(&a.out, &sweep, None)?);
    let valid = rows.iter().filter(|r| r.outcome.valid).count();
    let successes = rows.iter().filter(|r| r.outcome.success).count();
    files.extend(write_complete(&a.out, &sweep, rows.into_iter(), metric)?);
    let summary = serde_json::json!({
        "runs": sweep.runs(),
        "runs_written": texts.len(),
        "cells": sweep.cells(),
        "valid": valid,
        "successes": successes,
        "success_fraction": (valid > 0).then(|| successes as f64 / valid as f64),
        "wall_s": t0.elapsed().as_secs_f64(),
        "shards": count,
        "fingerprint": sweep.fingerprint(),
        "out": a.out.display().to_string(),
        "files": files,
    });
    println!("{summary}");
    Ok(())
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
