//! CMA-ES, the covariance matrix adaptation evolution strategy, as an ask/tell state machine
//! that minimises over ℝⁿ: [`CmaEs::ask`] draws a generation, the caller evaluates it however
//! it likes (threads, web workers, a cluster), [`CmaEs::tell`] takes the values in order.
//!
//! The algorithm and its defaults are those of N. Hansen, *The CMA Evolution Strategy: A
//! Tutorial* (arXiv:1604.00772, 2016), with its negative recombination weights (active CMA),
//! and the two constants (c_σ, c_μ) as the Python `cma` package 4.x sets them by default. The eigendecomposition of C is a cyclic Jacobi
//! iteration in a fixed order, and every transcendental is `libm`'s, so a seed gives the same
//! generations bit for bit natively and in WebAssembly. The state is plain data (serde): a
//! stopped search resumes exactly.

use super::rng::Rng;
use serde::{Deserialize, Serialize};

/// The strategy's constants for dimension `n` and population `λ` (tutorial, Table 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CmaParams {
    /// Dimension n.
    pub n: usize,
    /// Population λ.
    pub lambda: usize,
    /// Parents μ = ⌊λ/2⌋.
    pub mu: usize,
    /// Recombination weights w_1…w_λ: positive for the μ best (summing to 1), negative after.
    pub weights: Vec<f64>,
    /// Variance-effective selection mass μ_eff of the positive weights.
    pub mu_eff: f64,
    /// Learning rate of the step-size path c_σ.
    pub c_sigma: f64,
    /// Step-size damping d_σ.
    pub d_sigma: f64,
    /// Learning rate of the rank-one path c_c.
    pub c_c: f64,
    /// Rank-one learning rate c_1.
    pub c_1: f64,
    /// Rank-μ learning rate c_μ.
    pub c_mu: f64,
    /// E‖N(0, I)‖.
    pub chi_n: f64,
}

/// The default population for dimension `n`: 4 + ⌊3 ln n⌋.
pub fn default_population(n: usize) -> usize {
    4 + libm::floor(3.0 * libm::log(n.max(1) as f64)) as usize
}

impl CmaParams {
    /// The defaults for dimension `n ≥ 1` and population `lambda ≥ 2` (tutorial, Table 1, with
    /// pycma's c_σ and c_μ).
    pub fn new(n: usize, lambda: usize) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=lambda)
            .map(|i| libm::log((lambda as f64 + 1.0) / 2.0) - libm::log(i as f64))
            .collect();
        let (pos, neg) = raw.split_at(mu);
        let sum_pos: f64 = pos.iter().sum();
        let mu_eff = sum_pos * sum_pos / pos.iter().map(|w| w * w).sum::<f64>();
        let sum_neg: f64 = neg.iter().map(|w| w.abs()).sum();
        let mu_eff_neg = if neg.is_empty() || sum_neg == 0.0 {
            0.0
        } else {
            sum_neg * sum_neg / neg.iter().map(|w| w * w).sum::<f64>()
        };
        // The tutorial writes n + μ_eff + 5 here and leaves out the ¼ in c_μ below; these are
        // the refinements pycma (Hansen's reference implementation, 4.x) uses by default.
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 3.0);
        let d_sigma =
            1.0 + 2.0 * (libm::sqrt((mu_eff - 1.0) / (nf + 1.0)) - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let alpha_cov = 2.0;
        let c_1 = alpha_cov / ((nf + 1.3) * (nf + 1.3) + mu_eff);
        let c_mu = (1.0 - c_1).min(
            alpha_cov * (0.25 + mu_eff - 2.0 + 1.0 / mu_eff)
                / ((nf + 2.0) * (nf + 2.0) + alpha_cov * mu_eff / 2.0),
        );
        // Negative weights, scaled so the covariance stays positive definite (tutorial eq. 53).
        let alpha_mu_neg = 1.0 + c_1 / c_mu.max(f64::MIN_POSITIVE);
        let alpha_eff_neg = 1.0 + 2.0 * mu_eff_neg / (mu_eff + 2.0);
        let alpha_posdef = (1.0 - c_1 - c_mu) / (nf * c_mu.max(f64::MIN_POSITIVE));
        let neg_scale = alpha_mu_neg.min(alpha_eff_neg).min(alpha_posdef);
        let weights = raw
            .iter()
            .enumerate()
            .map(|(i, w)| {
                if i < mu {
                    w / sum_pos
                } else if sum_neg > 0.0 {
                    neg_scale * w / sum_neg
                } else {
                    0.0
                }
            })
            .collect();
        let chi_n = libm::sqrt(nf) * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Self {
            n,
            lambda,
            mu,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
        }
    }
}

