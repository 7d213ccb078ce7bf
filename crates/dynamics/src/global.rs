//! The dissertation's global matrix form of the dynamics (eqs. 38–39, as corrected in SPEC
//! §2.7), with every block operator as an explicit matrix:
//!
//! V = G S q̇,  V̇ = G S q̈ + G ad_{Sq̇} Γ V + G P₀ V̇₀,  F = Gᵀ J V̇ + Gᵀ ad*_V J V + Gᵀ P_t F_t,
//! τ = Sᵀ F; hence M = SᵀGᵀJGS, C = SᵀGᵀ(J G ad_{Sq̇} Γ + ad*_V J) G S, φ = SᵀGᵀJGP₀V̇₀ and
//! the tool's body Jacobian J_t = P_tᵀ G S.
//!
//! Dense 6n×6n matrices: an independent check of the recursive algorithms and the path to
//! this C (which, unlike [`crate::coriolis_matrix`], does not make Ṁ − 2C skew). Blocks are in
//! (v, ω) order; the dissertation's (ω, v) blocks are the same operators permuted by Π.

use crate::error::DynamicsError;
use crate::motion;
use crate::rnea::base_acceleration;
use faer::Mat;
use modex_kinematics::Model;
use modex_lie::{Mat6, Twist};

/// The block operators of eq. 38 at one state (q, q̇).
#[derive(Clone, Debug)]
pub struct GlobalForm {
    /// S = blockdiag(S₁ … S_n), 6n × n.
    pub s: Mat<f64>,
    /// Γ: sub-diagonal blocks Ad_{f⁻¹_{i−1,i}}, 6n × 6n.
    pub gamma: Mat<f64>,
    /// G = I + Γ + … + Γⁿ⁻¹ = (I − Γ)⁻¹, 6n × 6n.
    pub g: Mat<f64>,
    /// J = blockdiag(J₁ … J_n), the body spatial inertias, 6n × 6n.
    pub j: Mat<f64>,
    /// ad_{Sq̇} = blockdiag(−ad_{S_i q̇_i}), 6n × 6n.
    pub ad_sqd: Mat<f64>,
    /// ad*_V = blockdiag(−ad*_{V_i}), 6n × 6n.
    pub ad_star_v: Mat<f64>,
    /// P₀ = col(Ad_{f⁻¹_{0,1}}, 0, …, 0), 6n × 6.
    pub p0: Mat<f64>,
    /// P_t = col(0, …, 0, Ad*_{f⁻¹_{n,n+1}}), 6n × 6.
    pub pt: Mat<f64>,
    /// V̇₀ = (−g, 0) in the base frame, 6 × 1.
    pub base_acceleration: Mat<f64>,
    /// V = G S q̇, 6n × 1.
    pub velocity: Mat<f64>,
}

fn put(m: &mut Mat<f64>, bi: usize, bj: usize, b: &Mat6) {
    for r in 0..6 {
        for c in 0..6 {
            m[(6 * bi + r, 6 * bj + c)] = b.0[r][c];
        }
    }
}

fn block(m: &Mat<f64>, bi: usize, bj: usize) -> Mat6 {
    let mut b = Mat6::ZERO;
    for r in 0..6 {
        for c in 0..6 {
            b.0[r][c] = m[(6 * bi + r, 6 * bj + c)];
        }
    }
    b
}

