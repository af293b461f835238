//! Cost of the physics step: one dynamics evaluation; one step in contact for one walker and,
//! per walker, for a batch of walkers stepped together; 20 s of simulated time with the passive
//! walker falling onto the paper's eq. (25) terrain from Table 2; and whole controlled walks, one
//! at a time and batched.
//!
//! `cargo bench -p biped-core --bench step` (docs/performance.md compares the step with the
//! reference kernel run in the same session).
//!
//! A step is timed the way the reference kernel times its own: one walker stepped in place from
//! a state in contact, put back to that state every 1000 steps (cloning a walker for every
//! step, as an earlier version of this benchmark did, timed the copy and its cache misses too).

use biped_core::batch::{self, LANES};
use biped_core::contact::ContactParams;
use biped_core::dynamics::{forward_dynamics, ModelLanes};
use biped_core::model::{Model, Side, TABLE2_Q};
use biped_core::run;
use biped_core::sim::{step_lanes, Integrator, Sim, SimParams, State};
use biped_core::terrain::Terrain;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Steps between resets to the state in contact.
const RESET: usize = 1000;

fn sim(integrator: Integrator, dt: f64) -> Sim {
    Sim::new(
        Model::table1(),
        Terrain::paper(),
        ContactParams::default(),
        SimParams {
            dt,
            integrator,
            ..SimParams::default()
        },
        State::at_rest(TABLE2_Q, Side::Right),
    )
    .unwrap()
}

/// The walker standing on the ground after `t` s of the fall from Table 2.
fn in_contact(integrator: Integrator, dt: f64, t: f64) -> Sim {
    let mut s = sim(integrator, dt);
    for _ in 0..(t / dt).round() as usize {
        s.step().unwrap();
    }
    s
}

fn steps(c: &mut Criterion) {
    let model = Model::table1();
    let qd = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7];
    c.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            forward_dynamics(
                &model,
                black_box(&TABLE2_Q),
                black_box(&qd),
                &[1.0, 2.0, 3.0, 4.0],
                [0.0, 460.0],
                [0.0, 0.0],
            )
        })
    });
    for (name, integ, dt) in [
        ("euler dt=1e-4", Integrator::SemiImplicitEuler, 1e-4),
        ("rk4 dt=1e-4", Integrator::Rk4, 1e-4),
        ("rk4 dt=2e-4", Integrator::Rk4, 2e-4),
    ] {
        let start = in_contact(integ, dt, 0.1);
        let mut s = start.clone();
        let mut k = 0;
        c.bench_function(&format!("step/{name}"), |b| {
            b.iter(|| {
                if k == RESET {
                    s.clone_from(&start);
                    k = 0;
                }
                k += 1;
                s.step().unwrap()
            })
        });
    }
    // LANES walkers in contact, a little apart in time so their states differ, stepped
    // together; the time reported is per walker-step. Beside it the same walkers stepped one
    // after the other, for the gain of the lanes alone.
    let starts: Vec<Sim> = (0..LANES)
        .map(|i| in_contact(Integrator::SemiImplicitEuler, 1e-4, 0.1 + 0.0037 * i as f64))
        .collect();
    let body = ModelLanes::<LANES>::new(&model);
    let mut g = c.benchmark_group("step per walker");
    g.bench_function(format!("batched euler dt=1e-4 ({LANES} lanes)"), |b| {
        let mut sims = starts.clone();
        let mut k = 0;
        b.iter_custom(|iters| {
            let t = Instant::now();
            for _ in 0..iters {
                if k == RESET {
                    sims.clone_from_slice(&starts);
                    k = 0;
                }
                k += 1;
                let mut it = sims.iter_mut();
                let lanes = std::array::from_fn(|_| it.next());
                black_box(step_lanes(&body, lanes));
            }
            per_walker(t.elapsed())
        })
    });
    g.bench_function(
        format!("euler dt=1e-4, {LANES} walkers one after the other"),
        |b| {
            let mut sims = starts.clone();
            let mut k = 0;
            b.iter_custom(|iters| {
                let t = Instant::now();
                for _ in 0..iters {
                    if k == RESET {
                        sims.clone_from_slice(&starts);
                        k = 0;
                    }
                    k += 1;
                    for s in sims.iter_mut() {
                        black_box(s.step().unwrap());
                    }
                }
                per_walker(t.elapsed())
            })
        },
    );
    g.finish();
}

fn per_walker(d: Duration) -> Duration {
    d / LANES as u32
}

fn falls(c: &mut Criterion) {
    let mut g = c.benchmark_group("20 s passive fall on eq. 25");
    g.sample_size(10);
    for (name, integ, dt) in [
        ("euler dt=1e-4", Integrator::SemiImplicitEuler, 1e-4),
        ("rk4 dt=1e-4", Integrator::Rk4, 1e-4),
        ("rk4 dt=2e-4", Integrator::Rk4, 2e-4),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut s = sim(integ, dt);
                let n = (20.0 / dt).round() as usize;
                for _ in 0..n {
                    s.step().unwrap();
                }
                black_box(s.state.q)
            })
        });
    }
    g.finish();
}

/// Whole controlled walks (controller, events, metrics, trace hash: what a sweep runs), 20 s of
/// eight built-in presets, one after the other and as one batch; the time is for all eight.
fn walks(c: &mut Criterion) {
    let names = [
        "paper",
        "rough-steps",
        "flat",
        "fast",
        "slow",
        "robust",
        "vertical-risers",
        "paper-hard-ground",
    ];
    let jobs: Vec<_> = names
        .iter()
        .map(|n| (run::resolve(n).unwrap(), 20.0))
        .collect();
    let mut g = c.benchmark_group("8 walks of 20 s");
    g.sample_size(10);
    g.bench_function("one after the other", |b| {
        b.iter(|| {
            for (p, d) in &jobs {
                black_box(run::walk(p, *d, |_| {}).unwrap().trace_hash());
            }
        })
    });
    g.bench_function(format!("batched ({LANES} lanes)"), |b| {
        b.iter(|| {
            for w in batch::walk_many(&jobs, |_, _| {}) {
                black_box(w.unwrap().trace_hash());
            }
        })
    });
    g.finish();
}

criterion_group!(benches, steps, falls, walks);
criterion_main!(benches);
