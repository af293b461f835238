//! Equations of motion, paper eq. (1): `M(q) q̈ + C(q, q̇) q̇ + G(q) = Bᵀτ + J_stᵀ F_st + J_swᵀ F_sw`.
//!
//! Derived in closed form by Kane's method over the five link centres of mass. Writing each COM
//! as `base + Σ_k a_ik u(φ_k)` in absolute link angles φ gives, with `b_k = Σ_i m_i a_ik` and
//! `S_jk = Σ_i m_i a_ij a_ik` (constants of [`Model`]):
//!
//! * `M_xx = M_yy = m`, `M_xφk = −b_k cos φ_k`, `M_yφk = −b_k sin φ_k`,
//!   `M_φjφk = S_jk cos(φ_j − φ_k) + δ_jk J_j`;
//! * bias `h_x = Σ b_k sin φ_k φ̇_k²`, `h_y = −Σ b_k cos φ_k φ̇_k² + m g`,
//!   `h_φj = Σ_k S_jk sin(φ_j − φ_k) φ̇_k² − g b_j sin φ_j`.
//!
//! The paper's relative coordinates are `q = T̃ [x, y, φ]` with a constant matrix, so
//! `M(q) = T̃ᵀ M_φ T̃` and `C q̇ + G = T̃ᵀ h`. Forward dynamics eliminates the base acceleration
//! (a 2×2 block `m I`) and solves the remaining 5×5 system, whose matrix is the COM-frame inertia
//! `(S_jk − b_j b_k / m) cos(φ_j − φ_k) + δ_jk J_j`, by an LDLᵀ factorisation on the stack.
//!
//! A push on the torso (a timed event or the tuner's mouse) adds `J_torᵀ F_ext` to the right-hand
//! side ([`external_force`]); it is the only term beyond the paper's.

use crate::lanes::{Lanes, Real};
use crate::model::{absolute_rates, Model, Pose, NL, NQ};
use nalgebra::{SMatrix, SVector};

/// 7×7 matrix in the paper's coordinates.
pub type Matrix7 = SMatrix<f64, NQ, NQ>;
/// 7-vector in the paper's coordinates.
pub type Vector7 = SVector<f64, NQ>;

/// Joint torques in role order `[τst1, τst2, τsw2, τsw1]`, N·m, acting on the relative
/// coordinates θst1, θst2, θsw2, θsw1 (paper: `B = [0₄ₓ₃ I₄]`).
pub type RoleTorques = [f64; 4];

/// Paper eq. (1), `M(q)`: the inertia matrix in the paper's generalized coordinates.
pub fn mass_matrix(model: &Model, q: &[f64; NQ]) -> Matrix7 {
    let pose = Pose::new(q);
    let m_abs = mass_matrix_absolute(model, &pose);
    // T̃ maps q̇ to [v_base; φ̇]; φ_k depends on θ_j (q[j+2]) for j ≤ k, so Mq = T̃ᵀ Mφ T̃ is a
    // double suffix sum over the angle block.
    let mut t = Matrix7::zeros();
    t[(0, 0)] = 1.0;
    t[(1, 1)] = 1.0;
    for k in 0..NL {
        for j in 0..=k {
            t[(k + 2, j + 2)] = 1.0;
        }
    }
    t.transpose() * m_abs * t
}

/// The inertia matrix in absolute coordinates `[x, y, φ1 … φ5]`.
pub fn mass_matrix_absolute(model: &Model, pose: &Pose) -> Matrix7 {
    let mut m = Matrix7::zeros();
    m[(0, 0)] = model.m_total;
    m[(1, 1)] = model.m_total;
    for k in 0..NL {
        let mx = -model.b[k] * pose.cos[k];
        let my = -model.b[k] * pose.sin[k];
        m[(0, k + 2)] = mx;
        m[(k + 2, 0)] = mx;
        m[(1, k + 2)] = my;
        m[(k + 2, 1)] = my;
        for j in 0..NL {
            let cjk = pose.cos[j] * pose.cos[k] + pose.sin[j] * pose.sin[k];
            m[(j + 2, k + 2)] = model.s[j][k] * cjk;
        }
        m[(k + 2, k + 2)] += model.link_inertia[k];
    }
    m
}

