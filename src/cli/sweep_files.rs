//! The files of a sweep's output directory, written and read back with every check:
//! - `results.jsonl`: one row per run in run order, each ending in its `checksum`;
//! - `sweep.json`: the expanded definition, its fingerprint, the schema and the shard;
//! - `cells.csv` and `map.png` (complete sweeps): derived from `results.jsonl` in one pass that
//!   holds one cell's rows at a time.

use super::error::{CliError, ShardProblem};
use super::output::{for_each_line, write_file};
use crate::sweep_map::{self, MapCell};
use biped_core::sweep::FALL_KINDS;
use biped_core::sweep::{row_checksum, CellStats, CellStream, Metric, RunRow, Sweep, SweepDef};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Every name a sweep's output directory holds.
pub const SWEEP_FILES: &[&str] = &["results.jsonl", "sweep.json", "cells.csv", "map.png"];

/// The key of the checksum that ends every row.
const CHECKSUM: &str = ",\"checksum\":\"";

/// A row as `results.jsonl` holds it (one line, no newline): the row's JSON with its checksum
/// as the last field.
pub fn row_line(r: &RunRow) -> Result<String, CliError> {
    Ok(biped_core::sweep::with_checksum(&serde_json::to_string(r)?))
}

/// Reads line `n` of `path` as a row of `sweep`: the checksum must be its text's, the text must
/// be what the row writes (no field of another type, missing or moved), and the row must be the
/// sweep's ([`Sweep::check_row`]).
pub fn parse_row(sweep: &Sweep, path: &Path, n: usize, line: &str) -> Result<RunRow, CliError> {
    let bad = |p| CliError::shard(path, Some(n), p);
    let (open, sum) = line
        .rsplit_once(CHECKSUM)
        .ok_or_else(|| bad(ShardProblem::NotARow("no checksum at its end")))?;
    let sum = sum
        .strip_suffix("\"}")
        .filter(|s| s.len() == 16 && s.bytes().all(|b| b.is_ascii_hexdigit()))
        .ok_or_else(|| bad(ShardProblem::NotARow("no checksum at its end")))?;
    let body = format!("{open}}}");
    let computed = row_checksum(&body);
    if computed != sum {
        return Err(bad(ShardProblem::Checksum {
            found: sum.to_string(),
            computed,
        }));
    }
    let row: RunRow = serde_json::from_str(&body).map_err(|source| {
        bad(ShardProblem::Unreadable {
            what: "a sweep row",
            source,
        })
    })?;
    if serde_json::to_string(&row)? != body {
        return Err(bad(ShardProblem::NotCanonical));
    }
    sweep
        .check_row(&row)
        .map_err(|e| bad(ShardProblem::Row(e)))?;
    Ok(row)
}

/// The text of `sweep.json`.
pub fn info_text(sweep: &Sweep, shard: Option<(usize, usize)>) -> Result<String, CliError> {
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
    Ok(serde_json::to_string_pretty(&v)? + "\n")
}

/// What a sweep output directory's `sweep.json` says, checked: its definition expands, gives
/// the fingerprint recorded, and the file is exactly what this biped writes for it.
pub struct InfoFile {
    /// The directory.
    pub dir: PathBuf,
    /// The sweep rebuilt from the definition.
    pub sweep: Sweep,
    /// Which shard (index, count); (0, 1) for a whole sweep.
    pub shard: (u64, u64),
    /// The file said `"shard": null`.
    pub whole: bool,
}

/// Reads and checks `dir/sweep.json` (see [`InfoFile`]).
pub fn read_info(dir: &Path) -> Result<InfoFile, CliError> {
    let p = dir.join("sweep.json");
    let text = std::fs::read_to_string(&p).map_err(|e| CliError::Shard {
        path: p.clone(),
        line: None,
        problem: ShardProblem::Field(if e.kind() == std::io::ErrorKind::NotFound {
            "sweep.json (is it a sweep's output directory?)"
        } else {
            "sweep.json (cannot read it)"
        }),
    })?;
    let bad = |problem| CliError::shard(&p, None, problem);
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|source| {
        bad(ShardProblem::Unreadable {
            what: "JSON",
            source,
        })
    })?;
    let recorded = v["fingerprint"]
        .as_str()
        .ok_or_else(|| bad(ShardProblem::Field("fingerprint")))?
        .to_string();
    let definition: SweepDef =
        serde_json::from_value(v["definition"].clone()).map_err(|source| {
            bad(ShardProblem::Unreadable {
                what: "a sweep definition",
                source,
            })
        })?;
    let (shard, whole) = match &v["shard"] {
        serde_json::Value::Null => ((0, 1), true),
        s => {
            let index = s["index"]
                .as_u64()
                .ok_or_else(|| bad(ShardProblem::Field("shard.index")))?;
            let count = s["count"]
                .as_u64()
                .ok_or_else(|| bad(ShardProblem::Field("shard.count")))?;
            if count == 0 || index >= count {
                return Err(bad(ShardProblem::BadShard { index, count }));
            }
            ((index, count), false)
        }
    };
    let sweep = Sweep::new(&definition).map_err(|e| bad(ShardProblem::Definition(Box::new(e))))?;
    if sweep.fingerprint() != recorded {
        return Err(bad(ShardProblem::Fingerprint {
            computed: sweep.fingerprint(),
            recorded,
        }));
    }
    let as_written = (!whole).then_some((shard.0 as usize, shard.1 as usize));
    if info_text(&sweep, as_written)? != text {
        return Err(bad(ShardProblem::Rewritten));
    }
    Ok(InfoFile {
        dir: dir.to_path_buf(),
        sweep,
        shard,
        whole,
    })
}

