//! Share links: round trip, robustness of the parser against random and mutated
//! fragments, and literal version-1 links that must keep opening as they did.

use biped_core::preset::{
    apply_set, builtin, builtin_names, fragment, link, parse_link, Kind, Preset, MAX_FRAGMENT,
    PARAMS,
};
use biped_core::Error;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Every parameter of a parsed preset is valid, whatever the input was.
fn assert_valid(p: &Preset) {
    for param in PARAMS {
        if param.key == "until" {
            continue;
        }
        let v = p.get(param);
        assert!(param.check(v).is_ok(), "{} = {v} invalid", param.key);
    }
}

/// A random valid value for a parameter, from a 64-bit seed.
fn value(param: &biped_core::preset::Param, r: u64, r2: u64) -> f64 {
    let u = (r >> 11) as f64 / (1u64 << 53) as f64;
    match param.kind {
        Kind::Choice(names) => (r % names.len() as u64) as f64,
        Kind::Bool => (r % 2) as f64,
        Kind::Int => ((r >> 11) % (param.max as u64 + 1)) as f64,
        Kind::Real => {
            let v = if param.min > 0.0 && param.max / param.min > 100.0 {
                (param.min.ln() + u * (param.max.ln() - param.min.ln())).exp()
            } else {
                param.min + u * (param.max - param.min)
            };
            // Occasionally an exact bound or a short decimal, as people type them.
            match r2 % 8 {
                0 => param.min,
                1 => param.max,
                2 => (v * 1000.0).round() / 1000.0,
                _ => v,
            }
            .clamp(param.min, param.max)
        }
    }
}

#[test]
fn round_trip_of_random_valid_presets() {
    let mut runner = TestRunner::new(Config {
        cases: 2000,
        ..Config::default()
    });
    let names = builtin_names();
    runner
        .run(
            &(
                0..names.len(),
                prop::collection::vec((any::<u64>(), any::<u64>(), any::<bool>()), PARAMS.len()),
            ),
            |(base, vals)| {
                let mut p = builtin(names[base]).unwrap();
                for (param, (r, r2, use_it)) in PARAMS.iter().zip(vals) {
                    if use_it {
                        let v = value(param, r, r2);
                        p.assign(param, v).unwrap();
                    }
                }
                let f = fragment(&p);
                let back = parse_link(&f);
                if let Err(e) = p.validate() {
                    // Values valid alone but not together: the link opens with a notice naming
                    // the constraint, and with parameters that hold together.
                    prop_assert!(!back.notices.is_empty(), "{f}: no notice for {e}");
                    prop_assert!(back.preset.validate().is_ok(), "{f}: still invalid");
                    return Ok(());
                }
                prop_assert!(back.notices.is_empty(), "{f}: {:?}", back.notices);
                prop_assert_eq!(&back.preset, &p, "{}", f);
                // The whole link reads the same as its fragment.
                let l = link("http://127.0.0.1:8080/", &p);
                prop_assert_eq!(&parse_link(&l).preset, &p);
                Ok(())
            },
        )
        .unwrap();
}

/// Characters that links are made of, and some that they are not.
const ALPHABET: &[&str] = &[
    "=",
    "&",
    "#",
    "%",
    "%2",
    "%3D",
    "v",
    "1",
    "0",
    ".",
    "-",
    "+",
    "e",
    "E",
    "9",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "1e999",
    "kv",
    "mu",
    "terrain",
    "steps",
    "seed",
    "preset",
    "paper",
    "flat",
    "until",
    "h1",
    "é",
    "∞",
    " ",
    "\u{0}",
    "\n",
    "?",
    "/",
    "http://x/",
    "v=1",
    "v=2",
    "&&",
    "==",
    "0x10",
    "18446744073709551616",
    "true",
    "off",
    ":",
    ",",
    "e=",
    "e=1:",
    "push=",
    "push=1,2,0.1",
    "kv=1",
    "a=",
    "a=v%3D1%26e%3D1%3Akv%3D2",
];