/// Bias forces `C q̇ + G` in absolute coordinates (see the module docs).
fn bias_absolute(model: &Model, pose: &Pose, phid: &[f64; NL], with_velocity: bool) -> [f64; NQ] {
    let g = model.body.gravity;
    let mut h = [0.0; NQ];
    h[1] = model.m_total * g;
    for j in 0..NL {
        h[j + 2] = -g * model.b[j] * pose.sin[j];
    }
    if with_velocity {
        for k in 0..NL {
            let w2 = phid[k] * phid[k];
            h[0] += model.b[k] * pose.sin[k] * w2;
            h[1] -= model.b[k] * pose.cos[k] * w2;
            for j in 0..NL {
                // sin(φj − φk) = sj ck − cj sk
                let sjk = pose.sin[j] * pose.cos[k] - pose.cos[j] * pose.sin[k];
                h[j + 2] += model.s[j][k] * sjk * w2;
            }
        }
    }
    h
}

/// Maps a generalized force in absolute coordinates to the paper's coordinates (`T̃ᵀ`).
fn to_paper_coordinates(h: &[f64; NQ]) -> [f64; NQ] {
    let mut out = [0.0; NQ];
    out[0] = h[0];
    out[1] = h[1];
    let mut acc = 0.0;
    for k in (0..NL).rev() {
        acc += h[k + 2];
        out[k + 2] = acc;
    }
    out
}

/// Paper eq. (1), `C(q, q̇) q̇ + G(q)`: Coriolis, centripetal and gravity forces.
pub fn bias(model: &Model, q: &[f64; NQ], qd: &[f64; NQ]) -> [f64; NQ] {
    let pose = Pose::new(q);
    to_paper_coordinates(&bias_absolute(model, &pose, &absolute_rates(qd), true))
}

/// Paper eq. (1), `G(q)`: gravity forces alone.
pub fn gravity(model: &Model, q: &[f64; NQ]) -> [f64; NQ] {
    let pose = Pose::new(q);
    to_paper_coordinates(&bias_absolute(model, &pose, &[0.0; NL], false))
}

/// Generalized force of the joint torques and both foot forces, in absolute coordinates:
/// `Bᵀτ + J_stᵀ F_st + J_swᵀ F_sw` before the change to the paper's coordinates (the tests'
/// reference; the solver adds these terms in place).
#[cfg(test)]
fn applied_absolute(
    model: &Model,
    pose: &Pose,
    tau: &RoleTorques,
    f_st: [f64; 2],
    f_sw: [f64; 2],
) -> [f64; NQ] {
    let mut qf = [0.0; NQ];
    // A torque on the relative joint between links k and k+1 does virtual work τ(δφ_{k+1} − δφ_k).
    for (j, t) in tau.iter().enumerate() {
        qf[j + 2] -= t;
        qf[j + 3] += t;
    }
    qf[0] += f_st[0] + f_sw[0];
    qf[1] += f_st[1] + f_sw[1];
    let c = &model.foot_sw.0;
    for k in 0..NL {
        qf[k + 2] += c[k] * (-pose.cos[k] * f_sw[0] - pose.sin[k] * f_sw[1]);
    }
    qf
}

/// Generalized force `Bᵀτ + J_stᵀ F_st + J_swᵀ F_sw` in the paper's coordinates (the tests'
/// right-hand side of eq. 1; the solver works in absolute coordinates).
#[cfg(test)]
fn applied_force(
    model: &Model,
    q: &[f64; NQ],
    tau: &RoleTorques,
    f_st: [f64; 2],
    f_sw: [f64; 2],
) -> [f64; NQ] {
    let pose = Pose::new(q);
    to_paper_coordinates(&applied_absolute(model, &pose, tau, f_st, f_sw))
}

