//! The numerical machinery of the step-to-step analysis, on any map `z ↦ P(z)` of ℝⁿ given as a
//! function: central-difference Jacobians with a check that they have converged in the step,
//! Newton's method for a fixed point, the multipliers (eigenvalues of the Jacobian, through
//! nalgebra's Schur decomposition), and the gait sensitivity norm of a linearised map with a
//! disturbance input. The walker's return map ([`super::section`]) is one such map; the tests
//! run the same functions on maps whose answers are known in closed form.
//!
//! A map ([`Map`]; any closure `f(z) -> Result<Vec<f64>, Error>` is one) returns the next
//! state, optionally followed by outputs evaluated along the step (the gait indicators): its
//! first `n` entries are `P(z)`, any further ones are outputs. An `Err` is a state where the map
//! is undefined (the walker fell); Newton's line search steps back from it. A Jacobian's points
//! are independent, so they go to the map all at once ([`Map::eval_many`]): the walker's map
//! walks them together in a batch.
//!
//! Coordinates come with a scale each (`scales`): a finite-difference step is `ε·scale` per
//! coordinate, and residuals are measured as `max_i |r_i| / scale_i`, so metres of ground
//! deformation and radians per second weigh alike.

use crate::error::Error;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

fn err(part: &str, message: impl Into<String>) -> Error {
    Error::Analysis {
        part: part.into(),
        message: message.into(),
    }
}

/// A map `z ↦ P(z)` (see the module docs).
pub trait Map {
    /// The map's value at `z`.
    fn eval(&mut self, z: &[f64]) -> Result<Vec<f64>, Error>;
    /// Its values at several points, in their order (each as [`Map::eval`] gives it): a map
    /// that can evaluate points together (a batch of walks) does so here.
    fn eval_many(&mut self, zs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, Error>> {
        zs.iter().map(|z| self.eval(z)).collect()
    }
}

impl<F: FnMut(&[f64]) -> Result<Vec<f64>, Error>> Map for F {
    fn eval(&mut self, z: &[f64]) -> Result<Vec<f64>, Error> {
        self(z)
    }
}

/// One eigenvalue of a map's Jacobian (a Floquet multiplier of the periodic gait).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Multiplier {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// Modulus; the fixed point is stable when every modulus is below 1.
    pub abs: f64,
}

/// The eigenvalues of a square matrix, largest modulus first (ties: by real, then imaginary
/// part, so the order is deterministic). An error for a matrix with a non-finite entry.
pub fn multipliers(j: &DMatrix<f64>) -> Result<Vec<Multiplier>, Error> {
    if j.nrows() != j.ncols() || j.iter().any(|v| !v.is_finite()) {
        return Err(err(
            "multipliers",
            "the Jacobian is not a finite square matrix",
        ));
    }
    let mut out: Vec<Multiplier> = j
        .complex_eigenvalues()
        .iter()
        .map(|c| Multiplier {
            re: c.re,
            im: c.im,
            abs: libm::sqrt(c.re * c.re + c.im * c.im),
        })
        .collect();
    out.sort_by(|a, b| {
        b.abs
            .total_cmp(&a.abs)
            .then(b.re.total_cmp(&a.re))
            .then(b.im.total_cmp(&a.im))
    });
    Ok(out)
}

/// The largest modulus of a set of multipliers (the spectral radius).
pub fn spectral_radius(m: &[Multiplier]) -> f64 {
    m.iter().map(|m| m.abs).fold(0.0, f64::max)
}

/// How far apart two spectra are: the largest distance from a multiplier of either to the
/// nearest of the other (the Hausdorff distance in the complex plane). Sorting cannot pair
/// eigenvalues reliably (a complex pair and a real one of similar modulus swap places), this can.
pub fn spectrum_distance(a: &[Multiplier], b: &[Multiplier]) -> f64 {
    let near = |x: &Multiplier, set: &[Multiplier]| {
        set.iter()
            .map(|y| libm::sqrt((x.re - y.re).powi(2) + (x.im - y.im).powi(2)))
            .fold(f64::INFINITY, f64::min)
    };
    let ab = a.iter().map(|x| near(x, b)).fold(0.0, f64::max);
    let ba = b.iter().map(|x| near(x, a)).fold(0.0, f64::max);
    ab.max(ba)
}

