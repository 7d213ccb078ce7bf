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

/// A joint's motion as a type: it slides along, or turns about, coordinate axis `K` of its
/// frame. ABA's per-joint steps are monomorphised over it (one dispatch per joint and pass),
/// so every "which coordinate" below is a compile-time constant and S, Sᵀ and V × S are a few
/// scalar operations instead of 6-vector products with zeros (LLVM may not drop `x * 0.0`).
pub(crate) trait Axis {
    /// The axis: 0, 1, 2 for x, y, z.
    const K: usize;
    /// Whether the joint slides along e_K (else it turns about it).
    const PRISMATIC: bool;
    /// The same kind as a value.
    const MOTION: JointMotion;
    /// The plane (i, j) that a rotation about e_K turns: e_i → c e_i + s e_j.
    const PLANE: (usize, usize) = ((Self::K + 1) % 3, (Self::K + 2) % 3);

    /// ξ + S x.
    #[inline(always)]
    fn add_screw(xi: &Twist, x: f64) -> Twist {
        let mut xi = *xi;
        if Self::PRISMATIC {
            xi.v[Self::K] += x;
        } else {
            xi.w[Self::K] += x;
        }
        xi
    }

    /// Sᵀ F.
    #[inline(always)]
    fn project(f: &Wrench) -> f64 {
        if Self::PRISMATIC {
            f.f[Self::K]
        } else {
            f.t[Self::K]
        }
    }

    /// ad_V (S x) = V × S x, the velocity-product term of a joint moving at rate x: for a
    /// revolute joint (v × x e_K, ω × x e_K), for a prismatic one (ω × x e_K, 0). Both parts
    /// are exactly zero along e_K (and the angular part of a prismatic joint's term), which
    /// `ArticulatedInertia::apply_velocity_product` relies on.
    #[inline(always)]
    fn velocity_product(v: &Twist, x: f64) -> Twist {
        if Self::PRISMATIC {
            Twist::new(cross_axis(v.w, Self::K, x), DVec3::ZERO)
        } else {
            Twist::new(cross_axis(v.v, Self::K, x), cross_axis(v.w, Self::K, x))
        }
    }
}

/// `$step::<X, A, …>(args…)` with `A` the joint kind of `$motion` as a type (`motion::Axis`),
/// followed by any further generic arguments of `$step`.
macro_rules! with_axis {
    ($motion:expr, $step:ident::<$x:ty $(, $extra:tt)*>($($arg:expr),* $(,)?)) => {{
        use $crate::motion::{Prismatic, Revolute};
        use modex_kinematics::JointMotion as M;
        match $motion {
            M::RevoluteX => $step::<$x, Revolute<0> $(, $extra)*>($($arg),*),
            M::RevoluteY => $step::<$x, Revolute<1> $(, $extra)*>($($arg),*),
            M::RevoluteZ => $step::<$x, Revolute<2> $(, $extra)*>($($arg),*),
            M::PrismaticX => $step::<$x, Prismatic<0> $(, $extra)*>($($arg),*),
            M::PrismaticY => $step::<$x, Prismatic<1> $(, $extra)*>($($arg),*),
            M::PrismaticZ => $step::<$x, Prismatic<2> $(, $extra)*>($($arg),*),
        }
    }};
}
pub(crate) use with_axis;

/// A revolute joint about e_K.
pub(crate) struct Revolute<const K: usize>;
/// A prismatic joint along e_K.
pub(crate) struct Prismatic<const K: usize>;

impl<const K: usize> Axis for Revolute<K> {
    const K: usize = K;
    const PRISMATIC: bool = false;
    const MOTION: JointMotion = [
        JointMotion::RevoluteX,
        JointMotion::RevoluteY,
        JointMotion::RevoluteZ,
    ][K];
}

impl<const K: usize> Axis for Prismatic<K> {
    const K: usize = K;
    const PRISMATIC: bool = true;
    const MOTION: JointMotion = [
        JointMotion::PrismaticX,
        JointMotion::PrismaticY,
        JointMotion::PrismaticZ,
    ][K];
}

/// a × (x e_k): two products instead of six, since e_k has a single non-zero coordinate.
#[inline(always)]
fn cross_axis(a: DVec3, k: usize, x: f64) -> DVec3 {
    match k {
        0 => DVec3::new(0.0, a.z * x, -(a.y * x)),
        1 => DVec3::new(-(a.z * x), 0.0, a.x * x),
        _ => DVec3::new(a.y * x, -(a.x * x), 0.0),
    }
}

