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
    kind: AxisKind,
    c: f64,
    s: f64,
    /// The translation of X.
    pub(crate) p: DVec3,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum AxisKind {
    RotX,
    RotY,
    RotZ,
    Translation,
}

impl AxisTransform {
    #[inline(always)]
    pub(crate) fn new(placement: &Se3, m: JointMotion, q: f64) -> Self {
        let t = placement.translation;
        let rot = |kind| {
            let (s, c) = modex_lie::trig::sin_cos(q);
            Self { kind, c, s, p: t }
        };
        let slide = |d: DVec3| Self {
            kind: AxisKind::Translation,
            c: 1.0,
            s: 0.0,
            p: t + d,
        };
        match m {
            JointMotion::RevoluteX => rot(AxisKind::RotX),
            JointMotion::RevoluteY => rot(AxisKind::RotY),
            JointMotion::RevoluteZ => rot(AxisKind::RotZ),
            JointMotion::PrismaticX => slide(DVec3::new(q, 0.0, 0.0)),
            JointMotion::PrismaticY => slide(DVec3::new(0.0, q, 0.0)),
            JointMotion::PrismaticZ => slide(DVec3::new(0.0, 0.0, q)),
        }
    }

    /// R v.
    #[inline(always)]
    pub(crate) fn rotate(&self, v: DVec3) -> DVec3 {
        let (c, s) = (self.c, self.s);
        match self.kind {
            AxisKind::RotX => DVec3::new(v.x, c * v.y - s * v.z, s * v.y + c * v.z),
            AxisKind::RotY => DVec3::new(c * v.x + s * v.z, v.y, c * v.z - s * v.x),
            AxisKind::RotZ => DVec3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z),
            AxisKind::Translation => v,
        }
    }

    /// Rᵀ v.
    #[inline(always)]
    pub(crate) fn rotate_back(&self, v: DVec3) -> DVec3 {
        let (c, s) = (self.c, self.s);
        match self.kind {
            AxisKind::RotX => DVec3::new(v.x, c * v.y + s * v.z, c * v.z - s * v.y),
            AxisKind::RotY => DVec3::new(c * v.x - s * v.z, v.y, s * v.x + c * v.z),
            AxisKind::RotZ => DVec3::new(c * v.x + s * v.y, c * v.y - s * v.x, v.z),
            AxisKind::Translation => v,
        }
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

    /// R M Rᵀ for a 3×3 matrix: rotate the columns, then the rows.
    #[inline(always)]
    pub(crate) fn conjugate(&self, m: glam::DMat3) -> glam::DMat3 {
        if self.kind == AxisKind::Translation {
            return m;
        }
        let x = glam::DMat3::from_cols(
            self.rotate(m.x_axis),
            self.rotate(m.y_axis),
            self.rotate(m.z_axis),
        )
        .transpose();
        glam::DMat3::from_cols(
            self.rotate(x.x_axis),
            self.rotate(x.y_axis),
            self.rotate(x.z_axis),
        )
        .transpose()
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
