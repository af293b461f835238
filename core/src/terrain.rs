//! Ground profiles: flat, the paper's eq. (25), seeded random steps, a constant slope, and one
//! step down or up at a given place (a blind drop: the controller is not told of it).
//!
//! The plateau profiles (eq. 25 and random steps) are piecewise constant: flat plateaus joined by
//! vertical risers. A foot point that ends up below the surface next to a riser is, physically,
//! pressing on the riser's face, not on the plateau top a few millimetres above it. The contact
//! model can therefore measure penetration either as eq. (2) literally reads, vertically (`g(x) − y`,
//! which jumps by the step height when the foot crosses a riser), or as the distance to the
//! terrain's outline with the force along the normal of the face hit ([`ContactGeometry`]). See
//! [`Terrain::surface`].

use crate::error::Error;
use serde::{Deserialize, Serialize};

/// The paper's terrain (section 4): eq. (25) amplitude A, m.
pub const PAPER_AMPLITUDE: f64 = 0.01;
/// The paper's terrain: eq. (25) ω, 1/m.
pub const PAPER_OMEGA: f64 = 15.0;

/// A ground profile `y = g(x)`. Everything is deterministic: the random steps are a pure function
/// of (seed, plateau index), so a terrain is infinite, allocation-free and the same on every
/// platform.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Terrain {
    /// `g(x) = 0`.
    Flat,
    /// Paper eq. (25): `g(x) = A·sin(round(ω·x))`, plateaus `1/ω` wide with heights in `[−A, A]`.
    Eq25 {
        /// A, m (paper: 0.01).
        amplitude: f64,
        /// ω, 1/m (paper: 15).
        omega: f64,
        /// Base incline under the plateaus, rad (0: the paper's level terrain; see
        /// [`Terrain::incline`]).
        incline: f64,
    },
    /// Random plateaus: plateau `k = round(x / width)` has height `height·(U_k − ½)` with `U_k`
    /// uniform in [0, 1) from a counter-based generator seeded by `seed`; plateau 0 (where the
    /// walker starts) is at height 0.
    Steps {
        /// Peak-to-peak bound of the plateau heights, m.
        height: f64,
        /// Plateau width, m.
        width: f64,
        /// Generator seed.
        seed: u64,
        /// Base incline under the plateaus, rad (0: level; see [`Terrain::incline`]).
        incline: f64,
    },
    /// A constant slope through the origin, `g(x) = x·tan(angle)`.
    Slope {
        /// Inclination, rad (positive: uphill in +x).
        angle: f64,
    },
    /// Flat ground with one step at `x`: `g = 0` before it, `g = −height` from it on (positive
    /// height: a step down, negative: a step up). Two plateaus joined by a vertical riser, so the
    /// outline contact of the plateau profiles applies at the riser.
    Drop {
        /// Where the step is, m.
        x: f64,
        /// How far the ground drops there, m (negative: it rises).
        height: f64,
    },
}

impl Default for Terrain {
    fn default() -> Self {
        Terrain::paper()
    }
}

/// How the contact measures penetration (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ContactGeometry {
    /// Distance to the terrain's outline; the force acts along the normal of the nearest face
    /// (a riser pushes horizontally). Continuous in the foot position.
    Outline,
    /// Vertical penetration `g(x) − y` and a vertical normal everywhere, as eq. (2) literally reads.
    Vertical,
}

/// Which kind of profile a terrain is (the `terrain` parameter of presets and links).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum TerrainKind {
    /// `g(x) = 0`.
    Flat,
    /// Paper eq. (25).
    Eq25,
    /// Seeded random plateaus.
    Steps,
    /// A constant incline.
    Slope,
    /// One step down (or up) on flat ground.
    Drop,
}

impl Terrain {
    /// The kind of this profile.
    pub fn kind(&self) -> TerrainKind {
        match self {
            Terrain::Flat => TerrainKind::Flat,
            Terrain::Eq25 { .. } => TerrainKind::Eq25,
            Terrain::Steps { .. } => TerrainKind::Steps,
            Terrain::Slope { .. } => TerrainKind::Slope,
            Terrain::Drop { .. } => TerrainKind::Drop,
        }
    }
}