/// Forward dynamics, paper eq. (1) solved for `q̈` given joint torques and the contact forces on
/// both feet (world frame, N).
pub fn forward_dynamics(
    model: &Model,
    q: &[f64; NQ],
    qd: &[f64; NQ],
    tau: &RoleTorques,
    f_st: [f64; 2],
    f_sw: [f64; 2],
) -> [f64; NQ] {
    let pose = Pose::new(q);
    forward_dynamics_at(model, &pose, qd, tau, f_st, f_sw)
}

/// [`forward_dynamics`] at an already evaluated [`Pose`] (the integrator shares it with the
/// contact model). No heap allocation; each pairwise `cos(φj − φk)`, `sin(φj − φk)` is formed
/// once from the cached sines and cosines.
#[inline]
pub fn forward_dynamics_at(
    model: &Model,
    pose: &Pose,
    qd: &[f64; NQ],
    tau: &RoleTorques,
    f_st: [f64; 2],
    f_sw: [f64; 2],
) -> [f64; NQ] {
    solve(model, &pose.sin, &pose.cos, qd, tau, f_st, f_sw, None)
}

/// [`forward_dynamics_at`] with an external force `f_ext` (world frame, N) on the torso's centre
/// of mass, the generalized force of [`external_force`] added to the right-hand side of eq. (1).
#[inline]
pub fn forward_dynamics_pushed_at(
    model: &Model,
    pose: &Pose,
    qd: &[f64; NQ],
    tau: &RoleTorques,
    f_st: [f64; 2],
    f_sw: [f64; 2],
    f_ext: [f64; 2],
) -> [f64; NQ] {
    solve(
        model,
        &pose.sin,
        &pose.cos,
        qd,
        tau,
        f_st,
        f_sw,
        Some((f_ext, true)),
    )
}

/// An external force on the walker in eq. (1): `f` (world frame, N) applied at the torso's
/// centre of mass enters as the generalized force `J_torᵀ f`, where `J_tor` is the Jacobian of
/// the torso COM ([`Model::torso_com`]). Returned in absolute coordinates `[x, y, φ1 … φ5]`
/// (the paper's coordinates are `T̃ᵀ` of it, as for every other term). This is the one place a
/// push (a timed event, or the tuner's mouse perturbation) reaches the dynamics; without one the
/// solver skips it entirely, so runs without pushes keep every bit.
#[inline]
pub fn external_force(model: &Model, pose: &Pose, f: [f64; 2]) -> [f64; NQ] {
    torso_force(&model.torso_com.0, &pose.sin, &pose.cos, f)
}

/// [`external_force`] from the torso COM's coefficients and the pose's sines and cosines, for
/// one walker or the lanes of a batch.
#[inline(always)]
fn torso_force<R: Real>(c: &[R; NL], sn: &[R; NL], cs: &[R; NL], f: [R; 2]) -> [R; NQ] {
    // The torso COM is base + Σ_k c_k u(φ_k) with u(φ) = (−sin φ, cos φ), so ∂p/∂φ_k =
    // c_k (−cos φ_k, −sin φ_k), as for the swing foot in `applied_absolute`.
    let mut g = [f[0]; NQ];
    g[1] = f[1];
    for k in 0..NL {
        g[k + 2] = c[k] * (-cs[k] * f[0] - sn[k] * f[1]);
    }
    g
}

/// Generalized force `J_torᵀ f` of [`external_force`] in the paper's coordinates (for the tests).
#[cfg(test)]
fn external_force_paper(model: &Model, q: &[f64; NQ], f: [f64; 2]) -> [f64; NQ] {
    let pose = Pose::new(q);
    to_paper_coordinates(&external_force(model, &pose, f))
}