/// Counts over the rows of a results file.
#[derive(Default)]
pub struct Counts {
    /// Rows.
    pub rows: usize,
    /// Valid runs.
    pub valid: usize,
    /// Successful runs.
    pub successes: usize,
}

/// Reads `dir/results.jsonl` (every row checked, the runs those of `runs` in order) and, for a
/// complete sweep (`metric` given), writes `cells.csv` and `map.png` beside it. Returns the
/// counts and the names written.
pub fn derive(
    dir: &Path,
    sweep: &Sweep,
    runs: &[usize],
    metric: Option<&Metric>,
) -> Result<(Counts, Vec<&'static str>), CliError> {
    let path = dir.join("results.jsonl");
    let mut counts = Counts::default();
    let mut csv = match metric {
        Some(_) => {
            let p = dir.join("cells.csv");
            let f = std::fs::File::create(&p).map_err(|e| CliError::io("create", &p, e))?;
            let mut w = std::io::BufWriter::new(f);
            w.write_all(cells_header(sweep).as_bytes())
                .map_err(|e| CliError::io("write", &p, e))?;
            Some((w, p))
        }
        None => None,
    };
    let mut map: Vec<Option<MapCell>> = if metric.is_some() {
        vec![None; sweep.cells()]
    } else {
        Vec::new()
    };
    let mut stream = CellStream::new();
    for_each_line(&path, |n, line| {
        let row = parse_row(sweep, &path, n, line)?;
        match runs.get(n - 1) {
            Some(&r) if r == row.run => {}
            Some(&expected) => {
                return Err(CliError::shard(
                    &path,
                    Some(n),
                    ShardProblem::Order {
                        found: row.run,
                        expected,
                        index: 0,
                        count: 1,
                    },
                ))
            }
            None => {
                return Err(CliError::shard(
                    &path,
                    Some(n),
                    ShardProblem::Extra {
                        found: row.run,
                        index: 0,
                        count: 1,
                    },
                ))
            }
        }
        counts.rows += 1;
        counts.valid += row.outcome.valid as usize;
        counts.successes += row.outcome.success as usize;
        if let (Some(m), Some((w, p))) = (metric, csv.as_mut()) {
            if let Some(st) = stream.push(sweep, row) {
                w.write_all(cells_row(sweep, &st).as_bytes())
                    .map_err(|e| CliError::io("write", p.as_path(), e))?;
                map[st.cell] = Some(MapCell::of(&st, m));
            }
        }
        Ok(())
    })?;
    let mut written = Vec::new();
    if let (Some(m), Some((mut w, p))) = (metric, csv) {
        w.flush().map_err(|e| CliError::io("write", &p, e))?;
        written.push("cells.csv");
        sweep_map::write(&dir.join("map.png"), sweep, &map, m)?;
        written.push("map.png");
    }
    Ok((counts, written))
}

/// Writes `sweep.json` into `dir`.
pub fn write_info(
    dir: &Path,
    sweep: &Sweep,
    shard: Option<(usize, usize)>,
) -> Result<(), CliError> {
    write_file(dir, "sweep.json", info_text(sweep, shard)?.as_bytes()).map(|_| ())
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x}")).unwrap_or_default()
}

/// `cells.csv`'s header line: the cell, its axis values, counts, success rate and the
/// metrics' aggregates.
fn cells_header(sweep: &Sweep) -> String {
    let mut s = String::from("cell");
    for a in sweep.axes() {
        let _ = write!(s, ",{}", a.param.key);
    }
    s.push_str(",runs,valid,successes,success_rate,falls");
    for k in FALL_KINDS {
        let _ = write!(s, ",falls_{k}");
    }
    s.push_str(",msm_error_mean_mps,msm_error_max_mps,fy_max_n,torso_max_rad,rebounds_mean,distance_mean_m,time_to_fall_mean_s,slip_mean_s,trace_hash,link,error\n");
    s
}

/// One line of `cells.csv`: a complete cell (a complete sweep has no other).
fn cells_row(sweep: &Sweep, st: &CellStats) -> String {
    let mut s = String::new();
    let _ = write!(s, "{}", st.cell);
    for (a, i) in sweep.axes().iter().zip(&sweep.cell_index(st.cell)) {
        let _ = write!(s, ",{}", a.label(*i));
    }
    write_stats(&mut s, st);
    s.push('\n');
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