/// Which part of a plateau's outline a foot presses on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum FaceKind {
    /// The plateau's top (and all of flat ground or a slope).
    Top,
    /// The riser on the plateau's left, facing −x.
    LeftRiser,
    /// The riser on the plateau's right, facing +x.
    RightRiser,
    /// The corner at the foot of the left riser.
    LeftCorner,
    /// The corner at the foot of the right riser.
    RightCorner,
}

/// Identifies the face a foot is pressing on, so the contact can tell when the foot moves from a
/// plateau top onto a riser (its tangential deformation then starts afresh).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Face {
    /// Plateau index (0 for flat ground and slopes).
    pub index: i64,
    /// Which part of that plateau's outline.
    pub kind: FaceKind,
}

/// Where and how deep a point is inside the ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// Penetration depth, m (> 0).
    pub depth: f64,
    /// Unit normal out of the ground at the contact.
    pub normal: [f64; 2],
    /// The face pressed on.
    pub face: Face,
}

impl Terrain {
    /// The paper's terrain: eq. (25) with A = 0.01 m, ω = 15 1/m.
    pub const fn paper() -> Self {
        Terrain::Eq25 {
            amplitude: PAPER_AMPLITUDE,
            omega: PAPER_OMEGA,
            incline: 0.0,
        }
    }

    /// The base incline β under a plateau profile, rad (0 for the other profiles).
    ///
    /// With β ≠ 0 the plateau profile is *sheared* onto the line `x·tan β`: plateau k's top is
    /// the inclined segment `y = h_k + x·tan β` over the same x-interval, and the risers stay
    /// vertical at the same x, so a riser's height, `h_{k+1} − h_k`, is unchanged. Outline
    /// penetration is then the perpendicular distance to the inclined top (normal
    /// `(−sin β, cos β)`), the horizontal distance to the exposed part of a riser, or the
    /// distance to the corner where a riser meets the lower top, whichever is least — the level
    /// outline of docs/model.md with its tops tilted. At β = 0 every height and every contact
    /// quantity is computed by exactly the level formulas.
    pub fn incline(&self) -> f64 {
        match *self {
            Terrain::Eq25 { incline, .. } | Terrain::Steps { incline, .. } => incline,
            _ => 0.0,
        }
    }