impl GlobalForm {
    /// Builds every operator at (q, q̇). Dense and O(n³) to use: meant for n up to ~100.
    pub fn new(model: &Model, q: &[f64], qd: &[f64]) -> Result<Self, DynamicsError> {
        model.check_joint_vector("q", q)?;
        model.check_joint_vector("qd", qd)?;
        let n = model.nq();
        let nn = 6 * n;
        let mut s = Mat::<f64>::zeros(nn, n);
        let mut gamma = Mat::<f64>::zeros(nn, nn);
        let mut g = Mat::<f64>::zeros(nn, nn);
        let mut j = Mat::<f64>::zeros(nn, nn);
        let mut ad_sqd = Mat::<f64>::zeros(nn, nn);
        let mut p0 = Mat::<f64>::zeros(nn, 6);
        let mut pt = Mat::<f64>::zeros(nn, 6);
        let mut xs = Vec::with_capacity(n);
        for (i, joint) in model.joints.iter().enumerate() {
            let x = motion::parent_from_joint(
                &joint.parent_from_joint,
                model.translation_placements,
                joint.motion,
                q[i],
            );
            xs.push(x);
            let si = motion::twist(joint.motion, 1.0).to_vec6();
            for r in 0..6 {
                s[(6 * i + r, i)] = si[r];
            }
            if i > 0 {
                put(&mut gamma, i, i - 1, &x.adjoint_inverse_matrix());
            } else {
                put(&mut p0, 0, 0, &x.adjoint_inverse_matrix());
            }
            put(&mut j, i, i, &joint.inertia.matrix());
            put(
                &mut ad_sqd,
                i,
                i,
                &(Mat6::ad_matrix(&motion::twist(joint.motion, qd[i])) * -1.0),
            );
        }
        if n > 0 {
            put(
                &mut pt,
                n - 1,
                0,
                &model.last_from_tool.adjoint_inverse_matrix().transpose(),
            );
        }
        // G_ii = I, G_ij = Γ_{i,i−1} G_{i−1,j}: the block lower-triangular inverse of I − Γ.
        for i in 0..n {
            put(&mut g, i, i, &Mat6::identity());
            if i > 0 {
                let step = xs[i].adjoint_inverse_matrix();
                for jj in 0..i {
                    let below = step * block(&g, i - 1, jj);
                    put(&mut g, i, jj, &below);
                }
            }
        }
        let qd_col = Mat::<f64>::from_fn(n, 1, |i, _| qd[i]);
        let velocity = &g * (&s * &qd_col);
        let mut ad_star_v = Mat::<f64>::zeros(nn, nn);
        for i in 0..n {
            let vi = Twist::from_vec6(&modex_lie::Vec6(std::array::from_fn(|r| {
                velocity[(6 * i + r, 0)]
            })));
            put(
                &mut ad_star_v,
                i,
                i,
                &(Mat6::ad_matrix(&vi).transpose() * -1.0),
            );
        }
        let a0 = base_acceleration(model, true).to_vec6();
        let base_acceleration = Mat::<f64>::from_fn(6, 1, |r, _| a0[r]);
        Ok(Self {
            s,
            gamma,
            g,
            j,
            ad_sqd,
            ad_star_v,
            p0,
            pt,
            base_acceleration,
            velocity,
        })
    }

    /// M(q) = SᵀGᵀJGS.
    #[must_use]
    pub fn mass_matrix(&self) -> Mat<f64> {
        let gs = &self.g * &self.s;
        gs.transpose() * (&self.j * &gs)
    }

    /// C(q, q̇) = SᵀGᵀ(J G ad_{Sq̇} Γ + ad*_V J) G S (eq. 39; Ṁ − 2C is not skew-symmetric).
    #[must_use]
    pub fn coriolis_matrix(&self) -> Mat<f64> {
        let gs = &self.g * &self.s;
        let inner = &self.j * (&self.g * (&self.ad_sqd * &self.gamma)) + &self.ad_star_v * &self.j;
        gs.transpose() * (inner * &gs)
    }

    /// φ(q) = SᵀGᵀJGP₀V̇₀, n × 1.
    #[must_use]
    pub fn gravity(&self) -> Mat<f64> {
        let gs = &self.g * &self.s;
        gs.transpose() * (&self.j * (&self.g * (&self.p0 * &self.base_acceleration)))
    }

    /// J_t = P_tᵀ G S: the body Jacobian of the tool frame, 6 × n, rows (v, ω).
    #[must_use]
    pub fn tool_jacobian(&self) -> Mat<f64> {
        self.pt.transpose() * (&self.g * &self.s)
    }

    /// τ = M q̈ + C q̇ + φ + J_tᵀ F_t.
    #[must_use]
    pub fn inverse_dynamics(
        &self,
        qd: &[f64],
        qdd: &[f64],
        tool_wrench: &modex_lie::Wrench,
    ) -> Vec<f64> {
        let n = self.s.ncols();
        let qdd_col = Mat::<f64>::from_fn(n, 1, |i, _| qdd[i]);
        let qd_col = Mat::<f64>::from_fn(n, 1, |i, _| qd[i]);
        let f = tool_wrench.to_vec6();
        let f_col = Mat::<f64>::from_fn(6, 1, |r, _| f[r]);
        let tau = self.mass_matrix() * qdd_col
            + self.coriolis_matrix() * qd_col
            + self.gravity()
            + self.tool_jacobian().transpose() * f_col;
        (0..n).map(|i| tau[(i, 0)]).collect()
    }
}
