//! The timeline's cost: memory of the keyframes after a long run and the time of a seek to a
//! random control sample (restore the nearest keyframe, re-simulate to the sample), natively.
//! The browser's figures come from `tests/web/seek-bench.mjs`.
//!
//! `cargo run --release -p biped-core --example timeline [-- LINK SECONDS SEEKS]`
//! (defaults: the paper preset with a push, 120 s, 2000 seeks to random samples and as many to
//! the sample before a keyframe, the worst case). Prints one JSON line.

use biped_core::preset::parse_link;
use biped_core::run::Run;
use biped_core::timeline::Timeline;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let link = args
        .first()
        .cloned()
        .unwrap_or_else(|| "v=1&preset=paper&e=30:push=15,0,0.1&e=60:kv=0.9".into());
    let seconds: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(120.0);
    let seeks: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(2000);
    let parsed = parse_link(&link);
    if !parsed.notices.is_empty() {
        eprintln!("{:?}", parsed.notices);
        std::process::exit(2);
    }
    let mut head = Run::new(&parsed.preset).expect("a valid preset");
    let mut tl = Timeline::new(&head);
    let t0 = Instant::now();
    let n = libm::round(seconds / head.walker().setup.control.control_dt) as u64;
    while head.samples() < n {
        if head.advance().is_none() {
            break;
        }
        tl.observe(&head);
    }
    let sim_s = t0.elapsed().as_secs_f64();
    // Seeks to pseudo-random samples (xorshift, fixed seed), timed one by one.
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut times = Vec::with_capacity(seeks);
    let mut check = 0u64;
    for _ in 0..seeks {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let k = x % (head.samples() + 1);
        let t = Instant::now();
        let r = tl.seek(k, &head);
        times.push(t.elapsed().as_secs_f64() * 1e3);
        check ^= r.walker().trace_hash();
    }
    // The worst case: one sample before a keyframe (the most re-simulation a seek does).
    let stride = tl.stride();
    let mut worst = Vec::with_capacity(seeks);
    for i in 0..seeks as u64 {
        let k = ((i * 7919) % (head.samples() / stride)) * stride + stride - 1;
        let t = Instant::now();
        let r = tl.seek(k, &head);
        worst.push(t.elapsed().as_secs_f64() * 1e3);
        check ^= r.walker().trace_hash();
    }
    worst.sort_by(f64::total_cmp);
    times.sort_by(f64::total_cmp);
    let mean = times.iter().sum::<f64>() / times.len().max(1) as f64;
    let pct = |p: f64| times[((times.len() - 1) as f64 * p) as usize];
    let wpct = |p: f64| worst[((worst.len() - 1) as f64 * p) as usize];
    println!(
        "{{\"link\":\"{link}\",\"simulated_s\":{:.3},\"sim_wall_s\":{sim_s:.3},\"keyframes\":{},\"stride_samples\":{},\"keyframe_memory_mb\":{:.2},\"seeks\":{seeks},\"seek_ms_mean\":{mean:.3},\"seek_ms_p50\":{:.3},\"seek_ms_p99\":{:.3},\"seek_ms_max\":{:.3},\"worst_case_seek_ms_p50\":{:.3},\"worst_case_seek_ms_p99\":{:.3},\"check\":\"{check:016x}\"}}",
        head.time(),
        tl.len(),
        tl.stride(),
        tl.memory_bytes() as f64 / (1 << 20) as f64,
        pct(0.5),
        pct(0.99),
        times.last().copied().unwrap_or(0.0),
        wpct(0.5),
        wpct(0.99),
    );
}
