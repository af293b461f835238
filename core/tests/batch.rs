//! Batched walking gives every walk the bits of its single walk: random presets (any keys, any
//! values in range, both integrators, other steps and control periods), walks that fall at
//! different times, timed events (pushes and live parameter changes), different durations, runs
//! resumed from the middle, and more walks than lanes (lanes refilled as walks end). Compared by
//! trace hash, the whole summary and every sample.
//!
//! The pins themselves walked through the batch are in `pinned.rs`.

use biped_core::batch::{self, Driver, LANES};
use biped_core::preset::{builtin_names, parse_link, Kind, Preset, PARAMS};
use biped_core::run::{self, Run};
use biped_core::sample::Sample;
use biped_core::sim::{Sim, StepEvent};
use biped_core::walk::Walker;

/// SplitMix64 with a fixed seed (the same presets in CI every time).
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

/// A random valid preset: a built-in with a few keys changed anywhere in their ranges, some
/// events, and how long to walk it.
fn random_job(r: &mut Rng) -> (Preset, f64) {
    let names = builtin_names();
    let mut link = format!(
        "v=1&preset={}",
        names[(r.next() % names.len() as u64) as usize]
    );
    for p in PARAMS {
        if p.key == "until" || r.next() % 6 != 0 {
            continue;
        }
        let v = match p.kind {
            Kind::Choice(names) => (r.next() % names.len() as u64) as f64,
            Kind::Bool => (r.next() % 2) as f64,
            Kind::Int => (r.next() % 1000).min(p.max as u64) as f64,
            Kind::Real => p.min + r.unit() * (p.max - p.min),
        };
        link.push_str(&format!("&{}={}", p.key, p.format(v)));
    }
    // Pushes of every size (many walks fall from them, at different times) and live changes.
    let duration = 0.5 + 3.5 * r.unit();
    for _ in 0..r.next() % 3 {
        let t = duration * r.unit() * 0.9;
        let ix = 120.0 * (r.unit() - 0.5);
        link.push_str(&format!("&e={t:.3}:push={ix:.2},0,0.1"));
    }
    if r.next() % 3 == 0 {
        let t = duration * r.unit() * 0.9;
        link.push_str(&format!("&e={t:.3}:kv={:.2}", 0.3 + r.unit()));
    }
    let parsed = parse_link(&link);
    (parsed.preset, duration)
}

/// The scalar walk of each job: its walker and samples (an error for a job that cannot start).
fn single(jobs: &[(Preset, f64)]) -> Vec<Result<(Walker, Vec<Sample>), String>> {
    jobs.iter()
        .map(|(p, d)| {
            let mut samples = Vec::new();
            run::walk(p, *d, |s| samples.push(*s))
                .map(|w| (w, samples))
                .map_err(|e| e.to_string())
        })
        .collect()
}

fn same(link: &str, a: &Walker, sa: &[Sample], b: &Walker, sb: &[Sample]) -> Result<(), String> {
    if a.trace_hash() != b.trace_hash() {
        return Err(format!(
            "{link}: trace hash {:016x} batched, {:016x} single",
            b.trace_hash(),
            a.trace_hash()
        ));
    }
    // The whole summary (every metric, the fall and its reason) and every sample, as their
    // Debug text (every bit of every number; NaN where both have NaN compares equal there).
    let (ja, jb) = (format!("{:?}", a.summary()), format!("{:?}", b.summary()));
    if ja != jb {
        return Err(format!("{link}: summary\n  batched {jb}\n  single  {ja}"));
    }
    if sa.len() != sb.len() {
        return Err(format!(
            "{link}: {} samples batched, {}",
            sb.len(),
            sa.len()
        ));
    }
    for (x, y) in sa.iter().zip(sb) {
        if format!("{x:?}") != format!("{y:?}") {
            return Err(format!("{link}: sample at t = {} differs", x.time));
        }
    }
    Ok(())
}