    /// Checks the parameters; the error names the offending one.
    pub fn validate(&self) -> Result<(), Error> {
        let within = |what, v: f64, lo: f64, hi: f64, unit| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(Error::Invalid {
                    what,
                    message: format!("must be in {lo}..{hi} {unit} (got {v})"),
                })
            }
        };
        match *self {
            Terrain::Flat => Ok(()),
            Terrain::Eq25 {
                amplitude,
                omega,
                incline,
            } => {
                within("eq. 25 amplitude", amplitude, 0.0, 0.5, "m")?;
                within("eq. 25 ω", omega, 0.5, 1000.0, "1/m")?;
                within("incline", incline, -0.5, 0.5, "rad")
            }
            Terrain::Steps {
                height,
                width,
                incline,
                ..
            } => {
                within("step height", height, 0.0, 1.0, "m")?;
                within("plateau width", width, 0.001, 10.0, "m")?;
                within("incline", incline, -0.5, 0.5, "rad")
            }
            Terrain::Slope { angle } => within("slope", angle, -0.5, 0.5, "rad"),
            Terrain::Drop { x, height } => {
                within("drop position", x, -1000.0, 1000.0, "m")?;
                within("drop height", height, -0.5, 0.5, "m")
            }
        }
    }

    /// Roughness as the paper reports it: peak-to-peak height of the plateaus, m
    /// (eq. 25: 2A; random steps: the height bound; a drop: its height; flat ground and
    /// slopes: 0).
    pub fn roughness(&self) -> f64 {
        match *self {
            Terrain::Flat | Terrain::Slope { .. } => 0.0,
            Terrain::Drop { height, .. } => height.abs(),
            Terrain::Eq25 { amplitude, .. } => 2.0 * amplitude,
            Terrain::Steps { height, .. } => height,
        }
    }

    /// An upper bound of the plateau heights.
    fn max_height(&self) -> f64 {
        match *self {
            Terrain::Eq25 { amplitude, .. } => amplitude,
            Terrain::Steps { height, .. } => 0.5 * height,
            _ => f64::INFINITY,
        }
    }

    /// Plateau width for the plateau profiles.
    fn plateau_width(&self) -> Option<f64> {
        match *self {
            Terrain::Eq25 { omega, .. } => Some(1.0 / omega),
            Terrain::Steps { width, .. } => Some(width),
            _ => None,
        }
    }

    /// Index of the plateau containing `x`.
    fn plateau_index(&self, x: f64) -> i64 {
        match *self {
            Terrain::Eq25 { omega, .. } => libm::round(omega * x) as i64,
            Terrain::Steps { width, .. } => libm::round(x / width) as i64,
            Terrain::Drop { x: xd, .. } => i64::from(x >= xd),
            _ => 0,
        }
    }

    /// Height of plateau `k`.
    fn plateau_height(&self, k: i64) -> f64 {
        match *self {
            // Paper eq. (25): the height of plateau k is A·sin(k).
            Terrain::Eq25 { amplitude, .. } => amplitude * libm::sin(k as f64),
            Terrain::Steps { height, seed, .. } => {
                if k == 0 {
                    0.0
                } else {
                    height * (unit_random(seed, k) - 0.5)
                }
            }
            _ => 0.0,
        }
    }

    /// Paper eq. (25) and the other profiles: terrain height `g(x)`, m.
    pub fn height(&self, x: f64) -> f64 {
        match *self {
            Terrain::Flat => 0.0,
            Terrain::Slope { angle } => x * libm::tan(angle),
            Terrain::Drop { x: xd, height } => {
                if x < xd {
                    0.0
                } else {
                    -height
                }
            }
            Terrain::Eq25 {
                amplitude,
                omega,
                incline,
            } => {
                let h = amplitude * libm::sin(libm::round(omega * x));
                if incline == 0.0 {
                    h
                } else {
                    h + x * libm::tan(incline)
                }
            }
            Terrain::Steps { incline, .. } => {
                let h = self.plateau_height(self.plateau_index(x));
                if incline == 0.0 {
                    h
                } else {
                    h + x * libm::tan(incline)
                }
            }
        }
    }

    /// The penetration of point `p` into the ground, or `None` when it is not below the surface.
    pub fn surface(&self, p: [f64; 2], geometry: ContactGeometry) -> Option<Surface> {
        self.surface_with(p, geometry, &mut |k| self.plateau_height(k))
    }

    /// [`Terrain::surface`] with the plateau heights looked up in `heights` (a foot stays on
    /// one plateau for many steps: the sine of eq. 25 is taken once). The same numbers.
    #[inline]
    pub fn surface_cached(
        &self,
        p: [f64; 2],
        geometry: ContactGeometry,
        heights: &mut Heights,
    ) -> Option<Surface> {
        heights.follow(self);
        self.surface_with(p, geometry, &mut |k| heights.get(self, k))
    }

    /// [`Terrain::height`] with the plateau heights looked up in `heights`. The same numbers.
    pub fn height_cached(&self, x: f64, heights: &mut Heights) -> f64 {
        heights.follow(self);
        match *self {
            Terrain::Eq25 { omega, incline, .. } => {
                let kf = libm::round(omega * x);
                // Integer-valued and well inside i64, so `k as f64` is `kf` again (but for the
                // sign of a zero: plateau 0 is left to `height`, whose sine keeps it).
                if kf == 0.0 || !kf.is_finite() || kf.abs() >= 4.0e15 {
                    return self.height(x);
                }
                let h = heights.get(self, kf as i64);
                if incline == 0.0 {
                    h
                } else {
                    h + x * libm::tan(incline)
                }
            }
            Terrain::Steps { incline, .. } => {
                let h = heights.get(self, self.plateau_index(x));
                if incline == 0.0 {
                    h
                } else {
                    h + x * libm::tan(incline)
                }
            }
            _ => self.height(x),
        }
    }

    #[inline(always)]
    fn surface_with(
        &self,
        p: [f64; 2],
        geometry: ContactGeometry,
        height_of: &mut impl FnMut(i64) -> f64,
    ) -> Option<Surface> {
        let [x, y] = p;
        match (*self, geometry) {
            (Terrain::Slope { angle }, ContactGeometry::Outline) => {
                let (s, c) = libm::sincos(angle);
                let n = [-s, c];
                let depth = -(x * n[0] + y * n[1]);
                (depth > 0.0).then_some(Surface {
                    depth,
                    normal: n,
                    face: Face {
                        index: 0,
                        kind: FaceKind::Top,
                    },
                })
            }
            (Terrain::Drop { x: xd, height }, ContactGeometry::Outline) => {
                drop_surface(p, xd, height)
            }
            (_, ContactGeometry::Vertical) | (Terrain::Flat, _) => {
                let k = self.plateau_index(x);
                let depth = self.height(x) - y;
                (depth > 0.0).then_some(Surface {
                    depth,
                    normal: [0.0, 1.0],
                    face: Face {
                        index: k,
                        kind: FaceKind::Top,
                    },
                })
            }
            (_, ContactGeometry::Outline) if self.incline() != 0.0 => {
                self.inclined_surface(p, height_of)
            }
            (_, ContactGeometry::Outline) => self.plateau_surface(p, height_of),
        }
    }

    /// Outline distance for the plateau profiles: the nearest of the plateau top, the exposed
    /// part of either riser, and the corners at their feet.
    #[inline(always)]
    fn plateau_surface(
        &self,
        p: [f64; 2],
        height_of: &mut impl FnMut(i64) -> f64,
    ) -> Option<Surface> {
        let [x, y] = p;
        let w = self.plateau_width()?;
        // A point above every plateau needs no trigonometry (the swing foot, most of the time).
        if y >= self.max_height() {
            return None;
        }
        let k = self.plateau_index(x);
        let h = height_of(k);
        if y >= h {
            return None;
        }
        let mut best = Surface {
            depth: h - y,
            normal: [0.0, 1.0],
            face: Face {
                index: k,
                kind: FaceKind::Top,
            },
        };
        let kf = k as f64;
        // Left riser at x_l, exposed between h_{k−1} and h when the left plateau is lower. It can
        // only be nearer than the top if the point is closer to it horizontally than to the top,
        // so the neighbour's height is looked up only then.
        let dx_l = (x - (kf - 0.5) * w).max(0.0);
        let hl = if dx_l < best.depth {
            height_of(k - 1)
        } else {
            f64::INFINITY
        };
        if hl < h {
            let dx = dx_l;
            let cand = if y >= hl {
                Surface {
                    depth: dx,
                    normal: [-1.0, 0.0],
                    face: Face {
                        index: k,
                        kind: FaceKind::LeftRiser,
                    },
                }
            } else {
                corner(dx, hl - y, -1.0, k, FaceKind::LeftCorner)
            };
            if cand.depth < best.depth {
                best = cand;
            }
        }
        let dx_r = ((kf + 0.5) * w - x).max(0.0);
        let hr = if dx_r < best.depth {
            height_of(k + 1)
        } else {
            f64::INFINITY
        };
        if hr < h {
            let dx = dx_r;
            let cand = if y >= hr {
                Surface {
                    depth: dx,
                    normal: [1.0, 0.0],
                    face: Face {
                        index: k,
                        kind: FaceKind::RightRiser,
                    },
                }
            } else {
                corner(dx, hr - y, 1.0, k, FaceKind::RightCorner)
            };
            if cand.depth < best.depth {
                best = cand;
            }
        }
        (best.depth > 0.0).then_some(best)
    }

    /// Outline distance for a plateau profile on a base incline β ≠ 0 ([`Terrain::incline`]):
    /// the nearest of the inclined top, the exposed part of either riser and the corners at
    /// their feet. The same construction as [`Terrain::plateau_surface`] (which stays the level
    /// case bit for bit) with each top tilted: depths are measured perpendicular to the inclined
    /// top, horizontally to a riser, radially to a corner.
    fn inclined_surface(
        &self,
        p: [f64; 2],
        height_of: &mut impl FnMut(i64) -> f64,
    ) -> Option<Surface> {
        let [x, y] = p;
        let w = self.plateau_width()?;
        let beta = self.incline();
        let tb = libm::tan(beta);
        let (sb, cb) = libm::sincos(beta);
        let k = self.plateau_index(x);
        let h = height_of(k);
        // Height of plateau `j`'s (extended) top at abscissa `xs`.
        let top = |j_height: f64, xs: f64| j_height + xs * tb;
        let above = top(h, x) - y;
        if above <= 0.0 {
            return None;
        }
        let mut best = Surface {
            depth: above * cb,
            normal: [-sb, cb],
            face: Face {
                index: k,
                kind: FaceKind::Top,
            },
        };
        let kf = k as f64;
        for (side, xr, j, riser, corner_kind) in [
            (
                -1.0,
                (kf - 0.5) * w,
                k - 1,
                FaceKind::LeftRiser,
                FaceKind::LeftCorner,
            ),
            (
                1.0,
                (kf + 0.5) * w,
                k + 1,
                FaceKind::RightRiser,
                FaceKind::RightCorner,
            ),
        ] {
            let dx = (side * (xr - x)).max(0.0);
            if dx >= best.depth {
                continue;
            }
            let hj = height_of(j);
            if hj >= h {
                continue;
            }
            // The riser at xr is exposed from the neighbour's top up to this plateau's top.
            let foot = top(hj, xr);
            let cand = if y >= foot {
                Surface {
                    depth: dx,
                    normal: [side, 0.0],
                    face: Face {
                        index: k,
                        kind: riser,
                    },
                }
            } else {
                corner(dx, foot - y, side, k, corner_kind)
            };
            if cand.depth < best.depth {
                best = cand;
            }
        }
        (best.depth > 0.0).then_some(best)
    }

    /// Vertices of the terrain outline between `x0` and `x1` (plateaus and their risers), for
    /// drawing. Appends to `out`.
    pub fn outline(&self, x0: f64, x1: f64, out: &mut Vec<[f64; 2]>) {
        if let Terrain::Drop { x: xd, height } = *self {
            out.push([x0, self.height(x0)]);
            if x0 < xd && xd < x1 {
                out.push([xd, 0.0]);
                out.push([xd, -height]);
            }
            out.push([x1, self.height(x1)]);
            return;
        }
        match self.plateau_width() {
            None => {
                out.push([x0, self.height(x0)]);
                out.push([x1, self.height(x1)]);
            }
            Some(w) => {
                let k0 = self.plateau_index(x0);
                let k1 = self.plateau_index(x1);
                let tb = libm::tan(self.incline());
                let mut xa = x0;
                for k in k0..=k1 {
                    let h = self.plateau_height(k);
                    let xb = ((k as f64 + 0.5) * w).min(x1);
                    out.push([xa, h + xa * tb]);
                    out.push([xb, h + xb * tb]);
                    xa = xb;
                }
            }
        }
    }
}

