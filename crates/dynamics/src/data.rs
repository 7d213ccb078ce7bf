//! Work buffers of the dynamics algorithms (one per thread).

pub use crate::articulated::ArticulatedInertia;
use crate::error::DynamicsError;
use crate::motion::AxisTransform;
use glam::{DMat3, DVec3};
use modex_kinematics::Model;
use modex_lie::inertia::OriginInertia;
use modex_lie::{Se3, Twist, Wrench};

/// Work buffers of the dynamics algorithms, sized for one model (`Data::new(&model)`).
#[derive(Clone, Debug)]
pub struct Data {
    /// Written by `rnea` (and `nonlinear_effects`, `generalized_gravity`, …) and `aba`:
    /// f_{i−1,i}(q), the pose of joint frame i in its parent's frame.
    pub parent_from_joint: Vec<Se3>,
    /// Written by `crba`, `coriolis_matrix`, `potential_energy`: pose of joint frame i in the world.
    pub world_from_joint: Vec<Se3>,
    /// Written by `rnea`, `aba`, `kinetic_energy`: body twist V_i of body i in its frame.
    pub velocity: Vec<Twist>,
    /// Written by `rnea`, `aba`: body acceleration V̇_i (gravity included as V̇₀ = −g).
    pub acceleration: Vec<Twist>,
    /// Written by `rnea`: wrench F_i transmitted from body i−1 to body i, in frame i.
    pub wrench: Vec<Wrench>,
    /// Written by `rnea`: joint torques τ.
    pub tau: Vec<f64>,
    /// Written by `aba`: joint accelerations q̈.
    pub qdd: Vec<f64>,
    /// Written by `crba`: the mass matrix M(q), n×n row-major (both triangles).
    pub mass_matrix: Vec<f64>,
    /// Written by `coriolis_matrix`: the Christoffel-consistent C(q, q̇), n×n row-major.
    pub coriolis: Vec<f64>,
    /// Written by `mass_matrix_cholesky`: the lower Cholesky factor of M, n×n row-major.
    pub mass_matrix_factor: Vec<f64>,
    /// Written by `minverse` and `aba_derivatives`: M(q)⁻¹ = ∂q̈/∂τ, n×n row-major (both
    /// triangles).
    pub mass_matrix_inverse: Vec<f64>,
    /// Written by `rnea_derivatives`, `gravity_derivative` (at q̇ = q̈ = 0) and `aba_derivatives`
    /// (at q̈ = ABA(q, q̇, τ)): ∂τ/∂q, n×n row-major, entry (i, j) = ∂τ_i/∂q_j.
    pub dtau_dq: Vec<f64>,
    /// Written by `rnea_derivatives` and `aba_derivatives`: ∂τ/∂q̇ (= 2C(q, q̇)), n×n row-major.
    pub dtau_dqd: Vec<f64>,
    /// Written by `aba_derivatives`: ∂q̈/∂q, n×n row-major.
    pub dqdd_dq: Vec<f64>,
    /// Written by `aba_derivatives`: ∂q̈/∂q̇, n×n row-major.
    pub dqdd_dqd: Vec<f64>,
    /// f_{i−1,i} in axis-specialised form (translation placements only).
    pub(crate) axis_transform: Vec<AxisTransform>,
    /// Rigid-body inertias in origin form, in each body's frame (copied from the model).
    pub(crate) body_inertia: Vec<OriginInertia>,
    /// Composite or world-frame inertias (scratch).
    pub(crate) composite: Vec<OriginInertia>,
    /// Velocity-dependent bias wrenches p_i = −ad*_{V_i}(I_i V_i) (scratch of `aba`).
    pub(crate) bias: Vec<Wrench>,
    /// U_i / D_i with U_i = I^A_i S_i and D_i = S_iᵀ U_i (scratch of `aba`).
    pub(crate) u_over_d: Vec<Wrench>,
    /// u_i / D_i with u_i = τ_i − S_iᵀ p^A_i (scratch of `aba`).
    pub(crate) qdd_free: Vec<f64>,
    /// 1/D_i (scratch of `aba`, read by `minverse`).
    pub(crate) inv_d: Vec<f64>,
    /// Per-joint world-frame terms of the derivatives (scratch of `rnea_derivatives`).
    pub(crate) derivative_terms: Vec<JointTerms>,
    /// U_i/D_i in world coordinates (scratch of `minverse`).
    pub(crate) u_over_d_world: Vec<Wrench>,
    /// Per-column wrenches and twists of the articulated solves (scratch of `minverse`).
    pub(crate) column_wrench: Vec<Wrench>,
    /// See `column_wrench`.
    pub(crate) column_twist: Vec<Twist>,
    /// World-frame joint screws (scratch).
    pub(crate) screw_world: Vec<Twist>,
    /// World-frame twists, their screw derivatives and B(V) matrices (scratch of `coriolis_matrix`).
    pub(crate) world_scratch: Vec<(Twist, Twist)>,
    /// Per-body and composite B(V) blocks (scratch of `coriolis_matrix`).
    pub(crate) coriolis_blocks: Vec<CoriolisBlocks>,
}

