//! Pinned trajectories: every built-in preset, walked for 20 s, must give exactly these trace
//! hashes and exactly this `trace.csv` (by digest). A refactor changes none of them; a deliberate
//! change of the model, the controller or a default updates the pins in the same commit and says
//! why in its message.
//!
//! To see the current values after a deliberate change:
//! `cargo test --release -p biped-core --test pinned -- --nocapture`.

use biped_core::batch;
use biped_core::preset::{parse_link, BUILTINS};
use biped_core::run::Run;
use biped_core::trace::{csv_header, csv_row};

/// (link or built-in preset, trace hash after 20 s, FNV-1a 64 of the 20-s trace.csv text).
const PINS: &[(&str, &str, &str)] = &[
    ("paper", "28b00ecd05e3542e", "99c4713c0298bd84"),
    (
        "paper-position-control",
        "1d0a1532bd9ef189",
        "6ea67337dd821518",
    ),
    ("paper-pure-sign", "14e71c8c7b7443e6", "c3bbd635a75a890e"),
    ("flat", "42a0c8c95a072e6c", "000722380caeb5fa"),
    ("rough-steps", "f274ed09bf35f448", "fb098cbfc25ef8dc"),
    ("slow", "faaa70e65b9f1983", "37cfcc011690f75e"),
    ("fast", "b040646196ad77c1", "2d0b350fca4f8413"),
    ("vertical-risers", "e478a894775f9eb4", "62b65c2ae6921bf1"),
    ("robust", "1a3ef63b8aad137e", "dadd45d4767da068"),
    // The earlier default ground: the paper preset's trajectory before the ground changed.
    ("paper-hard-ground", "9c895d5e5500d955", "3bcf03238a0a43b7"),
];

/// Links beyond the built-ins that must keep their trajectories too (terrains and options the
/// built-ins do not exercise, and timed events: parameter changes and pushes).
const LINK_PINS: &[(&str, &str, &str)] = &[
    (
        "v=1&preset=rough-steps&seed=7",
        "822691af3f01cff2",
        "3be7d0063301aecf",
    ),
    (
        "v=1&preset=paper&kv=1.2&terrain=slope&slope=0.03",
        "4300a2c75e0efa71",
        "abf632aed6019bf7",
    ),
    (
        "v=1&preset=paper&terrain=steps&steph=0.04&stepw=0.05&seed=3",
        "f5c93d2d8136f1db",
        "1c98a8d36d71f757",
    ),
    (
        "v=1&preset=paper&integ=rk4&dt=0.0002",
        "918ca7760089ec4e",
        "394af644fba34a93",
    ),
    (
        "v=1&preset=paper&swing=task&hctl=position&pff=false&amp=0.02&omega=25",
        "af68600538597719",
        "548abf027e6a2a5a",
    ),
    (
        "v=1&preset=flat&vdes=1.2&mu=0.6&tau0=gravity-row",
        "aac0f48966eebd94",
        "d49bd9e7c4d083a8",
    ),
    (
        "v=1&preset=slow&geom=vertical&side=left&vx0=0.3&sgrav=true&first=nominal",
        "2c695ea790a7dffa",
        "8ade7f6d5d150b3f",
    ),
    (
        "v=1&preset=paper&e=4:push=20,0,0.1&e=6.5:kv=1.1&e=6.5:swing=task&e=9:push=-5,3,0.25",
        "212e74e627188a2c",
        "ef74cb95f786ceb0",
    ),
    (
        "v=1&preset=rough-steps&e=3:push=-60,0,0.1&e=3.02:push=0,-10,0.05",
        "b40dbee0c884b556",
        "de76b34fcc870f34",
    ),
    // The drop terrain: a 10-cm step down 3 m ahead (the paper's controller falls at it), an
    // 8-cm step up (it walks on), and a 3-cm step down with eq. 2's vertical contact.
    (
        "v=1&preset=paper&terrain=drop",
        "a50e75a2075eb8f5",
        "6f65b2741e8ccfd5",
    ),
    (
        "v=1&preset=paper&terrain=drop&droph=-0.08",
        "60cd0bc83f5ea3b2",
        "68a35d97c0bdc667",
    ),
    (
        "v=1&preset=flat&terrain=drop&droph=0.03&dropx=1.5&geom=vertical",
        "cf7b700de43b7f8a",
        "a8f6c20e88d8cd67",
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

/// Every pin again, walked together through the batch ([`batch::walk_many`], lanes refilled as
/// walks end): each lane's trace hash and `trace.csv` are the single walk's pins, bit for bit.
#[test]
fn batched_walks_keep_the_pinned_trajectories() {
    let pins: Vec<_> = PINS.iter().chain(LINK_PINS).collect();
    let jobs: Vec<_> = pins
        .iter()
        .map(|(link, _, _)| (parse_link(link).preset, 20.0))
        .collect();
    let mut csv: Vec<String> = pins.iter().map(|_| csv_header()).collect();
    let walks = batch::walk_many(&jobs, |i, s| csv_row(&mut csv[i], s));
    let mut failures = Vec::new();
    for (((link, h, c), w), text) in pins.iter().zip(walks).zip(&csv) {
        let hash = format!("{:016x}", w.unwrap().trace_hash());
        let digest = format!("{:016x}", fnv(text.as_bytes()));
        if hash != *h || digest != *c {
            failures.push(format!(
                "{link}: batched {hash} / {digest}, pinned {h} / {c}"
            ));
        }
    }
    // A batch one lane wide (WebAssembly's width).
    for ((link, h, _), hash) in pins.iter().zip(widths::<1>(&jobs)) {
        if hash != *h {
            failures.push(format!("{link}: one lane {hash}, pinned {h}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The trace hashes of `jobs` walked `N` at a time.
fn widths<const N: usize>(jobs: &[(biped_core::preset::Preset, f64)]) -> Vec<String> {
    struct Pins {
        queue: Vec<(usize, Run, u64)>,
        ends: Vec<u64>,
        out: Vec<String>,
    }
    impl batch::Driver for Pins {
        type Walk = Run;
        fn next(&mut self) -> Option<(usize, Run)> {
            let (i, r, end) = self.queue.pop()?;
            self.ends[i] = end;
            Some((i, r))
        }
        fn proceed(&mut self, id: usize, w: &biped_core::walk::Walker) -> bool {
            w.samples() < self.ends[id]
        }
        fn done(&mut self, id: usize, r: Run) {
            self.out[id] = format!("{:016x}", r.walker().trace_hash());
        }
    }
    let mut d = Pins {
        queue: jobs
            .iter()
            .enumerate()
            .map(|(i, (p, t))| {
                let r = Run::new(p).unwrap();
                let end = r.end_sample(*t);
                (i, r, end)
            })
            .collect(),
        ends: vec![0; jobs.len()],
        out: vec![String::new(); jobs.len()],
    };
    batch::drive::<_, N>(&mut d);
    d.out
}
