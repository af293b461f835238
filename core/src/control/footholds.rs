//! What the walker knows of the ground it has crossed: the footholds it has stood on, found from
//! its own kinematics (at a role exchange the new support foot lies at `−(hip) − (old support foot
//! relative to the hip)` from the old one, both measured by the leg encoders and the torso IMU),
//! and the local slope they imply. The controller never sees the terrain itself.
//!
//! Storage is a fixed ring of the last [`MAX_FOOTHOLDS`] positions (no allocation).

use serde::Serialize;

/// Footholds remembered, the largest window of the estimates.
pub const MAX_FOOTHOLDS: usize = 8;

/// A least-squares line fit of fewer footholds than this, or over less horizontal spread than
/// [`MIN_SPREAD`], keeps the previous estimate.
const MIN_FIT: usize = 2;
/// Least horizontal spread of the footholds for a slope fit, m (a walker stepping in place tells
/// nothing about the slope).
pub const MIN_SPREAD: f64 = 0.05;

/// The last footholds in the walker's odometry frame (x forward, y up, origin at the first
/// support foot), newest last.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Footholds {
    ring: [[f64; 2]; MAX_FOOTHOLDS],
    /// Footholds stored so far (saturates at [`MAX_FOOTHOLDS`] in the ring, counts on).
    count: usize,
}

impl Footholds {
    /// The log with the first support foot at the origin.
    pub fn new() -> Self {
        Self {
            count: 1,
            ..Self::default()
        }
    }

    /// Footholds known (at most [`MAX_FOOTHOLDS`]).
    pub fn len(&self) -> usize {
        self.count.min(MAX_FOOTHOLDS)
    }

    /// Whether no foothold is known (never, after [`Footholds::new`]).
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The `i`-th newest foothold (0 = the current support foot).
    pub fn back(&self, i: usize) -> [f64; 2] {
        let n = self.count;
        self.ring[(n - 1 - i) % MAX_FOOTHOLDS]
    }

    /// A landing: the new support foot at `offset` from the current one (world axes), m.
    pub fn land(&mut self, offset: [f64; 2]) {
        let last = if self.count == 0 {
            [0.0; 2]
        } else {
            self.back(0)
        };
        self.ring[self.count % MAX_FOOTHOLDS] = [last[0] + offset[0], last[1] + offset[1]];
        self.count += 1;
    }

    /// The least-squares line through the newest `n` footholds (clamped to what is known):
    /// `y = ȳ + s (x − x̄)`, as `(s, x̄, ȳ)`, or None when they are too few or too close in x
    /// to define a slope.
    pub fn line(&self, n: usize) -> Option<(f64, f64, f64)> {
        let n = n.min(self.len());
        if n < MIN_FIT {
            return None;
        }
        let (mut sx, mut sy) = (0.0, 0.0);
        for i in 0..n {
            let p = self.back(i);
            sx += p[0];
            sy += p[1];
        }
        let (xm, ym) = (sx / n as f64, sy / n as f64);
        let (mut sxx, mut sxy) = (0.0, 0.0);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..n {
            let p = self.back(i);
            sxx += (p[0] - xm) * (p[0] - xm);
            sxy += (p[0] - xm) * (p[1] - ym);
            lo = lo.min(p[0]);
            hi = hi.max(p[0]);
        }
        (hi - lo >= MIN_SPREAD).then(|| (sxy / sxx, xm, ym))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_slope_is_recovered() {
        let mut f = Footholds::new();
        for _ in 0..12 {
            f.land([0.3, 0.3 * 0.08]);
        }
        let (s, _, _) = f.line(6).unwrap();
        assert!((s - 0.08).abs() < 1e-12, "{s}");
        assert_eq!(f.len(), MAX_FOOTHOLDS);
        assert!((f.back(0)[0] - 3.6).abs() < 1e-12);
    }

    #[test]
    fn too_few_or_too_close_footholds_give_no_slope() {
        let mut g = Footholds::new();
        assert!(g.line(4).is_none());
        g.land([0.01, 0.0]);
        assert!(g.line(4).is_none());
    }
}
