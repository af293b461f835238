//! Pinned trajectories: every built-in preset, walked for 20 s, must give exactly these trace
//! hashes and exactly this `trace.csv` (by digest). A refactor changes none of them; a deliberate
//! change of the model, the controller or a default updates the pins in the same commit and says
//! why in its message.
//!
//! To see the current values after a deliberate change:
//! `cargo test --release -p biped-core --test pinned -- --nocapture`.

use biped_core::preset::{parse_link, BUILTINS};
use biped_core::run::Run;
use biped_core::trace::{csv_header, csv_row};

/// (link or built-in preset, trace hash after 20 s, FNV-1a 64 of the 20-s trace.csv text).
const PINS: &[(&str, &str, &str)] = &[
    ("paper", "9c895d5e5500d955", "491079ac29985523"),
    (
        "paper-position-control",
        "ca1d2a52ad2ae752",
        "2be772d646321590",
    ),
    ("paper-pure-sign", "3ef66afa6dd46f82", "49348250ad740533"),
    ("flat", "943a416a55cfb480", "6eb5ba9f25e5dd02"),
    ("rough-steps", "39084da7413f86d4", "a4c7b38ebc01cbda"),
    ("slow", "ca90aef03bf53c90", "9705db85e66b4df8"),
    ("fast", "a7243b10ee8b719e", "74673f817b72ac96"),
    ("vertical-risers", "c133f1f3fcc4b9ea", "4ed9a4bfbd79aa53"),
    ("robust", "35ef1efcf9f58bb7", "c75700f464064e9d"),
];

/// Links beyond the built-ins that must keep their trajectories too (terrains and options the
/// built-ins do not exercise, and timed events: parameter changes and pushes).
const LINK_PINS: &[(&str, &str, &str)] = &[
    (
        "v=1&preset=rough-steps&seed=7",
        "dea8dc488bebc92c",
        "f0dbca84dc3f1345",
    ),
    (
        "v=1&preset=paper&kv=1.2&terrain=slope&slope=0.03",
        "a8960479e07f3444",
        "fa563237ad00d3cb",
    ),
    (
        "v=1&preset=paper&terrain=steps&steph=0.04&stepw=0.05&seed=3",
        "91b53d909815a542",
        "3cfea006ea91207f",
    ),
    (
        "v=1&preset=paper&integ=rk4&dt=0.0002",
        "2e9c1f4b64fd38a1",
        "1f6757b68e77080d",
    ),
    (
        "v=1&preset=paper&swing=task&hctl=position&pff=false&amp=0.02&omega=25",
        "838698bbd05aae9d",
        "88d450295de80746",
    ),
    (
        "v=1&preset=flat&vdes=1.2&mu=0.6&tau0=gravity-row",
        "f09a1e551710788b",
        "f135945fa5069ebc",
    ),
    (
        "v=1&preset=slow&geom=vertical&side=left&vx0=0.3&sgrav=true&first=nominal",
        "818e80c7fb275b53",
        "9f86394a1ea61a30",
    ),
    (
        "v=1&preset=paper&e=4:push=20,0,0.1&e=6.5:kv=1.1&e=6.5:swing=task&e=9:push=-5,3,0.25",
        "6ee69473d366f294",
        "ffe3ef392fa505cc",
    ),
    (
        "v=1&preset=rough-steps&e=3:push=-60,0,0.1&e=3.02:push=0,-10,0.05",
        "49ae86e0f845b67e",
        "e07875fee3cfd6e7",
    ),
];

fn fnv(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn walk(link: &str) -> (String, String) {
    let parsed = parse_link(link);
    assert!(parsed.notices.is_empty(), "{link}: {:?}", parsed.notices);
    let p = parsed.preset;
    let mut w = Run::new(&p).unwrap();
    let mut csv = csv_header();
    w.run_until(20.0, |s| csv_row(&mut csv, s));
    (
        format!("{:016x}", w.walker().trace_hash()),
        format!("{:016x}", fnv(csv.as_bytes())),
    )
}

#[test]
fn built_in_presets_keep_their_trajectories() {
    let mut now = Vec::new();
    let mut failures = Vec::new();
    for b in BUILTINS {
        let (hash, csv) = walk(b.name);
        println!("    (\"{}\", \"{hash}\", \"{csv}\"),", b.name);
        match PINS.iter().find(|p| p.0 == b.name) {
            None => failures.push(format!("{}: no pin", b.name)),
            Some((_, h, c)) => {
                if *h != hash {
                    failures.push(format!("{}: trace hash {hash}, pinned {h}", b.name));
                }
                if *c != csv {
                    failures.push(format!("{}: trace.csv digest {csv}, pinned {c}", b.name));
                }
            }
        }
        now.push(b.name);
    }
    for (name, _, _) in PINS {
        if !now.contains(name) {
            failures.push(format!("{name}: pinned but no longer a built-in preset"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn other_links_keep_their_trajectories() {
    let mut failures = Vec::new();
    for (link, h, c) in LINK_PINS {
        let (hash, csv) = walk(link);
        println!("    (\"{link}\", \"{hash}\", \"{csv}\"),");
        if *h != hash || *c != csv {
            failures.push(format!("{link}: {hash} / {csv}, pinned {h} / {c}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
