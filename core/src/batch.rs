//! Batched walking: many walks advanced together, [`LANES`] at a time, their physics steps
//! taken in lanes ([`step_lanes`]: eq. 1 and the integration for all of them in one pass), so
//! sweeps, searches and tuning run at the batch's throughput while every walk gets exactly the
//! bits of its single walk (the same equations in the same order per lane; the tests compare
//! trace hashes).
//!
//! A batch is driven by a [`Driver`]: it hands out the walks to take, says when each ends and
//! receives them back. A lane whose walk falls or ends takes the driver's next one at the next
//! control period, so lanes never wait for each other's walks to end. The walks themselves are
//! ordinary [`Walker`]s or [`Run`]s (with their events): the controller, events, metrics, trace
//! hash and fall checks run lane by lane, exactly as in [`Walker::advance`]; only the physics
//! steps between control samples are taken together. No threads here: callers that have them
//! run one batch per thread (the CLI's sweep with rayon); a Web Worker runs one batch.

use crate::dynamics::ModelLanes;
use crate::error::Error;
use crate::metrics::Summary;
use crate::model::Model;
use crate::preset::Preset;
use crate::run::{duration, events_within, resolve, Run};
use crate::sample::Sample;
use crate::sim::{step_lanes, Sim, StepEvent};
use crate::trace::TraceHash;
use crate::walk::{Actuation, Walker};

/// Walks per batch. Natively four: the lanes' solver runs on SIMD registers (two-wide SSE2 in a
/// default x86-64 build, wider with AVX) and four walkers give it enough independent work.
/// In WebAssembly one: V8 runs the lanes' solver slower than four single walkers (with and
/// without `simd128`, docs/performance.md), so there a batch is the scalar step with the
/// batch's refilling. Only the speed differs: every width gives every walk the bits of its
/// single walk (the tests walk the pins at both widths).
pub const LANES: usize = if cfg!(target_arch = "wasm32") { 1 } else { 4 };

/// A walk a batch can advance: a [`Walker`], or a [`Run`] (a walker with its events).
pub trait Walk {
    /// The walker.
    fn walker(&self) -> &Walker;
    /// The walker, to advance.
    fn walker_mut(&mut self) -> &mut Walker;
    /// What comes before the walker's part of each control period (a run's events due).
    fn begin_sample(&mut self) {}
}

impl Walk for Walker {
    fn walker(&self) -> &Walker {
        self
    }
    fn walker_mut(&mut self) -> &mut Walker {
        self
    }
}

impl Walk for Run {
    fn walker(&self) -> &Walker {
        Run::walker(self)
    }
    fn walker_mut(&mut self) -> &mut Walker {
        Run::walker_mut(self)
    }
    fn begin_sample(&mut self) {
        self.apply_due_events();
    }
}

/// What a batch asks of whoever drives it. Walks are known by the id the driver gives them.
pub trait Driver {
    /// The kind of walk.
    type Walk: Walk;
    /// The next walk to start, or `None` when there is none now (a later call may have one: a
    /// search's next trial once its current one is done). The batch ends when every lane is
    /// empty and this says `None`.
    fn next(&mut self) -> Option<(usize, Self::Walk)>;
    /// Whether walk `id`, not fallen, takes another control period.
    fn proceed(&mut self, id: usize, walker: &Walker) -> bool;
    /// The sample of the control period walk `id` has just taken (as [`Run::run_until`] hands
    /// it to its sink: after the period's physics steps).
    fn on_sample(&mut self, id: usize, sample: &Sample) {
        let _ = (id, sample);
    }
    /// After every physics step of walk `id` (as [`Walker::advance_observed`] calls `on_step`).
    fn on_step(&mut self, id: usize, sim: &Sim, event: StepEvent) {
        let _ = (id, sim, event);
    }
    /// Walk `id` has ended: it fell, or `proceed` said no.
    fn done(&mut self, id: usize, walk: Self::Walk);
}