#[test]
fn parser_survives_100k_random_and_mutated_fragments() {
    let keys: Vec<&str> = PARAMS.iter().map(|p| p.key).collect();
    let mut runner = TestRunner::new(Config {
        cases: 100_000,
        failure_persistence: None,
        ..Config::default()
    });
    let token = prop::sample::select(ALPHABET.to_vec());
    let random = prop::collection::vec(token, 0..40).prop_map(|t| t.concat());
    // Mutations of valid fragments: a pair's value replaced, characters cut or inserted.
    let key = prop::sample::select(keys);
    let mutated = (
        key,
        prop::sample::select(ALPHABET.to_vec()),
        any::<u16>(),
        any::<u8>(),
    )
        .prop_map(|(k, junk, pos, op)| {
            let mut f = format!("v=1&preset=paper&{k}=0.5&kv=1.25&terrain=steps&seed=7");
            let i = (pos as usize) % (f.len() + 1);
            let i = (0..=i).rev().find(|&j| f.is_char_boundary(j)).unwrap_or(0);
            match op % 4 {
                0 => f.insert_str(i, junk),
                1 => f.truncate(i),
                2 => f = f.replacen("0.5", junk, 1),
                _ => f.push_str(&format!("&{k}={junk}")),
            }
            f
        });
    runner
        .run(&prop_oneof![random, mutated], |text| {
            let parsed = parse_link(&text);
            for n in &parsed.notices {
                prop_assert!(!n.message.trim().is_empty());
                prop_assert!(!n.message.contains('\n'));
            }
            assert_valid(&parsed.preset);
            if parsed.notices.is_empty() {
                // Accepted links round-trip.
                let again = parse_link(&fragment(&parsed.preset));
                prop_assert_eq!(&again.preset, &parsed.preset);
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn bad_links_name_every_rejected_key() {
    let r = parse_link("#v=1&kv=abc&zz=1&kp=1e99&h1=NaN&mu=inf&seed=-3&terrain=moon&ydes=0.75");
    assert_eq!(r.preset.control.y_des, 0.75);
    for k in ["kv", "zz", "kp", "h1", "mu", "seed", "terrain"] {
        let n = r
            .notices
            .iter()
            .find(|n| n.key == k)
            .unwrap_or_else(|| panic!("no notice for {k}: {:?}", r.notices));
        assert!(n.message.starts_with(k), "{}", n.message);
    }
    // The rest is the paper preset.
    let paper = builtin("paper").unwrap();
    assert_eq!(r.preset.control.k_v, paper.control.k_v);

    let version = parse_link("v=9&kv=2");
    assert_eq!(version.preset.control.k_v, 2.0);
    assert!(version.notices.iter().any(|n| n.key == "v"));

    let long = format!("v=1&kv=2&{}", "x".repeat(MAX_FRAGMENT));
    let r = parse_link(&long);
    assert_eq!(r.preset, paper);
    assert!(r.notices[0].message.contains(&MAX_FRAGMENT.to_string()));

    let unknown = parse_link("preset=moonwalk&kv=2");
    assert!(unknown.notices.iter().any(|n| n.key == "preset"));
    assert_eq!(unknown.preset.control.k_v, 2.0);
}

/// Literal links of version 1 as users will have pasted them: each must keep loading exactly
/// these values in every later version (add a migration in `preset.rs` if a key is renamed).
#[test]
fn literal_v1_links_keep_opening() {
    let cases: &[(&str, &[(&str, f64)])] = &[
        ("http://127.0.0.1:8080/#v=1&preset=paper", &[]),
        (
            "#v=1&preset=paper&kv=1.25&terrain=steps&seed=7",
            &[("kv", 1.25), ("terrain", 2.0), ("seed", 7.0)],
        ),
        (
            "v=1&preset=flat&vdes=0.9&until=20",
            &[("vdes", 0.9), ("terrain", 0.0), ("until", 20.0)],
        ),
        (
            "v=1&preset=paper-position-control&pkp=3000&pkd=100&pff=false",
            &[("hctl", 1.0), ("pkp", 3000.0), ("pkd", 100.0), ("pff", 0.0)],
        ),
        (
            "v=1&preset=rough-steps&steph=0.015&stepw=0.05&seed=42&geom=vertical&integ=rk4",
            &[
                ("terrain", 2.0),
                ("steph", 0.015),
                ("stepw", 0.05),
                ("seed", 42.0),
                ("geom", 1.0),
                ("integ", 1.0),
            ],
        ),
        (
            "v=1&preset=paper&amp=0.005&omega=19&tlayer=0&flayer=0&tau0=gravity-row",
            &[
                ("amp", 0.005),
                ("omega", 19.0),
                ("tlayer", 0.0),
                ("flayer", 0.0),
                ("tau0", 1.0),
            ],
        ),
    ];
    for (text, expect) in cases {
        let r = parse_link(text);
        assert!(r.notices.is_empty(), "{text}: {:?}", r.notices);
        for (k, v) in *expect {
            let p = biped_core::preset::param(k).unwrap();
            assert_eq!(r.preset.get(p), *v, "{text}: {k}");
        }
    }
}

#[test]
fn set_rejects_with_the_allowed_values() {
    let mut p = builtin("paper").unwrap();
    let e = apply_set(&mut p, "nosuch=1").unwrap_err().to_string();
    assert!(e.contains("allowed") && e.contains("kv"), "{e}");
    let e = apply_set(&mut p, "terrain=moon").unwrap_err();
    assert!(
        matches!(&e, Error::UnknownChoice { key: "terrain", allowed, .. } if allowed == "flat, eq25, steps, slope, drop"),
        "{e:?}"
    );
    let e = apply_set(&mut p, "kv=-1").unwrap_err();
    assert!(matches!(e, Error::OutOfRange { key: "kv", .. }), "{e:?}");
    assert!(e.to_string().contains("out of range"), "{e}");
    let e = apply_set(&mut p, "kv").unwrap_err();
    assert!(e.to_string().contains("KEY=VALUE"), "{e}");
}
