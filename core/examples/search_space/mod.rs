//! The search space of the evolution-strategy examples (`tune`, `reach_search`): a searched
//! parameter with its range, the map between its value and the unit interval the strategy
//! samples in (log-spread where the range spans decades), and a seeded generator so a seed gives
//! the same search. Shared with `mod search_space;`; not an example itself (no `main.rs`).

use biped_core::preset::{param, Preset};

/// A searched parameter and its range (log-spread when `log`).
pub struct Dim {
    pub key: &'static str,
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

pub const fn dim(key: &'static str, lo: f64, hi: f64, log: bool) -> Dim {
    Dim { key, lo, hi, log }
}

/// xorshift64 with a Box–Muller normal: a fixed seed gives the same search.
pub struct Rng(pub u64);

impl Rng {
    /// A generator from any seed (the state must not be 0).
    pub fn seeded(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal.
    pub fn gauss(&mut self) -> f64 {
        let (a, b) = (self.next().max(1e-12), self.next());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// A value of `d` as a point of [0, 1] (0 at `lo`, 1 at `hi`).
pub fn to_unit(d: &Dim, v: f64) -> f64 {
    if d.log {
        (v.ln() - d.lo.ln()) / (d.hi.ln() - d.lo.ln())
    } else {
        (v - d.lo) / (d.hi - d.lo)
    }
}

/// The value of `d` at `u` (clamped to [0, 1]).
pub fn from_unit(d: &Dim, u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    if d.log {
        (d.lo.ln() + u * (d.hi.ln() - d.lo.ln())).exp()
    } else {
        d.lo + u * (d.hi - d.lo)
    }
}

/// The values of every dimension at the unit point `u`.
pub fn from_units(dims: &[Dim], u: &[f64]) -> Vec<f64> {
    dims.iter().zip(u).map(|(d, u)| from_unit(d, *u)).collect()
}

/// The search's start in unit coordinates: the value given for a key, else `base`'s.
pub fn unit_start(dims: &[Dim], start: &[(String, f64)], base: &Preset) -> Vec<f64> {
    dims.iter()
        .map(|d| {
            let v = start
                .iter()
                .find(|(k, _)| k == d.key)
                .map(|(_, v)| *v)
                .unwrap_or_else(|| base.get(param(d.key).unwrap()));
            to_unit(d, v)
        })
        .collect()
}

/// A point as `KEY=VALUE` words.
pub fn show(dims: &[Dim], x: &[f64]) -> String {
    dims.iter()
        .zip(x)
        .map(|(d, v)| format!("{}={:.4}", d.key, v))
        .collect::<Vec<_>>()
        .join(" ")
}