/// The constants of the body that eq. (1)'s solver reads: those of a [`Model`] for one walker,
/// or of [`ModelLanes`] for the walkers of a batch, each lane its own body.
pub trait BodyConsts<R: Real> {
    /// Total mass, kg.
    fn m_total(&self) -> R;
    /// Gravitational acceleration, m/s².
    fn gravity(&self) -> R;
    /// `b_k` of [`Model::b`].
    fn b(&self, k: usize) -> R;
    /// `S_jk` of [`Model::s`].
    fn s(&self, j: usize, k: usize) -> R;
    /// `S_jk − b_j b_k / m` of [`Model::s_red`].
    fn s_red(&self, j: usize, k: usize) -> R;
    /// Link inertia `J_k`.
    fn inertia(&self, k: usize) -> R;
    /// The swing foot's coefficients ([`Model::foot_sw`]).
    fn foot_sw(&self) -> [R; NL];
    /// The torso COM's coefficients ([`Model::torso_com`]).
    fn torso_com(&self) -> [R; NL];
}

impl BodyConsts<f64> for Model {
    #[inline(always)]
    fn m_total(&self) -> f64 {
        self.m_total
    }
    #[inline(always)]
    fn gravity(&self) -> f64 {
        self.body.gravity
    }
    #[inline(always)]
    fn b(&self, k: usize) -> f64 {
        self.b[k]
    }
    #[inline(always)]
    fn s(&self, j: usize, k: usize) -> f64 {
        self.s[j][k]
    }
    #[inline(always)]
    fn s_red(&self, j: usize, k: usize) -> f64 {
        self.s_red[j][k]
    }
    #[inline(always)]
    fn inertia(&self, k: usize) -> f64 {
        self.link_inertia[k]
    }
    #[inline(always)]
    fn foot_sw(&self) -> [f64; NL] {
        self.foot_sw.0
    }
    #[inline(always)]
    fn torso_com(&self) -> [f64; NL] {
        self.torso_com.0
    }
}

/// The [`BodyConsts`] of `N` models side by side, lane `i` from the model of walker `i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelLanes<const N: usize> {
    m_total: Lanes<N>,
    gravity: Lanes<N>,
    b: [Lanes<N>; NL],
    s: [[Lanes<N>; NL]; NL],
    s_red: [[Lanes<N>; NL]; NL],
    inertia: [Lanes<N>; NL],
    foot_sw: [Lanes<N>; NL],
    torso_com: [Lanes<N>; NL],
}

impl<const N: usize> ModelLanes<N> {
    /// Every lane holding `model`.
    pub fn new(model: &Model) -> Self {
        let z = Lanes([0.0; N]);
        let mut m = Self {
            m_total: z,
            gravity: z,
            b: [z; NL],
            s: [[z; NL]; NL],
            s_red: [[z; NL]; NL],
            inertia: [z; NL],
            foot_sw: [z; NL],
            torso_com: [z; NL],
        };
        for i in 0..N {
            m.set(i, model);
        }
        m
    }

    /// Lane `i` takes `model`'s constants.
    pub fn set(&mut self, i: usize, model: &Model) {
        self.m_total.0[i] = model.m_total;
        self.gravity.0[i] = model.body.gravity;
        for j in 0..NL {
            self.b[j].0[i] = model.b[j];
            self.inertia[j].0[i] = model.link_inertia[j];
            self.foot_sw[j].0[i] = model.foot_sw.0[j];
            self.torso_com[j].0[i] = model.torso_com.0[j];
            for k in 0..NL {
                self.s[j][k].0[i] = model.s[j][k];
                self.s_red[j][k].0[i] = model.s_red[j][k];
            }
        }
    }
}