/// Outline distance for [`Terrain::Drop`]: the nearest of the top of the plateau the point is
/// under, the exposed part of the riser at `xd` (on the higher side) and the corner at its foot —
/// [`Terrain::plateau_surface`]'s construction for two plateaus, heights 0 and `−height`.
fn drop_surface(p: [f64; 2], xd: f64, height: f64) -> Option<Surface> {
    let [x, y] = p;
    let (k, h, other) = if x < xd {
        (0, 0.0, -height)
    } else {
        (1, -height, 0.0)
    };
    if y >= h {
        return None;
    }
    let mut best = Surface {
        depth: h - y,
        normal: [0.0, 1.0],
        face: Face {
            index: k,
            kind: FaceKind::Top,
        },
    };
    if other < h {
        // The riser faces +x on the upper plateau before a step down, −x after a step up.
        let (side, riser, corner_kind) = if k == 0 {
            (1.0, FaceKind::RightRiser, FaceKind::RightCorner)
        } else {
            (-1.0, FaceKind::LeftRiser, FaceKind::LeftCorner)
        };
        let dx = (side * (xd - x)).max(0.0);
        let cand = if y >= other {
            Surface {
                depth: dx,
                normal: [side, 0.0],
                face: Face {
                    index: k,
                    kind: riser,
                },
            }
        } else {
            corner(dx, other - y, side, k, corner_kind)
        };
        if cand.depth < best.depth {
            best = cand;
        }
    }
    (best.depth > 0.0).then_some(best)
}

