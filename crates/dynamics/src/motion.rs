//! Sparse motion subspaces of axis-aligned joints: S q̇ and Sᵀ F without 6-vector products.

use glam::DVec3;
use modex_kinematics::JointMotion;
use modex_lie::{Se3, Twist, Wrench};

/// S q for the joint's unit screw S (linear first).
#[inline(always)]
pub(crate) fn twist(m: JointMotion, x: f64) -> Twist {
    match m {
        JointMotion::RevoluteX => Twist::new(DVec3::ZERO, DVec3::new(x, 0.0, 0.0)),
        JointMotion::RevoluteY => Twist::new(DVec3::ZERO, DVec3::new(0.0, x, 0.0)),
        JointMotion::RevoluteZ => Twist::new(DVec3::ZERO, DVec3::new(0.0, 0.0, x)),
        JointMotion::PrismaticX => Twist::new(DVec3::new(x, 0.0, 0.0), DVec3::ZERO),
        JointMotion::PrismaticY => Twist::new(DVec3::new(0.0, x, 0.0), DVec3::ZERO),
        JointMotion::PrismaticZ => Twist::new(DVec3::new(0.0, 0.0, x), DVec3::ZERO),
    }
}

/// Sᵀ F: the component of the wrench along the joint's screw.
#[inline(always)]
pub(crate) fn project(m: JointMotion, f: &Wrench) -> f64 {
    match m {
        JointMotion::RevoluteX => f.t.x,
        JointMotion::RevoluteY => f.t.y,
        JointMotion::RevoluteZ => f.t.z,
        JointMotion::PrismaticX => f.f.x,
        JointMotion::PrismaticY => f.f.y,
        JointMotion::PrismaticZ => f.f.z,
    }
}

/// f_{i−1,i}(q) = M_i e^{[S_i] q}: the pose of joint frame i in its parent's frame.
#[inline(always)]
pub(crate) fn parent_from_joint(
    placement: &Se3,
    translation_only: bool,
    m: JointMotion,
    q: f64,
) -> Se3 {
    let (s, c) = modex_lie::trig::sin_cos(q);
    let rot = |r: glam::DMat3| {
        if translation_only {
            Se3::from_rotation_translation(r, placement.translation)
        } else {
            *placement * Se3::from_rotation(r)
        }
    };
    match m {
        JointMotion::RevoluteX => rot(glam::DMat3::from_cols(
            DVec3::X,
            DVec3::new(0.0, c, s),
            DVec3::new(0.0, -s, c),
        )),
        JointMotion::RevoluteY => rot(glam::DMat3::from_cols(
            DVec3::new(c, 0.0, -s),
            DVec3::Y,
            DVec3::new(s, 0.0, c),
        )),
        JointMotion::RevoluteZ => rot(glam::DMat3::from_cols(
            DVec3::new(c, s, 0.0),
            DVec3::new(-s, c, 0.0),
            DVec3::Z,
        )),
        JointMotion::PrismaticX | JointMotion::PrismaticY | JointMotion::PrismaticZ => {
            let d = twist(m, q).v;
            *placement * Se3::from_translation(d)
        }
    }
}

/// f_{i−1,i}(q) for a joint whose placement is a pure translation t: X = (R_k(q), t) for a
/// revolute joint about axis k, (I, t + q e_k) for a prismatic one. Its actions on twists and
/// wrenches rotate two coordinates instead of multiplying 3×3 matrices.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AxisTransform {
    /// The joint axis: 0, 1, 2 for x, y, z.
    k: usize,
    /// Whether the joint rotates (else R = I).
    revolute: bool,
    c: f64,
    s: f64,
    /// The translation of X.
    pub(crate) p: DVec3,
}

#[inline(always)]
fn others(k: usize) -> (usize, usize) {
    ((k + 1) % 3, (k + 2) % 3)
}