/// The central-difference Jacobian of `f` at `z`: column j is
/// `(f(z + h_j e_j) − f(z − h_j e_j)) / (2 h_j)`. Rows are every entry `f` returns (state, then
/// outputs), columns the state's coordinates.
pub fn jacobian<M: Map + ?Sized>(f: &mut M, z: &[f64], h: &[f64]) -> Result<DMatrix<f64>, Error> {
    let points = jacobian_points(z, h);
    let values = f.eval_many(&points);
    jacobian_of(z.len(), h, values)
}

/// The points a central-difference Jacobian at `z` with steps `h` evaluates: `z + h_j e_j`,
/// `z − h_j e_j` for each coordinate j in turn.
fn jacobian_points(z: &[f64], h: &[f64]) -> Vec<Vec<f64>> {
    let mut out = Vec::with_capacity(2 * z.len());
    for j in 0..z.len() {
        for s in [1.0, -1.0] {
            let mut p = z.to_vec();
            p[j] = z[j] + s * h[j];
            out.push(p);
        }
    }
    out
}

/// The Jacobian from the values at [`jacobian_points`] (the first error, in their order, if
/// any).
fn jacobian_of(
    n: usize,
    h: &[f64],
    values: Vec<Result<Vec<f64>, Error>>,
) -> Result<DMatrix<f64>, Error> {
    let mut values = values.into_iter();
    let mut cols: Vec<Vec<f64>> = Vec::with_capacity(n);
    for j in 0..n {
        let (Some(up), Some(down)) = (values.next(), values.next()) else {
            return Err(err("jacobian", "the map returned too few values"));
        };
        let (up, down) = (up?, down?);
        if up.len() != down.len() {
            return Err(err("jacobian", "the map returned outputs of two lengths"));
        }
        cols.push(
            up.iter()
                .zip(&down)
                .map(|(a, b)| (a - b) / (2.0 * h[j]))
                .collect(),
        );
    }
    let rows = cols.first().map_or(0, Vec::len);
    if rows < n {
        return Err(err(
            "jacobian",
            "the map returned fewer numbers than its state",
        ));
    }
    Ok(DMatrix::from_fn(rows, n, |i, j| cols[j][i]))
}

/// The top `n × n` block of a Jacobian: the state-to-state part.
pub fn state_block(j: &DMatrix<f64>, n: usize) -> DMatrix<f64> {
    j.view((0, 0), (n, n)).into_owned()
}

/// One finite-difference step of the convergence check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FdLevel {
    /// ε: the step is ε·scale in every coordinate.
    pub eps: f64,
    /// The multipliers of the Jacobian at this step.
    pub multipliers: Vec<Multiplier>,
    /// [`spectrum_distance`] to the level before (the next larger step); null for the first.
    pub change: Option<f64>,
}

/// A Jacobian whose step was chosen by the convergence check.
#[derive(Clone, Debug)]
pub struct CheckedJacobian {
    /// The Jacobian at the chosen step (state and outputs by state).
    pub jacobian: DMatrix<f64>,
    /// The chosen ε.
    pub eps: f64,
    /// Every step tried, largest first.
    pub levels: Vec<FdLevel>,
    /// The smallest change between neighbouring steps, at the chosen one.
    pub change: f64,
    /// Whether that change is within the tolerance asked for.
    pub converged: bool,
}