impl Data {
    /// Buffers for `model`.
    #[must_use]
    pub fn new(model: &Model) -> Self {
        let n = model.nq();
        Self {
            parent_from_joint: model.joints.iter().map(|j| j.parent_from_joint).collect(),
            world_from_joint: model.world_from_joint_home.clone(),
            velocity: vec![Twist::ZERO; n],
            acceleration: vec![Twist::ZERO; n],
            wrench: vec![Wrench::ZERO; n],
            tau: vec![0.0; n],
            qdd: vec![0.0; n],
            mass_matrix: vec![0.0; n * n],
            coriolis: vec![0.0; n * n],
            mass_matrix_factor: vec![0.0; n * n],
            mass_matrix_inverse: vec![0.0; n * n],
            dtau_dq: vec![0.0; n * n],
            dtau_dqd: vec![0.0; n * n],
            dqdd_dq: vec![0.0; n * n],
            dqdd_dqd: vec![0.0; n * n],
            axis_transform: model
                .joints
                .iter()
                .map(|j| AxisTransform::new(&j.parent_from_joint, j.motion, 0.0))
                .collect(),
            body_inertia: model
                .joints
                .iter()
                .map(|j| OriginInertia::from(&j.inertia))
                .collect(),
            composite: vec![OriginInertia::default(); n],
            bias: vec![Wrench::ZERO; n],
            u_over_d: vec![Wrench::ZERO; n],
            qdd_free: vec![0.0; n],
            inv_d: vec![0.0; n],
            derivative_terms: vec![JointTerms::default(); n],
            u_over_d_world: vec![Wrench::ZERO; n],
            column_wrench: vec![Wrench::ZERO; n],
            column_twist: vec![Twist::ZERO; n],
            screw_world: vec![Twist::ZERO; n],
            world_scratch: vec![(Twist::ZERO, Twist::ZERO); n],
            coriolis_blocks: vec![CoriolisBlocks::default(); n],
        }
    }

    /// Every buffer's length against `model` (n entries, or n² for the matrices): a `Data`
    /// made for another model is a `DimensionMismatch` error, not an index panic.
    pub(crate) fn check_sizes(&self, model: &Model) -> Result<(), crate::DynamicsError> {
        let n = model.nq();
        let vectors = [
            ("data.parent_from_joint", self.parent_from_joint.len()),
            ("data.world_from_joint", self.world_from_joint.len()),
            ("data.velocity", self.velocity.len()),
            ("data.acceleration", self.acceleration.len()),
            ("data.wrench", self.wrench.len()),
            ("data.tau", self.tau.len()),
            ("data.qdd", self.qdd.len()),
            ("data.axis_transform", self.axis_transform.len()),
            ("data.body_inertia", self.body_inertia.len()),
            ("data.composite", self.composite.len()),
            ("data.bias", self.bias.len()),
            ("data.u_over_d", self.u_over_d.len()),
            ("data.qdd_free", self.qdd_free.len()),
            ("data.inv_d", self.inv_d.len()),
            ("data.screw_world", self.screw_world.len()),
            ("data.world_scratch", self.world_scratch.len()),
            ("data.coriolis_blocks", self.coriolis_blocks.len()),
            ("data.derivative_terms", self.derivative_terms.len()),
            ("data.u_over_d_world", self.u_over_d_world.len()),
            ("data.column_wrench", self.column_wrench.len()),
            ("data.column_twist", self.column_twist.len()),
        ];
        let matrices = [
            ("data.mass_matrix", self.mass_matrix.len()),
            ("data.coriolis", self.coriolis.len()),
            ("data.mass_matrix_factor", self.mass_matrix_factor.len()),
            ("data.mass_matrix_inverse", self.mass_matrix_inverse.len()),
            ("data.dtau_dq", self.dtau_dq.len()),
            ("data.dtau_dqd", self.dtau_dqd.len()),
            ("data.dqdd_dq", self.dqdd_dq.len()),
            ("data.dqdd_dqd", self.dqdd_dqd.len()),
        ];
        let wrong = vectors
            .into_iter()
            .map(|(what, got)| (what, n, got))
            .chain(matrices.into_iter().map(|(what, got)| (what, n * n, got)))
            .find(|&(_, expected, got)| got != expected);
        match wrong {
            None => Ok(()),
            Some((what, expected, got)) => {
                Err(modex_kinematics::KinematicsError::DimensionMismatch {
                    what,
                    expected,
                    got,
                }
                .into())
            }
        }
    }
}

