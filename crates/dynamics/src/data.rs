//! Work buffers of the dynamics algorithms (one per thread).

use glam::DMat3;
use modex_kinematics::Model;
use modex_lie::inertia::OriginInertia;
use modex_lie::{Se3, Twist, Wrench};

/// An articulated-body inertia [[A, B], [Bᵀ, D]] (symmetric 6×6 in (v, ω) order) as 3×3 blocks.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ArticulatedInertia {
    /// Linear–linear block A (symmetric).
    pub a: DMat3,
    /// Linear–angular block B.
    pub b: DMat3,
    /// Angular–angular block D (symmetric).
    pub d: DMat3,
}

impl ArticulatedInertia {
    /// From a rigid-body inertia in origin form: A = m I, B = −ĥ, D = Ī.
    #[must_use]
    pub fn from_rigid(i: &OriginInertia) -> Self {
        Self {
            a: DMat3::IDENTITY * i.mass,
            b: -modex_lie::hat(i.first_moment),
            d: i.inertia,
        }
    }

    /// I ξ.
    #[inline(always)]
    #[must_use]
    pub fn apply(&self, xi: &Twist) -> Wrench {
        Wrench::new(
            self.a * xi.v + self.b * xi.w,
            self.b.transpose() * xi.v + self.d * xi.w,
        )
    }

    /// Expressed in the parent frame: Ad_{X⁻¹}ᵀ I Ad_{X⁻¹} for X = parent_from_child.
    #[inline(always)]
    #[must_use]
    pub fn expressed_in_parent(&self, x: &Se3) -> Self {
        self.expressed_in_parent_with(x)
    }

    #[inline(always)]
    pub(crate) fn expressed_in_parent_with<X: crate::motion::JointFrame>(&self, x: &X) -> Self {
        let a = x.conjugate(self.a);
        let b = x.conjugate(self.b);
        let d = x.conjugate(self.d);
        let p = modex_lie::hat(x.translation());
        let pa = p * a;
        // Top-right −A′p̂ + B′, bottom-right −p̂A′p̂ + p̂B′ − B′ᵀp̂ + D′.
        let pb = p * b;
        Self {
            a,
            b: b - a * p,
            d: d - pa * p + pb + pb.transpose(),
        }
    }

    /// In-place sum.
    #[inline(always)]
    pub fn add_assign(&mut self, o: &Self) {
        self.a += o.a;
        self.b += o.b;
        self.d += o.d;
    }
}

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
    /// Articulated inertias (scratch of `aba`).
    pub(crate) articulated: Vec<ArticulatedInertia>,
    /// Bias wrenches p^A (scratch of `aba`).
    pub(crate) bias: Vec<Wrench>,
    /// U_i = I^A_i S_i (scratch of `aba`).
    pub(crate) u_col: Vec<Wrench>,
    /// D_i and u_i (scratch of `aba`).
    pub(crate) d_u: Vec<(f64, f64)>,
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
            articulated: vec![ArticulatedInertia::default(); n],
            bias: vec![Wrench::ZERO; n],
            u_col: vec![Wrench::ZERO; n],
            d_u: vec![(0.0, 0.0); n],
            screw_world: vec![Twist::ZERO; n],
            world_scratch: vec![(Twist::ZERO, Twist::ZERO); n],
            coriolis_blocks: vec![crate::coriolis::CoriolisBlocks::default(); n],
        }
    }
}
