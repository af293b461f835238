//! Fault injection: the CLI under the failures a user's machine produces. A full disk on stdout
//! (`/dev/full`), a reader that closes the pipe, SIGKILL at random points of a sweep (then
//! `--resume`) and of a run over an earlier one, shards tampered with in every field a merge
//! reads, absurd `--jobs`, states whose dynamics overflow. Every test is named `fault_…`, so
//! `scripts/test.sh` runs them as their own step (`cargo test -- fault_`).
//!
//! The kill points are drawn from a seed printed with each failure; `FAULT_SEED=N` replays one.

mod common;

use common::{assert_one_line_error, biped};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    common::tmp("faults", name)
}

fn exe() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_biped"));
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "JOB_COMPLETION_INDEX",
    ] {
        c.env_remove(v);
    }
    c
}

/// xorshift64*, seeded from the clock unless `FAULT_SEED` is set.
struct Rng(u64);

impl Rng {
    fn new() -> (Self, u64) {
        let seed = std::env::var("FAULT_SEED")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| {
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(1, |d| d.as_nanos() as u64)
            })
            | 1;
        (Rng(seed), seed)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) % n.max(1)
    }
}

/// A small sweep: 3 × 2 cells of 4-s walks on random steps, 2 seeds (12 runs, about 0.3 s on
/// two cores).
const SWEEP: &[&str] = &[
    "sweep",
    "--preset",
    "rough-steps",
    "--axis",
    "steph=0:0.04:3",
    "--axis",
    "vdes=0.5,0.9",
    "--seeds",
    "2",
    "--duration",
    "4",
];

fn sweep_args(extra: &[&str]) -> Vec<String> {
    SWEEP.iter().chain(extra).map(|s| s.to_string()).collect()
}

fn files_of(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            let e = e.unwrap();
            let p = e.path();
            let bytes = if p.is_dir() {
                Vec::new()
            } else {
                std::fs::read(&p).unwrap()
            };
            (e.file_name().to_string_lossy().into_owned(), bytes)
        })
        .collect();
    v.sort();
    v
}

/// Entries beside `dir` in its parent other than `dir` itself (staging left behind).
fn siblings(dir: &Path) -> Vec<String> {
    let name = dir.file_name().unwrap().to_string_lossy().into_owned();
    std::fs::read_dir(dir.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(&name) && *n != name)
        .collect()
}

