//! `biped tune` and `biped score` as a user runs them: the files, byte-identical evaluations for
//! any `--jobs` and through the engine subcommands (init/ask/eval/tell), the best's link scoring
//! its best score exactly, and bad input (exit code 2, one line).

mod common;

use common::{assert_one_line_error, biped, json};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    common::tmp("tune-test", name)
}

/// A small tune: two gains, a map of two speeds (held out: the speed between), walks of 4 s,
/// 10 evaluations in generations of 4 (the last cut to 2).
const TUNE: &[&str] = &[
    "--preset",
    "paper",
    "--free",
    "kv:0.3:2,h1:0.05:0.2",
    "--objective",
    "map=vdes=0.4:1.2:2;terrain=steps;seeds=1",
    "--duration",
    "4",
    "--budget",
    "10",
    "--popsize",
    "4",
    "--seed",
    "5",
];

fn tune(out: &Path, jobs: &str) -> serde_json::Value {
    let mut args = vec!["tune"];
    args.extend_from_slice(TUNE);
    args.extend_from_slice(&["--jobs", jobs, "--out", out.to_str().unwrap()]);
    let (code, stdout, err) = biped(&args);
    assert_eq!(code, 0, "{err}");
    json(&stdout)
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn a_tune_writes_its_files_the_same_for_any_jobs_and_its_best_link_scores_the_same() {
    let (a, b) = (tmp("jobs1"), tmp("jobs2"));
    let ra = tune(&a, "1");
    tune(&b, "2");
    for k in [
        "start_score",
        "best_score",
        "heldout_start_score",
        "heldout_best_score",
        "evaluations",
        "best_link",
        "seconds",
    ] {
        assert!(ra.get(k).is_some(), "{k} missing: {ra}");
    }
    assert_eq!(ra["evaluations"], 10);
    for f in ["evaluations.jsonl", "best.json"] {
        assert_eq!(
            read(&a.join(f)),
            read(&b.join(f)),
            "{f} differs between --jobs 1 and 2"
        );
    }
    assert!(read(&a.join("convergence.png")).starts_with(b"\x89PNG"));
    let text = String::from_utf8(read(&a.join("evaluations.jsonl"))).unwrap();
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // The start, 10 candidates, and the check of the best unless the start stayed best.
    let best_is_start = ra["best_index"] == 0;
    assert_eq!(lines.len(), 11 + usize::from(!best_is_start));
    assert_eq!(lines[0]["kind"], "start");
    assert!(lines[0]["heldout_score"].is_number());
    for (i, l) in lines.iter().enumerate() {
        assert_eq!(l["index"], i);
        assert!(l["scenarios"][0]["fy_max_n"].is_number());
    }
    let best = ra["best_score"].as_f64().unwrap();
    assert!(best >= ra["start_score"].as_f64().unwrap());
    // Scoring the best's link walks the same scenarios: the same score, bit for bit.
    let link = ra["best_link"].as_str().unwrap();
    let (code, out, err) = biped(&[
        "score",
        "--preset",
        link,
        "--objective",
        "map=vdes=0.4:1.2:2;terrain=steps;seeds=1",
        "--duration",
        "4",
    ]);
    assert_eq!(code, 0, "{err}");
    let s = json(&out);
    assert_eq!(s["score"].as_f64().unwrap().to_bits(), best.to_bits());
    assert_eq!(s["heldout_score"], ra["heldout_best_score"]);
    // The search's own link reproduces the search.
    let c = tmp("from-link");
    let (code, out, err) = biped(&[
        "tune",
        "--preset",
        ra["tune_link"].as_str().unwrap(),
        "--out",
        c.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(json(&out)["best_link"], ra["best_link"]);
    assert_eq!(
        read(&a.join("evaluations.jsonl")),
        read(&c.join("evaluations.jsonl"))
    );
    for d in [a, b, c] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn the_engine_subcommands_give_the_single_process_files() {
    let (single, engine) = (tmp("single"), tmp("engine"));
    tune(&single, "2");
    let state = engine.join("state.json");
    let tasks = engine.join("tasks");
    let out = engine.join("out");
    let mut args = vec!["tune", "init"];
    args.extend_from_slice(TUNE);
    let (s, t, o) = (
        state.to_str().unwrap(),
        tasks.to_str().unwrap(),
        out.to_str().unwrap(),
    );
    std::fs::create_dir_all(&engine).unwrap();
    args.extend_from_slice(&["--state", s, "--out", o]);
    let (code, _, err) = biped(&args);
    assert_eq!(code, 0, "{err}");
    for _ in 0..20 {
        let (code, stdout, err) = biped(&["tune", "ask", "--state", s, "--tasks", t]);
        assert_eq!(code, 0, "{err}");
        let asked = json(&stdout);
        if asked["done"] == true {
            break;
        }
        let mut files = Vec::new();
        // Evaluated in reverse order, as an engine may finish them.
        for task in asked["tasks"].as_array().unwrap().iter().rev() {
            let (code, line, err) = biped(&["tune", "eval", "--task", task.as_str().unwrap()]);
            assert_eq!(code, 0, "{err}");
            let f = format!("{}.eval", task.as_str().unwrap());
            std::fs::write(&f, line).unwrap();
            files.push(f);
        }
        let mut tell = vec!["tune", "tell", "--state", s, "--out", o];
        tell.extend(files.iter().map(String::as_str));
        let (code, _, err) = biped(&tell);
        assert_eq!(code, 0, "{err}");
    }
    for f in ["evaluations.jsonl", "best.json"] {
        assert_eq!(read(&single.join(f)), read(&out.join(f)), "{f}");
    }
    for d in [single, engine] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn bad_input_is_refused_in_one_line() {
    let base = |free: &str, objective: &str, budget: &str| -> (i32, String, String) {
        biped(&[
            "tune",
            "--free",
            free,
            "--objective",
            objective,
            "--budget",
            budget,
            "--duration",
            "1",
        ])
    };
    for (free, objective, budget, needle) in [
        ("zz", "reach", "4", "unknown key 'zz'"),
        ("amp", "reach", "4", "amp cannot be tuned"),
        ("vdes", "reach", "4", "vdes cannot be tuned"),
        ("", "reach", "4", "no free parameters"),
        ("kv", "reach", "0", "budget"),
        ("kv", "nope", "4", "unknown objective 'nope'"),
        ("kv:0:99", "reach", "4", "out of range"),
        ("kv:1:0.5", "reach", "4", "empty range"),
        ("kp", "map=kp=1000:3000:2", "4", "scenarios set it"),
    ] {
        let (code, _, err) = base(free, objective, budget);
        assert_one_line_error(code, &err, needle);
    }
    let (code, _, err) = biped(&["score", "--objective", "nope"]);
    assert_one_line_error(code, &err, "unknown objective");
    let (code, _, err) = biped(&[
        "tune",
        "tell",
        "--state",
        "/nonexistent/state.json",
        "--out",
        "/tmp",
    ]);
    assert_one_line_error(code, &err, "--state");
}