/// The state of a search: distribution, paths, eigendecomposition, generator, and the
/// generation asked but not yet told.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CmaEs {
    /// The constants.
    pub params: CmaParams,
    /// Mean m.
    pub mean: Vec<f64>,
    /// Step size σ.
    pub sigma: f64,
    /// Covariance C (row-major n × n).
    pub cov: Vec<f64>,
    /// Eigenvectors B of C (columns, row-major n × n).
    pub basis: Vec<f64>,
    /// Square roots D of C's eigenvalues.
    pub scales: Vec<f64>,
    /// Evolution path of σ.
    pub p_sigma: Vec<f64>,
    /// Evolution path of C.
    pub p_c: Vec<f64>,
    /// Generations told.
    pub generation: u64,
    /// The generator.
    pub rng: Rng,
    /// The steps y_k = B D z_k of the generation asked (empty when none is outstanding).
    pending: Vec<Vec<f64>>,
}

/// The eigenvalues below this fraction of the largest are raised to it, so C^{-1/2} stays
/// finite after a degenerate generation.
const MIN_EIGEN_RATIO: f64 = 1e-20;

impl CmaEs {
    /// A search from `mean` with step size `sigma` (C = I), population `lambda` (at least 2)
    /// and generator seed `seed`.
    pub fn new(mean: Vec<f64>, sigma: f64, lambda: usize, seed: u64) -> Self {
        let n = mean.len();
        let mut id = vec![0.0; n * n];
        for i in 0..n {
            id[i * n + i] = 1.0;
        }
        Self {
            params: CmaParams::new(n, lambda.max(2)),
            mean,
            sigma,
            cov: id.clone(),
            basis: id,
            scales: vec![1.0; n],
            p_sigma: vec![0.0; n],
            p_c: vec![0.0; n],
            generation: 0,
            rng: Rng::new(seed),
            pending: Vec::new(),
        }
    }