#[test]
fn random_presets_walk_the_same_in_a_batch() {
    let mut r = Rng(0x5EED_BA7C);
    let jobs: Vec<_> = (0..28).map(|_| random_job(&mut r)).collect();
    let want = single(&jobs);
    let mut samples: Vec<Vec<Sample>> = jobs.iter().map(|_| Vec::new()).collect();
    let got = batch::walk_many(&jobs, |i, s| samples[i].push(*s));
    let mut falls = Vec::new();
    let mut failures = Vec::new();
    for (i, (w, g)) in want.iter().zip(&got).enumerate() {
        let link = biped_core::preset::fragment(&jobs[i].0);
        match (w, g) {
            (Ok((a, sa)), Ok(b)) => {
                if a.fallen() {
                    falls.push(a.time());
                }
                if let Err(e) = same(&link, a, sa, b, &samples[i]) {
                    failures.push(e);
                }
            }
            (Err(a), Err(b)) if *a == b.to_string() => {}
            (a, b) => failures.push(format!(
                "{link}: single {:?}, batched {:?}",
                a.as_ref().err(),
                b.as_ref().err()
            )),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The set exercises what it claims: falls at different times, walks that do not fall.
    falls.sort_by(f64::total_cmp);
    falls.dedup();
    assert!(falls.len() >= 3, "falls at {falls:?}");
    assert!(got.iter().flatten().any(|w| !w.fallen()));
}

#[test]
fn runs_resumed_mid_walk_end_as_their_own_run_until() {
    // Runs stopped at different samples (one with its push already under way), then taken on
    // together to different ends; and more runs than lanes.
    let links = [
        "v=1&preset=paper&e=1.2:push=25,0,0.2",
        "v=1&preset=rough-steps&e=0.8:push=-40,5,0.1&e=1.5:mu=0.5",
        "v=1&preset=flat&integ=rk4&dt=0.0002",
        "v=1&preset=slow&cdt=0.002",
        "v=1&preset=robust",
        "v=1&preset=paper&e=0.3:push=200,0,0.1",
    ];
    let mut starts = Vec::new();
    let mut want = Vec::new();
    for (k, link) in links.iter().cycle().take(2 * LANES + 1).enumerate() {
        let p = parse_link(link).preset;
        let mut run = Run::new(&p).unwrap();
        run.run_until(0.9 + 0.01 * k as f64, |_| {});
        let end = 2.0 + 0.25 * k as f64;
        let mut alone = run.clone();
        alone.run_until(end, |_| {});
        want.push(alone);
        starts.push((run, end));
    }
    let got = batch::run_many(starts, |_, _| {});
    for (a, b) in want.iter().zip(&got) {
        assert_eq!(a.walker().trace_hash(), b.walker().trace_hash());
        assert_eq!(a.samples(), b.samples());
        assert_eq!(
            format!("{:?}", a.walker().summary()),
            format!("{:?}", b.walker().summary())
        );
    }
}

/// A driver that hands out its next walk only when the previous one is done (a search's
/// trials), watching every physics step: the batch waits for it and gives the same steps.
struct OneAtATime {
    walkers: Vec<Walker>,
    next: usize,
    busy: bool,
    ends: Vec<u64>,
    steps: Vec<Vec<(u64, bool)>>,
    out: Vec<Option<Walker>>,
}

impl Driver for OneAtATime {
    type Walk = Walker;
    fn next(&mut self) -> Option<(usize, Walker)> {
        if self.busy || self.next == self.walkers.len() {
            return None;
        }
        self.busy = true;
        self.next += 1;
        Some((self.next - 1, self.walkers[self.next - 1].clone()))
    }
    fn proceed(&mut self, id: usize, w: &Walker) -> bool {
        w.samples() < self.ends[id]
    }
    fn on_step(&mut self, id: usize, sim: &Sim, ev: StepEvent) {
        self.steps[id].push((sim.state.time.to_bits(), ev == StepEvent::Touchdown));
    }
    fn done(&mut self, id: usize, w: Walker) {
        self.busy = false;
        self.out[id] = Some(w);
    }
}

#[test]
fn a_driver_that_feeds_one_walk_at_a_time_gets_the_same_steps() {
    let setups: Vec<_> = ["paper", "fast", "rough-steps"]
        .iter()
        .map(|n| run::resolve(n).unwrap().setup())
        .collect();
    let walkers: Vec<Walker> = setups.iter().map(|s| Walker::new(s).unwrap()).collect();
    let ends = vec![800, 1200, 1000];
    let mut d = OneAtATime {
        walkers: walkers.clone(),
        next: 0,
        busy: false,
        ends: ends.clone(),
        steps: vec![Vec::new(); 3],
        out: vec![None, None, None],
    };
    batch::drive::<_, LANES>(&mut d);
    for (k, mut w) in walkers.into_iter().enumerate() {
        let mut steps = Vec::new();
        while w.samples() < ends[k] {
            if w.advance_observed(|sim, ev| {
                steps.push((sim.state.time.to_bits(), ev == StepEvent::Touchdown))
            })
            .is_none()
            {
                break;
            }
        }
        let b = d.out[k].as_ref().unwrap();
        assert_eq!(w.trace_hash(), b.trace_hash(), "walk {k}");
        assert_eq!(steps, d.steps[k], "walk {k}: physics steps observed");
        assert!(steps.iter().any(|s| s.1), "walk {k} has touchdowns");
    }
}

#[test]
fn a_job_that_cannot_start_comes_back_as_its_error() {
    let good = run::resolve("paper").unwrap();
    let mut late = good.clone();
    late.events = parse_link("v=1&preset=paper&e=5:push=10,0,0.1")
        .preset
        .events;
    let jobs = vec![(good.clone(), 0.5), (late.clone(), 1.0), (good, 0.3)];
    let got = batch::walk_many(&jobs, |_, _| {});
    let want = run::walk(&late, 1.0, |_| {}).unwrap_err().to_string();
    assert_eq!(got[1].as_ref().unwrap_err().to_string(), want);
    assert_eq!(got[0].as_ref().unwrap().samples(), 500);
    assert_eq!(got[2].as_ref().unwrap().samples(), 300);
}

#[test]
fn summaries_of_links_are_their_single_runs() {
    let links = [
        ("paper", Some(1.5)),
        ("v=1&preset=flat&until=1.2", None),
        ("no-such-preset", None),
        ("v=1&preset=rough-steps&e=0.5:push=-80,0,0.1", Some(2.0)),
    ];
    let got = batch::summaries(&links);
    for ((link, d), g) in links.iter().zip(&got) {
        let want = run::summary(link, *d);
        assert_eq!(format!("{want:?}"), format!("{g:?}"), "{link}");
    }
    assert!(got[2].is_err());
}