impl<const N: usize> BodyConsts<Lanes<N>> for ModelLanes<N> {
    #[inline(always)]
    fn m_total(&self) -> Lanes<N> {
        self.m_total
    }
    #[inline(always)]
    fn gravity(&self) -> Lanes<N> {
        self.gravity
    }
    #[inline(always)]
    fn b(&self, k: usize) -> Lanes<N> {
        self.b[k]
    }
    #[inline(always)]
    fn s(&self, j: usize, k: usize) -> Lanes<N> {
        self.s[j][k]
    }
    #[inline(always)]
    fn s_red(&self, j: usize, k: usize) -> Lanes<N> {
        self.s_red[j][k]
    }
    #[inline(always)]
    fn inertia(&self, k: usize) -> Lanes<N> {
        self.inertia[k]
    }
    #[inline(always)]
    fn foot_sw(&self) -> [Lanes<N>; NL] {
        self.foot_sw
    }
    #[inline(always)]
    fn torso_com(&self) -> [Lanes<N>; NL] {
        self.torso_com
    }
}

/// Paper eq. (1) solved for `q̈`, for one walker or the lanes of a batch: the joint torques
/// `tau` (role order), the foot forces (world frame, N) and, where `f_ext`'s mask is set, an
/// external force on the torso COM ([`external_force`]), at the configuration whose absolute
/// angles have sines `sn` and cosines `cs`, with rates `qd`. The base acceleration is eliminated
/// (a 2×2 block `m I`) and the remaining 5×5 system, the COM-frame inertia, is solved by LDLᵀ.
/// One fixed sequence of operations, the same in every lane.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn solve<R: Real, B: BodyConsts<R>>(
    model: &B,
    sn: &[R; NL],
    cs: &[R; NL],
    qd: &[R; NQ],
    tau: &[R; 4],
    f_st: [R; 2],
    f_sw: [R; 2],
    f_ext: Option<([R; 2], R::Mask)>,
) -> [R; NQ] {
    // Absolute rates (the map of `absolute_rates`) and their squares.
    let mut phid = [qd[2]; NL];
    for k in 1..NL {
        phid[k] = phid[k - 1] + qd[k + 2];
    }
    let w2 = phid.map(|w| w * w);
    // cos(φj − φk) and sin(φj − φk) for j > k; sin is antisymmetric, cos(0) = 1, sin(0) = 0.
    let zero = R::splat(0.0);
    let mut cc = [[R::splat(1.0); NL]; NL];
    let mut ss = [[zero; NL]; NL];
    for j in 0..NL {
        for k in 0..j {
            let c = cs[j] * cs[k] + sn[j] * sn[k];
            let s = sn[j] * cs[k] - cs[j] * sn[k];
            cc[j][k] = c;
            cc[k][j] = c;
            ss[j][k] = s;
            ss[k][j] = -s;
        }
    }
    let g = model.gravity();
    let m = model.m_total();
    // r = Bᵀτ + Jᵀ F − h, in absolute coordinates.
    let fx = f_st[0] + f_sw[0];
    let fy = f_st[1] + f_sw[1];
    let mut rx = fx;
    let mut ry = fy - m * g;
    let mut r = [zero; NL];
    let csw = model.foot_sw();
    for j in 0..NL {
        let bj = model.b(j);
        let mut hj = -g * bj * sn[j];
        for k in 0..NL {
            hj = hj + model.s(j, k) * ss[j][k] * w2[k];
        }
        rx = rx - bj * sn[j] * w2[j];
        ry = ry + bj * cs[j] * w2[j];
        r[j] = csw[j] * (-cs[j] * f_sw[0] - sn[j] * f_sw[1]) - hj;
    }
    r[0] = r[0] - tau[0];
    r[1] = r[1] + (tau[0] - tau[1]);
    r[2] = r[2] + (tau[1] - tau[2]);
    r[3] = r[3] + (tau[2] - tau[3]);
    r[4] = r[4] + tau[3];
    if let Some((f, mask)) = f_ext {
        let e = torso_force(&model.torso_com(), sn, cs, f);
        rx = R::select(mask, rx + e[0], rx);
        ry = R::select(mask, ry + e[1], ry);
        for j in 0..NL {
            r[j] = R::select(mask, r[j] + e[j + 2], r[j]);
        }
    }
    // Eliminate the base: m a = r_xy − A φ̈ with A = [−b cos φ; −b sin φ]. The solver reads the
    // lower triangle of the reduced inertia only.
    let inv_m = R::splat(1.0) / m;
    let mut mr = [[zero; NL]; NL];
    let mut rhs = [zero; NL];
    for j in 0..NL {
        let bj = model.b(j);
        rhs[j] = r[j] + bj * (cs[j] * rx + sn[j] * ry) * inv_m;
        for k in 0..j {
            mr[j][k] = model.s_red(j, k) * cc[j][k];
        }
        // cos(0) = 1: the diagonal is S_red,jj exactly.
        mr[j][j] = model.s_red(j, j) + model.inertia(j);
    }
    let phidd = solve_spd5(&mr, &rhs);
    let mut ax = rx;
    let mut ay = ry;
    for k in 0..NL {
        let bk = model.b(k);
        ax = ax + bk * cs[k] * phidd[k];
        ay = ay + bk * sn[k] * phidd[k];
    }
    [
        ax * inv_m,
        ay * inv_m,
        phidd[0],
        phidd[1] - phidd[0],
        phidd[2] - phidd[1],
        phidd[3] - phidd[2],
        phidd[4] - phidd[3],
    ]
}