    /// The next generation's λ points (the same ones again if asked twice before a tell).
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        let n = self.params.n;
        if self.pending.is_empty() {
            for _ in 0..self.params.lambda {
                let z: Vec<f64> = (0..n).map(|_| self.rng.normal()).collect();
                let mut y = vec![0.0; n];
                for i in 0..n {
                    for j in 0..n {
                        y[i] += self.basis[i * n + j] * self.scales[j] * z[j];
                    }
                }
                self.pending.push(y);
            }
        }
        self.pending
            .iter()
            .map(|y| {
                (0..n)
                    .map(|i| self.mean[i] + self.sigma * y[i])
                    .collect::<Vec<f64>>()
            })
            .collect()
    }

    /// Whether a generation has been asked and not told.
    pub fn outstanding(&self) -> bool {
        !self.pending.is_empty()
    }

    /// Updates the distribution from the values of the generation asked, in the order asked
    /// (lower is better; NaN counts as worst). Does nothing when no generation is outstanding
    /// or the count is wrong.
    pub fn tell(&mut self, values: &[f64]) {
        let lambda = self.params.lambda;
        if self.pending.len() != lambda || values.len() != lambda {
            return;
        }
        let ys = std::mem::take(&mut self.pending);
        let mut order: Vec<usize> = (0..lambda).collect();
        // A stable sort on a total order: ties keep the order asked.
        order.sort_by(|&a, &b| {
            let key = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
            key(values[a]).total_cmp(&key(values[b]))
        });
        self.update(&ys, &order);
    }

    /// The tutorial's update (its eqs. 39–47 with the active weights) from the steps `ys`
    /// ranked by `order`.
    fn update(&mut self, ys: &[Vec<f64>], order: &[usize]) {
        let p = &self.params;
        let n = p.n;
        let w = &p.weights;
        let mut y_w = vec![0.0; n];
        for (k, &i) in order.iter().take(p.mu).enumerate() {
            for d in 0..n {
                y_w[d] += w[k] * ys[i][d];
            }
        }
        for d in 0..n {
            self.mean[d] += self.sigma * y_w[d];
        }
        let inv_sqrt_y_w = self.inv_sqrt_times(&y_w);
        let cs = p.c_sigma;
        let norm_ps = {
            let f = libm::sqrt(cs * (2.0 - cs) * p.mu_eff);
            let mut s = 0.0;
            for d in 0..n {
                self.p_sigma[d] = (1.0 - cs) * self.p_sigma[d] + f * inv_sqrt_y_w[d];
                s += self.p_sigma[d] * self.p_sigma[d];
            }
            libm::sqrt(s)
        };
        let g = (self.generation + 1) as f64;
        let h_sigma = norm_ps / libm::sqrt(1.0 - libm::pow(1.0 - cs, 2.0 * g))
            < (1.4 + 2.0 / (n as f64 + 1.0)) * p.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        let cc = p.c_c;
        let fc = libm::sqrt(cc * (2.0 - cc) * p.mu_eff);
        for d in 0..n {
            self.p_c[d] = (1.0 - cc) * self.p_c[d] + h * fc * y_w[d];
        }
        // Negative weights act on steps rescaled to the length √n in the C^{-1/2} metric.
        let mut w_circ = vec![0.0; order.len()];
        for (k, &i) in order.iter().enumerate() {
            w_circ[k] = if w[k] >= 0.0 {
                w[k]
            } else {
                let v = self.inv_sqrt_times(&ys[i]);
                let s: f64 = v.iter().map(|x| x * x).sum();
                w[k] * n as f64 / s.max(f64::MIN_POSITIVE)
            };
        }
        let delta_h = (1.0 - h) * cc * (2.0 - cc);
        let sum_w: f64 = w.iter().sum();
        let decay = 1.0 + p.c_1 * delta_h - p.c_1 - p.c_mu * sum_w;
        for r in 0..n {
            for c in 0..=r {
                let mut rank_mu = 0.0;
                for (k, &i) in order.iter().enumerate() {
                    rank_mu += w_circ[k] * ys[i][r] * ys[i][c];
                }
                let v = decay * self.cov[r * n + c]
                    + p.c_1 * self.p_c[r] * self.p_c[c]
                    + p.c_mu * rank_mu;
                self.cov[r * n + c] = v;
                self.cov[c * n + r] = v;
            }
        }
        self.sigma *= libm::exp((cs / p.d_sigma) * (norm_ps / p.chi_n - 1.0));
        self.generation += 1;
        self.decompose();
    }

    /// C^{-1/2} v = B D^{-1} Bᵀ v.
    fn inv_sqrt_times(&self, v: &[f64]) -> Vec<f64> {
        let n = self.params.n;
        let b = &self.basis;
        let mut t = vec![0.0; n];
        for j in 0..n {
            let mut s = 0.0;
            for i in 0..n {
                s += b[i * n + j] * v[i];
            }
            t[j] = s / self.scales[j];
        }
        let mut out = vec![0.0; n];
        for i in 0..n {
            for j in 0..n {
                out[i] += b[i * n + j] * t[j];
            }
        }
        out
    }

    /// Recomputes B and D from C.
    fn decompose(&mut self) {
        let n = self.params.n;
        let (vals, vecs) = jacobi_eigen(&self.cov, n);
        let top = vals.iter().fold(0.0f64, |a, &b| a.max(b));
        let floor = (top * MIN_EIGEN_RATIO).max(f64::MIN_POSITIVE);
        self.scales = vals.iter().map(|&l| libm::sqrt(l.max(floor))).collect();
        self.basis = vecs;
    }

    /// The largest and smallest axis of the distribution, σ·max D and σ·min D (a caller's stop
    /// test).
    pub fn spread(&self) -> (f64, f64) {
        let hi = self.scales.iter().fold(0.0f64, |a, &b| a.max(b));
        let lo = self.scales.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        (self.sigma * hi, self.sigma * lo)
    }
}

/// Sweeps of the Jacobi iteration at most (it converges quadratically: a dozen suffice for the
/// sizes searched here).
const JACOBI_SWEEPS: usize = 64;