/// Errors unless every listed length is the model's n. A `Data` made for another model (or a
/// buffer resized by hand) is then a `DimensionMismatch` naming the buffer rather than an index
/// panic, and past this check LLVM knows the lengths and drops the per-joint bounds checks
/// (5 % of ABA's instructions).
#[inline(always)]
pub(crate) fn check_lengths<const K: usize>(
    n: usize,
    lengths: [(&'static str, usize); K],
) -> Result<(), DynamicsError> {
    match lengths.into_iter().find(|&(_, got)| got != n) {
        None => Ok(()),
        Some((what, got)) => Err(modex_kinematics::KinematicsError::DimensionMismatch {
            what,
            expected: n,
            got,
        }
        .into()),
    }
}

/// B(V) = ½[(V×*) I − I (V×) + (I V)×̄*] in (v, ω) blocks. Its top-left block is zero and its
/// off-diagonal blocks are skew, B = [[0, â], [b̂, D]]; with h = m c, f = I V:
/// a = ½(h × ω − m v − f_lin), b = ½(m v − h × ω − f_lin),
/// D = ½(2(h·v) I − h vᵀ − v hᵀ + ω̂Ī − Īω̂ − f̂_ang).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct CoriolisBlocks {
    pub(crate) a: DVec3,
    pub(crate) b: DVec3,
    pub(crate) d: DMat3,
}

/// Per joint k, the world-frame terms the O(n²) fills read.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct JointTerms {
    /// ṡ_k = V_{k−1} × s_k, the rate of the screw.
    pub(crate) sdot: Twist,
    /// c_k = A_{k−1} × s_k − ṡ_k × V_{k−1}: how turning joint k changes the accelerations
    /// beyond it, besides carrying them along.
    pub(crate) c: Twist,
    /// f_k, then (after the composites) F_k = Σ_{i≥k} f_i.
    pub(crate) force: Wrench,
    /// w_k with ∂τ_j/∂q_k = s_jᵀ w_k for j < k.
    pub(crate) upper_dq: Wrench,
    /// w′_k with ∂τ_j/∂q̇_k = s_jᵀ w′_k for j < k.
    pub(crate) upper_dqd: Wrench,
}

/// Where each joint-frame representation is kept in [`Data`] between an algorithm's passes (kept
/// here, so the joint-frame code needs nothing of `Data`).
pub(crate) trait StoredFrame: Copy {
    /// Stores it in the data's buffer for joint i.
    fn store(self, data: &mut Data, i: usize);
    /// Reads it back.
    fn load(data: &Data, i: usize) -> Self;
}

impl StoredFrame for AxisTransform {
    #[inline(always)]
    fn store(self, data: &mut Data, i: usize) {
        data.axis_transform[i] = self;
    }
    #[inline(always)]
    fn load(data: &Data, i: usize) -> Self {
        data.axis_transform[i]
    }
}

impl StoredFrame for Se3 {
    #[inline(always)]
    fn store(self, data: &mut Data, i: usize) {
        data.parent_from_joint[i] = self;
    }
    #[inline(always)]
    fn load(data: &Data, i: usize) -> Self {
        data.parent_from_joint[i]
    }
}
