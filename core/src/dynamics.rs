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
    solve(model, pose, qd, tau, f_st, f_sw, None)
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
    solve(model, pose, qd, tau, f_st, f_sw, Some(f_ext))
}

/// An external force on the walker in eq. (1): `f` (world frame, N) applied at the torso's
/// centre of mass enters as the generalized force `J_torᵀ f`, where `J_tor` is the Jacobian of
/// the torso COM ([`Model::torso_com`]). Returned in absolute coordinates `[x, y, φ1 … φ5]`
/// (the paper's coordinates are `T̃ᵀ` of it, as for every other term). This is the one place a
/// push (a timed event, or the tuner's mouse perturbation) reaches the dynamics; without one the
/// solver skips it entirely, so runs without pushes keep every bit.
#[inline]
pub fn external_force(model: &Model, pose: &Pose, f: [f64; 2]) -> [f64; NQ] {
    // The torso COM is base + Σ_k c_k u(φ_k) with u(φ) = (−sin φ, cos φ), so ∂p/∂φ_k =
    // c_k (−cos φ_k, −sin φ_k), as for the swing foot in `applied_absolute`.
    let c = &model.torso_com.0;
    let mut g = [0.0; NQ];
    g[0] = f[0];
    g[1] = f[1];
    for k in 0..NL {
        g[k + 2] = c[k] * (-pose.cos[k] * f[0] - pose.sin[k] * f[1]);
    }
    g
}

/// Generalized force `J_torᵀ f` of [`external_force`] in the paper's coordinates (for the tests).
#[cfg(test)]
fn external_force_paper(model: &Model, q: &[f64; NQ], f: [f64; 2]) -> [f64; NQ] {
    let pose = Pose::new(q);
    to_paper_coordinates(&external_force(model, &pose, f))
}

/// Eq. (1) solved for `q̈`, with or without an external force on the torso (see the callers).
#[inline(always)]
fn solve(
    model: &Model,
    pose: &Pose,
    qd: &[f64; NQ],
    tau: &RoleTorques,
    f_st: [f64; 2],
    f_sw: [f64; 2],
    f_ext: Option<[f64; 2]>,
) -> [f64; NQ] {
    let (sn, cs) = (&pose.sin, &pose.cos);
    let phid = absolute_rates(qd);
    let mut w2 = [0.0; NL];
    for k in 0..NL {
        w2[k] = phid[k] * phid[k];
    }
    let mut cc = [[0.0; NL]; NL];
    let mut ss = [[0.0; NL]; NL];
    for j in 0..NL {
        for k in 0..j {
            let c = cs[j] * cs[k] + sn[j] * sn[k];
            let s = sn[j] * cs[k] - cs[j] * sn[k];
            cc[j][k] = c;
            cc[k][j] = c;
            ss[j][k] = s;
            ss[k][j] = -s;
        }
        cc[j][j] = 1.0;
    }
    let g = model.body.gravity;
    let m = model.m_total;
    let b = &model.b;
    // r = Bᵀτ + Jᵀ F − h, in absolute coordinates.
    let fx = f_st[0] + f_sw[0];
    let fy = f_st[1] + f_sw[1];
    let mut rx = fx;
    let mut ry = fy - m * g;
    let mut r = [0.0; NL];
    let csw = &model.foot_sw.0;
    for j in 0..NL {
        let mut hj = -g * b[j] * sn[j];
        for k in 0..NL {
            hj += model.s[j][k] * ss[j][k] * w2[k];
        }
        rx -= b[j] * sn[j] * w2[j];
        ry += b[j] * cs[j] * w2[j];
        r[j] = csw[j] * (-cs[j] * f_sw[0] - sn[j] * f_sw[1]) - hj;
    }
    r[0] -= tau[0];
    r[1] += tau[0] - tau[1];
    r[2] += tau[1] - tau[2];
    r[3] += tau[2] - tau[3];
    r[4] += tau[3];
    if let Some(f) = f_ext {
        let g = external_force(model, pose, f);
        rx += g[0];
        ry += g[1];
        for j in 0..NL {
            r[j] += g[j + 2];
        }
    }
    // Eliminate the base: m a = r_xy − A φ̈ with A = [−b cos φ; −b sin φ].
    let inv_m = 1.0 / m;
    let mut mr = [[0.0; NL]; NL];
    let mut rhs = [0.0; NL];
    for j in 0..NL {
        rhs[j] = r[j] + b[j] * (cs[j] * rx + sn[j] * ry) * inv_m;
        for k in 0..NL {
            mr[j][k] = model.s_red[j][k] * cc[j][k];
        }
        mr[j][j] += model.link_inertia[j];
    }
    let phidd = solve_spd5(&mr, &rhs);
    let mut ax = rx;
    let mut ay = ry;
    for k in 0..NL {
        ax += b[k] * cs[k] * phidd[k];
        ay += b[k] * sn[k] * phidd[k];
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

/// Solves `A x = b` for a symmetric positive definite 5×5 `A` by LDLᵀ (no square roots, fixed
/// operation order, so the result is the same bits on every target).
#[inline]
fn solve_spd5(a: &[[f64; NL]; NL], b: &[f64; NL]) -> [f64; NL] {
    // l[i][k]·d[k] is kept in ld to save a multiplication in the inner loops.
    let mut l = [[0.0; NL]; NL];
    let mut ld = [[0.0; NL]; NL];
    let mut inv_d = [0.0; NL];
    for j in 0..NL {
        let mut dj = a[j][j];
        for k in 0..j {
            dj -= l[j][k] * ld[j][k];
        }
        inv_d[j] = 1.0 / dj;
        for i in (j + 1)..NL {
            let mut v = a[i][j];
            for k in 0..j {
                v -= ld[i][k] * l[j][k];
            }
            ld[i][j] = v;
            l[i][j] = v * inv_d[j];
        }
    }
    let mut y = *b;
    for i in 0..NL {
        for k in 0..i {
            y[i] -= l[i][k] * y[k];
        }
    }
    for i in 0..NL {
        y[i] *= inv_d[i];
    }
    for i in (0..NL).rev() {
        for k in (i + 1)..NL {
            y[i] -= l[k][i] * y[k];
        }
    }
    y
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