impl AxisTransform {
    #[inline(always)]
    pub(crate) fn new(placement: &Se3, m: JointMotion, q: f64) -> Self {
        let k = match m.axis() {
            modex_kinematics::Axis::X => 0,
            modex_kinematics::Axis::Y => 1,
            modex_kinematics::Axis::Z => 2,
        };
        let t = placement.translation;
        if m.kind() == modex_kinematics::JointKind::Revolute {
            let (s, c) = modex_lie::trig::sin_cos(q);
            Self {
                k,
                revolute: true,
                c,
                s,
                p: t,
            }
        } else {
            let mut p = t;
            p[k] += q;
            Self {
                k,
                revolute: false,
                c: 1.0,
                s: 0.0,
                p,
            }
        }
    }

    /// R v.
    #[inline(always)]
    pub(crate) fn rotate(&self, v: DVec3) -> DVec3 {
        if !self.revolute {
            return v;
        }
        let (i, j) = others(self.k);
        let mut out = v;
        out[i] = self.c * v[i] - self.s * v[j];
        out[j] = self.s * v[i] + self.c * v[j];
        out
    }

    /// Rᵀ v.
    #[inline(always)]
    pub(crate) fn rotate_back(&self, v: DVec3) -> DVec3 {
        if !self.revolute {
            return v;
        }
        let (i, j) = others(self.k);
        let mut out = v;
        out[i] = self.c * v[i] + self.s * v[j];
        out[j] = self.c * v[j] - self.s * v[i];
        out
    }

    /// Ad_{X⁻¹} ξ = (Rᵀ(v − p × ω), Rᵀ ω).
    #[inline(always)]
    pub(crate) fn inverse_act(&self, xi: &Twist) -> Twist {
        Twist::new(
            self.rotate_back(xi.v - self.p.cross(xi.w)),
            self.rotate_back(xi.w),
        )
    }

    /// Ad_{X⁻¹}ᵀ F = (R f, R τ + p × R f): a child-frame wrench in the parent frame.
    #[inline(always)]
    pub(crate) fn act_wrench(&self, f: &Wrench) -> Wrench {
        let ff = self.rotate(f.f);
        Wrench::new(ff, self.rotate(f.t) + self.p.cross(ff))
    }

    /// R M Rᵀ for a 3×3 matrix.
    #[inline(always)]
    pub(crate) fn conjugate(&self, m: glam::DMat3) -> glam::DMat3 {
        if !self.revolute {
            return m;
        }
        let (i, j) = others(self.k);
        let (c, s) = (self.c, self.s);
        let mut a = m.to_cols_array_2d(); // a[col][row]
        // rows: (R M)_i = c M_i − s M_j, (R M)_j = s M_i + c M_j
        for col in a.iter_mut() {
            let (mi, mj) = (col[i], col[j]);
            col[i] = c * mi - s * mj;
            col[j] = s * mi + c * mj;
        }
        // columns: (X Rᵀ)_i = c X_i − s X_j, (X Rᵀ)_j = s X_i + c X_j
        let (xi, xj) = (a[i], a[j]);
        for r in 0..3 {
            a[i][r] = c * xi[r] - s * xj[r];
            a[j][r] = s * xi[r] + c * xj[r];
        }
        glam::DMat3::from_cols_array_2d(&a)
    }

    /// As an `Se3`.
    #[inline(always)]
    pub(crate) fn to_se3(self) -> Se3 {
        let r = glam::DMat3::from_cols(
            self.rotate(DVec3::X),
            self.rotate(DVec3::Y),
            self.rotate(DVec3::Z),
        );
        Se3::from_rotation_translation(r, self.p)
    }
}

/// The two representations of f_{i−1,i}: the axis-specialised one for translation placements
/// (every module joint) and the general `Se3`. Algorithms are written once over this trait.
pub(crate) trait JointFrame: Copy {
    /// f_{i−1,i}(q).
    fn build(placement: &Se3, m: JointMotion, q: f64) -> Self;
    /// Ad_{X⁻¹} ξ.
    fn inverse_act(&self, xi: &Twist) -> Twist;
    /// Ad_{X⁻¹}ᵀ F.
    fn act_wrench(&self, f: &Wrench) -> Wrench;
    /// As an `Se3`.
    fn se3(&self) -> Se3;
    /// R M Rᵀ.
    fn conjugate(&self, m: glam::DMat3) -> glam::DMat3;
    /// R v.
    fn rotate_vector(&self, v: DVec3) -> DVec3;
    /// The translation p.
    fn translation(&self) -> DVec3;
    /// Stores it in the data's buffer for joint i.
    fn store(self, data: &mut crate::data::Data, i: usize);
    /// Reads it back.
    fn load(data: &crate::data::Data, i: usize) -> Self;
}

