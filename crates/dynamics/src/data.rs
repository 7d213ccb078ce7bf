//! Work buffers of the dynamics algorithms (one per thread).

pub use crate::articulated::ArticulatedInertia;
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
    /// f_{i−1,i} in axis-specialised form (translation placements only).
    pub(crate) axis_transform: Vec<crate::motion::AxisTransform>,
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
    /// World-frame joint screws (scratch).
    pub(crate) screw_world: Vec<Twist>,
    /// World-frame twists, their screw derivatives and B(V) matrices (scratch of `coriolis_matrix`).
    pub(crate) world_scratch: Vec<(Twist, Twist)>,
    /// Per-body and composite B(V) blocks (scratch of `coriolis_matrix`).
    pub(crate) coriolis_blocks: Vec<crate::coriolis::CoriolisBlocks>,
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
            axis_transform: model
                .joints
                .iter()
                .map(|j| crate::motion::AxisTransform::new(&j.parent_from_joint, j.motion, 0.0))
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
            screw_world: vec![Twist::ZERO; n],
            world_scratch: vec![(Twist::ZERO, Twist::ZERO); n],
            coriolis_blocks: vec![crate::coriolis::CoriolisBlocks::default(); n],
        }
    }
}
