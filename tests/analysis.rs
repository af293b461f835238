//! The analyses as a user runs them: `biped push-recovery`, `biped stability` and `biped ground`
//! print one JSON object, write their files, replay as share links, and refuse bad input with
//! exit code 2 and one line. Small cases, so the file runs in seconds.

mod common;

use common::{assert_one_line_error, biped, json};

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("analysis", name)
}

#[test]
fn push_recovery_finds_thresholds_that_replay() {
    let dir = tmp("push");
    let d = dir.to_str().unwrap();
    let (code, out, err) = biped(&[
        "push-recovery",
        "--preset",
        "flat",
        "--phases",
        "2",
        "--settle-steps",
        "4",
        "--walk-after",
        "4",
        "--settled-window",
        "2",
        "--resolution",
        "2",
        "--out",
        d,
    ]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert!((v["mass_kg"].as_f64().unwrap() - 46.888).abs() < 1e-9);
    // The weakest phase per kilogram, per direction (the figure walkers are compared by).
    for (d, key) in [
        ("forward", "min_forward_ns"),
        ("backward", "min_backward_ns"),
    ] {
        let per_kg = v["min_ns_per_kg"][d].as_f64().unwrap();
        assert!(
            (per_kg - v[key].as_f64().unwrap() / 46.888).abs() < 1e-12,
            "{d}"
        );
    }
    let phases = v["phases"].as_array().unwrap();
    assert_eq!(phases.len(), 2);
    for p in phases {
        for k in [
            "phase",
            "max_forward_ns",
            "max_backward_ns",
            "steps_to_recover",
        ] {
            assert!(p[k].is_number(), "{k} in {p}");
        }
        let f = &p["forward"];
        let (ok, failed) = (
            f["max_ns"].as_f64().unwrap(),
            f["failed_ns"].as_f64().unwrap(),
        );
        assert!(ok > 0.0 && failed - ok <= 2.0, "{f}");
        // The largest push survived replays as a link and walks on; the smallest failing one
        // does not meet the criterion (here: falls, or the speed is out of the band).
        let (c, o, e) = biped(&["run", "--preset", f["link_survived"].as_str().unwrap()]);
        assert_eq!(c, 0, "{e}");
        assert_eq!(json(&o)["fell"], false);
        assert!(f["failed_why"].is_string());
    }
    assert_eq!(phases[0]["phase"], 0.0);
    assert_eq!(phases[1]["phase"], 0.5);
    for f in ["push.json", "push.png"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn push_recovery_refuses_bad_input() {
    let (c, _, e) = biped(&["push-recovery", "--phases", "0"]);
    assert_one_line_error(c, &e, "--phases");
    let (c, _, e) = biped(&["push-recovery", "--duration", "-1"]);
    assert_one_line_error(c, &e, "--duration");
    let (c, _, e) = biped(&["push-recovery", "--preset", "nope"]);
    assert_one_line_error(c, &e, "unknown preset");
    let (c, _, e) = biped(&[
        "push-recovery",
        "--walk-after",
        "3",
        "--settled-window",
        "5",
    ]);
    assert_one_line_error(c, &e, "--settled-window");
}

#[test]
fn stability_on_flat_ground_has_a_stable_fixed_point_and_its_files() {
    let dir = tmp("stability");
    let d = dir.to_str().unwrap();
    let (code, out, err) = biped(&["stability", "--preset", "flat", "--out", d]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    let fp = &v["fixed_point"];
    assert!(fp.is_object(), "{v}");
    assert!(v["residual"].as_f64().unwrap() < 1e-8);
    assert_eq!(fp["state"].as_object().unwrap().len(), 13);
    let speed = fp["msm_speed_mps"].as_f64().unwrap();
    // The fixed point is where the walk itself settles (within its step-to-step spread).
    let sp = &v["spread"];
    let (mean, std) = (
        sp["mean_mps"].as_f64().unwrap(),
        sp["std_mps"].as_f64().unwrap(),
    );
    assert!(
        (speed - mean).abs() < 3.0 * std + 1e-3,
        "{speed} vs {mean} ± {std}"
    );
    let fl = v["floquet"].as_array().unwrap();
    assert_eq!(fl.len(), 13);
    for m in fl {
        let (re, im, abs) = (
            m["re"].as_f64().unwrap(),
            m["im"].as_f64().unwrap(),
            m["abs"].as_f64().unwrap(),
        );
        assert!((re.hypot(im) - abs).abs() < 1e-12 && abs < 1.0);
    }
    assert_eq!(v["stable"], true);
    assert!(v["fd"]["converged"].as_bool().unwrap());
    assert!(v["gsn"].as_f64().unwrap() > 0.0);
    let b = v["basin_msm_speed_mps"].as_array().unwrap();
    let (lo, hi) = (b[0].as_f64().unwrap(), b[1].as_f64().unwrap());
    assert!(lo < speed && speed < hi, "{lo} {speed} {hi}");
    for f in ["stability.json", "return_map.png", "floquet.png"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn stability_on_rough_terrain_reports_the_spread_instead() {
    let (code, out, err) = biped(&["stability", "--preset", "paper", "--duration", "8"]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert!(v["fixed_point"].is_null());
    assert_eq!(v["periodic"], false);
    assert!(v["spread"]["std_mps"].as_f64().unwrap() > 0.0);
    assert!(v["notes"][0].as_str().unwrap().contains("no fixed point"));
}

#[test]
fn stability_refuses_bad_input() {
    let (c, _, e) = biped(&["stability", "--settle-steps", "1"]);
    assert_one_line_error(c, &e, "--settle-steps");
    let (c, _, e) = biped(&["stability", "--preset", "v=1&preset=flat&e=3:push=20,0,0.1"]);
    assert_one_line_error(c, &e, "events");
    let (c, _, e) = biped(&["stability", "--set", "kv=abc"]);
    assert_one_line_error(c, &e, "kv");
}

#[test]
fn ground_study_cells_are_runs_that_replay() {
    let dir = tmp("ground");
    let d = dir.to_str().unwrap();
    let (code, out, err) = biped(&[
        "ground",
        "--kn",
        "1e6:1e7:2",
        "--dn",
        "1e4:2e5:2",
        "--no-generalise",
        "--out",
        d,
    ]);
    assert_eq!(code, 0, "{err}");
    let v = json(&out);
    assert_eq!(v["cells"], 4);
    assert!(v["touchdown"]["mass_kg"].as_f64().unwrap() > 1.0);
    let csv = std::fs::read_to_string(dir.join("ground.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .contains("penetration_mm,damping_ratio,restitution"));
    // Every row's link replays to its trace hash, the tangential constants tied.
    let rows = std::fs::read_to_string(dir.join("results.jsonl")).unwrap();
    let first: serde_json::Value = serde_json::from_str(rows.lines().next().unwrap()).unwrap();
    let link = first["link"].as_str().unwrap();
    for k in ["kn=1000000&", "kt=1000000&", "dn=10000&", "dtan=10000&"] {
        assert!(link.contains(k), "{k} in {link}");
    }
    let (c, o, e) = biped(&["run", "--preset", link]);
    assert_eq!(c, 0, "{e}");
    assert_eq!(json(&o)["trace_hash"], first["trace_hash"]);
    for f in ["ground.json", "ground.png"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
    let (c, _, e) = biped(&["ground", "--kn", "1e6"]);
    assert_one_line_error(c, &e, "--kn");
}