impl JointFrame for AxisTransform {
    #[inline(always)]
    fn build(placement: &Se3, m: JointMotion, q: f64) -> Self {
        AxisTransform::new(placement, m, q)
    }
    #[inline(always)]
    fn inverse_act(&self, xi: &Twist) -> Twist {
        AxisTransform::inverse_act(self, xi)
    }
    #[inline(always)]
    fn act_wrench(&self, f: &Wrench) -> Wrench {
        AxisTransform::act_wrench(self, f)
    }
    #[inline(always)]
    fn se3(&self) -> Se3 {
        self.to_se3()
    }
    #[inline(always)]
    fn conjugate(&self, m: glam::DMat3) -> glam::DMat3 {
        AxisTransform::conjugate(self, m)
    }
    #[inline(always)]
    fn rotate_vector(&self, v: DVec3) -> DVec3 {
        self.rotate(v)
    }
    #[inline(always)]
    fn translation(&self) -> DVec3 {
        self.p
    }
    #[inline(always)]
    fn store(self, data: &mut crate::data::Data, i: usize) {
        data.axis_transform[i] = self;
    }
    #[inline(always)]
    fn load(data: &crate::data::Data, i: usize) -> Self {
        data.axis_transform[i]
    }
}

impl JointFrame for Se3 {
    #[inline(always)]
    fn build(placement: &Se3, m: JointMotion, q: f64) -> Self {
        parent_from_joint(placement, false, m, q)
    }
    #[inline(always)]
    fn inverse_act(&self, xi: &Twist) -> Twist {
        self.adjoint_inverse_act(xi)
    }
    #[inline(always)]
    fn act_wrench(&self, f: &Wrench) -> Wrench {
        Se3::act_wrench(self, f)
    }
    #[inline(always)]
    fn se3(&self) -> Se3 {
        *self
    }
    #[inline(always)]
    fn conjugate(&self, m: glam::DMat3) -> glam::DMat3 {
        self.rotation * m * self.rotation.transpose()
    }
    #[inline(always)]
    fn rotate_vector(&self, v: DVec3) -> DVec3 {
        self.rotation * v
    }
    #[inline(always)]
    fn translation(&self) -> DVec3 {
        self.translation
    }
    #[inline(always)]
    fn store(self, data: &mut crate::data::Data, i: usize) {
        data.parent_from_joint[i] = self;
    }
    #[inline(always)]
    fn load(data: &crate::data::Data, i: usize) -> Self {
        data.parent_from_joint[i]
    }
}

/// An origin-form inertia of the child frame expressed in the parent frame of X:
/// h′ = R h + m p, Ī′ = R Ī Rᵀ − (p w′ᵀ + w′ pᵀ) + (2 h_r·p + m|p|²) I with w′ = h_r + (m/2) p.
#[inline(always)]
pub(crate) fn inertia_in_parent<X: JointFrame>(
    x: &X,
    i: &modex_lie::inertia::OriginInertia,
) -> modex_lie::inertia::OriginInertia {
    let p = x.translation();
    let hr = x.rotate_vector(i.first_moment);
    let m = i.mass;
    let diag = 2.0 * hr.dot(p) + m * p.length_squared();
    let w = hr + p * (0.5 * m);
    let rot = x.conjugate(i.inertia);
    let col = |c: DVec3, pc: f64, wc: f64, e: DVec3| c - p * wc - w * pc + e * diag;
    modex_lie::inertia::OriginInertia {
        mass: m,
        first_moment: hr + p * m,
        inertia: glam::DMat3::from_cols(
            col(rot.x_axis, p.x, w.x, DVec3::X),
            col(rot.y_axis, p.y, w.y, DVec3::Y),
            col(rot.z_axis, p.z, w.z, DVec3::Z),
        ),
    }
}