/// Advances the driver's walks `N` at a time until it has no more (see the module docs).
pub fn drive<D: Driver, const N: usize>(d: &mut D) {
    let mut lanes: [Option<(usize, D::Walk)>; N] = [const { None }; N];
    let mut body = ModelLanes::<N>::new(&Model::table1());
    loop {
        let mut samples: [Option<Sample>; N] = [None; N];
        for (i, lane) in lanes.iter_mut().enumerate() {
            samples[i] = begin(d, lane, |w| body.set(i, &w.walker().sim.model));
        }
        if lanes.iter().all(Option::is_none) {
            return;
        }
        let mut k = 0;
        let hashes = lanes.each_mut().map(|lane| {
            let s = samples[k].as_ref();
            k += 1;
            match (lane, s) {
                (Some((_, w)), Some(s)) => {
                    let (h, state) = w.walker_mut().hash_parts();
                    Some((h, s, state))
                }
                _ => None,
            }
        });
        TraceHash::add_samples(hashes);
        let mut left = [0usize; N];
        for i in 0..N {
            if let (Some(_), Some((_, w))) = (samples[i], &lanes[i]) {
                left[i] = w.walker().substeps();
            }
        }
        while left.iter().any(|&n| n > 0) {
            let mut i = 0;
            let sims = lanes.each_mut().map(|lane| {
                let take = left[i] > 0;
                i += 1;
                match lane {
                    Some((_, w)) if take => Some(&mut w.walker_mut().sim),
                    _ => None,
                }
            });
            let steps = step_lanes(&body, sims);
            for (i, step) in steps.into_iter().enumerate() {
                let (Some(step), Some((id, w))) = (step, &mut lanes[i]) else {
                    continue;
                };
                left[i] -= 1;
                match w.walker_mut().after_step(step) {
                    Some(ev) => d.on_step(*id, &w.walker().sim, ev),
                    None => left[i] = 0,
                }
            }
        }
        for i in 0..N {
            if let (Some(s), Some((id, w))) = (samples[i], &mut lanes[i]) {
                w.walker_mut().end_period(s);
                d.on_sample(*id, &s);
            }
        }
    }
}

/// Lane `lane` at the start of a control period: its walk ends (back to the driver) and the next
/// one starts until one takes the period; returns that period's sample, or `None` for a lane
/// left empty. `started` is told of each walk that enters the lane.
fn begin<D: Driver>(
    d: &mut D,
    lane: &mut Option<(usize, D::Walk)>,
    mut started: impl FnMut(&D::Walk),
) -> Option<Sample> {
    loop {
        if lane.is_none() {
            let (id, w) = d.next()?;
            started(&w);
            *lane = Some((id, w));
        }
        let (id, w) = lane.as_mut()?;
        if !w.walker().fallen() && d.proceed(*id, w.walker()) {
            w.begin_sample();
            // Hashed by the caller, all lanes together.
            if let Some(s) = w.walker_mut().begin_period_unhashed(Actuation::Controller) {
                return Some(s);
            }
        }
        let (id, w) = lane.take()?;
        d.done(id, w);
    }
}

/// [`Run::run_until`] for many runs: run `i` of `runs` is advanced until `t_end` (its own) or a
/// fall, `sink(i, sample)` receiving its samples, and comes back at index `i`. The runs go
/// [`LANES`] at a time through [`drive`]; each ends exactly as its own `run_until` would leave
/// it, bit for bit.
pub fn run_many(runs: Vec<(Run, f64)>, sink: impl FnMut(usize, &Sample)) -> Vec<Run> {
    let ends: Vec<u64> = runs.iter().map(|(r, t)| r.end_sample(*t)).collect();
    let mut out: Vec<Option<Run>> = (0..runs.len()).map(|_| None).collect();
    let mut d = Many {
        queue: runs.into_iter().map(|(r, _)| r).enumerate(),
        ends,
        out: &mut out,
        sink,
    };
    drive::<_, LANES>(&mut d);
    out.into_iter()
        .map(|r| r.expect("every run comes back from the batch"))
        .collect()
}

/// [`crate::run::walk`] for many presets: preset `i` of `jobs`, checked with its events, walked
/// for its duration (or until it falls), `sink(i, sample)` receiving its samples; result `i` is
/// its walker, or why it could not be walked. The walks go [`LANES`] at a time; each gives the
/// bits of its own `walk`.
pub fn walk_many(
    jobs: &[(Preset, f64)],
    sink: impl FnMut(usize, &Sample),
) -> Vec<Result<Walker, Error>> {
    let mut out: Vec<Option<Result<Walker, Error>>> = (0..jobs.len()).map(|_| None).collect();
    let mut next = 0;
    walk_stream(
        || {
            let j = jobs.get(next).map(|(p, t)| (next, p.clone(), *t));
            next += 1;
            j
        },
        sink,
        |i, r| out[i] = Some(r),
    );
    out.into_iter()
        .map(|r| r.expect("every job comes back from the batch"))
        .collect()
}

