//! Plot buffers over the whole run, so the plots can show any time of it (the timeline scrubs
//! back): each series is a log in time order that the plots read a window of as one borrowed
//! slice. Memory stays bounded however long the walk runs: a log past its cap drops every other
//! point and keeps one point in two from then on (older parts of a very long run are drawn at half
//! the resolution, then a quarter …).

use biped_core::sample::Sample;
use biped_core::walk::Walker;

/// Every `DECIMATE`-th control sample goes into the plots (250 Hz at the default rate).
pub const DECIMATE: u64 = 4;
/// Width of the plots' time window, s.
pub const WINDOW_S: f64 = 10.0;
/// Length of the phase trail, s.
pub const TRAIL_S: f64 = 3.0;
/// Points a plot series keeps before it thins (240 s at 250 Hz).
pub const SERIES_CAP: usize = 60_000;
/// Points the phase trail keeps before it thins (240 s at 1 kHz).
pub const TRAIL_CAP: usize = 240_000;

/// An item of a [`Log`]: it carries its time.
pub trait Stamped: Copy {
    /// Its time, s.
    fn time(&self) -> f64;
}

/// A point of a plot series: time and value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotPoint {
    /// Time, s.
    pub x: f64,
    /// Value, in the series' unit.
    pub y: f64,
}

impl PlotPoint {
    /// The point `(x, y)`.
    pub fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }
}

impl Stamped for PlotPoint {
    fn time(&self) -> f64 {
        self.x
    }
}

/// A point of the phase trail.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrailPoint {
    /// Time, s.
    pub t: f64,
    /// (x_hip, ẋ_hip).
    pub p: [f64; 2],
}

impl Stamped for TrailPoint {
    fn time(&self) -> f64 {
        self.t
    }
}

/// A time-ordered log of at most `cap` items (see the module docs).
#[derive(Clone)]
pub struct Log<T> {
    items: Vec<T>,
    cap: usize,
    keep_every: u32,
    skipped: u32,
}

impl<T: Stamped> Log<T> {
    fn new(cap: usize) -> Self {
        Self {
            items: Vec::new(),
            cap,
            keep_every: 1,
            skipped: 0,
        }
    }

    fn push(&mut self, item: T) {
        self.skipped += 1;
        if self.skipped < self.keep_every {
            return;
        }
        self.skipped = 0;
        if self.items.len() >= self.cap {
            let mut i = 0;
            self.items.retain(|_| {
                i += 1;
                i % 2 == 1
            });
            self.keep_every *= 2;
        }
        self.items.push(item);
    }

    /// The items with times in `[t0, t1]`, oldest first.
    pub fn range(&self, t0: f64, t1: f64) -> &[T] {
        let a = self.items.partition_point(|x| x.time() < t0);
        let b = self.items.partition_point(|x| x.time() <= t1);
        &self.items[a..b.max(a)]
    }

    /// Every item.
    pub fn all(&self) -> &[T] {
        &self.items
    }

    /// Drops the items after time `t` (the old future of a fork).
    fn truncate_after(&mut self, t: f64) {
        let n = self.items.partition_point(|x| x.time() <= t);
        self.items.truncate(n);
    }

    fn clear(&mut self) {
        *self = Self::new(self.cap);
    }

    fn bytes(&self) -> usize {
        self.items.capacity() * std::mem::size_of::<T>()
    }
}

/// A plot series: decimated samples of the whole run.
pub type Series = Log<PlotPoint>;

/// The plots' data over the whole run.
#[derive(Clone)]
pub struct PlotBuffers {
    /// Torso angle θtor, rad.
    pub torso: Series,
    /// Hip height above the support foot, m.
    pub y_hip: Series,
    /// Its desired value, m.
    pub y_des: Series,
    /// Vertical force on the support foot, N.
    pub fy: Series,
    /// Desired vertical force (eq. 23, clipped), N.
    pub f_des: Series,
    /// Horizontal force on the support foot, N.
    pub fx: Series,
    /// +μ F_y, N.
    pub fx_max: Series,
    /// −μ F_y, N.
    pub fx_min: Series,
    /// Torques: right hip, right knee, left hip, left knee, N·m.
    pub tau: [Series; 4],
    /// External force on the torso (pushes, the mouse), horizontal, N.
    pub f_ext: Series,
    /// Phase trail (x_hip, ẋ_hip) at every control sample.
    pub trail: Log<TrailPoint>,
    n: u64,
    // Peaks since the last decimated point, so short force spikes stay visible.
    fy_peak: f64,
    fx_peak: f64,
}

impl Default for PlotBuffers {
    fn default() -> Self {
        let s = || Series::new(SERIES_CAP);
        Self {
            torso: s(),
            y_hip: s(),
            y_des: s(),
            fy: s(),
            f_des: s(),
            fx: s(),
            fx_max: s(),
            fx_min: s(),
            tau: [s(), s(), s(), s()],
            f_ext: s(),
            trail: Log::new(TRAIL_CAP),
            n: 0,
            fy_peak: 0.0,
            fx_peak: 0.0,
        }
    }
}