/// Central-difference Jacobians at every ε of `eps` (largest first), and the one to use: a step
/// too large has truncation error, one too small amplifies the map's own roughness (for the
/// walker: the control samples of a sampled-data controller), so the multipliers are taken where
/// two neighbouring steps agree best, at the smaller of the two. `converged` when they agree
/// within `tol` (in multiplier units). `n` is the state's dimension (the multipliers are those of
/// the top `n × n` block).
pub fn checked_jacobian<M: Map + ?Sized>(
    f: &mut M,
    z: &[f64],
    scales: &[f64],
    eps: &[f64],
    tol: f64,
) -> Result<CheckedJacobian, Error> {
    if eps.is_empty() {
        return Err(err("jacobian", "no finite-difference step given"));
    }
    let n = z.len();
    // Every level's points in one call (a batch of walks for the walker's map).
    let steps: Vec<Vec<f64>> = eps
        .iter()
        .map(|&e| scales.iter().map(|s| e * s).collect())
        .collect();
    let points: Vec<Vec<f64>> = steps.iter().flat_map(|h| jacobian_points(z, h)).collect();
    let mut values = f.eval_many(&points).into_iter();
    let mut levels: Vec<FdLevel> = Vec::with_capacity(eps.len());
    let mut jacs: Vec<DMatrix<f64>> = Vec::with_capacity(eps.len());
    for (&e, h) in eps.iter().zip(&steps) {
        let j = jacobian_of(n, h, values.by_ref().take(2 * n).collect())?;
        let m = multipliers(&state_block(&j, n))?;
        let change = levels
            .last()
            .map(|prev: &FdLevel| spectrum_distance(&prev.multipliers, &m));
        levels.push(FdLevel {
            eps: e,
            multipliers: m,
            change,
        });
        jacs.push(j);
    }
    // The level with the smallest change to its predecessor (a single level: itself).
    let best = (0..levels.len())
        .filter(|&i| levels[i].change.is_some())
        .min_by(|&a, &b| {
            levels[a]
                .change
                .unwrap_or(f64::INFINITY)
                .total_cmp(&levels[b].change.unwrap_or(f64::INFINITY))
        })
        .unwrap_or(0);
    let change = levels[best].change.unwrap_or(f64::INFINITY);
    Ok(CheckedJacobian {
        jacobian: jacs.swap_remove(best),
        eps: levels[best].eps,
        converged: change <= tol,
        change,
        levels,
    })
}

/// Settings of [`newton`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NewtonOptions {
    /// Converged when the scaled residual `max_i |P(z)_i − z_i| / scale_i` is at most this.
    pub tol: f64,
    /// Most Newton steps.
    pub max_iter: usize,
    /// ε of the finite-difference Jacobian of each step.
    pub eps: f64,
}

/// What [`newton`] found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NewtonResult {
    /// The last iterate (the fixed point when converged).
    pub z: Vec<f64>,
    /// Its scaled residual.
    pub residual: f64,
    /// Newton steps taken.
    pub iterations: usize,
    /// Whether the residual reached the tolerance.
    pub converged: bool,
    /// The scaled residual at the start and after every step.
    pub history: Vec<f64>,
}

/// Scaled residual `max_i |p_i − z_i| / scale_i` of the state part `p` of a map's value.
pub fn residual(p: &[f64], z: &[f64], scales: &[f64]) -> f64 {
    z.iter()
        .zip(p)
        .zip(scales)
        .map(|((z, p), s)| ((p - z) / s).abs())
        .fold(0.0, f64::max)
}

/// Newton's method for a fixed point `P(z) = z` from `z0`: each step solves
/// `(J − I) δ = −(P(z) − z)` with the central-difference Jacobian J, then halves δ (up to six
/// times) until the residual decreases and the map is defined there. Stops at the tolerance,
/// after `max_iter` steps, or when no step along δ decreases the residual (then `converged` is
/// false and the residual says how close it came).
pub fn newton<M: Map + ?Sized>(
    f: &mut M,
    z0: &[f64],
    scales: &[f64],
    opts: &NewtonOptions,
) -> Result<NewtonResult, Error> {
    let n = z0.len();
    let mut z = z0.to_vec();
    let mut p = f.eval(&z)?;
    let mut r = residual(&p[..n], &z, scales);
    let mut history = vec![r];
    let mut iterations = 0;
    while r > opts.tol && iterations < opts.max_iter {
        let h: Vec<f64> = scales.iter().map(|s| opts.eps * s).collect();
        let j = state_block(&jacobian(f, &z, &h)?, n);
        let a = j - DMatrix::<f64>::identity(n, n);
        let rhs = DVector::from_iterator(n, (0..n).map(|i| -(p[i] - z[i])));
        let Some(delta) = a.lu().solve(&rhs) else {
            return Err(err(
                "newton",
                "J − I is singular: a multiplier is 1, the fixed point is not isolated",
            ));
        };
        let mut lambda = 1.0;
        let mut accepted = None;
        for _ in 0..7 {
            let trial: Vec<f64> = (0..n).map(|i| z[i] + lambda * delta[i]).collect();
            if let Ok(pt) = f.eval(&trial) {
                let rt = residual(&pt[..n], &trial, scales);
                if rt < r {
                    accepted = Some((trial, pt, rt));
                    break;
                }
            }
            lambda *= 0.5;
        }
        iterations += 1;
        match accepted {
            Some((zt, pt, rt)) => {
                z = zt;
                p = pt;
                r = rt;
                history.push(r);
            }
            None => break,
        }
    }
    Ok(NewtonResult {
        z,
        residual: r,
        iterations,
        converged: r <= opts.tol,
        history,
    })
}