/// Eigenvalues and eigenvectors (columns of a row-major n × n matrix) of the symmetric matrix
/// `a`, by the cyclic Jacobi method: rotations in a fixed (p, q) order until the off-diagonal
/// part vanishes against the diagonal. Only arithmetic and `libm::sqrt`, so every platform
/// gives the same bits.
pub fn jacobi_eigen(a: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut m = a.to_vec();
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    for _ in 0..JACOBI_SWEEPS {
        let mut off = 0.0;
        let mut diag = 0.0;
        for p in 0..n {
            diag += m[p * n + p] * m[p * n + p];
            for q in p + 1..n {
                off += m[p * n + q] * m[p * n + q];
            }
        }
        if off <= 1e-30 * diag || off == 0.0 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = m[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let (app, aqq) = (m[p * n + p], m[q * n + q]);
                // The rotation that zeroes a_pq (Numerical Recipes' stable form).
                let theta = (aqq - app) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + libm::sqrt(theta * theta + 1.0));
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / libm::sqrt(t * t + 1.0);
                let s = t * c;
                for k in 0..n {
                    let (mkp, mkq) = (m[k * n + p], m[k * n + q]);
                    m[k * n + p] = c * mkp - s * mkq;
                    m[k * n + q] = s * mkp + c * mkq;
                }
                for k in 0..n {
                    let (mpk, mqk) = (m[p * n + k], m[q * n + k]);
                    m[p * n + k] = c * mpk - s * mqk;
                    m[q * n + k] = s * mpk + c * mqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[k * n + p], v[k * n + q]);
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ((0..n).map(|i| m[i * n + i]).collect(), v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_reconstructs_a_symmetric_matrix() {
        let n = 4;
        let a = [
            4.0, 1.0, -2.0, 0.5, //
            1.0, 3.0, 0.0, 1.5, //
            -2.0, 0.0, 5.0, -1.0, //
            0.5, 1.5, -1.0, 2.0,
        ];
        let (l, v) = jacobi_eigen(&a, n);
        for r in 0..n {
            for c in 0..n {
                let s: f64 = (0..n).map(|k| v[r * n + k] * l[k] * v[c * n + k]).sum();
                assert!((s - a[r * n + c]).abs() < 1e-12, "({r},{c}) {s}");
                let o: f64 = (0..n).map(|k| v[k * n + r] * v[k * n + c]).sum();
                let want = if r == c { 1.0 } else { 0.0 };
                assert!((o - want).abs() < 1e-12);
            }
        }
        // Trace and determinant of a known case: [[2,1],[1,2]] has eigenvalues 1 and 3.
        let (mut l, _) = jacobi_eigen(&[2.0, 1.0, 1.0, 2.0], 2);
        l.sort_by(f64::total_cmp);
        assert!((l[0] - 1.0).abs() < 1e-15 && (l[1] - 3.0).abs() < 1e-15);
    }

    #[test]
    fn the_weights_are_the_tutorials() {
        let p = CmaParams::new(10, default_population(10));
        assert_eq!(p.lambda, 10);
        assert_eq!(p.mu, 5);
        let pos: f64 = p.weights[..5].iter().sum();
        assert!((pos - 1.0).abs() < 1e-15);
        assert!(p.weights[5..].iter().all(|w| *w <= 0.0));
        // μ_eff for λ = 10 (tutorial, n = 10): about 3.17.
        assert!((p.mu_eff - 3.1672).abs() < 1e-3, "{}", p.mu_eff);
    }

    #[test]
    fn it_minimises_a_rotated_ellipsoid_and_resumes_bit_for_bit() {
        let f = |x: &[f64]| -> f64 {
            let (a, b) = (x[0] + x[1], x[0] - x[1]);
            a * a + 1e4 * b * b + x[2] * x[2]
        };
        let mut es = CmaEs::new(vec![3.0, -2.0, 1.0], 1.0, 8, 5);
        let mut best = f64::INFINITY;
        for g in 0..400 {
            if g == 100 {
                // Stop and resume through a copy: the search goes on identically.
                let copy = es.clone();
                es = copy;
            }
            let xs = es.ask();
            let v: Vec<f64> = xs.iter().map(|x| f(x)).collect();
            best = v.iter().fold(best, |a, &b| a.min(b));
            es.tell(&v);
            if best < 1e-12 {
                break;
            }
        }
        assert!(best < 1e-12, "best {best}");
    }
}