/// A small cache of plateau heights for one terrain (direct-mapped on the plateau index): the
/// feet of a walk press on a handful of plateaus at a time, and eq. (25)'s height is a sine.
/// A lookup gives exactly what the terrain computes; the cache forgets everything when asked
/// about another terrain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Heights {
    terrain: Option<Terrain>,
    keys: [i64; HEIGHT_SLOTS],
    values: [f64; HEIGHT_SLOTS],
}

/// Slots of [`Heights`] (a power of two).
const HEIGHT_SLOTS: usize = 8;

impl Default for Heights {
    fn default() -> Self {
        Self {
            terrain: None,
            keys: [i64::MIN; HEIGHT_SLOTS],
            values: [0.0; HEIGHT_SLOTS],
        }
    }
}

impl Heights {
    /// Empties the cache if it holds another terrain's heights.
    #[inline]
    fn follow(&mut self, t: &Terrain) {
        if self.terrain.as_ref() != Some(t) {
            *self = Self {
                terrain: Some(*t),
                ..Self::default()
            };
        }
    }

    /// The height of plateau `k` of `t` (the terrain [`Heights::follow`] was given).
    #[inline]
    fn get(&mut self, t: &Terrain, k: i64) -> f64 {
        let slot = (k as usize) & (HEIGHT_SLOTS - 1);
        if self.keys[slot] != k {
            self.keys[slot] = k;
            self.values[slot] = t.plateau_height(k);
        }
        self.values[slot]
    }
}

