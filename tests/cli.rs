//! The `biped` command line as a user runs it: outputs, files, and bad input (exit code 2 with
//! one clear line per problem, never a panic).

mod common;

use common::{assert_clean_error, biped};

#[test]
fn model_prints_the_dynamics_of_table2() {
    let (code, out, err) = biped(&[
        "model",
        "--state",
        r#"{"q":[0,0,-0.364,0.792,-0.428,0.997,-0.540],"qd":[0,0,0,0,0,0,0]}"#,
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["M"].as_array().unwrap().len(), 7);
    for row in v["M"].as_array().unwrap() {
        assert_eq!(row.as_array().unwrap().len(), 7);
    }
    assert_eq!(v["bias"].as_array().unwrap().len(), 7);
    let hip = &v["points"]["hip"];
    assert!((hip[1].as_f64().unwrap() - 0.840).abs() < 1e-3);
    let foot = &v["points"]["foot_sw"];
    assert!((foot[0].as_f64().unwrap() - 0.569).abs() < 1e-3);
    assert!((foot[1].as_f64().unwrap() - 0.172).abs() < 1e-3);
    for k in ["foot_st", "knee_st", "torso_com", "knee_sw"] {
        assert!(v["points"][k].is_array(), "{k}");
    }
    assert!(v["com"].is_array());
    assert_eq!(v["energy"]["kinetic"].as_f64().unwrap(), 0.0);
}

/// The energies against other parts of the same output, at a state with every rate nonzero:
/// the kinetic energy is ½ q̇ᵀ M q̇ with the printed mass matrix (eq. 1's, computed apart from
/// the energy), the potential is the walker's weight (Table 1's 46.888 kg) times the printed
/// centre of mass's height, and the total is their sum.
#[test]
fn model_energy_agrees_with_the_mass_matrix_and_the_centre_of_mass() {
    let qd = [0.3, -0.2, 1.1, -0.7, 0.4, 2.0, -1.5];
    let state = format!(
        r#"{{"q":[0.1,0.02,-0.364,0.792,-0.428,0.997,-0.540],"qd":{}}}"#,
        serde_json::to_string(&qd).unwrap()
    );
    let (code, out, err) = biped(&["model", "--state", &state]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let num = |x: &serde_json::Value| x.as_f64().unwrap();
    let m: Vec<Vec<f64>> = v["M"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_array().unwrap().iter().map(num).collect())
        .collect();
    let quad: f64 = (0..7)
        .map(|i| (0..7).map(|j| qd[i] * m[i][j] * qd[j]).sum::<f64>())
        .sum();
    let e = &v["energy"];
    let (kinetic, potential) = (num(&e["kinetic"]), num(&e["potential"]));
    assert!(kinetic > 1.0, "{kinetic}");
    assert!(
        (kinetic - 0.5 * quad).abs() < 1e-9 * kinetic,
        "{kinetic} vs {}",
        0.5 * quad
    );
    let weight = 46.888 * 9.81;
    let com_y = num(&v["com"][1]);
    assert!(
        (potential - weight * com_y).abs() < 1e-9 * potential,
        "{potential} vs {}",
        weight * com_y
    );
    assert!((num(&v["gravity"][1]) - weight).abs() < 1e-9 * weight);
    assert!((num(&e["total"]) - kinetic - potential).abs() < 1e-9 * (kinetic + potential));
}

#[test]
fn model_bad_input_exits_2_with_a_clear_message() {
    let cases: &[(&[&str], &str)] = &[
        (&["model", "--state", "not json"], "--state is not valid"),
        (
            &["model", "--state", r#"{"q":[1,2]}"#],
            "must have 7 numbers, got 2",
        ),
        (
            &["model", "--state", r#"{"q":[1,2,3,4,5,6,7],"qd":[1]}"#],
            "\"qd\" must have 7 numbers",
        ),
        (&["model", "--state", r#"{"q":[1,2,3,4,5,6,NaN]}"#], "NaN"),
        (
            &["model", "--state", r#"{"q":[1,2,3,4,5,6,1e999]}"#],
            "finite",
        ),
        (&["model"], "--state"),
        (&["frobnicate"], "unrecognized subcommand 'frobnicate'"),
    ];
    for (args, needle) in cases {
        let (code, _, err) = biped(args);
        assert_clean_error(code, &err, needle);
        assert_eq!(err.lines().count(), 1, "one line: {err}");
    }
}

#[test]
fn run_bad_input_lists_what_is_allowed() {
    let (code, _, err) = biped(&["run", "--preset", "moonwalk"]);
    assert_clean_error(code, &err, "allowed: paper, paper-position-control");
    let (code, _, err) = biped(&["run", "--set", "zz=1"]);
    assert_clean_error(code, &err, "unknown key 'zz'");
    let (code, _, err) = biped(&["run", "--set", "kv=-4"]);
    assert_clean_error(code, &err, "out of range");
    let (code, _, err) = biped(&["run", "--set", "terrain=moon"]);
    assert_clean_error(code, &err, "allowed: flat, eq25, steps, slope");
    let (code, _, err) = biped(&["run", "--duration", "-1"]);
    assert_clean_error(code, &err, "--duration");
    // A bad share link: every rejected part named, one line each, exit 2.
    let (code, _, err) = biped(&["run", "--preset", "#v=1&kv=abc&zz=1&kp=1e99&h1=NaN"]);
    assert_clean_error(code, &err, "kv: 'abc' is not a number");
    for k in ["zz", "kp", "h1"] {
        assert!(
            err.lines().any(|l| l.contains(&format!("link: {k}"))),
            "{k}: {err}"
        );
    }
}

#[test]
fn run_writes_summary_trace_and_figures() {
    let dir = std::env::temp_dir().join(format!("biped-cli-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (code, out, err) = biped(&[
        "run",
        "--preset",
        "paper",
        "--duration",
        "3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 1, "one JSON line");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in [
        "steps",
        "fell",
        "fall_reason",
        "t_end_s",
        "distance_m",
        "msm_speed_mean_mps",
        "torso_max_abs_rad",
        "torso_max_abs_recent_rad",
        "fy_max_n",
        "tau_max_abs_nm",
        "trace_hash",
    ] {
        assert!(v.get(k).is_some(), "{k} missing");
    }
    assert_eq!(v["fell"], false);
    let trace = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let header = trace.lines().next().unwrap();
    let names: Vec<&str> = biped_core::trace::COLUMNS.iter().map(|c| c.name).collect();
    assert_eq!(header, names.join(","));
    assert_eq!(trace.lines().count(), 3001, "one row per 1-ms sample");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["trace_hash"], v["trace_hash"]);
    for f in biped::figures::FILES {
        let bytes = std::fs::read(dir.join(f)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{f}");
        assert!(bytes.len() > 10_000, "{f} is suspiciously small");
    }
    assert!(dir.join("steps.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn link_reproduces_the_run() {
    let (code, link, err) = biped(&[
        "link", "--preset", "flat", "--set", "kv=1.1", "--set", "until=2",
    ]);
    assert_eq!(code, 0, "{err}");
    let link = link.trim();
    assert_eq!(
        link,
        "http://127.0.0.1:8080/#v=1&preset=flat&kv=1.1&until=2"
    );
    let (_, a, _) = biped(&["run", "--preset", link]);
    let (_, b, _) = biped(&[
        "run",
        "--preset",
        "flat",
        "--set",
        "kv=1.1",
        "--duration",
        "2",
    ]);
    let ha: serde_json::Value = serde_json::from_str(&a).unwrap();
    let hb: serde_json::Value = serde_json::from_str(&b).unwrap();
    assert_eq!(ha["trace_hash"], hb["trace_hash"]);
    assert_eq!(ha["t_end_s"].as_f64().unwrap().round(), 2.0);
}

#[test]
fn run_replays_the_events_of_a_link_and_refuses_bad_ones() {
    let link = "v=1&preset=paper&until=3&e=1:push=20,0,0.1&e=2:kv=1.1";
    let (code, out, err) = biped(&["run", "--preset", link]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["preset"], link);
    // The same experiment through --set, and the same walk without the events differs.
    let (_, again, _) = biped(&[
        "run",
        "--preset",
        "paper",
        "--set",
        "e=2:kv=1.1",
        "--set",
        "e=1:push=20,0,0.1",
        "--duration",
        "3",
    ]);
    let again: serde_json::Value = serde_json::from_str(&again).unwrap();
    assert_eq!(again["trace_hash"], v["trace_hash"]);
    assert_eq!(
        again["preset"],
        "v=1&preset=paper&e=1:push=20,0,0.1&e=2:kv=1.1"
    );
    let (_, plain, _) = biped(&["run", "--preset", "v=1&preset=paper&until=3"]);
    let plain: serde_json::Value = serde_json::from_str(&plain).unwrap();
    assert_ne!(plain["trace_hash"], v["trace_hash"]);

    // One line per bad event, exit 2.
    let (code, _, err) = biped(&[
        "run",
        "--preset",
        "v=1&preset=paper&until=3&e=1:zz=1&e=1:terrain=flat&e=5:kv=1&e=1:push=1,2",
    ]);
    assert_clean_error(code, &err, "unknown key 'zz'");
    assert_eq!(err.lines().count(), 4, "{err}");
    for needle in [
        "applies on reset",
        "not before the stop time",
        "push needs IX,IY,DUR",
    ] {
        assert!(err.contains(needle), "{needle}: {err}");
    }
    // An event after the end of the run.
    let (code, _, err) = biped(&["run", "--preset", "v=1&preset=paper&e=30:kv=1"]);
    assert_clean_error(code, &err, "not before the end of the run (20 s)");
    let (code, _, err) = biped(&["run", "--set", "e=1:push=1"]);
    assert_clean_error(code, &err, "push needs IX,IY,DUR");
}

#[test]
fn compare_prints_both_runs_and_the_table_and_its_link_replays_it() {
    let a = "v=1&preset=paper&until=3";
    let b = "v=1&preset=paper&until=3&e=1:push=25,0,0.1";
    let dir = std::env::temp_dir().join(format!("biped-cli-compare-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (code, out, err) = biped(&[
        "run",
        "--preset",
        a,
        "--compare",
        b,
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 1);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let (_, sa, _) = biped(&["run", "--preset", a]);
    let (_, sb, _) = biped(&["run", "--preset", b]);
    let sa: serde_json::Value = serde_json::from_str(&sa).unwrap();
    let sb: serde_json::Value = serde_json::from_str(&sb).unwrap();
    assert_eq!(v["a"], sa);
    assert_eq!(v["b"], sb);
    let rows = v["compare"]["rows"].as_array().unwrap();
    let steps = rows.iter().find(|r| r["key"] == "steps").unwrap();
    assert_eq!(
        steps["diff"].as_f64().unwrap(),
        sb["steps"].as_f64().unwrap() - sa["steps"].as_f64().unwrap()
    );
    for key in [
        "msm_speed_mean_mps",
        "msm_spread_mps",
        "fy_max_n",
        "torso_max_abs_rad",
        "rebounds",
        "fell",
    ] {
        assert!(rows.iter().any(|r| r["key"] == key), "{key}");
    }
    let link = v["link"].as_str().unwrap();
    assert!(
        link.contains("&a=v%3D1%26preset%3Dpaper%26until%3D3"),
        "{link}"
    );
    // The comparison link alone gives the same comparison.
    let (code, again, err) = biped(&["run", "--preset", link]);
    assert_eq!(code, 0, "{err}");
    let again: serde_json::Value = serde_json::from_str(&again).unwrap();
    assert_eq!(again["compare"], v["compare"]);
    assert_eq!(again["b"]["trace_hash"], sb["trace_hash"]);
    // Files: each run's trace and the overlaid figures.
    for f in [
        "a/trace.csv",
        "b/trace.csv",
        "a/steps.csv",
        "b/summary.json",
        "summary.json",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    for f in biped::figures::FILES {
        let bytes = std::fs::read(dir.join(f)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
    // Both ways of naming a comparison at once is refused.
    let (code, _, err) = biped(&["run", "--preset", link, "--compare", a]);
    assert_clean_error(code, &err, "not both");
    let (code, _, err) = biped(&["run", "--compare", "v=1&kv=abc"]);
    assert_clean_error(code, &err, "--compare");
}

#[test]
fn link_writes_events_after_the_parameters() {
    let (code, out, err) = biped(&[
        "link",
        "--preset",
        "paper",
        "--set",
        "e=2:push=20,0,0.1",
        "--set",
        "kv=1.2",
        "--set",
        "e=1.5:vdes=0.8",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        out.trim(),
        "http://127.0.0.1:8080/#v=1&preset=paper&kv=1.2&e=1.5:vdes=0.8&e=2:push=20,0,0.1"
    );
}
