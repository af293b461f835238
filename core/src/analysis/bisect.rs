//! The largest value that still passes a test, by bracketing then bisection: push recovery's
//! largest impulse survived, and the basin's edges along the MSM speed.
//!
//! The test is assumed to pass at 0 and to have one threshold (pass below, fail above). A test
//! that is not monotone (a larger push survived where a smaller one was not) has more than one
//! threshold; the search then finds one of them, the first above which a bracket point fails,
//! and reports the pair it ended between, so the answer can always be replayed.

use crate::error::Error;
use serde::Serialize;

/// What the search found.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Threshold {
    /// The largest value known to pass.
    pub passed: f64,
    /// The smallest value known to fail above it (None when even `max` passed).
    pub failed: Option<f64>,
    /// Evaluations of the test.
    pub trials: usize,
}

/// The largest `x` in `[0, max]` with `pass(x)`, to within `resolution`: `start`, 2·`start`,
/// 4·`start` … until one fails (or `max` passes), then bisection of the last bracket until it is
/// at most `resolution` wide. With `start = resolution · 2^k` every value tried is a multiple of
/// `resolution`, so the answers read as typed (23.5 N·s, not 23.4375).
pub fn largest_passing(
    mut pass: impl FnMut(f64) -> Result<bool, Error>,
    start: f64,
    max: f64,
    resolution: f64,
) -> Result<Threshold, Error> {
    let mut b = Bisection::new(start, max, resolution)?;
    loop {
        match b.next() {
            Next::Test(x) => b.record(pass(x)?),
            Next::Done(t) => return Ok(t),
        }
    }
}

/// What a [`Bisection`] needs next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Next {
    /// The value to test.
    Test(f64),
    /// The answer.
    Done(Threshold),
}

/// [`largest_passing`] one test at a time, for callers that run the tests of many searches
/// together (push recovery's searches in a batch of walks): ask [`Bisection::next`], test the
/// value, [`Bisection::record`] the result. The same values in the same order as
/// `largest_passing`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bisection {
    lo: f64,
    hi: f64,
    max: f64,
    resolution: f64,
    trials: usize,
    /// Still doubling (no failure yet).
    bracketing: bool,
    done: Option<Threshold>,
}

impl Bisection {
    /// A search from `start` up to `max` to within `resolution` (see [`largest_passing`]).
    pub fn new(start: f64, max: f64, resolution: f64) -> Result<Self, Error> {
        if !(start > 0.0 && max >= start && resolution > 0.0 && max.is_finite()) {
            return Err(Error::Analysis {
                part: "bisection".into(),
                message: format!(
                    "needs 0 < start ≤ max and a positive resolution (start {start}, max {max}, resolution {resolution})"
                ),
            });
        }
        Ok(Self {
            lo: 0.0,
            hi: start,
            max,
            resolution,
            trials: 0,
            bracketing: true,
            done: None,
        })
    }

    /// The next value to test, or the answer once the bracket is narrow enough.
    pub fn next(&self) -> Next {
        match self.done {
            Some(t) => Next::Done(t),
            None if self.bracketing => Next::Test(self.hi),
            None => Next::Test(0.5 * (self.lo + self.hi)),
        }
    }

    /// The outcome of testing the value [`Bisection::next`] gave.
    pub fn record(&mut self, passed: bool) {
        if self.done.is_some() {
            return;
        }
        self.trials += 1;
        if self.bracketing {
            if passed {
                self.lo = self.hi;
                if self.hi >= self.max {
                    self.done = Some(Threshold {
                        passed: self.max,
                        failed: None,
                        trials: self.trials,
                    });
                    return;
                }
                self.hi = (2.0 * self.hi).min(self.max);
                return;
            }
            self.bracketing = false;
        } else {
            let mid = 0.5 * (self.lo + self.hi);
            if passed {
                self.lo = mid;
            } else {
                self.hi = mid;
            }
        }
        if self.hi - self.lo <= self.resolution {
            self.done = Some(Threshold {
                passed: self.lo,
                failed: Some(self.hi),
                trials: self.trials,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_test_at_a_time_tries_what_the_loop_tries() {
        for t in [0.0, 0.3, 7.9, 64.0, 999.0, 2000.0] {
            let mut tried = Vec::new();
            let r = largest_passing(
                |x| {
                    tried.push(x);
                    Ok(x <= t)
                },
                8.0,
                1000.0,
                0.5,
            )
            .unwrap();
            let mut b = Bisection::new(8.0, 1000.0, 0.5).unwrap();
            let mut again = Vec::new();
            let done = loop {
                match b.next() {
                    Next::Test(x) => {
                        again.push(x);
                        b.record(x <= t);
                    }
                    Next::Done(d) => break d,
                }
            };
            assert_eq!(tried, again, "{t}");
            assert_eq!(done, r, "{t}");
        }
    }

    #[test]
    fn finds_a_known_threshold_to_the_resolution() {
        for t in [0.3, 7.9, 23.6, 64.0, 64.2, 511.0] {
            let r = largest_passing(|x| Ok(x <= t), 8.0, 1000.0, 0.5).unwrap();
            assert!(r.passed <= t && t < r.failed.unwrap(), "{t}: {r:?}");
            assert!(r.failed.unwrap() - r.passed <= 0.5);
            // Every value tried is on the 0.5 grid.
            assert_eq!((r.passed * 2.0).fract(), 0.0);
            // Doublings from 8 to 1024 at most, then halvings of the last bracket to 0.5.
            assert!(r.trials <= 8 + 10, "{t}: {r:?}");
        }
        let all = largest_passing(|_| Ok(true), 8.0, 1000.0, 0.5).unwrap();
        assert_eq!(all.passed, 1000.0);
        assert_eq!(all.failed, None);
        let none = largest_passing(|_| Ok(false), 8.0, 1000.0, 0.5).unwrap();
        assert_eq!(none.passed, 0.0);
        assert!(none.failed.unwrap() <= 0.5);
        assert!(largest_passing(|_| Ok(true), 0.0, 1.0, 0.5).is_err());
        let e = largest_passing(
            |x| {
                if x > 100.0 {
                    Err(Error::Analysis {
                        part: "t".into(),
                        message: "m".into(),
                    })
                } else {
                    Ok(true)
                }
            },
            8.0,
            1000.0,
            0.5,
        );
        assert!(e.is_err());
    }
}