/// The gait sensitivity norm's parts: the norm and each output's share.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sensitivity {
    /// `‖∂g/∂e‖₂` over every output and every step of the response.
    pub norm: f64,
    /// The same for each output alone (their squares add up to `norm²`).
    pub per_output: Vec<f64>,
    /// Steps summed (until the response's state part fell below 1e-12 of its start).
    pub steps: usize,
}

/// The gait sensitivity norm of Hobbelen and Wisse ("A disturbance rejection measure for limit
/// cycle walkers: the gait sensitivity norm", IEEE Transactions on Robotics 23(6), 2007) for the
/// linearised map `x_{k+1} = A x_k + B e_k`, `g_k = C x_k + D e_k` and a single disturbance
/// `e_0 = 1` from the fixed point: the 2-norm of the gait indicators' whole response,
/// `‖[D; CB; CAB; CA²B; …]‖₂`. None when the map is not stable (spectral radius ≥ 1): the
/// response then does not die out.
pub fn gait_sensitivity(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    c: &DMatrix<f64>,
    d: &DVector<f64>,
) -> Result<Option<Sensitivity>, Error> {
    if spectral_radius(&multipliers(a)?) >= 1.0 {
        return Ok(None);
    }
    let k = c.nrows();
    let mut sq: Vec<f64> = d.iter().map(|v| v * v).collect();
    let mut x = b.clone();
    let start = x.norm().max(f64::MIN_POSITIVE);
    let mut steps = 0;
    while steps < MAX_RESPONSE_STEPS {
        let g = c * &x;
        for i in 0..k {
            sq[i] += g[i] * g[i];
        }
        steps += 1;
        if x.norm() <= 1e-12 * start {
            break;
        }
        x = a * x;
    }
    let per_output: Vec<f64> = sq.iter().map(|s| libm::sqrt(*s)).collect();
    Ok(Some(Sensitivity {
        norm: libm::sqrt(sq.iter().sum()),
        per_output,
        steps,
    }))
}

/// Most steps of a response summed by [`gait_sensitivity`] (a spectral radius of 0.999 needs
/// about 28 000 to fall by 1e-12).
const MAX_RESPONSE_STEPS: usize = 100_000;

/// The central difference of a one-parameter function: `(f(+h) − f(−h)) / (2h)`, entry by entry
/// (the disturbance column B, D of the gait sensitivity norm).
pub fn derivative<F>(f: &mut F, h: f64) -> Result<DVector<f64>, Error>
where
    F: FnMut(f64) -> Result<Vec<f64>, Error>,
{
    let up = f(h)?;
    let down = f(-h)?;
    derivative_of(Ok(up), Ok(down), h)
}