impl PlotBuffers {
    /// Empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets everything (on reset).
    pub fn clear(&mut self) {
        for s in self.series_mut() {
            s.clear();
        }
        self.trail.clear();
        self.n = 0;
    }

    /// Forgets everything after time `t` (a fork); the next point continues the decimation as
    /// if the run had gone on from sample `samples`.
    pub fn truncate_after(&mut self, t: f64, samples: u64) {
        for s in self.series_mut() {
            s.truncate_after(t);
        }
        self.trail.truncate_after(t);
        self.n = samples;
        // The peaks of a decimation window begun before the fork restart from its samples.
        self.fy_peak = f64::NEG_INFINITY;
        self.fx_peak = 0.0;
    }

    fn series_mut(&mut self) -> [&mut Series; 13] {
        let [a, b, c, d] = &mut self.tau;
        [
            &mut self.torso,
            &mut self.y_hip,
            &mut self.y_des,
            &mut self.fy,
            &mut self.f_des,
            &mut self.fx,
            &mut self.fx_max,
            &mut self.fx_min,
            a,
            b,
            c,
            d,
            &mut self.f_ext,
        ]
    }

    /// Bytes the buffers hold.
    pub fn bytes(&self) -> usize {
        let [a, b, c, d] = &self.tau;
        [
            &self.torso,
            &self.y_hip,
            &self.y_des,
            &self.fy,
            &self.f_des,
            &self.fx,
            &self.fx_max,
            &self.fx_min,
            a,
            b,
            c,
            d,
            &self.f_ext,
        ]
        .iter()
        .map(|s| s.bytes())
        .sum::<usize>()
            + self.trail.bytes()
    }

    /// The phase trail of the [`TRAIL_S`] seconds up to `t` (a slice of the log: nothing is
    /// copied per frame).
    pub fn trail_until(&self, t: f64) -> &[TrailPoint] {
        self.trail.range(t - TRAIL_S, t)
    }

    /// Adds one control sample.
    pub fn push(&mut self, s: &Sample, w: &Walker) {
        self.trail.push(TrailPoint {
            t: s.time,
            p: [s.hip_world[0] - s.q[0], s.hip_vel[0]],
        });
        self.n += 1;
        if self.n % DECIMATE == 1 || DECIMATE == 1 {
            self.fy_peak = s.f_st[1];
            self.fx_peak = s.f_st[0];
        } else {
            self.fy_peak = self.fy_peak.max(s.f_st[1]);
            if s.f_st[0].abs() > self.fx_peak.abs() {
                self.fx_peak = s.f_st[0];
            }
        }
        if self.n % DECIMATE != 0 {
            return;
        }
        let t = s.time;
        let mu = w.sim.contact.mu;
        self.torso.push(PlotPoint::new(t, s.torso));
        self.y_hip.push(PlotPoint::new(t, s.ctrl.hip[1]));
        self.y_des.push(PlotPoint::new(t, w.ctrl.params.y_des));
        self.fy.push(PlotPoint::new(t, self.fy_peak));
        self.f_des.push(PlotPoint::new(t, s.ctrl.f_des));
        self.fx.push(PlotPoint::new(t, self.fx_peak));
        self.fx_max.push(PlotPoint::new(t, mu * s.f_st[1]));
        self.fx_min.push(PlotPoint::new(t, -mu * s.f_st[1]));
        self.f_ext.push(PlotPoint::new(t, s.f_ext[0]));
        let tq = [
            s.torques.hip[0],
            s.torques.knee[0],
            s.torques.hip[1],
            s.torques.knee[1],
        ];
        for (series, v) in self.tau.iter_mut().zip(tq) {
            series.push(PlotPoint::new(t, v));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Log, PlotPoint};

    #[test]
    fn a_log_reads_windows_and_stays_bounded() {
        let mut l = Log::<PlotPoint>::new(8);
        assert!(l.all().is_empty());
        for i in 0..6 {
            l.push(PlotPoint::new(i as f64, i as f64));
        }
        let ys = |v: &[PlotPoint]| v.iter().map(|p| p.y).collect::<Vec<_>>();
        assert_eq!(ys(l.range(1.5, 4.0)), [2.0, 3.0, 4.0]);
        assert!(l.range(10.0, 12.0).is_empty());
        for i in 6..1000 {
            l.push(PlotPoint::new(i as f64, i as f64));
            assert!(l.all().len() <= 8, "memory grows past the cap");
        }
        // The newest point is kept at the current resolution.
        assert!(l.all().last().unwrap().x >= (1000 - l.keep_every) as f64);
        assert!(l.all().windows(2).all(|w| w[0].x < w[1].x));
        l.truncate_after(500.0);
        assert!(l.all().iter().all(|p| p.x <= 500.0));
        l.clear();
        assert!(l.all().is_empty());
    }
}