/// Solves `A x = b` for a symmetric positive definite 5×5 `A` (its lower triangle is read) by
/// LDLᵀ: no square roots, one fixed order of operations, so the result is the same bits on
/// every target and in every lane. Written out in full so that every entry stays in a register.
#[inline(always)]
fn solve_spd5<R: Real>(a: &[[R; NL]; NL], b: &[R; NL]) -> [R; NL] {
    let one = R::splat(1.0);
    // Column 0: ld = l·d (kept to save a multiplication in the later columns).
    let i0 = one / a[0][0];
    let (ld10, ld20, ld30, ld40) = (a[1][0], a[2][0], a[3][0], a[4][0]);
    let (l10, l20, l30, l40) = (ld10 * i0, ld20 * i0, ld30 * i0, ld40 * i0);
    // Column 1.
    let i1 = one / (a[1][1] - l10 * ld10);
    let ld21 = a[2][1] - ld20 * l10;
    let ld31 = a[3][1] - ld30 * l10;
    let ld41 = a[4][1] - ld40 * l10;
    let (l21, l31, l41) = (ld21 * i1, ld31 * i1, ld41 * i1);
    // Column 2.
    let i2 = one / (a[2][2] - l20 * ld20 - l21 * ld21);
    let ld32 = a[3][2] - ld30 * l20 - ld31 * l21;
    let ld42 = a[4][2] - ld40 * l20 - ld41 * l21;
    let (l32, l42) = (ld32 * i2, ld42 * i2);
    // Column 3.
    let i3 = one / (a[3][3] - l30 * ld30 - l31 * ld31 - l32 * ld32);
    let ld43 = a[4][3] - ld40 * l30 - ld41 * l31 - ld42 * l32;
    let l43 = ld43 * i3;
    // Column 4.
    let i4 = one / (a[4][4] - l40 * ld40 - l41 * ld41 - l42 * ld42 - l43 * ld43);
    // L y = b, then D, then Lᵀ x = y.
    let y0 = b[0];
    let y1 = b[1] - l10 * y0;
    let y2 = b[2] - l20 * y0 - l21 * y1;
    let y3 = b[3] - l30 * y0 - l31 * y1 - l32 * y2;
    let y4 = b[4] - l40 * y0 - l41 * y1 - l42 * y2 - l43 * y3;
    let x4 = y4 * i4;
    let x3 = y3 * i3 - l43 * x4;
    let x2 = y2 * i2 - l32 * x3 - l42 * x4;
    let x1 = y1 * i1 - l21 * x2 - l31 * x3 - l41 * x4;
    let x0 = y0 * i0 - l10 * x1 - l20 * x2 - l30 * x3 - l40 * x4;
    [x0, x1, x2, x3, x4]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::TABLE2_Q;

    fn states() -> Vec<([f64; NQ], [f64; NQ])> {
        // A small deterministic spread of states (the property tests in tests/ use many more).
        let mut v = Vec::new();
        let mut s: u64 = 0x1234_5678_9abc_def0;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..50 {
            let mut q = [0.0; NQ];
            let mut qd = [0.0; NQ];
            for i in 0..NQ {
                q[i] = 2.0 * next();
                qd[i] = 3.0 * next();
            }
            v.push((q, qd));
        }
        v
    }

    #[test]
    fn forward_dynamics_inverts_the_mass_matrix() {
        let m = Model::table1();
        for (q, qd) in states() {
            let tau = [10.0, -20.0, 5.0, 3.0];
            let fst = [30.0, 400.0];
            let fsw = [-10.0, 100.0];
            let qdd = forward_dynamics(&m, &q, &qd, &tau, fst, fsw);
            let mm = mass_matrix(&m, &q);
            let h = bias(&m, &q, &qd);
            let qf = applied_force(&m, &q, &tau, fst, fsw);
            let lhs = mm * Vector7::from(qdd);
            for i in 0..NQ {
                let res = lhs[i] + h[i] - qf[i];
                assert!(
                    res.abs() < 1e-9 * (1.0 + qf[i].abs() + h[i].abs()),
                    "row {i}: {res}"
                );
            }
        }
    }

    #[test]
    fn an_external_force_enters_through_the_torso_com_jacobian() {
        // M q̈ + h = Bᵀτ + J_stᵀF_st + J_swᵀF_sw + J_torᵀ F_ext, with J_tor from the model's own
        // point Jacobian (written independently of `external_force`).
        let m = Model::table1();
        for (q, qd) in states() {
            let tau = [10.0, -20.0, 5.0, 3.0];
            let (fst, fsw, fext) = ([30.0, 400.0], [-10.0, 100.0], [120.0, -45.0]);
            let pose = Pose::new(&q);
            let qdd = forward_dynamics_pushed_at(&m, &pose, &qd, &tau, fst, fsw, fext);
            let mm = mass_matrix(&m, &q);
            let h = bias(&m, &q, &qd);
            let qf = applied_force(&m, &q, &tau, fst, fsw);
            let jt = pose.point_jacobian(&m.torso_com);
            let lhs = mm * Vector7::from(qdd);
            for i in 0..NQ {
                let ext = jt[0][i] * fext[0] + jt[1][i] * fext[1];
                let res = lhs[i] + h[i] - qf[i] - ext;
                assert!(
                    res.abs() < 1e-9 * (1.0 + qf[i].abs() + h[i].abs() + ext.abs()),
                    "row {i}: {res}"
                );
                let paper = external_force_paper(&m, &q, fext);
                assert!((paper[i] - ext).abs() < 1e-9 * (1.0 + ext.abs()));
            }
        }
    }

    #[test]
    fn a_zero_external_force_changes_nothing_and_no_force_is_the_unpushed_solver() {
        let m = Model::table1();
        for (q, qd) in states() {
            let pose = Pose::new(&q);
            let tau = [1.0, 2.0, -3.0, 4.0];
            let a = forward_dynamics_at(&m, &pose, &qd, &tau, [5.0, 300.0], [0.0; 2]);
            let b = forward_dynamics(&m, &q, &qd, &tau, [5.0, 300.0], [0.0; 2]);
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
            let c =
                forward_dynamics_pushed_at(&m, &pose, &qd, &tau, [5.0, 300.0], [0.0; 2], [0.0; 2]);
            for i in 0..NQ {
                assert!((a[i] - c[i]).abs() <= 1e-12 * (1.0 + a[i].abs()));
            }
        }
    }

    #[test]
    fn table2_gravity_row_four() {
        // The literal "fourth row of eq. 1 without dynamic terms" at Table 2 is about −49 N·m
        // (docs/model.md, "Controller findings", τ0).
        let m = Model::table1();
        let g = gravity(&m, &TABLE2_Q);
        assert!((g[3] + 49.0).abs() < 2.0, "G4 = {}", g[3]);
    }
}