/// Distance to a riser's foot corner at horizontal offset `dx` and vertical offset `dy` (both
/// ≥ 0) from the point; `side` is −1 for a corner on the left, +1 on the right.
fn corner(dx: f64, dy: f64, side: f64, k: i64, kind: FaceKind) -> Surface {
    let d = libm::sqrt(dx * dx + dy * dy);
    let normal = if d > 0.0 {
        [side * dx / d, dy / d]
    } else {
        [0.0, 1.0]
    };
    Surface {
        depth: d,
        normal,
        face: Face { index: k, kind },
    }
}

/// Uniform number in [0, 1) from (seed, k): SplitMix64 of the pair, the top 53 bits.
fn unit_random(seed: u64, k: i64) -> f64 {
    let mut z = seed ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq25_values() {
        let t = Terrain::paper();
        // g(x) = 0.01 sin(round(15 x)).
        assert_eq!(t.height(0.0), 0.0);
        assert_eq!(t.height(0.02), 0.0); // round(0.3) = 0
        assert!((t.height(0.05) - 0.01 * 1f64.sin()).abs() < 1e-15); // round(0.75) = 1
        assert!((t.height(0.1) - 0.01 * 2f64.sin()).abs() < 1e-15); // round(1.5) = 2 (half away)
        assert!((t.height(-0.1) - 0.01 * (-2f64).sin()).abs() < 1e-15); // round(−1.5) = −2
        assert!((t.height(1.0) - 0.01 * 15f64.sin()).abs() < 1e-15);
        assert!((t.roughness() - 0.02).abs() < 1e-15);
        // Plateaus are 1/15 m wide: constant inside one.
        assert_eq!(t.height(1.0 / 15.0 - 0.03), t.height(1.0 / 15.0 + 0.03));
    }

    #[test]
    fn steps_are_bounded_and_seeded() {
        let a = Terrain::Steps {
            height: 0.02,
            width: 0.1,
            seed: 7,
            incline: 0.0,
        };
        let b = Terrain::Steps {
            height: 0.02,
            width: 0.1,
            seed: 8,
            incline: 0.0,
        };
        let mut differ = false;
        for i in -200..200 {
            let x = i as f64 * 0.05;
            assert!(a.height(x).abs() <= 0.01);
            differ |= a.height(x) != b.height(x);
        }
        assert!(differ);
        assert_eq!(a.height(0.0), 0.0);
    }

    #[test]
    fn outline_surface_at_a_riser_is_continuous() {
        let t = Terrain::paper();
        // Riser between plateau 0 (h=0) and plateau 1 (h = 0.01 sin 1 ≈ 8.4 mm) at x = 0.5/15.
        let xr = 0.5 / 15.0;
        let y = 0.004;
        let before = t.surface([xr - 1e-4, y], ContactGeometry::Outline);
        assert!(before.is_none());
        let after = t.surface([xr + 1e-4, y], ContactGeometry::Outline).unwrap();
        assert!((after.depth - 1e-4).abs() < 1e-9, "{after:?}");
        assert_eq!(after.normal, [-1.0, 0.0]);
        // Vertical measurement jumps by the riser height.
        let v = t
            .surface([xr + 1e-4, y], ContactGeometry::Vertical)
            .unwrap();
        assert!(v.depth > 0.004);
    }

    #[test]
    fn an_incline_shears_the_plateaus_and_keeps_the_risers() {
        let level = Terrain::paper();
        let beta: f64 = 0.08;
        let tilted = Terrain::Eq25 {
            amplitude: PAPER_AMPLITUDE,
            omega: PAPER_OMEGA,
            incline: beta,
        };
        assert_eq!(tilted.incline(), beta);
        assert_eq!(level.incline(), 0.0);
        let tb = beta.tan();
        for i in -300..300 {
            let x = i as f64 * 0.0071;
            assert!((tilted.height(x) - level.height(x) - x * tb).abs() < 1e-15);
        }
        // A riser keeps its height: both tops are evaluated at the riser's x.
        let xr = 0.5 / PAPER_OMEGA;
        let jump_level = level.height(xr + 1e-9) - level.height(xr - 1e-9);
        let jump_tilted = tilted.height(xr + 1e-9) - tilted.height(xr - 1e-9);
        assert!((jump_level - jump_tilted).abs() < 1e-9);
        // On a top, the depth is the perpendicular distance to the inclined line.
        let x = 8.0 / PAPER_OMEGA; // the middle of plateau 8
        let d = 0.002;
        let s = tilted
            .surface([x, tilted.height(x) - d], ContactGeometry::Outline)
            .unwrap();
        assert!((s.depth - d * beta.cos()).abs() < 1e-12, "{s:?}");
        assert!((s.normal[0] + beta.sin()).abs() < 1e-12 && s.face.kind == FaceKind::Top);
        // Next to the riser up onto plateau 1, a point below the upper top and above the lower
        // one presses on the riser horizontally, continuously across it.
        let y = tilted.height(xr - 1e-6) + 0.004;
        assert!(tilted
            .surface([xr - 1e-4, y], ContactGeometry::Outline)
            .is_none());
        let r = tilted
            .surface([xr + 1e-4, y], ContactGeometry::Outline)
            .unwrap();
        assert!(
            (r.depth - 1e-4).abs() < 1e-9 && r.normal == [-1.0, 0.0],
            "{r:?}"
        );
        // Below the lower top's end the nearest point is the corner at the riser's foot.
        let c = tilted
            .surface(
                [xr + 1e-3, tilted.height(xr - 1e-6) - 1e-3],
                ContactGeometry::Outline,
            )
            .unwrap();
        assert_eq!(c.face.kind, FaceKind::LeftCorner);
        assert!((c.depth - 2f64.sqrt() * 1e-3).abs() < 1e-6, "{c:?}");
    }

    #[test]
    fn a_zero_incline_is_the_level_terrain_bit_for_bit() {
        let t = Terrain::Steps {
            height: 0.04,
            width: 0.05,
            seed: 3,
            incline: 0.0,
        };
        for i in -500..500 {
            let p = [i as f64 * 0.00313, (i % 17) as f64 * -0.001];
            let a = t.surface(p, ContactGeometry::Outline);
            let b = t.plateau_surface(p, &mut |k| t.plateau_height(k));
            assert_eq!(a, b);
        }
    }

    #[test]
    fn a_drop_is_flat_then_one_riser_with_the_outline_contact() {
        let down = Terrain::Drop {
            x: 2.0,
            height: 0.2,
        };
        assert_eq!(down.height(1.999), 0.0);
        assert_eq!(down.height(2.0), -0.2);
        assert_eq!(down.height(50.0), -0.2);
        assert_eq!(down.kind(), TerrainKind::Drop);
        assert!((down.roughness() - 0.2).abs() < 1e-15);
        // Before the edge, just inside the upper plateau's right face: pushed out along +x.
        let r = down
            .surface([2.0 - 1e-4, -0.01], ContactGeometry::Outline)
            .unwrap();
        assert!(
            (r.depth - 1e-4).abs() < 1e-12 && r.normal == [1.0, 0.0],
            "{r:?}"
        );
        // Past the edge, in the air above the lower plateau: no contact; on it: its top.
        assert!(down
            .surface([2.0 + 1e-4, -0.01], ContactGeometry::Outline)
            .is_none());
        let t = down
            .surface([2.5, -0.201], ContactGeometry::Outline)
            .unwrap();
        assert!((t.depth - 1e-3).abs() < 1e-12 && t.face.index == 1);
        // A step up: the riser faces −x on the upper (second) plateau.
        let up = Terrain::Drop {
            x: 2.0,
            height: -0.1,
        };
        let u = up
            .surface([2.0 + 1e-4, 0.05], ContactGeometry::Outline)
            .unwrap();
        assert!(
            (u.depth - 1e-4).abs() < 1e-12 && u.normal == [-1.0, 0.0],
            "{u:?}"
        );
        assert!(up
            .surface([2.0 - 1e-4, 0.05], ContactGeometry::Outline)
            .is_none());
        // Vertical contact jumps at the riser, as eq. 2 reads.
        let v = up
            .surface([2.0 + 1e-4, 0.05], ContactGeometry::Vertical)
            .unwrap();
        assert!((v.depth - 0.05).abs() < 1e-12);
        let mut o = Vec::new();
        down.outline(0.0, 4.0, &mut o);
        assert_eq!(o, vec![[0.0, 0.0], [2.0, 0.0], [2.0, -0.2], [4.0, -0.2]]);
        assert!(Terrain::Drop {
            x: 0.0,
            height: 0.6
        }
        .validate()
        .is_err());
    }

    #[test]
    fn cached_heights_are_the_terrains_bit_for_bit() {
        let terrains = [
            Terrain::paper(),
            Terrain::Eq25 {
                amplitude: 0.02,
                omega: 25.0,
                incline: 0.05,
            },
            Terrain::Steps {
                height: 0.04,
                width: 0.05,
                seed: 3,
                incline: 0.0,
            },
            Terrain::Steps {
                height: 0.04,
                width: 0.3,
                seed: 9,
                incline: -0.1,
            },
            Terrain::Flat,
            Terrain::Slope { angle: 0.1 },
        ];
        // One cache for all of them: it must notice the terrain changing under it.
        let mut h = Heights::default();
        for _ in 0..2 {
            for t in &terrains {
                for i in -700..700 {
                    let x = i as f64 * 0.00713;
                    let p = [x, (i % 23) as f64 * -0.0009];
                    for g in [ContactGeometry::Outline, ContactGeometry::Vertical] {
                        assert_eq!(
                            t.surface(p, g),
                            t.surface_cached(p, g, &mut h),
                            "{t:?} {p:?}"
                        );
                    }
                    assert_eq!(
                        t.height(x).to_bits(),
                        t.height_cached(x, &mut h).to_bits(),
                        "{t:?} {x}"
                    );
                }
            }
        }
        // Far out and not a number: the uncached value.
        let t = Terrain::paper();
        for x in [1e300, -1e17, f64::NAN, f64::INFINITY] {
            assert_eq!(t.height(x).to_bits(), t.height_cached(x, &mut h).to_bits());
        }
    }

    #[test]
    fn slope_outline_is_normal_distance() {
        let t = Terrain::Slope { angle: 0.1 };
        let p = [1.0, 1.0f64 * 0.1f64.tan() - 0.01];
        let s = t.surface(p, ContactGeometry::Outline).unwrap();
        assert!((s.depth - 0.01 * 0.1f64.cos()).abs() < 1e-12);
    }
}
