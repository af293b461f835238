//! The samples recorded since the last reset, for "Download CSV" and `window.biped.csv()`.
//!
//! Kept in chunks shared behind `Arc`s, so an export can take a snapshot of everything recorded
//! so far for the price of a few pointer copies and format it over many frames while the walk
//! goes on (or restarts): a new sample lands in the last chunk, which is copied once if a
//! snapshot still holds it.

use biped_core::sample::Sample;
use std::sync::Arc;

/// Samples per chunk.
const CHUNK: usize = 4096;

/// The recording: at most `cap` samples.
pub struct Recording {
    chunks: Vec<Arc<Vec<Sample>>>,
    len: usize,
    cap: usize,
}

/// A frozen view of the first samples of a recording.
#[derive(Clone)]
pub struct Snapshot {
    chunks: Vec<Arc<Vec<Sample>>>,
    len: usize,
}

impl Recording {
    /// An empty recording that keeps at most `cap` samples.
    pub fn new(cap: usize) -> Self {
        Self {
            chunks: Vec::new(),
            len: 0,
            cap,
        }
    }

    /// Samples recorded.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Nothing recorded.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Bytes the chunks hold (each is allocated whole).
    pub fn bytes(&self) -> usize {
        self.chunks.len() * CHUNK * std::mem::size_of::<Sample>()
    }

    /// The cap was reached (later samples are not kept).
    pub fn full(&self) -> bool {
        self.len >= self.cap
    }

    /// Appends a sample (ignored once full).
    pub fn push(&mut self, s: Sample) {
        if self.full() {
            return;
        }
        match self.chunks.last_mut() {
            Some(last) if last.len() < CHUNK => Arc::make_mut(last).push(s),
            _ => {
                let mut v = Vec::with_capacity(CHUNK);
                v.push(s);
                self.chunks.push(Arc::new(v));
            }
        }
        self.len += 1;
    }

    /// Forgets everything (snapshots keep what they hold).
    pub fn clear(&mut self) {
        self.chunks.clear();
        self.len = 0;
    }

    /// Keeps the first `n` samples (a fork drops the old future); snapshots keep what they hold.
    pub fn truncate(&mut self, n: usize) {
        if n >= self.len {
            return;
        }
        let keep = n.div_ceil(CHUNK);
        self.chunks.truncate(keep);
        if let Some(last) = self.chunks.last_mut() {
            let in_last = n - (keep - 1) * CHUNK;
            if last.len() > in_last {
                Arc::make_mut(last).truncate(in_last);
            }
        }
        self.len = n;
    }

    /// Everything recorded so far, frozen.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            chunks: self.chunks.clone(),
            len: self.len,
        }
    }
}

impl Snapshot {
    /// Samples held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// No samples.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Samples `start .. start + n` (clipped to the snapshot), in order.
    pub fn range(&self, start: usize, n: usize) -> impl Iterator<Item = &Sample> {
        let end = (start + n).min(self.len);
        let start = start.min(end);
        (start..end).map(move |i| &self.chunks[i / CHUNK][i % CHUNK])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64) -> Sample {
        let setup = biped_core::preset::builtin("flat").unwrap().setup();
        let mut w = biped_core::walk::Walker::new(&setup).unwrap();
        let mut s = w.advance().unwrap();
        s.time = t;
        s
    }

    #[test]
    fn truncation_keeps_the_first_samples_and_frozen_snapshots() {
        let base = sample(0.0);
        let at = |t: f64| {
            let mut s = base;
            s.time = t;
            s
        };
        let mut r = Recording::new(100_000);
        for i in 0..(2 * CHUNK + 10) {
            r.push(at(i as f64));
        }
        let snap = r.snapshot();
        for n in [2 * CHUNK + 3, 2 * CHUNK, CHUNK + 1, 7, 0] {
            r.truncate(n);
            assert_eq!(r.len(), n);
            let now = r.snapshot();
            let times: Vec<f64> = now.range(0, usize::MAX / 2).map(|s| s.time).collect();
            assert_eq!(times, (0..n).map(|i| i as f64).collect::<Vec<_>>());
        }
        r.push(at(-1.0));
        assert_eq!(
            r.snapshot().range(0, 5).map(|s| s.time).collect::<Vec<_>>(),
            vec![-1.0]
        );
        assert_eq!(snap.len(), 2 * CHUNK + 10);
        assert_eq!(
            snap.range(2 * CHUNK + 9, 1).next().unwrap().time,
            (2 * CHUNK + 9) as f64
        );
    }

    #[test]
    fn snapshots_are_frozen_and_bounded() {
        let base = sample(0.0);
        let at = |t: f64| {
            let mut s = base;
            s.time = t;
            s
        };
        let mut r = Recording::new(10_000);
        for i in 0..5000 {
            r.push(at(i as f64));
        }
        let snap = r.snapshot();
        for i in 5000..12_000 {
            r.push(at(i as f64));
        }
        assert_eq!(r.len(), 10_000, "capped");
        assert!(r.full());
        assert_eq!(snap.len(), 5000);
        let times: Vec<f64> = snap.range(4094, 4).map(|s| s.time).collect();
        assert_eq!(times, vec![4094.0, 4095.0, 4096.0, 4097.0]);
        assert_eq!(snap.range(4999, 10).count(), 1);
        r.clear();
        assert!(r.is_empty());
        assert_eq!(
            snap.range(0, usize::MAX / 2).count(),
            5000,
            "a reset keeps the snapshot"
        );
        assert_eq!(snap.range(0, 1).next().unwrap().time, 0.0);
    }
}
