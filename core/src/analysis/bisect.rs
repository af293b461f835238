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
    if !(start > 0.0 && max >= start && resolution > 0.0 && max.is_finite()) {
        return Err(Error::Analysis {
            part: "bisection".into(),
            message: format!(
                "needs 0 < start ≤ max and a positive resolution (start {start}, max {max}, resolution {resolution})"
            ),
        });
    }
    let mut trials = 0;
    let mut lo = 0.0;
    let mut hi = start;
    loop {
        trials += 1;
        if !pass(hi)? {
            break;
        }
        lo = hi;
        if hi >= max {
            return Ok(Threshold {
                passed: max,
                failed: None,
                trials,
            });
        }
        hi = (2.0 * hi).min(max);
    }
    while hi - lo > resolution {
        let mid = 0.5 * (lo + hi);
        trials += 1;
        if pass(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Threshold {
        passed: lo,
        failed: Some(hi),
        trials,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
