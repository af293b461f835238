//! The mouse pulling the walker, as state: a spring from the grabbed point to the mouse acting on
//! the torso's centre of mass (the one point a push event acts on), sampled every
//! [`PULL_WINDOW_S`] and recorded as a push over each window, so the run and its share link are
//! the same experiment. The gesture and the arrow are `ui::views::perturbation`.

use biped_core::model::absolute_rates;
use biped_core::walk::Walker;

/// Stiffness of the pulling spring, N/m (10 cm of drag pull with 150 N).
pub const SPRING_N_PER_M: f64 = 1500.0;
/// Its damping on the torso's velocity, N·s/m.
pub const DAMPING_N_S_PER_M: f64 = 120.0;
/// Largest pulling force, N (several times the walker's weight is no longer a poke).
pub const MAX_PULL_N: f64 = 600.0;
/// The pull is recorded as pushes this long, s (20 events per second of pulling).
pub const PULL_WINDOW_S: f64 = 0.05;

/// The mouse pulling the walker.
#[derive(Clone, Copy, Debug)]
pub struct Pull {
    /// Where the mouse is, world coordinates, m.
    pub target: [f64; 2],
    /// The grabbed point relative to the torso COM when it was grabbed, m.
    pub offset: [f64; 2],
    /// Samples per recorded push.
    pub window: u64,
    /// The sample of the next push.
    pub next: u64,
}

fn torso_com(w: &Walker) -> ([f64; 2], [f64; 2]) {
    let s = &w.sim.state;
    let pose = &w.sim.data.pose;
    let c = &w.sim.model.torso_com;
    let v = pose.point_velocity(c, [s.qd[0], s.qd[1]], &absolute_rates(&s.qd));
    (pose.point(c), v)
}

impl Pull {
    /// A pull of the point `grab` (world) of walker `w`, from sample `k` on.
    pub fn start(w: &Walker, grab: [f64; 2], k: u64, control_dt: f64) -> Self {
        let (p, _) = torso_com(w);
        Self {
            target: grab,
            offset: [grab[0] - p[0], grab[1] - p[1]],
            window: (libm::round(PULL_WINDOW_S / control_dt) as u64).max(1),
            next: k,
        }
    }

    /// The spring's force on the torso COM now, N.
    pub fn spring(&self, w: &Walker) -> [f64; 2] {
        let (p, v) = torso_com(w);
        let mut f = [0.0; 2];
        for i in 0..2 {
            let stretch = self.target[i] - self.offset[i] - p[i];
            f[i] = SPRING_N_PER_M * stretch - DAMPING_N_S_PER_M * v[i];
        }
        let n = (f[0] * f[0] + f[1] * f[1]).sqrt();
        if n > MAX_PULL_N {
            f = [f[0] * MAX_PULL_N / n, f[1] * MAX_PULL_N / n];
        }
        f
    }

    /// The grabbed point now (the torso COM plus the offset), world.
    pub fn anchor(&self, w: &Walker) -> [f64; 2] {
        let (p, _) = torso_com(w);
        [p[0] + self.offset[0], p[1] + self.offset[1]]
    }
}
