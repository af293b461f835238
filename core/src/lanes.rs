//! Lane-generic arithmetic: the physics written once, for one walker (`f64`) and for `N`
//! walkers side by side ([`Lanes<N>`], structure of arrays), so a batch of walkers runs the same
//! equations as the single walk.
//!
//! Every operation of [`Lanes`] is the IEEE operation of `f64` applied to each lane on its own:
//! no fused multiply-add (Rust never contracts `a * b + c`), no reassociation, no horizontal
//! operation. A lane of a batch therefore gets exactly the bits the scalar code gets from the
//! same inputs, whether the compiler turns the arrays into SIMD instructions (SSE2 and AVX
//! natively, `simd128` in WebAssembly) or not; the batch tests check it bit for bit.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A number the lane-generic code computes with: `f64` for one walker, [`Lanes`] for several.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Per-lane flags of the same width (which lanes an optional term applies to).
    type Mask: Copy;
    /// The same value in every lane.
    fn splat(v: f64) -> Self;
    /// `a` in the lanes where `mask` is set, `b` elsewhere (exact: no arithmetic).
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn select(mask: bool, a: f64, b: f64) -> f64 {
        if mask {
            a
        } else {
            b
        }
    }
}

/// `N` numbers, one per walker of a batch, operated on lane by lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes<const N: usize>(pub [f64; N]);

impl<const N: usize> Lanes<N> {
    /// Lane `i`.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> f64 {
        self.0[i]
    }
}

macro_rules! lane_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const N: usize> $trait for Lanes<N> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: Self) -> Self {
                let mut out = self.0;
                for i in 0..N {
                    out[i] = self.0[i] $op rhs.0[i];
                }
                Lanes(out)
            }
        }
    };
}

lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const N: usize> Neg for Lanes<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let mut out = self.0;
        for v in &mut out {
            *v = -*v;
        }
        Lanes(out)
    }
}

impl<const N: usize> Real for Lanes<N> {
    type Mask = [bool; N];
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Lanes([v; N])
    }
    #[inline(always)]
    fn select(mask: [bool; N], a: Self, b: Self) -> Self {
        let mut out = b.0;
        for i in 0..N {
            if mask[i] {
                out[i] = a.0[i];
            }
        }
        Lanes(out)
    }
}

/// Gathers lane `i` of an array of per-lane values from `N` scalar arrays.
#[inline(always)]
pub fn gather<const N: usize, const M: usize>(rows: [&[f64; M]; N]) -> [Lanes<N>; M] {
    let mut out = [Lanes([0.0; N]); M];
    for (i, r) in rows.iter().enumerate() {
        for k in 0..M {
            out[k].0[i] = r[k];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A few awkward values: signed zeros, subnormals, infinities, NaN, large and small.
    const VALUES: [f64; 10] = [
        0.0,
        -0.0,
        1.0,
        -3.5,
        1e-310,
        f64::INFINITY,
        f64::NAN,
        1e300,
        0.1,
        -7.25e-5,
    ];

    #[test]
    fn every_lane_gets_the_bits_of_the_scalar_operation() {
        for &a in &VALUES {
            for &b in &VALUES {
                let x = Lanes([a, b, a, b]);
                let y = Lanes([b, a, a, b]);
                type Op = fn(f64, f64) -> f64;
                let ops: [(Op, Lanes<4>); 4] = [
                    (|p, q| p + q, x + y),
                    (|p, q| p - q, x - y),
                    (|p, q| p * q, x * y),
                    (|p, q| p / q, x / y),
                ];
                for (f, v) in ops {
                    for i in 0..4 {
                        assert_eq!(v.0[i].to_bits(), f(x.0[i], y.0[i]).to_bits());
                    }
                }
                assert_eq!((-x).0.map(f64::to_bits), x.0.map(|v| (-v).to_bits()));
            }
        }
    }

    #[test]
    fn select_takes_whole_lanes() {
        let a = Lanes([1.0, 2.0, 3.0]);
        let b = Lanes([-0.0, f64::NAN, 6.0]);
        let s = Lanes::select([true, false, false], a, b);
        assert_eq!(s.0[0], 1.0);
        assert!(s.0[1].is_nan());
        assert_eq!(s.0[2], 6.0);
        assert_eq!(f64::select(false, 1.0, -0.0).to_bits(), (-0.0f64).to_bits());
    }

    #[test]
    fn gather_transposes() {
        let g = gather([&[1.0, 2.0], &[3.0, 4.0], &[5.0, 6.0]]);
        assert_eq!(g[0].0, [1.0, 3.0, 5.0]);
        assert_eq!(g[1].0, [2.0, 4.0, 6.0]);
    }
}