/// v rotated in the coordinate plane (i, j) by (c, s): e_i → c e_i + s e_j.
#[inline(always)]
pub(crate) fn rotate_in_plane(v: DVec3, (i, j): (usize, usize), c: f64, s: f64) -> DVec3 {
    let mut r = v;
    r[i] = c * v[i] - s * v[j];
    r[j] = s * v[i] + c * v[j];
    r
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

impl AxisTransform {
    /// (cos q, sin q) of the rotation about the joint axis (1, 0 for a prismatic joint).
    #[inline(always)]
    pub(crate) fn cos_sin(&self) -> (f64, f64) {
        (self.c, self.s)
    }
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

    /// As an `Se3`, from the rotation's action on the basis: the reference the axis-typed
    /// `se3_axis` is tested against.
    #[cfg(test)]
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
/// The `_axis` methods take the joint kind as a type ([`Axis`]): `AxisTransform` then knows
/// its rotation axis at compile time instead of matching on it at run time.
pub(crate) trait JointFrame: Copy {
    /// f_{i−1,i}(q).
    fn build(placement: &Se3, m: JointMotion, q: f64) -> Self;
    /// Ad_{X⁻¹}ᵀ F.
    fn act_wrench(&self, f: &Wrench) -> Wrench;
    /// R M Rᵀ.
    fn conjugate(&self, m: glam::DMat3) -> glam::DMat3;
    /// R v.
    fn rotate_vector(&self, v: DVec3) -> DVec3;
    /// f_{i−1,i}(q) for a joint of kind `A`.
    fn build_axis<A: Axis>(placement: &Se3, q: f64) -> Self;
    /// R v for a joint of kind `A`.
    fn rotate_axis<A: Axis>(&self, v: DVec3) -> DVec3;
    /// Rᵀ v for a joint of kind `A`.
    fn rotate_back_axis<A: Axis>(&self, v: DVec3) -> DVec3;
    /// As an `Se3`, for a joint of kind `A`.
    fn se3_axis<A: Axis>(&self) -> Se3;
    /// The translation p.
    fn translation(&self) -> DVec3;
}

impl JointFrame for AxisTransform {
    #[inline(always)]
    fn build(placement: &Se3, m: JointMotion, q: f64) -> Self {
        AxisTransform::new(placement, m, q)
    }
    #[inline(always)]
    fn act_wrench(&self, f: &Wrench) -> Wrench {
        AxisTransform::act_wrench(self, f)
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
    fn build_axis<A: Axis>(placement: &Se3, q: f64) -> Self {
        let t = placement.translation;
        if A::PRISMATIC {
            let mut p = t;
            p[A::K] += q;
            return Self {
                kind: AxisKind::Translation,
                c: 1.0,
                s: 0.0,
                p,
            };
        }
        let (s, c) = modex_lie::trig::sin_cos(q);
        let kind = [AxisKind::RotX, AxisKind::RotY, AxisKind::RotZ][A::K];
        Self { kind, c, s, p: t }
    }
    #[inline(always)]
    fn rotate_axis<A: Axis>(&self, v: DVec3) -> DVec3 {
        if A::PRISMATIC {
            v
        } else {
            rotate_in_plane(v, A::PLANE, self.c, self.s)
        }
    }
    #[inline(always)]
    fn rotate_back_axis<A: Axis>(&self, v: DVec3) -> DVec3 {
        if A::PRISMATIC {
            v
        } else {
            rotate_in_plane(v, A::PLANE, self.c, -self.s)
        }
    }
    #[inline(always)]
    fn se3_axis<A: Axis>(&self) -> Se3 {
        // R e_i = c e_i + s e_j, R e_j = −s e_i + c e_j, R e_K = e_K.
        let mut r = glam::DMat3::IDENTITY;
        if !A::PRISMATIC {
            let (i, j) = A::PLANE;
            (r.col_mut(i)[i], r.col_mut(i)[j]) = (self.c, self.s);
            (r.col_mut(j)[i], r.col_mut(j)[j]) = (-self.s, self.c);
        }
        Se3::from_rotation_translation(r, self.p)
    }
    #[inline(always)]
    fn translation(&self) -> DVec3 {
        self.p
    }
}

impl JointFrame for Se3 {
    #[inline(always)]
    fn build(placement: &Se3, m: JointMotion, q: f64) -> Self {
        parent_from_joint(placement, false, m, q)
    }
    #[inline(always)]
    fn act_wrench(&self, f: &Wrench) -> Wrench {
        Se3::act_wrench(self, f)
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
    fn build_axis<A: Axis>(placement: &Se3, q: f64) -> Self {
        parent_from_joint(placement, false, A::MOTION, q)
    }
    #[inline(always)]
    fn rotate_axis<A: Axis>(&self, v: DVec3) -> DVec3 {
        self.rotation * v
    }
    #[inline(always)]
    fn rotate_back_axis<A: Axis>(&self, v: DVec3) -> DVec3 {
        self.rotation.transpose() * v
    }
    #[inline(always)]
    fn se3_axis<A: Axis>(&self) -> Se3 {
        *self
    }
    #[inline(always)]
    fn translation(&self) -> DVec3 {
        self.translation
    }
}

/// Ad_{X⁻¹} ξ = (Rᵀ(v − p × ω), Rᵀ ω) for a joint of kind `A`.
#[inline(always)]
pub(crate) fn inverse_act_axis<X: JointFrame, A: Axis>(x: &X, xi: &Twist) -> Twist {
    Twist::new(
        x.rotate_back_axis::<A>(xi.v - x.translation().cross(xi.w)),
        x.rotate_back_axis::<A>(xi.w),
    )
}

/// Ad_{X⁻¹}ᵀ F = (R f, R τ + p × R f) for a joint of kind `A`: a child-frame wrench in the
/// parent frame.
#[inline(always)]
pub(crate) fn act_wrench_axis<X: JointFrame, A: Axis>(x: &X, f: &Wrench) -> Wrench {
    let ff = x.rotate_axis::<A>(f.f);
    Wrench::new(ff, x.rotate_axis::<A>(f.t) + x.translation().cross(ff))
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