/// [`crate::run::summary`] for many links (or built-in names), each with its duration (`None`:
/// the link's stop time, else 20 s): the summaries in their order, the walks taken together.
pub fn summaries(links: &[(&str, Option<f64>)]) -> Vec<Result<Summary, Error>> {
    let mut out: Vec<Option<Result<Summary, Error>>> = links.iter().map(|_| None).collect();
    let mut jobs = Vec::with_capacity(links.len());
    let mut ids = Vec::with_capacity(links.len());
    for (i, (link, d)) in links.iter().enumerate() {
        match resolve(link).and_then(|p| duration(&p, *d).map(|d| (p, d))) {
            Ok(job) => {
                jobs.push(job);
                ids.push(i);
            }
            Err(e) => out[i] = Some(Err(e)),
        }
    }
    for (i, w) in ids.into_iter().zip(walk_many(&jobs, |_, _| {})) {
        out[i] = Some(w.map(|w| w.summary()));
    }
    out.into_iter()
        .map(|r| r.expect("every link has its summary"))
        .collect()
}

/// [`walk_many`] as a stream, for callers that hand out work as they go (a thread taking the
/// next run of a shared queue, a search's next trial): `next()` gives the next job `(id, preset,
/// duration)`, `done(id, result)` receives each walk as it ends, in the order they end.
pub fn walk_stream(
    next: impl FnMut() -> Option<(usize, Preset, f64)>,
    sink: impl FnMut(usize, &Sample),
    done: impl FnMut(usize, Result<Walker, Error>),
) {
    let mut d = Stream {
        next,
        ends: Vec::with_capacity(LANES),
        sink,
        done,
    };
    drive::<_, LANES>(&mut d);
}

/// The driver of [`walk_stream`]: jobs from `next`, each run's end sample kept while it walks.
struct Stream<N, S, D> {
    next: N,
    ends: Vec<(usize, u64)>,
    sink: S,
    done: D,
}

impl<N, S, D> Driver for Stream<N, S, D>
where
    N: FnMut() -> Option<(usize, Preset, f64)>,
    S: FnMut(usize, &Sample),
    D: FnMut(usize, Result<Walker, Error>),
{
    type Walk = Run;
    fn next(&mut self) -> Option<(usize, Run)> {
        loop {
            let (id, p, t) = (self.next)()?;
            // A job that cannot start goes back at once.
            match events_within(&p, t).and_then(|_| Run::new(&p)) {
                Ok(r) => {
                    self.ends.push((id, r.end_sample(t)));
                    return Some((id, r));
                }
                Err(e) => (self.done)(id, Err(e)),
            }
        }
    }
    fn proceed(&mut self, id: usize, w: &Walker) -> bool {
        self.ends
            .iter()
            .find(|e| e.0 == id)
            .is_some_and(|e| w.samples() < e.1)
    }
    fn on_sample(&mut self, id: usize, s: &Sample) {
        (self.sink)(id, s);
    }
    fn done(&mut self, id: usize, run: Run) {
        self.ends.retain(|e| e.0 != id);
        (self.done)(id, Ok(run.into_walker()));
    }
}

struct Many<'a, I, S> {
    queue: I,
    ends: Vec<u64>,
    out: &'a mut Vec<Option<Run>>,
    sink: S,
}

impl<I, S> Driver for Many<'_, I, S>
where
    I: Iterator<Item = (usize, Run)>,
    S: FnMut(usize, &Sample),
{
    type Walk = Run;
    fn next(&mut self) -> Option<(usize, Run)> {
        self.queue.next()
    }
    fn proceed(&mut self, id: usize, w: &Walker) -> bool {
        w.samples() < self.ends[id]
    }
    fn on_sample(&mut self, id: usize, s: &Sample) {
        (self.sink)(id, s);
    }
    fn done(&mut self, id: usize, run: Run) {
        self.out[id] = Some(run);
    }
}
