//! `biped sweep merge`: shard outputs joined into exactly the files a single-process sweep
//! writes. Every shard is checked before anything is written: its `sweep.json` (the definition
//! expands to the fingerprint recorded, the file is what biped writes for it, the shard index
//! and count can be), that all are shards of one split of one sweep, each once, none missing,
//! and every row of every `results.jsonl` (its checksum, its form, the fields the definition
//! fixes, the runs of its shard in order, as many as the shard has). A refusal names the file
//! and line. The rows are then interleaved in run order, a line at a time from each shard.

use super::error::{CliError, ShardProblem};
use super::output::{self, for_each_line, Journal, Staged};
use super::sweep_files::{self, parse_row, read_info, InfoFile, SWEEP_FILES};
use biped_core::sweep::{row_checksum, Metric, Sweep};
use std::collections::BTreeMap;
use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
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

/// Most missing shard indices a refusal lists.
const MISSING_LISTED: usize = 10;

pub fn merge(a: MergeArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let metric = *Metric::by_name(&a.metric)?;
    let shards = a
        .dirs
        .iter()
        .map(|d| read_info(d))
        .collect::<Result<Vec<_>, _>>()?;
    let count = check_split(&shards)?;
    let sweep = &shards[0].sweep;
    for s in &shards {
        check_rows(s)?;
    }
    let staged = Staged::begin(&a.out, "sweep merge", SWEEP_FILES)?;
    let dir = staged.dir().to_path_buf();
    interleave(&shards, &dir.join("results.jsonl"))?;
    sweep_files::write_info(&dir, sweep, None)?;
    let runs: Vec<usize> = (0..sweep.runs()).collect();
    let (counts, _) = sweep_files::derive(&dir, sweep, &runs, Some(&metric))?;
    staged.commit()?;
    let files: Vec<String> = SWEEP_FILES
        .iter()
        .map(|f| a.out.join(f).display().to_string())
        .collect();
    output::print_json(&serde_json::json!({
        "runs": sweep.runs(),
        "runs_written": counts.rows,
        "cells": sweep.cells(),
        "valid": counts.valid,
        "successes": counts.successes,
        "success_fraction": (counts.valid > 0).then(|| counts.successes as f64 / counts.valid as f64),
        "wall_s": t0.elapsed().as_secs_f64(),
        "shards": count,
        "fingerprint": sweep.fingerprint(),
        "out": a.out.display().to_string(),
        "files": files,
    }))
}

/// The shards are of one sweep, of one split, each once, none missing; returns the count.
fn check_split(shards: &[InfoFile]) -> Result<u64, CliError> {
    let first = &shards[0];
    let count = first.shard.1;
    let mut seen: BTreeMap<u64, &Path> = BTreeMap::new();
    for s in shards {
        if s.sweep.fingerprint() != first.sweep.fingerprint() {
            return Err(CliError::shard(
                s.dir.join("sweep.json"),
                None,
                ShardProblem::OtherSweep {
                    found: s.sweep.fingerprint(),
                    expected: format!(
                        "{}, that of {}",
                        first.sweep.fingerprint(),
                        first.dir.display()
                    ),
                },
            ));
        }
        let (i, n) = s.shard;
        if n != count {
            return Err(CliError::MixedSplits {
                dir: s.dir.clone(),
                index: i,
                count: n,
                first: first.dir.clone(),
                first_count: count,
            });
        }
        if let Some(other) = seen.insert(i, &s.dir) {
            return Err(CliError::ShardTwice {
                index: i,
                count,
                first: other.to_path_buf(),
                second: s.dir.clone(),
            });
        }
    }
    if seen.len() as u64 != count {
        let mut missing: Vec<String> = (0..count)
            .filter(|i| !seen.contains_key(i))
            .take(MISSING_LISTED + 1)
            .map(|i| i.to_string())
            .collect();
        if missing.len() > MISSING_LISTED {
            missing.truncate(MISSING_LISTED);
            missing.push("…".into());
        }
        return Err(CliError::MissingShards {
            missing: missing.join(", "),
            count,
        });
    }
    Ok(count)
}

/// Runs of shard `index` of `count` of a sweep of `runs` runs.
fn shard_len(runs: usize, index: usize, count: usize) -> usize {
    if index >= runs {
        0
    } else {
        (runs - index).div_ceil(count)
    }
}

/// Every row of a shard's `results.jsonl`: its own, in run order, all of them.
fn check_rows(s: &InfoFile) -> Result<(), CliError> {
    let path = s.dir.join("results.jsonl");
    // The count was checked to be at most the number of directories given.
    let (i, n) = (s.shard.0 as usize, s.shard.1 as usize);
    let expected = shard_len(s.sweep.runs(), i, n);
    let mut got = 0;
    for_each_line(&path, |k, line| {
        let row = parse_row(&s.sweep, &path, k, line)?;
        let due = i + (k - 1) * n;
        if k > expected {
            return Err(CliError::shard(
                &path,
                Some(k),
                ShardProblem::Extra {
                    found: row.run,
                    index: i,
                    count: n,
                },
            ));
        }
        if row.run != due {
            return Err(CliError::shard(
                &path,
                Some(k),
                ShardProblem::Order {
                    found: row.run,
                    expected: due,
                    index: i,
                    count: n,
                },
            ));
        }
        got = k;
        Ok(())
    })?;
    if got != expected {
        return Err(CliError::shard(
            &path,
            None,
            ShardProblem::Count {
                found: got,
                expected,
                index: i,
                count: n,
            },
        ));
    }
    Ok(())
}

/// Writes the shards' rows into `out` in run order: run r is the next line of shard r mod N.
/// The rows were checked; a file that changed since is caught by its checksum here and by the
/// full check of the merged file after.
fn interleave(shards: &[InfoFile], out: &Path) -> Result<(), CliError> {
    let sweep: &Sweep = &shards[0].sweep;
    let n = shards.len();
    let mut readers: Vec<Option<(PathBuf, std::io::BufReader<std::fs::File>)>> =
        (0..n).map(|_| None).collect();
    for s in shards {
        let p = s.dir.join("results.jsonl");
        let f = std::fs::File::open(&p).map_err(|e| CliError::io("read", &p, e))?;
        readers[s.shard.0 as usize] = Some((p, std::io::BufReader::new(f)));
    }
    let mut journal = Journal::create(out)?;
    let mut line = String::new();
    for r in 0..sweep.runs() {
        let Some((p, reader)) = readers[r % n].as_mut() else {
            continue;
        };
        line.clear();
        reader
            .read_line(&mut line)
            .map_err(|e| CliError::io("read", p.as_path(), e))?;
        let text = line.strip_suffix('\n').unwrap_or(&line);
        let intact = text
            .rsplit_once(",\"checksum\":\"")
            .and_then(|(open, sum)| Some((open, sum.strip_suffix("\"}")?)))
            .is_some_and(|(open, sum)| row_checksum(&format!("{open}}}")) == sum);
        if !intact {
            return Err(CliError::shard(
                p.as_path(),
                Some(r / n + 1),
                ShardProblem::NotARow("changed while the merge read it"),
            ));
        }
        journal.append(text)?;
    }
    journal.finish()
}
