//! The outputs are an API: the key sets of `biped run`'s summary, `trace.csv`, `steps.csv`,
//! `sweep.json`, the rows of `results.jsonl` and `cells.csv`, pinned. A key dropped or renamed
//! fails here; a key added is added to its pin (and the `schema` it appeared in noted in
//! docs/reliability.md). Keys renamed in the past stay under their old names too.

mod common;

use common::{biped, json};
use std::collections::BTreeSet;

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("outputs", name)
}

fn set(keys: &[&str]) -> BTreeSet<String> {
    keys.iter().map(|k| k.to_string()).collect()
}

fn keys(v: &serde_json::Value) -> BTreeSet<String> {
    v.as_object().expect("an object").keys().cloned().collect()
}

/// Every key of the summary since the first release (old names of renamed keys included).
const SUMMARY: &[&str] = &[
    "alpha_saturated_steps",
    "cot_mech",
    "distance_m",
    "duration_s",
    "fall_reason",
    "fell",
    "fy_bound_n",
    "fy_max_n",
    "fy_max_sampled_n",
    "fy_max_time_s",
    "fy_over_2000_s",
    "fy_over_bound_s",
    "link",
    "mean_speed_mps",
    "msm_count",
    "msm_speed_max_mps",
    "msm_speed_mean_mps",
    "msm_speed_min_mps",
    "preset",
    "rebounds",
    "schema",
    "slip_time_s",
    "step_duration_mean_s",
    "step_length_cv",
    "step_length_mean_m",
    "steps",
    "support_liftoffs",
    "t_end_s",
    "tau_max_abs_nm",
    "torso_max_abs_last_5s_rad",
    "torso_max_abs_rad",
    "torso_max_abs_recent_rad",
    "torso_max_step",
    "torso_window_s",
    "trace_hash",
];

const TRACE: &str = "time_s,support,x_c,y_c,th_st0,th_st1,th_st2,th_sw2,th_sw1,xd_c,yd_c,thd_st0,thd_st1,thd_st2,thd_sw2,thd_sw1,fx_st,fy_st,fx_sw,fy_sw,contact_st,contact_sw,slip_st,swing_des_x,swing_des_y,swing_x,swing_y,fy_des,fy_des_raw,tau_st1,tau_st2,tau_sw2,tau_sw1,tau_hip_right,tau_knee_right,tau_hip_left,tau_knee_left,x_hip,xd_hip,y_hip,yd_hip,hip_world_x,hip_world_y,hip_vx,hip_vy,torso,torso_rate,alpha,x_c_land,s_tor,s_c,energy,fx_ext,fy_ext";

const STEPS: &str =
    "step,start_s,duration_s,length_m,msm_time_s,msm_speed_mps,alpha_rad,alpha_saturated,fy_peak_n";

const SWEEP_JSON: &[&str] = &[
    "axes",
    "cells",
    "definition",
    "duration_s",
    "fingerprint",
    "format",
    "preset",
    "runs",
    "schema",
    "seeds",
    "shard",
    "tolerance_mps",
];

/// A row's own keys, before the summary's (a valid run's row has both), in file order.
const ROW: &[&str] = &[
    "run",
    "cell",
    "cell_index",
    "axes",
    "seed",
    "link",
    "duration_s",
    "valid",
    "error",
    "success",
    "v_des_mps",
    "msm_error_mps",
    "fall_kind",
];

const CELLS: &str = "cell,amp,runs,valid,successes,success_rate,falls,falls_hip_low,falls_torso,falls_stopped,falls_ground_contact,falls_diverged,falls_other,msm_error_mean_mps,msm_error_max_mps,fy_max_n,torso_max_rad,rebounds_mean,distance_mean_m,time_to_fall_mean_s,slip_mean_s,trace_hash,link,error";

#[test]
fn the_summary_and_trace_keep_every_key_they_ever_had() {
    let out = tmp("run");
    let o = out.to_str().unwrap();
    let (code, stdout, err) = biped(&["run", "--duration", "1", "--out", o]);
    assert_eq!(code, 0, "{err}");
    let s = json(&stdout);
    let mut with_figures = set(SUMMARY);
    with_figures.insert("figures".into());
    assert_eq!(keys(&s), with_figures);
    assert_eq!(s["schema"], 1);
    // The old names carry the same numbers as the new ones.
    assert_eq!(
        s["torso_max_abs_last_5s_rad"],
        s["torso_max_abs_recent_rad"]
    );
    assert_eq!(s["torso_window_s"], 5.0);
    assert_eq!(s["fy_over_2000_s"], s["fy_over_bound_s"]);
    assert_eq!(s["fy_bound_n"], 2000.0);
    let file: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(keys(&file), with_figures);
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert_eq!(trace.lines().next().unwrap(), TRACE);
    let steps = std::fs::read_to_string(out.join("steps.csv")).unwrap();
    assert_eq!(steps.lines().next().unwrap(), STEPS);
    // Without --out: the same keys but the figures.
    let (_, stdout, _) = biped(&["run", "--duration", "1"]);
    assert_eq!(keys(&json(&stdout)), set(SUMMARY));
    // A comparison: both runs' summaries in full.
    let (_, stdout, _) = biped(&["run", "--duration", "1", "--compare", "flat"]);
    let c = json(&stdout);
    assert_eq!(c["schema"], 1);
    assert_eq!(keys(&c["a"]), set(SUMMARY));
    assert_eq!(keys(&c["b"]), set(SUMMARY));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn the_sweep_files_keep_their_keys() {
    let out = tmp("sweep");
    let o = out.to_str().unwrap();
    let (code, _, err) = biped(&[
        "sweep",
        "--axis",
        "amp=0,0.01",
        "--set",
        "fallh=1.5",
        "--duration",
        "0.5",
        "--out",
        o,
    ]);
    assert_eq!(code, 0, "{err}");
    let info: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(keys(&info), set(SWEEP_JSON));
    assert_eq!(info["schema"], 1);
    let text = std::fs::read_to_string(out.join("results.jsonl")).unwrap();
    let line = text.lines().next().unwrap();
    let row: serde_json::Map<String, serde_json::Value> = serde_json::from_str(line).unwrap();
    let mut expected: Vec<&str> = ROW.to_vec();
    let summary: Vec<&str> = SUMMARY
        .iter()
        .copied()
        .filter(|k| {
            // The summary's own keys; the CLI's additions and old names are not in rows.
            !matches!(
                *k,
                "duration_s"
                    | "link"
                    | "preset"
                    | "schema"
                    | "torso_max_abs_last_5s_rad"
                    | "fy_over_2000_s"
            )
        })
        .collect();
    expected.extend(&summary);
    expected.push("checksum");
    let got: BTreeSet<String> = row.keys().cloned().collect();
    assert_eq!(got, set(&expected));
    // In the file: the row's own keys first, in order, the checksum last.
    let at: Vec<usize> = ROW
        .iter()
        .map(|k| line.find(&format!("\"{k}\":")).unwrap())
        .collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{line}");
    assert!(line.contains(",\"checksum\":\""), "{line}");
    assert!(
        line.rsplit_once(",\"checksum\":\"").unwrap().1.len() == 18,
        "{line}"
    );
    assert_eq!(row["fall_kind"], "hip_low");
    let cells = std::fs::read_to_string(out.join("cells.csv")).unwrap();
    assert_eq!(cells.lines().next().unwrap(), CELLS);
    // The fall is counted in its kind's column.
    let first: Vec<&str> = cells.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first[7], "1", "falls_hip_low of {cells}");
    let _ = std::fs::remove_dir_all(&out);
}