/// [`derivative`] from the two values, `f(+h)` and `f(−h)` (the first error if either is one).
pub fn derivative_of(
    up: Result<Vec<f64>, Error>,
    down: Result<Vec<f64>, Error>,
    h: f64,
) -> Result<DVector<f64>, Error> {
    let (up, down) = (up?, down?);
    if up.len() != down.len() {
        return Err(err("derivative", "the map returned outputs of two lengths"));
    }
    Ok(DVector::from_iterator(
        up.len(),
        up.iter().zip(&down).map(|(a, b)| (a - b) / (2.0 * h)),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3-D linear map z' = A z + c with eigenvalues 0.5 and −0.3 ± 0.4i (modulus 0.5), built as
    /// A = S Λ S⁻¹ with Λ in real block form.
    fn linear() -> (DMatrix<f64>, DVector<f64>) {
        let lambda =
            DMatrix::from_row_slice(3, 3, &[0.5, 0.0, 0.0, 0.0, -0.3, 0.4, 0.0, -0.4, -0.3]);
        let s = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.0, 0.5, 1.0, 1.0, -1.0, 0.0, 3.0]);
        let a = &s * lambda * s.clone().try_inverse().unwrap();
        (a, DVector::from_row_slice(&[1.0, -2.0, 0.5]))
    }

    #[test]
    fn a_linear_map_gives_its_jacobian_fixed_point_and_eigenvalues() {
        let (a, c) = linear();
        let mut f = |z: &[f64]| -> Result<Vec<f64>, Error> {
            let v = &a * DVector::from_row_slice(z) + &c;
            Ok(v.iter().copied().collect())
        };
        let scales = [1.0; 3];
        let j = checked_jacobian(
            &mut f,
            &[3.0, -1.0, 2.0],
            &scales,
            &[1e-1, 1e-2, 1e-3],
            1e-9,
        )
        .unwrap();
        assert!((j.jacobian.clone() - &a).abs().max() < 1e-9);
        assert!(j.converged);
        let m = multipliers(&j.jacobian).unwrap();
        assert_eq!(m.len(), 3);
        for mu in &m {
            assert!((mu.abs - 0.5).abs() < 1e-9, "{mu:?}");
        }
        let real = m.iter().find(|m| m.im.abs() < 1e-9).unwrap();
        assert!((real.re - 0.5).abs() < 1e-9);
        let cplx: Vec<_> = m.iter().filter(|m| m.im.abs() > 1e-9).collect();
        assert_eq!(cplx.len(), 2);
        assert!(cplx
            .iter()
            .all(|m| (m.re + 0.3).abs() < 1e-9 && (m.im.abs() - 0.4).abs() < 1e-9));
        // Fixed point (I − A)⁻¹ c, by Newton from far away in one step.
        let want = (DMatrix::identity(3, 3) - &a).try_inverse().unwrap() * &c;
        let opts = NewtonOptions {
            tol: 1e-12,
            max_iter: 5,
            eps: 1e-3,
        };
        let r = newton(&mut f, &[40.0, -30.0, 7.0], &scales, &opts).unwrap();
        assert!(r.converged, "{r:?}");
        assert!(r.iterations <= 2);
        for i in 0..3 {
            assert!((r.z[i] - want[i]).abs() < 1e-10);
        }
    }

    /// The logistic map x' = r x (1 − x): fixed point 1 − 1/r with multiplier 2 − r; for
    /// 3 < r < 1 + √6 a 2-cycle x± = (r + 1 ± √((r + 1)(r − 3))) / (2r) with multiplier
    /// −r² + 2r + 4 of the twice-applied map.
    fn logistic(r: f64) -> impl FnMut(&[f64]) -> Result<Vec<f64>, Error> {
        move |z: &[f64]| Ok(vec![r * z[0] * (1.0 - z[0])])
    }

    #[test]
    fn the_logistic_map_gives_its_fixed_point_and_two_cycle_by_hand() {
        let opts = NewtonOptions {
            tol: 1e-13,
            max_iter: 30,
            eps: 1e-4,
        };
        let mut f = logistic(2.8);
        let fp = newton(&mut f, &[0.5], &[1.0], &opts).unwrap();
        assert!(fp.converged);
        assert!((fp.z[0] - (1.0 - 1.0 / 2.8)).abs() < 1e-12);
        let j = checked_jacobian(&mut f, &fp.z, &[1.0], &[1e-2, 1e-3, 1e-4], 1e-6).unwrap();
        let m = multipliers(&state_block(&j.jacobian, 1)).unwrap();
        assert!((m[0].re - (2.0 - 2.8)).abs() < 1e-8, "{m:?}");

        // At r = 3.2 the fixed point is unstable (multiplier −1.2) and the 2-cycle is stable.
        let r = 3.2;
        let mut f = logistic(r);
        let fp = newton(&mut f, &[0.6], &[1.0], &opts).unwrap();
        let j = checked_jacobian(&mut f, &fp.z, &[1.0], &[1e-3, 1e-4], 1e-6).unwrap();
        assert!((multipliers(&j.jacobian).unwrap()[0].re - (2.0 - r)).abs() < 1e-8);
        let mut twice = |z: &[f64]| {
            let once = logistic(r)(z)?;
            logistic(r)(&once)
        };
        let c2 = newton(&mut twice, &[0.5], &[1.0], &opts).unwrap();
        assert!(c2.converged, "{c2:?}");
        let root = ((r + 1.0) * (r - 3.0)).sqrt();
        let (lo, hi) = ((r + 1.0 - root) / (2.0 * r), (r + 1.0 + root) / (2.0 * r));
        let x = c2.z[0];
        assert!(
            (x - lo).abs() < 1e-11 || (x - hi).abs() < 1e-11,
            "{x} vs {lo}, {hi}"
        );
        let j2 = checked_jacobian(&mut twice, &c2.z, &[1.0], &[1e-3, 1e-4], 1e-6).unwrap();
        let m2 = multipliers(&j2.jacobian).unwrap();
        assert!((m2[0].re - (-r * r + 2.0 * r + 4.0)).abs() < 1e-7, "{m2:?}");
    }

    #[test]
    fn newton_reports_a_map_without_a_fixed_point() {
        // x' = x + 1 + x²/10 has none: J − I = x/5 vanishes at 0 and the residual stays ≥ 1.
        let mut f = |z: &[f64]| Ok(vec![z[0] + 1.0 + z[0] * z[0] / 10.0]);
        let opts = NewtonOptions {
            tol: 1e-9,
            max_iter: 20,
            eps: 1e-4,
        };
        let r = newton(&mut f, &[3.0], &[1.0], &opts).unwrap();
        assert!(!r.converged);
        assert!(r.residual >= 1.0 - 1e-9, "{r:?}");
    }

    #[test]
    fn the_convergence_check_picks_the_step_where_neighbours_agree() {
        // A smooth map with a fine ripple (like the control samples of the walker): steps much
        // smaller than the ripple see its slope, large ones suffer from curvature.
        let x0 = 0.0123;
        let mut f = |z: &[f64]| {
            let x = z[0];
            Ok(vec![
                0.4 * x + 0.5 * x * x * x + 1e-7 * libm::sin(1e6 * (x - x0)),
            ])
        };
        let j =
            checked_jacobian(&mut f, &[x0], &[1.0], &[1e-1, 3e-2, 1e-2, 3e-3, 1e-6], 1e-3).unwrap();
        let exact = 0.4 + 1.5 * x0 * x0;
        assert!(j.eps >= 3e-3 && j.eps <= 3e-2, "{:?}", j.levels);
        assert!(j.converged);
        assert!((j.jacobian[(0, 0)] - exact).abs() < 2e-3);
        // The tiny step sees the ripple's slope (0.1 at x0).
        let tiny = &j.levels.last().unwrap().multipliers[0];
        assert!((tiny.re - exact).abs() > 1e-2, "{tiny:?}");
    }

    #[test]
    fn gait_sensitivity_of_a_scalar_map_by_hand() {
        // x' = a x + b e, g = (c x + d e): GSN² = d² + c² b² / (1 − a²).
        let (a, b, c, d) = (0.6, 0.7, -1.3, 0.25);
        let am = DMatrix::from_element(1, 1, a);
        let bm = DVector::from_element(1, b);
        let cm = DMatrix::from_element(1, 1, c);
        let dm = DVector::from_element(1, d);
        let s = gait_sensitivity(&am, &bm, &cm, &dm).unwrap().unwrap();
        let want = (d * d + c * c * b * b / (1.0 - a * a)).sqrt();
        assert!((s.norm - want).abs() < 1e-12, "{} vs {want}", s.norm);
        // The same through finite differences of the map as a black box with its disturbance.
        let step = |x: f64, e: f64| vec![a * x + b * e, c * x + d * e];
        let mut f = |z: &[f64]| Ok(step(z[0], 0.0));
        let j = jacobian(&mut f, &[0.0], &[1e-3]).unwrap();
        let mut g = |e: f64| Ok(step(0.0, e));
        let col = derivative(&mut g, 1e-3).unwrap();
        let s2 = gait_sensitivity(
            &state_block(&j, 1),
            &DVector::from_element(1, col[0]),
            &j.view((1, 0), (1, 1)).into_owned(),
            &DVector::from_element(1, col[1]),
        )
        .unwrap()
        .unwrap();
        assert!((s2.norm - want).abs() < 1e-9);
        // Unstable: no norm.
        let un = gait_sensitivity(&DMatrix::from_element(1, 1, 1.2), &bm, &cm, &dm).unwrap();
        assert!(un.is_none());
    }
}
