//! No combination of valid values may crash: random presets — any subset of keys, values anywhere
//! in their ranges including the ends, spread by ratios over wide ranges — each read as a share
//! link and walked for a few seconds. Every run must end without a panic and with every number
//! it reports finite; every part of a link that is not applied must come back as a one-line
//! notice; and a preset that passes the constraints must start.
//!
//! Deterministic (a fixed seed); `BIPED_PRESET_CASES=N BIPED_PRESET_SEED=S` explores further.

use biped_core::metrics::Summary;
use biped_core::preset::{builtin_names, fragment, parse_link, Kind, Param, Scale, PARAMS};
use biped_core::run;
use biped_core::trace::{Value, COLUMNS};
use rayon::prelude::*;

/// SplitMix64: a small, fast generator with a fixed seed, so CI sees the same presets.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A valid value of `p`: an end of the range one time in four, else spread evenly, or by
/// ratios where the range spans decades (the registry's log scale, or a range from zero to
/// over a thousand times its smallest useful value).
fn value(p: &Param, r: &mut Rng) -> f64 {
    match p.kind {
        Kind::Choice(names) => (r.next() % names.len() as u64) as f64,
        Kind::Bool => (r.next() % 2) as f64,
        Kind::Int => (r.next() % 1000).min(p.max as u64) as f64,
        Kind::Real => {
            let u = r.unit();
            match r.next() % 8 {
                0 => p.min,
                1 => p.max,
                _ => {
                    let wide = p.scale == Scale::Log || (p.min > 0.0 && p.max / p.min > 100.0);
                    if wide && p.max > 0.0 {
                        let lo = if p.min > 0.0 { p.min } else { p.max * 1e-6 };
                        (lo.ln() + u * (p.max.ln() - lo.ln()))
                            .exp()
                            .clamp(p.min, p.max)
                    } else {
                        p.min + u * (p.max - p.min)
                    }
                }
            }
        }
    }
}

fn summary_numbers(s: &Summary) -> Vec<(&'static str, f64)> {
    let mut v = vec![
        ("t_end_s", s.t_end_s),
        ("distance_m", s.distance_m),
        ("mean_speed_mps", s.mean_speed_mps),
        ("torso_max_abs_rad", s.torso_max_abs_rad),
        ("torso_max_abs_recent_rad", s.torso_max_abs_recent_rad),
        ("fy_max_n", s.fy_max_n),
        ("fy_max_sampled_n", s.fy_max_sampled_n),
        ("fy_max_time_s", s.fy_max_time_s),
        ("fy_over_bound_s", s.fy_over_bound_s),
        ("tau_max_abs_nm", s.tau_max_abs_nm),
        ("slip_time_s", s.slip_time_s),
    ];
    for (k, o) in [
        ("msm_speed_mean_mps", s.msm_speed_mean_mps),
        ("msm_speed_min_mps", s.msm_speed_min_mps),
        ("msm_speed_max_mps", s.msm_speed_max_mps),
        ("step_length_mean_m", s.step_length_mean_m),
        ("step_length_cv", s.step_length_cv),
        ("step_duration_mean_s", s.step_duration_mean_s),
    ] {
        if let Some(x) = o {
            v.push((k, x));
        }
    }
    v
}

/// One random preset through the whole pipeline; `Err` says what went wrong.
fn case(seed: u64) -> Result<(), String> {
    let mut r = Rng(seed);
    let names = builtin_names();
    let mut link = format!(
        "v=1&preset={}",
        names[(r.next() % names.len() as u64) as usize]
    );
    // Any subset of keys: each key with probability 1/4.
    for p in PARAMS {
        if p.key == "until" || r.next() % 4 != 0 {
            continue;
        }
        let v = value(p, &mut r);
        link.push_str(&format!("&{}={}", p.key, p.format(v)));
    }
    let parsed = parse_link(&link);
    for n in &parsed.notices {
        if n.message.is_empty() || n.message.contains('\n') {
            return Err(format!("{link}: notice not one line: {n:?}"));
        }
    }
    let preset = parsed.preset;
    preset
        .validate()
        .map_err(|e| format!("{link}: the link reader left an invalid preset: {e}"))?;
    let mut bad_sample = None;
    let w = run::walk(&preset, 2.0, |s| {
        if bad_sample.is_none() {
            for c in COLUMNS {
                if let Value::Num(x) = (c.value)(s) {
                    if !x.is_finite() {
                        bad_sample = Some(format!("{} = {x} at t = {}", c.name, s.time));
                    }
                }
            }
        }
    })
    .map_err(|e| format!("{}: a valid preset did not start: {e}", fragment(&preset)))?;
    if let Some(b) = bad_sample {
        return Err(format!("{}: trace {b}", fragment(&preset)));
    }
    for (k, x) in summary_numbers(&w.summary()) {
        if !x.is_finite() {
            return Err(format!("{}: summary {k} = {x}", fragment(&preset)));
        }
    }
    Ok(())
}

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn random_presets_never_crash() {
    let cases = env("BIPED_PRESET_CASES", 600);
    assert!(cases > 0, "BIPED_PRESET_CASES=0 would run no random preset");
    let seed = env("BIPED_PRESET_SEED", 0x5EED_B1BE_D000);
    let failures: Vec<String> = (0..cases)
        .into_par_iter()
        .filter_map(|i| {
            let s = seed.wrapping_add(i.wrapping_mul(0x9E37_79B9_7F4A_7C15));
            match std::panic::catch_unwind(|| case(s)) {
                Ok(Ok(())) => None,
                Ok(Err(e)) => Some(e),
                Err(p) => Some(format!(
                    "case {i}: panic: {}",
                    p.downcast_ref::<String>()
                        .cloned()
                        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_default()
                )),
            }
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {cases} random presets failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The case the issue found: a clip made empty by one key opens with a notice and the last good
/// parameters, naming both keys; the same edit through the panel's `set` is refused.
#[test]
fn an_empty_force_clip_is_refused_with_both_keys() {
    for link in ["v=1&preset=paper&fmax=100", "v=1&preset=paper&fmin=2000"] {
        let r = parse_link(link);
        assert_eq!(r.notices.len(), 1, "{link}: {:?}", r.notices);
        let m = &r.notices[0].message;
        assert!(m.contains("fmin") && m.contains("fmax"), "{m}");
        assert_eq!(r.preset.control.height.f_clip, [250.0, 1500.0]);
    }
    let mut p = biped_core::preset::builtin("paper").unwrap();
    let fmax = biped_core::preset::param("fmax").unwrap();
    let e = p.set(fmax, 100.0).unwrap_err();
    assert!(
        matches!(
            e,
            biped_core::Error::Conflict {
                first: "fmax",
                second: "fmin",
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        p.control.height.f_clip[1], 1500.0,
        "a refused edit changes nothing"
    );
    // The CLI's --set list is checked as a whole.
    let e = run::preset_with("paper", &["fmin=2000".into()]).unwrap_err();
    assert!(e.to_string().contains("fmin and fmax"), "{e}");
    assert!(run::preset_with("paper", &["fmax=3000".into(), "fmin=2000".into()]).is_ok());
}
