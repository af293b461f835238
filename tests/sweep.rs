//! `biped sweep` as a user runs it: the files it writes, shards that merge into exactly the
//! single-process files, and bad input (exit code 2, one line).

mod common;

use common::{assert_one_line_error, biped_env};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    common::tmp("sweep-test", name)
}

/// A small sweep: 3 × 2 cells on random steps with 2 seeds (12 runs of 2 s), one invalid cell
/// (fmin above fmax) among them.
const AXES: &[&str] = &[
    "--preset",
    "rough-steps",
    "--axis",
    "steph=0:0.04:3",
    "--axis",
    "fmin=250,1600",
    "--seeds",
    "2",
    "--duration",
    "2",
];

fn sweep(out: &Path, extra: &[&str], env: &[(&str, &str)]) -> serde_json::Value {
    let mut args = vec!["sweep"];
    args.extend_from_slice(AXES);
    args.extend_from_slice(extra);
    let o = out.to_str().unwrap();
    args.extend_from_slice(&["--out", o]);
    let (code, stdout, err) = biped_env(&args, env);
    assert_eq!(code, 0, "{err}");
    assert_eq!(stdout.lines().count(), 1, "one JSON line: {stdout}");
    serde_json::from_str(&stdout).unwrap()
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn sweep_writes_rows_cells_and_map_and_shards_merge_to_the_same_bytes() {
    let single = tmp("single");
    let s = sweep(&single, &["--jobs", "2"], &[]);
    assert_eq!(s["runs"], 12);
    assert_eq!(s["cells"], 6);
    assert_eq!(s["valid"], 6, "{s}");
    let text = std::fs::read_to_string(single.join("results.jsonl")).unwrap();
    let rows: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 12);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r["run"], i);
        assert_eq!(r["cell"], i / 2);
        assert_eq!(r["seed"], (i % 2 + 1) as u64);
        assert_eq!(r["axes"]["steph"], [0.0, 0.02, 0.04][i / 4]);
    }
    // The invalid cell (fmin 1600 N above fmax 1500 N) says why; a valid run replays with
    // `biped run` to the same trace hash.
    let bad = &rows[2]; // cell 1 = (steph 0, fmin 1600), seed 1
    assert_eq!(bad["axes"]["fmin"], 1600.0);
    assert_eq!(bad["valid"], false);
    assert!(bad["error"].as_str().unwrap().contains("fmin"), "{bad}");
    let good = &rows[4];
    assert_eq!(good["valid"], true);
    let (code, out, err) = biped_env(&["run", "--preset", good["link"].as_str().unwrap()], &[]);
    assert_eq!(code, 0, "{err}");
    let run: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(run["trace_hash"], good["trace_hash"]);
    assert_eq!(run["steps"], good["steps"]);
    let cells = std::fs::read_to_string(single.join("cells.csv")).unwrap();
    assert_eq!(cells.lines().count(), 7);
    assert!(cells.starts_with("cell,steph,fmin,runs,valid,successes,success_rate"));
    let png = read(&single.join("map.png"));
    assert_eq!(&png[1..4], b"PNG");

    // The CLI walks its runs in batches (biped_core::batch): the rows are, byte for byte, those
    // of the runs walked one at a time (Sweep::run, the scalar path).
    let info: serde_json::Value =
        serde_json::from_slice(&read(&single.join("sweep.json"))).unwrap();
    let def: biped_core::sweep::SweepDef =
        serde_json::from_value(info["definition"].clone()).unwrap();
    let def_sweep = biped_core::sweep::Sweep::new(&def).unwrap();
    let scalar: String = (0..def_sweep.runs())
        .map(|r| {
            let body = serde_json::to_string(&def_sweep.run(r)).unwrap();
            biped_core::sweep::with_checksum(&body) + "\n"
        })
        .collect();
    assert_eq!(
        text, scalar,
        "batched rows differ from the runs walked one at a time"
    );

    // One thread gives the same bytes as two.
    let one = tmp("one");
    sweep(&one, &["--jobs", "1"], &[]);
    assert_eq!(
        read(&one.join("results.jsonl")),
        read(&single.join("results.jsonl"))
    );

    // Three shards, from the flag, Slurm's variables and Kubernetes' index; a shard run twice
    // rewrites the same bytes.
    let dirs: Vec<PathBuf> = (0..3).map(|i| tmp(&format!("shard{i}"))).collect();
    sweep(&dirs[0], &["--shard", "0/3"], &[]);
    let s1 = sweep(
        &dirs[1],
        &[],
        &[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    );
    assert_eq!(s1["shard"], "1/3");
    let s2 = sweep(
        &dirs[2],
        &["--shards", "3"],
        &[("JOB_COMPLETION_INDEX", "2")],
    );
    assert_eq!(s2["shard"], "2/3");
    assert_eq!(s2["runs_written"], 4);
    let before = read(&dirs[2].join("results.jsonl"));
    sweep(
        &dirs[2],
        &["--shards", "3"],
        &[("JOB_COMPLETION_INDEX", "2")],
    );
    assert_eq!(read(&dirs[2].join("results.jsonl")), before);
    assert!(!dirs[2].join("cells.csv").exists());

    let merged = tmp("merged");
    let m = merged.to_str().unwrap();
    // Order of the shard directories does not matter.
    let (code, out, err) = biped_env(
        &[
            "sweep",
            "merge",
            "--out",
            m,
            dirs[2].to_str().unwrap(),
            dirs[0].to_str().unwrap(),
            dirs[1].to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["runs_written"], 12);
    for f in ["results.jsonl", "cells.csv", "sweep.json", "map.png"] {
        assert_eq!(
            read(&merged.join(f)),
            read(&single.join(f)),
            "{f} differs after merge"
        );
    }

    // Merge refuses a missing shard, a repeated one, and a shard of another sweep.
    let (code, _, err) = biped_env(
        &[
            "sweep",
            "merge",
            "--out",
            m,
            dirs[0].to_str().unwrap(),
            dirs[1].to_str().unwrap(),
        ],
        &[],
    );
    assert_one_line_error(code, &err, "missing shard(s) 2 of 3");
    let (code, _, err) = biped_env(
        &[
            "sweep",
            "merge",
            "--out",
            m,
            dirs[0].to_str().unwrap(),
            dirs[0].to_str().unwrap(),
            dirs[1].to_str().unwrap(),
        ],
        &[],
    );
    assert_one_line_error(code, &err, "given twice");
    let other = tmp("other");
    let o = other.to_str().unwrap();
    let (code, _, err) = biped_env(
        &[
            "sweep",
            "--axis",
            "amp=0:0.01:2",
            "--duration",
            "1",
            "--shard",
            "1/3",
            "--out",
            o,
        ],
        &[],
    );
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = biped_env(
        &[
            "sweep",
            "merge",
            "--out",
            m,
            dirs[0].to_str().unwrap(),
            o,
            dirs[2].to_str().unwrap(),
        ],
        &[],
    );
    assert_one_line_error(code, &err, "is from another sweep");
    for d in dirs.iter().chain([&single, &one, &merged, &other]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn bad_sweeps_exit_2_with_one_line() {
    let out = tmp("bad");
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (vec!["--axis", "zz=0:1:3"], "unknown key 'zz'"),
        (vec!["--axis", "amp=0.02:0.01:3"], "empty range"),
        (vec!["--axis", "amp=0:0.02:0"], "N = 0"),
        (vec!["--axis", "amp=0:0.02:3", "--seeds", "0"], "N = 0"),
        (
            vec!["--axis", "amp=0:0.02:3", "--shard", "3/3"],
            "out of range",
        ),
        (
            vec!["--axis", "amp=0:0.02:3", "--shards", "4"],
            "JOB_COMPLETION_INDEX",
        ),
        (vec!["--axis", "amp=0:0.02:3", "--jobs", "0"], "--jobs"),
        (
            vec!["--axis", "amp=0:0.02:3", "--metric", "zz"],
            "unknown metric",
        ),
        (
            vec!["--axis", "amp=0:0.02:3", "--duration", "-1"],
            "duration",
        ),
        (vec!["--axis", "amp"], "not KEY=LO:HI:N"),
        (vec!["--axis", "amp=0:0.02:3", "--preset", "v=1&zz=1"], "zz"),
    ] {
        let mut a = vec!["sweep"];
        a.extend(args.iter().copied());
        a.extend(["--out", o]);
        let (code, _, err) = biped_env(&a, &[]);
        assert_one_line_error(code, &err, needle);
    }
    let (code, _, err) = biped_env(&["sweep", "merge", "--out", o, "/nonexistent-dir"], &[]);
    assert_one_line_error(code, &err, "sweep.json");
    let _ = std::fs::remove_dir_all(&out);
}