#[cfg(target_os = "linux")]
#[test]
fn fault_a_full_disk_on_stdout_is_exit_2_with_one_line() {
    let state = r#"{"q":[0,0,0.1,0.2,0.3,0.4,0.5]}"#;
    let out = tmp("full-sweep");
    let o = out.to_str().unwrap();
    let sweep: Vec<String> = [
        "sweep",
        "--axis",
        "amp=0,0.01",
        "--duration",
        "0.5",
        "--out",
        o,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let cases: Vec<Vec<String>> = vec![
        vec!["run".into(), "--duration".into(), "0.5".into()],
        vec!["params".into(), "--markdown".into()],
        vec!["params".into()],
        vec!["link".into()],
        vec!["model".into(), "--state".into(), state.into()],
        vec!["--help".into()],
        sweep,
    ];
    for args in cases {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .expect("/dev/full");
        let o = exe().args(&args).stdout(full).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_one_line_error(o.status.code().unwrap_or(-1), &err, "No space left");
        assert!(err.contains("standard output"), "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn fault_a_closed_pipe_ends_a_command_quietly() {
    // Commands that compute before they print: the pipe is closed by then.
    let slow: Vec<Vec<&str>> = vec![
        vec!["run", "--duration", "3"],
        vec![
            "sweep",
            "--axis",
            "amp=0:0.02:2",
            "--duration",
            "2",
            "--out",
        ],
    ];
    let out = tmp("pipe-sweep");
    for mut args in slow {
        if args.last() == Some(&"--out") {
            args.push(out.to_str().unwrap());
        }
        let mut child = exe()
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(141), "{args:?}: {err}");
        assert!(err.is_empty(), "quiet: {err}");
    }
    // Quick ones may finish writing before the pipe closes: either way no panic.
    for args in [vec!["params", "--markdown"], vec!["--help"], vec!["link"]] {
        let mut child = exe()
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            matches!(o.status.code(), Some(0 | 141)),
            "{args:?}: {:?} {err}",
            o.status
        );
        assert!(err.is_empty(), "{err}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Runs `args` and kills it (SIGKILL) after `delay`; true if it finished first (exit 0).
fn run_or_kill(args: &[String], delay: Duration) -> bool {
    let mut child = exe()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while t0.elapsed() < delay {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            use std::io::Read;
            child
                .stderr
                .take()
                .unwrap()
                .read_to_string(&mut err)
                .unwrap();
            assert_eq!(status.code(), Some(0), "{args:?}: {err}");
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    if status.code() == Some(0) {
        return true;
    }
    false
}

#[test]
fn fault_a_sweep_killed_at_random_points_resumes_to_the_same_bytes() {
    let (mut rng, seed) = Rng::new();
    let reference = tmp("kill-ref");
    let t0 = Instant::now();
    let (code, _, err) = {
        let a = sweep_args(&["--jobs", "2", "--out", reference.to_str().unwrap()]);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        biped(&a)
    };
    assert_eq!(code, 0, "{err}");
    let whole = t0.elapsed();
    let out = tmp("kill-out");
    let o = out.to_str().unwrap();
    let mut kills = 0;
    let mut first = true;
    loop {
        let mut extra = vec!["--jobs", "2", "--out", o];
        if !first {
            extra.push("--resume");
        }
        first = false;
        // Anywhere in the first half of the whole run's time, plus a tenth of it per kill so far:
        // a try that was killed before writing anything (process start-up, a batch not yet in)
        // cannot repeat for ever, and by the tenth try the delay is past the whole run's time.
        let ms = whole.as_millis() as u64;
        let delay = Duration::from_millis(rng.below(ms / 2 + 1) + kills * ms / 10);
        if run_or_kill(&sweep_args(&extra), delay) {
            break;
        }
        kills += 1;
        // Killed: the output directory does not exist (it did not before), unless the kill came
        // after the commit.
        if out.exists() {
            assert_eq!(
                files_of(&out),
                files_of(&reference),
                "seed {seed}: a killed sweep left {o}"
            );
            break;
        }
        assert!(kills < 40, "seed {seed}: the sweep never finished");
    }
    assert_eq!(
        files_of(&out),
        files_of(&reference),
        "seed {seed}: resumed after {kills} kills"
    );
    assert_eq!(siblings(&out), Vec::<String>::new(), "seed {seed}");
    assert!(
        kills > 0,
        "seed {seed}: never killed (the sweep took {whole:?})"
    );
    // A resumed sweep of another definition is refused, naming both.
    let other = tmp("kill-other");
    let oo = other.to_str().unwrap();
    let mut a = sweep_args(&["--jobs", "1", "--out", oo]);
    a[4] = "steph=0:0.04:4".into();
    a[10] = "20".into();
    assert!(!run_or_kill(&a, Duration::from_millis(300)));
    a[4] = "steph=0:0.04:3".into();
    a[10] = "4".into();
    a.push("--resume".into());
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let (code, _, err) = biped(&a);
    assert_one_line_error(code, &err, "another sweep");
    for d in [&reference, &out, &other] {
        let _ = std::fs::remove_dir_all(d);
        let _ = std::fs::remove_dir_all(d.with_file_name(format!(
            ".{}.partial",
            d.file_name().unwrap().to_string_lossy()
        )));
    }
}

/// A tune of six generations (a two-cell map, 3-s walks): a fraction of a second.
const TUNE_SPEC: &str =
    "free=kv:0.3:2,h1:0.06:0.2;duration=3;budget=18;popsize=3;seed=4;objective=map=vdes=0.5,0.9";

fn tune_args(spec: &str, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = ["tune", "--preset", "paper", "--spec", spec]
        .iter()
        .map(|s| s.to_string())
        .collect();
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

#[test]
fn fault_a_tune_killed_at_random_points_resumes_to_the_same_bytes() {
    let (mut rng, seed) = Rng::new();
    let reference = tmp("tune-ref");
    let r = reference.to_str().unwrap();
    let t0 = Instant::now();
    let a = tune_args(TUNE_SPEC, &["--jobs", "2", "--out", r]);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let (code, _, err) = biped(&a);
    assert_eq!(code, 0, "{err}");
    let whole = t0.elapsed();
    let out = tmp("tune-out");
    let o = out.to_str().unwrap();
    let mut kills = 0;
    let mut first = true;
    loop {
        let mut extra = vec!["--jobs", "2", "--out", o];
        if !first {
            extra.push("--resume");
        }
        first = false;
        // Anywhere in the first half of the whole run's time, plus a tenth of it per kill so far:
        // a try that was killed before writing anything (process start-up, a batch not yet in)
        // cannot repeat for ever, and by the tenth try the delay is past the whole run's time.
        let ms = whole.as_millis() as u64;
        let delay = Duration::from_millis(rng.below(ms / 2 + 1) + kills * ms / 10);
        if run_or_kill(&tune_args(TUNE_SPEC, &extra), delay) {
            break;
        }
        kills += 1;
        if out.exists() {
            assert_eq!(
                files_of(&out),
                files_of(&reference),
                "seed {seed}: a killed tune left {o}"
            );
            break;
        }
        assert!(kills < 40, "seed {seed}: the tune never finished");
    }
    assert_eq!(
        files_of(&out),
        files_of(&reference),
        "seed {seed}: resumed after {kills} kills"
    );
    assert_eq!(siblings(&out), Vec::<String>::new(), "seed {seed}");
    assert!(
        kills > 0,
        "seed {seed}: never killed (the tune took {whole:?})"
    );
    // Resuming another search's journal is refused at the first evaluation that differs (the
    // start is every seed's; the first generation is not).
    let other = tmp("tune-other");
    let partial = other.with_file_name(format!(
        ".{}.partial",
        other.file_name().unwrap().to_string_lossy()
    ));
    std::fs::create_dir_all(&partial).unwrap();
    std::fs::copy(
        reference.join("evaluations.jsonl"),
        partial.join("evaluations.jsonl"),
    )
    .unwrap();
    let spec5 = TUNE_SPEC.replace("seed=4", "seed=5");
    let a = tune_args(
        &spec5,
        &["--jobs", "1", "--out", other.to_str().unwrap(), "--resume"],
    );
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let (code, _, err) = biped(&a);
    assert_one_line_error(code, &err, "another spec or seed");
    assert!(err.contains("evaluations.jsonl"), "{err}");
    assert!(!other.exists(), "nothing written for a refused resume");
    for d in [&reference, &out, &other] {
        let _ = std::fs::remove_dir_all(d);
        let _ = std::fs::remove_dir_all(d.with_file_name(format!(
            ".{}.partial",
            d.file_name().unwrap().to_string_lossy()
        )));
    }
}

#[test]
fn fault_a_run_killed_over_an_earlier_one_leaves_the_old_or_the_new() {
    let (mut rng, seed) = Rng::new();
    let out = tmp("kill-run");
    let o = out.to_str().unwrap();
    let (code, _, err) = biped(&["run", "--duration", "1", "--out", o]);
    assert_eq!(code, 0, "{err}");
    let old = files_of(&out);
    let new_args: Vec<String> = ["run", "--duration", "3", "--out", o]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let t0 = Instant::now();
    let mut finished = false;
    for _ in 0..6 {
        let delay = Duration::from_millis(rng.below(1500));
        finished = run_or_kill(&new_args, delay);
        let now = files_of(&out);
        if finished || now != old {
            // Killed after the commit, or done: then it is the new run, complete.
            finished = true;
            break;
        }
    }
    if !finished {
        assert!(run_or_kill(&new_args, Duration::from_secs(60)));
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["duration_s"], 3.0, "seed {seed}");
    assert_eq!(siblings(&out), Vec::<String>::new(), "seed {seed}");
    assert!(t0.elapsed() < Duration::from_secs(60));
    let _ = std::fs::remove_dir_all(&out);
}

/// A row with its checksum computed again over its (edited) text: what a forger would do.
fn rechecksum(line: &str) -> String {
    let (open, _) = line.rsplit_once(",\"checksum\":\"").unwrap();
    let body = format!("{open}}}");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in body.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{open},\"checksum\":\"{h:016x}\"}}")
}

/// Shards 0/2 and 1/2 of a small sweep (4 runs of 1 s) in fresh directories.
fn two_shards(tag: &str) -> [PathBuf; 2] {
    let dirs = [tmp(&format!("{tag}-0")), tmp(&format!("{tag}-1"))];
    for (i, d) in dirs.iter().enumerate() {
        let (code, _, err) = biped(&[
            "sweep",
            "--axis",
            "amp=0:0.02:2",
            "--axis",
            "fmin=250,1600",
            "--duration",
            "1",
            "--shard",
            &format!("{i}/2"),
            "--out",
            d.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
    }
    dirs
}

fn edit(path: &Path, f: impl Fn(&str) -> String) {
    let t = std::fs::read_to_string(path).unwrap();
    std::fs::write(path, f(&t)).unwrap();
}

/// Replaces the first `from` in line `n` (from 1) of a results file.
fn edit_line(path: &Path, n: usize, from: &str, to: &str) {
    edit(path, |t| {
        t.lines()
            .enumerate()
            .map(|(i, l)| {
                if i + 1 == n {
                    assert!(l.contains(from), "{from} not in {l}");
                    l.replacen(from, to, 1) + "\n"
                } else {
                    l.to_string() + "\n"
                }
            })
            .collect()
    });
}

#[test]
fn fault_tampered_shards_are_refused_with_the_file_and_line_before_anything_is_written() {
    let clean = two_shards("tamper");
    // (what, needle, the refusal names the file, the tampering)
    type Tamper = (&'static str, &'static str, bool, Box<dyn Fn(&[PathBuf; 2])>);
    let cases: Vec<Tamper> = vec![
        (
            "index past count",
            "sweep.json",
            true,
            Box::new(|d| {
                edit(&d[1].join("sweep.json"), |t| {
                    t.replace("\"index\": 1", "\"index\": 5")
                })
            }),
        ),
        (
            "count 0",
            "sweep.json",
            true,
            Box::new(|d| {
                edit(&d[1].join("sweep.json"), |t| {
                    t.replace("\"count\": 2", "\"count\": 0")
                })
            }),
        ),
        (
            "count 2^62",
            "missing shard(s) 2, 3",
            false,
            Box::new(|d| {
                edit(&d[0].join("sweep.json"), |t| {
                    t.replace("\"count\": 2", "\"count\": 4611686018427387904")
                });
                edit(&d[1].join("sweep.json"), |t| {
                    t.replace("\"count\": 2", "\"count\": 4611686018427387904")
                })
            }),
        ),
        (
            "the second shard's duration",
            "sweep.json",
            true,
            Box::new(|d| {
                edit(&d[1].join("sweep.json"), |t| {
                    t.replacen("\"duration\": 1.0", "\"duration\": 2.0", 1)
                })
            }),
        ),
        (
            "a type",
            "line 1",
            true,
            Box::new(|d| {
                edit_line(
                    &d[0].join("results.jsonl"),
                    1,
                    "\"steps\":",
                    "\"steps\":\"x\",\"was\":",
                )
            }),
        ),
        (
            "a cell",
            "line 1",
            true,
            Box::new(|d| {
                edit_line(
                    &d[0].join("results.jsonl"),
                    1,
                    "\"cell\":0",
                    "\"cell\":999999",
                )
            }),
        ),
        (
            "a cell index",
            "line 2",
            true,
            Box::new(|d| {
                edit_line(
                    &d[1].join("results.jsonl"),
                    2,
                    "\"cell_index\":[1,1]",
                    "\"cell_index\":[99,99]",
                )
            }),
        ),
        (
            "a trace hash",
            "line 1",
            true,
            Box::new(|d| {
                edit_line(
                    &d[0].join("results.jsonl"),
                    1,
                    "\"trace_hash\":\"",
                    "\"trace_hash\":\"0",
                )
            }),
        ),
        (
            "a valid flag",
            "line 1",
            true,
            Box::new(|d| {
                edit_line(
                    &d[0].join("results.jsonl"),
                    1,
                    "\"valid\":true",
                    "\"valid\":false",
                )
            }),
        ),
        (
            "a link, with its checksum made again",
            "link",
            true,
            Box::new(|d| {
                edit(&d[0].join("results.jsonl"), |t| {
                    let mut lines: Vec<String> = t.lines().map(String::from).collect();
                    lines[1] = rechecksum(&lines[1].replacen("amp=", "kv=1&amp=", 1));
                    lines.iter().map(|l| l.clone() + "\n").collect()
                })
            }),
        ),
        (
            "a success, with its checksum made again",
            "success",
            true,
            Box::new(|d| {
                edit(&d[0].join("results.jsonl"), |t| {
                    let mut lines: Vec<String> = t.lines().map(String::from).collect();
                    lines[0] =
                        rechecksum(&lines[0].replacen("\"success\":false", "\"success\":true", 1));
                    lines.iter().map(|l| l.clone() + "\n").collect()
                })
            }),
        ),
        (
            "a link",
            "line 2",
            true,
            Box::new(|d| edit_line(&d[0].join("results.jsonl"), 2, "amp=", "kv=1&amp=")),
        ),
        (
            "a missing row",
            "rows",
            true,
            Box::new(|d| {
                edit(&d[1].join("results.jsonl"), |t| {
                    t.lines().take(1).map(|l| l.to_string() + "\n").collect()
                })
            }),
        ),
        (
            "a repeated row",
            "line 2",
            true,
            Box::new(|d| {
                edit(&d[0].join("results.jsonl"), |t| {
                    let first = t.lines().next().unwrap().to_string();
                    format!("{first}\n{first}\n")
                })
            }),
        ),
        (
            "a cut-off row",
            "line 2",
            true,
            Box::new(|d| {
                edit(&d[0].join("results.jsonl"), |t| {
                    t[..t.len() - 40].to_string()
                })
            }),
        ),
    ];
    for (what, needle, names_file, tamper) in cases {
        let dirs = [tmp("tamper-x0"), tmp("tamper-x1")];
        for (c, d) in clean.iter().zip(&dirs) {
            std::fs::create_dir_all(d).unwrap();
            for f in ["sweep.json", "results.jsonl"] {
                std::fs::copy(c.join(f), d.join(f)).unwrap();
            }
        }
        tamper(&dirs);
        let out = tmp("tamper-merged");
        let (code, _, err) = biped(&[
            "sweep",
            "merge",
            "--out",
            out.to_str().unwrap(),
            dirs[0].to_str().unwrap(),
            dirs[1].to_str().unwrap(),
        ]);
        assert_one_line_error(code, &err, needle);
        if names_file {
            assert!(err.contains("tamper-x"), "{what}: the file is named: {err}");
        }
        assert!(!out.exists(), "{what}: nothing written");
        assert_eq!(siblings(&out), Vec::<String>::new(), "{what}");
    }
    // The untouched shards merge.
    let out = tmp("tamper-merged");
    let (code, _, err) = biped(&[
        "sweep",
        "merge",
        "--out",
        out.to_str().unwrap(),
        clean[0].to_str().unwrap(),
        clean[1].to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for d in clean
        .iter()
        .chain([&out, &tmp("tamper-x0"), &tmp("tamper-x1")])
    {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn fault_absurd_jobs_are_clamped_and_overflowing_states_refused() {
    let out = tmp("jobs");
    let t0 = Instant::now();
    let (code, stdout, err) = biped(&[
        "sweep",
        "--axis",
        "amp=0,0.01",
        "--duration",
        "0.5",
        "--jobs",
        "100000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("biped: notice: --jobs 100000 is more than"),
        "{err}"
    );
    let cores = std::thread::available_parallelism().unwrap().get();
    assert_eq!(common::json(&stdout)["jobs"], cores);
    assert!(t0.elapsed() < Duration::from_secs(20));
    for state in [
        r#"{"q":[0,0,1e200,1e200,0,0,0],"qd":[1e200,0,0,0,0,0,0]}"#,
        r#"{"q":[0,0,0,0,0,0,0],"qd":[0,0,1e160,0,1e160,0,0]}"#,
    ] {
        let (code, _, err) = biped(&["model", "--state", state]);
        assert_one_line_error(code, &err, "overflow");
    }
    let _ = std::fs::remove_dir_all(&out);
}
