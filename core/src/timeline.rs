//! A run's past as keyframes: a [`Snapshot`] of the whole state every ~0.1 s of simulated time,
//! and deterministic re-simulation from the nearest one, so any control sample of a run can be
//! shown again (the tuner's scrubbing, stepping back, forking) in bounded memory and at most a
//! tenth of a second of simulation per seek.
//!
//! Memory stays bounded however long the run: past [`MAX_KEYFRAMES`] keyframes every other one
//! is dropped and the spacing doubles (seeks then re-simulate up to twice as far).

use crate::run::{Run, Snapshot};

/// Simulated time between keyframes, s.
pub const KEYFRAME_SPACING_S: f64 = 0.1;
/// Most keyframes kept (240 s at the first spacing, about 10 MB); beyond it the spacing doubles.
pub const MAX_KEYFRAMES: usize = 2400;

/// Keyframes of one run, oldest first, at every `stride`-th control sample from 0.
#[derive(Clone, Debug)]
pub struct Timeline {
    keyframes: Vec<Snapshot>,
    stride: u64,
}

impl Timeline {
    /// The timeline of `run` from its current state (a run at sample 0, normally).
    pub fn new(run: &Run) -> Self {
        let cdt = run.walker().setup.control.control_dt;
        let stride = (libm::round(KEYFRAME_SPACING_S / cdt) as u64).max(1);
        Self {
            keyframes: vec![run.snapshot()],
            stride,
        }
    }

    /// Control samples between keyframes.
    pub fn stride(&self) -> u64 {
        self.stride
    }

    /// Keyframes kept.
    pub fn len(&self) -> usize {
        self.keyframes.len()
    }

    /// No keyframes (never: there is always the first).
    pub fn is_empty(&self) -> bool {
        self.keyframes.is_empty()
    }

    /// Keeps `run`'s state now as a keyframe whatever the stride: a change outside the schedule
    /// (the tuner's live edit) happened at this sample, and a seek past it must start from a
    /// state that has it.
    pub fn keep(&mut self, run: &Run) {
        let k = run.samples();
        let last = self.keyframes.last().map_or(0, |s| s.samples());
        if k > last {
            self.keyframes.push(run.snapshot());
            if self.keyframes.len() > MAX_KEYFRAMES {
                self.thin();
            }
        } else if k == last {
            if let Some(s) = self.keyframes.last_mut() {
                *s = run.snapshot();
            }
        }
    }

    /// Call after every sample `run` takes: keeps a keyframe on every `stride`-th sample.
    pub fn observe(&mut self, run: &Run) {
        let k = run.samples();
        let last = self.keyframes.last().map_or(0, |s| s.samples());
        if k % self.stride == 0 && k > last {
            self.keyframes.push(run.snapshot());
            if self.keyframes.len() > MAX_KEYFRAMES {
                self.thin();
            }
        }
    }

    /// Halves the keyframes: keeps those on multiples of twice the stride.
    fn thin(&mut self) {
        let s2 = 2 * self.stride;
        self.keyframes.retain(|s| s.samples() % s2 == 0);
        self.stride = s2;
    }

    /// Forgets the keyframes after sample `k` (the old future of a fork).
    pub fn truncate_after(&mut self, k: u64) {
        let keep = self.keyframes.partition_point(|s| s.samples() <= k);
        self.keyframes.truncate(keep.max(1));
    }

    /// The run at sample `k` (at most `head`'s): the nearest keyframe at or before it, resumed
    /// under `head`'s schedule and step log, and walked on to `k` (fewer if it falls first).
    pub fn seek(&self, k: u64, head: &Run) -> Run {
        self.seek_from(None, k, head)
    }

    /// [`Timeline::seek`], walking on from `from` instead when it is at or before `k` and no
    /// farther back than a keyframe would be (stepping forward, following a playing run).
    pub fn seek_from(&self, from: Option<Run>, k: u64, head: &Run) -> Run {
        let k = k.min(head.samples());
        let i = self
            .keyframes
            .partition_point(|s| s.samples() <= k)
            .saturating_sub(1);
        let kf = &self.keyframes[i];
        let mut r = match from {
            Some(r) if r.samples() <= k && r.samples() >= kf.samples() => r,
            _ => Run::resume(kf, head.schedule().clone(), &head.walker().metrics.steps),
        };
        while r.samples() < k {
            if r.advance().is_none() {
                break;
            }
        }
        r
    }

    /// Bytes the keyframes hold (inline and on the heap).
    pub fn memory_bytes(&self) -> usize {
        self.keyframes
            .iter()
            .map(Snapshot::size_bytes)
            .sum::<usize>()
            + (self.keyframes.capacity() - self.keyframes.len()) * std::mem::size_of::<Snapshot>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::parse_link;

    #[test]
    fn a_seek_anywhere_is_the_run_at_that_sample() {
        let p = parse_link("v=1&preset=paper&e=1.23:push=10,0,0.1&e=2.5:kv=1.1").preset;
        let mut head = Run::new(&p).unwrap();
        let mut tl = Timeline::new(&head);
        let mut hashes = vec![head.walker().trace_hash()];
        while head.samples() < 4000 {
            head.advance().unwrap();
            tl.observe(&head);
            hashes.push(head.walker().trace_hash());
        }
        assert_eq!(tl.len(), 41);
        for k in [
            0u64, 1, 99, 100, 101, 1229, 1230, 1231, 2499, 2500, 3999, 4000,
        ] {
            let r = tl.seek(k, &head);
            assert_eq!(r.samples(), k);
            assert_eq!(r.walker().trace_hash(), hashes[k as usize], "sample {k}");
            // And it walks on exactly as the head did.
            let mut r2 = r.clone();
            while r2.samples() < 4000 {
                r2.advance();
            }
            assert_eq!(r2.walker().summary(), head.walker().summary(), "from {k}");
        }
        let stepped = tl.seek_from(Some(tl.seek(1500, &head)), 1501, &head);
        assert_eq!(stepped.walker().trace_hash(), hashes[1501]);
    }

    #[test]
    fn memory_stays_bounded_by_thinning() {
        let p = parse_link("v=1&preset=flat").preset;
        let mut head = Run::new(&p).unwrap();
        let mut tl = Timeline::new(&head);
        // Thinning starts after 2400 keyframes (240 s).
        for _ in 0..(MAX_KEYFRAMES as u64 + 10) * 100 {
            head.advance().expect("flat ground: walks on");
            tl.observe(&head);
        }
        assert!(tl.len() <= MAX_KEYFRAMES);
        assert_eq!(tl.stride(), 200);
        // 23.1 MB with the controller's extension state (a snapshot is 5.2 kB at the start: the
        // foothold ring, the landing approach's branches, the extension gains in the controller,
        // the setup and the live preset); 20.7 MB before it.
        assert!(tl.memory_bytes() < 24 << 20, "{} bytes", tl.memory_bytes());
        let k = head.samples() - 77;
        assert_eq!(tl.seek(k, &head).samples(), k);
    }
}
