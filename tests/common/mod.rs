//! What the command-line tests share: running `biped` as a user does, a scratch directory, and
//! the check every refusal must pass (exit code 2, lines prefixed `biped: `, never a panic).

// Each test file is its own crate and uses only part of this module.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// Shard variables of the cluster engines: a test never inherits them from the shell it runs in.
const ENGINE_VARS: [&str; 4] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_MIN",
    "JOB_COMPLETION_INDEX",
];

/// Runs `biped args` with `env` added to the environment; returns the exit code, stdout, stderr.
pub fn biped_env(args: &[&str], env: &[(&str, &str)]) -> (i32, String, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_biped"));
    c.args(args);
    for v in ENGINE_VARS {
        c.env_remove(v);
    }
    c.envs(env.iter().copied());
    let out = c.output().expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `biped args`; returns the exit code, stdout, stderr.
pub fn biped(args: &[&str]) -> (i32, String, String) {
    biped_env(args, &[])
}

/// An empty scratch path for test `name` of file `tag` (removed first if a run left it).
pub fn tmp(tag: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("biped-{tag}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Stdout as the one JSON object every command prints.
pub fn json(out: &str) -> serde_json::Value {
    assert_eq!(out.lines().count(), 1, "one line of JSON: {out}");
    serde_json::from_str(out).expect("JSON")
}

/// A refusal: exit code 2, `needle` named, every line prefixed `biped: ` (one per problem), no
/// panic or backtrace.
pub fn assert_clean_error(code: i32, err: &str, needle: &str) {
    assert_eq!(code, 2, "exit code for: {err}");
    assert!(err.contains(needle), "'{needle}' not in: {err}");
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err}"
    );
    for line in err.lines() {
        assert!(line.starts_with("biped: "), "unprefixed line: {line}");
    }
}

/// A refusal of one problem: as [`assert_clean_error`], on one line.
pub fn assert_one_line_error(code: i32, err: &str, needle: &str) {
    assert_clean_error(code, err, needle);
    assert_eq!(err.lines().count(), 1, "one line: {err}");
}
