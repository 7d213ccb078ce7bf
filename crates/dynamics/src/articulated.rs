//! Articulated-body inertias [[A, B], [Bᵀ, D]] with the symmetric blocks A and D stored by
//! their six distinct entries, and the operations ABA needs on them written out in 3×3 blocks:
//! the joint column U = I S (a column of the 6×6 matrix for an axis-aligned joint), the rank-1
//! update I − U Uᵀ/D, the rotation about a coordinate axis and the change of origin.

use crate::motion::{Axis, AxisTransform, JointFrame};
use glam::{DMat3, DVec3};
use modex_lie::inertia::OriginInertia;
use modex_lie::{Mat6, Se3, Twist, Wrench};

/// A symmetric 3×3 matrix by its upper triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Sym3 {
    xx: f64,
    yy: f64,
    zz: f64,
    xy: f64,
    xz: f64,
    yz: f64,
}

impl Sym3 {
    const ZERO: Self = Self {
        xx: 0.0,
        yy: 0.0,
        zz: 0.0,
        xy: 0.0,
        xz: 0.0,
        yz: 0.0,
    };

    /// The symmetric part (M + Mᵀ)/2 of M (M itself when M is symmetric).
    #[inline(always)]
    pub(crate) fn from_mat(m: DMat3) -> Self {
        let e = |i: usize, j: usize| 0.5 * (m.col(j)[i] + m.col(i)[j]);
        Self {
            xx: m.x_axis.x,
            yy: m.y_axis.y,
            zz: m.z_axis.z,
            xy: e(0, 1),
            xz: e(0, 2),
            yz: e(1, 2),
        }
    }

    /// Both triangles.
    #[inline(always)]
    pub(crate) fn to_mat(self) -> DMat3 {
        DMat3::from_cols(self.col(0), self.col(1), self.col(2))
    }

    /// m I.
    #[inline(always)]
    fn diagonal(m: f64) -> Self {
        Self {
            xx: m,
            yy: m,
            zz: m,
            ..Self::ZERO
        }
    }

    /// Entry (i, j) for indices known at compile time after inlining.
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        match (i.min(j), i.max(j)) {
            (0, 0) => self.xx,
            (1, 1) => self.yy,
            (2, 2) => self.zz,
            (0, 1) => self.xy,
            (0, 2) => self.xz,
            _ => self.yz,
        }
    }

    /// The matrix whose upper-triangle entry (i, j) is f(i, j).
    #[inline(always)]
    fn from_fn(f: impl Fn(usize, usize) -> f64) -> Self {
        Self {
            xx: f(0, 0),
            yy: f(1, 1),
            zz: f(2, 2),
            xy: f(0, 1),
            xz: f(0, 2),
            yz: f(1, 2),
        }
    }

    /// Column (= row) i.
    #[inline(always)]
    pub(crate) fn col(&self, i: usize) -> DVec3 {
        DVec3::new(self.at(0, i), self.at(1, i), self.at(2, i))
    }

    /// S v.
    #[inline(always)]
    pub(crate) fn mul_vec(&self, v: DVec3) -> DVec3 {
        DVec3::new(
            self.xx * v.x + self.xy * v.y + self.xz * v.z,
            self.xy * v.x + self.yy * v.y + self.yz * v.z,
            self.xz * v.x + self.yz * v.y + self.zz * v.z,
        )
    }

    /// Sets row and column k to zero.
    #[inline(always)]
    fn clear_row_col(&mut self, k: usize) {
        match k {
            0 => (self.xx, self.xy, self.xz) = (0.0, 0.0, 0.0),
            1 => (self.xy, self.yy, self.yz) = (0.0, 0.0, 0.0),
            _ => (self.xz, self.yz, self.zz) = (0.0, 0.0, 0.0),
        }
    }

    /// S − u wᵀ for w parallel to u (so that the product is symmetric): six products.
    #[inline(always)]
    fn sub_outer(&self, u: DVec3, w: DVec3) -> Self {
        Self::from_fn(|i, j| self.at(i, j) - u[i] * w[j])
    }

    /// R S Rᵀ for the rotation by (c, s) = (cos θ, sin θ) in the coordinate plane (i, j)
    /// (e_i → c e_i + s e_j), given (c2, s2) = (cos 2θ, sin 2θ). The (i, j) block turns by the
    /// double angle (its mean is invariant); the two entries coupling k to it turn as a vector;
    /// S_kk is unchanged: ten products instead of the 54 of two 3×3 products.
    #[inline(always)]
    fn rotated_in_plane(
        &self,
        (i, j): (usize, usize),
        (c, s): (f64, f64),
        double: (f64, f64),
    ) -> Self {
        let k = 3 - i - j;
        let (ki, kj) = (self.at(k, i), self.at(k, j));
        let (ki, kj) = (c * ki - s * kj, s * ki + c * kj);
        let mut out = self.block_rotated_in_plane((i, j), double);
        out.set(k, k, self.at(k, k));
        out.set(k, i, ki);
        out.set(k, j, kj);
        out
    }

    /// Only the (i, j) block of [`Self::rotated_in_plane`], the rest zero: R S Rᵀ for an S
    /// whose row and column k are zero.
    #[inline(always)]
    fn block_rotated_in_plane(&self, (i, j): (usize, usize), (c2, s2): (f64, f64)) -> Self {
        let (a, b, e) = (self.at(i, i), self.at(j, j), self.at(i, j));
        let (mean, half_diff) = (0.5 * (a + b), 0.5 * (a - b));
        let mut out = Self::ZERO;
        out.set(i, i, mean + half_diff * c2 - e * s2);
        out.set(j, j, mean - half_diff * c2 + e * s2);
        out.set(i, j, half_diff * s2 + e * c2);
        out
    }

    /// Sets entry (i, j) and (j, i).
    #[inline(always)]
    fn set(&mut self, i: usize, j: usize, x: f64) {
        match (i.min(j), i.max(j)) {
            (0, 0) => self.xx = x,
            (1, 1) => self.yy = x,
            (2, 2) => self.zz = x,
            (0, 1) => self.xy = x,
            (0, 2) => self.xz = x,
            _ => self.yz = x,
        }
    }
}

impl std::ops::AddAssign for Sym3 {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.xx += o.xx;
        self.yy += o.yy;
        self.zz += o.zz;
        self.xy += o.xy;
        self.xz += o.xz;
        self.yz += o.yz;
    }
}

/// R M Rᵀ for the rotation of [`Sym3::rotated_in_plane`] and a 3×3 M with M e_k = 0 (which R
/// keeps, as it fixes e_k): rows i and j of columns i and j mix, then columns i and j
/// (20 products instead of the 54 of two 3×3 products).
#[inline(always)]
fn rotated_in_plane_zero_col(m: DMat3, (i, j): (usize, usize), (c, s): (f64, f64)) -> DMat3 {
    let mut a = m.to_cols_array_2d(); // a[col][row]
    for n in [i, j] {
        let (u, w) = (a[n][i], a[n][j]);
        a[n][i] = c * u - s * w;
        a[n][j] = s * u + c * w;
    }
    let (ci, cj) = (a[i], a[j]);
    for row in 0..3 {
        a[i][row] = c * ci[row] - s * cj[row];
        a[j][row] = s * ci[row] + c * cj[row];
    }
    DMat3::from_cols_array_2d(&a)
}

/// An articulated-body inertia [[A, B], [Bᵀ, D]] (symmetric 6×6 in (v, ω) order) as 3×3 blocks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia {
    /// Linear–linear block A.
    pub(crate) a: Sym3,
    /// Linear–angular block B.
    pub(crate) b: DMat3,
    /// Angular–angular block D.
    pub(crate) d: Sym3,
}

impl ArticulatedInertia {
    /// The zero inertia (not `Default`: glam's default 3×3 matrix is the identity).
    pub const ZERO: Self = Self {
        a: Sym3::ZERO,
        b: DMat3::ZERO,
        d: Sym3::ZERO,
    };

    /// From a rigid-body inertia in origin form: A = m I, B = −ĥ, D = Ī.
    #[must_use]
    #[inline(always)]
    pub fn from_rigid(i: &OriginInertia) -> Self {
        Self {
            a: Sym3::diagonal(i.mass),
            b: -modex_lie::hat(i.first_moment),
            d: Sym3::from_mat(i.inertia),
        }
    }

    /// The blocks (A, B, D).
    #[must_use]
    pub fn blocks(&self) -> (DMat3, DMat3, DMat3) {
        (self.a.to_mat(), self.b, self.d.to_mat())
    }

    /// The 6×6 matrix [[A, B], [Bᵀ, D]].
    #[must_use]
    pub fn matrix(&self) -> Mat6 {
        let (a, b, d) = self.blocks();
        Mat6::from_blocks(a, b, b.transpose(), d)
    }

    /// I ξ.
    #[inline(always)]
    #[must_use]
    pub fn apply(&self, xi: &Twist) -> Wrench {
        let bt_v = DVec3::new(
            self.b.x_axis.dot(xi.v),
            self.b.y_axis.dot(xi.v),
            self.b.z_axis.dot(xi.v),
        );
        Wrench::new(
            self.a.mul_vec(xi.v) + self.b * xi.w,
            bt_v + self.d.mul_vec(xi.w),
        )
    }

    /// Column m of the 6×6 matrix for a linear coordinate: I (e_m, 0) = (A e_m, Bᵀ e_m).
    #[inline(always)]
    fn linear_column(&self, m: usize) -> Wrench {
        Wrench::new(self.a.col(m), self.b.row(m))
    }

    /// Column m for an angular coordinate: I (0, e_m) = (B e_m, D e_m).
    #[inline(always)]
    fn angular_column(&self, m: usize) -> Wrench {
        Wrench::new(self.b.col(m), self.d.col(m))
    }

    /// U = I S for the joint's unit screw S = e_K: a column of the 6×6 matrix, no products.
    #[inline(always)]
    pub(crate) fn joint_column<A: Axis>(&self) -> Wrench {
        if A::PRISMATIC {
            self.linear_column(A::K)
        } else {
            self.angular_column(A::K)
        }
    }

    /// I^a c for a velocity product c = V × S q̇ of a joint of kind `A`
    /// ([`Axis::velocity_product`]) and an inertia that annihilates S (from
    /// [`Self::sub_rank_one`]): only the columns of c's possibly non-zero coordinates (four of
    /// six for a revolute joint, two for a prismatic one), and the S-component
    /// Sᵀ I^a c = (I^a S)ᵀ c = 0 is not formed.
    #[inline(always)]
    pub(crate) fn apply_velocity_product<A: Axis>(&self, c: &Twist) -> Wrench {
        let (i, j) = A::PLANE;
        let linear = self.linear_column(i) * c.v[i] + self.linear_column(j) * c.v[j];
        let mut f = if A::PRISMATIC {
            linear
        } else {
            linear + self.angular_column(i) * c.w[i] + self.angular_column(j) * c.w[j]
        };
        if A::PRISMATIC {
            f.f[A::K] = 0.0;
        } else {
            f.t[A::K] = 0.0;
        }
        f
    }

    /// I − U Uᵀ/D given U and w = U/D (21 products for the distinct entries). The result
    /// annihilates S (I^a S = U − U = 0): the row and column of e_K are set to exact zeros
    /// instead of being computed as round-off.
    #[inline(always)]
    pub(crate) fn sub_rank_one<A: Axis>(&self, u: &Wrench, w: &Wrench) -> Self {
        let outer = DMat3::from_cols(u.f * w.t.x, u.f * w.t.y, u.f * w.t.z);
        let mut r = Self {
            a: self.a.sub_outer(u.f, w.f),
            b: self.b - outer,
            d: self.d.sub_outer(u.t, w.t),
        };
        let k = A::K;
        if A::PRISMATIC {
            r.a.clear_row_col(k);
            r.b.col_mut(0)[k] = 0.0;
            r.b.col_mut(1)[k] = 0.0;
            r.b.col_mut(2)[k] = 0.0;
        } else {
            *r.b.col_mut(k) = DVec3::ZERO;
            r.d.clear_row_col(k);
        }
        r
    }

    /// Adds a rigid-body inertia: A += m I, B −= ĥ, D += Ī (no products).
    #[inline(always)]
    pub(crate) fn add_rigid(&mut self, i: &OriginInertia) {
        let m = i.mass;
        self.a.xx += m;
        self.a.yy += m;
        self.a.zz += m;
        self.b -= modex_lie::hat(i.first_moment);
        self.d += Sym3::from_mat(i.inertia);
    }

    /// The reduced inertia of a revolute joint about e_k (B e_k = 0 and D e_k = 0, see
    /// [`Self::sub_rank_one`]) conjugated by the joint's own rotation by (c, s) in the plane
    /// (i, j), which fixes e_k and so keeps these zeros: A turns as in
    /// [`Sym3::rotated_in_plane`], B's columns i and j and D's (i, j) block by the double
    /// angle (computed once for A and D).
    #[inline(always)]
    pub(crate) fn reduced_rotated_about_joint(
        &self,
        plane: (usize, usize),
        c: f64,
        s: f64,
    ) -> Self {
        let double = (c * c - s * s, 2.0 * s * c);
        Self {
            a: self.a.rotated_in_plane(plane, (c, s), double),
            b: rotated_in_plane_zero_col(self.b, plane, (c, s)),
            d: self.d.block_rotated_in_plane(plane, double),
        }
    }

    /// Each block conjugated by a general rotation R: R M Rᵀ.
    #[inline(always)]
    pub(crate) fn rotated(&self, r: &DMat3) -> Self {
        let rt = r.transpose();
        Self {
            a: Sym3::from_mat(*r * self.a.to_mat() * rt),
            b: *r * self.b * rt,
            d: Sym3::from_mat(*r * self.d.to_mat() * rt),
        }
    }

    /// Tᵀ I T for T = [[1, −p̂], [0, 1]]: the inertia about an origin at −p (the parent's,
    /// for p the child's origin in the parent, in axes already rotated to the parent's):
    /// A′ = A, B′ = B − A p̂, D′ = D − p̂ A p̂ + p̂ B − Bᵀ p̂ = D + p̂ B′ − Bᵀ p̂. Products with p̂
    /// are cross products (row r of M p̂ is r × p), and only D′'s distinct entries are formed.
    #[inline(always)]
    pub(crate) fn translated(&self, p: DVec3) -> Self {
        // A is symmetric, so its rows are its columns.
        let row = |r: usize| self.b.row(r) - self.a.col(r).cross(p);
        let b = DMat3::from_cols(row(0), row(1), row(2)).transpose();
        // (p̂ B′)_ij = (p × B′ e_j)_i and (Bᵀ p̂)_ij = (B e_i × p)_j.
        let pb = DMat3::from_cols(p.cross(b.x_axis), p.cross(b.y_axis), p.cross(b.z_axis));
        let bp = DMat3::from_cols(
            self.b.x_axis.cross(p),
            self.b.y_axis.cross(p),
            self.b.z_axis.cross(p),
        );
        Self {
            a: self.a,
            b,
            d: Sym3::from_fn(|i, j| self.d.at(i, j) + pb.col(j)[i] - bp.col(i)[j]),
        }
    }

    /// Expressed in the parent frame: Ad_{X⁻¹}ᵀ I Ad_{X⁻¹} for X = parent_from_child.
    #[inline]
    #[must_use]
    pub fn expressed_in_parent(&self, x: &Se3) -> Self {
        self.rotated(&x.rotation).translated(x.translation)
    }

    /// [`Self::expressed_in_parent`] for the reduced inertia I^a of a joint of kind `A` (from
    /// [`Self::sub_rank_one`]) and the joint's frame: rotate the blocks into the parent's axes
    /// (no rotation for a prismatic joint, the zero column kept for a revolute one), then move
    /// the origin by X's translation.
    #[inline(always)]
    pub(crate) fn reduced_in_parent_axis<X: ArticulatedFrame, A: Axis>(&self, x: &X) -> Self {
        x.rotate_reduced_axis::<A>(self).translated(x.translation())
    }

    /// In-place sum.
    #[inline(always)]
    pub fn add_assign(&mut self, o: &Self) {
        self.a += o.a;
        self.b += o.b;
        self.d += o.d;
    }
}

/// A joint frame that carries a reduced articulated inertia into its parent's axes (kept here,
/// beside the inertia, so the joint-frame code needs nothing of articulated inertias).
pub(crate) trait ArticulatedFrame: JointFrame {
    /// The blocks of the reduced articulated inertia I^a of a joint of kind `A` (one that
    /// annihilates S, from [`ArticulatedInertia::sub_rank_one`]) conjugated by R.
    fn rotate_reduced_axis<A: Axis>(&self, ia: &ArticulatedInertia) -> ArticulatedInertia;
}

impl ArticulatedFrame for AxisTransform {
    #[inline(always)]
    fn rotate_reduced_axis<A: Axis>(&self, ia: &ArticulatedInertia) -> ArticulatedInertia {
        if A::PRISMATIC {
            *ia
        } else {
            let (c, s) = self.cos_sin();
            ia.reduced_rotated_about_joint(A::PLANE, c, s)
        }
    }
}

impl ArticulatedFrame for Se3 {
    #[inline(always)]
    fn rotate_reduced_axis<A: Axis>(&self, ia: &ArticulatedInertia) -> ArticulatedInertia {
        ia.rotated(&self.rotation)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::{AxisTransform, Prismatic, Revolute};
    use modex_lie::inertia::SpatialInertia;

    /// A generic articulated inertia: a rigid body plus a rank-1 term (not a rigid inertia).
    fn sample() -> ArticulatedInertia {
        let body = SpatialInertia::cuboid(
            0.7,
            DVec3::new(0.03, -0.02, 0.11),
            DVec3::new(0.05, 0.07, 0.2),
        );
        let mut ia = ArticulatedInertia::ZERO;
        ia.add_rigid(&OriginInertia::from(&body));
        assert_eq!(
            ia,
            ArticulatedInertia::from_rigid(&OriginInertia::from(&body))
        );
        let u = Wrench::new(DVec3::new(0.1, 0.3, -0.2), DVec3::new(0.02, -0.05, 0.04));
        let uv = u.to_vec6();
        let mut m = ia.matrix();
        for r in 0..6 {
            for c in 0..6 {
                m.0[r][c] += 0.8 * uv.0[r] * uv.0[c];
            }
        }
        let (a, b, d) = (m.block(0, 0), m.block(0, 3), m.block(3, 3));
        ArticulatedInertia {
            a: Sym3::from_mat(a),
            b,
            d: Sym3::from_mat(d),
        }
    }

    fn max_diff(a: &Mat6, b: &Mat6) -> f64 {
        let mut m = 0.0_f64;
        for r in 0..6 {
            for c in 0..6 {
                m = m.max((a.0[r][c] - b.0[r][c]).abs());
            }
        }
        m
    }

    /// Every fast path of a joint kind against the 6×6 formulas.
    fn check_kind<A: Axis>() {
        let ia = sample();
        let name = format!("{:?}", A::MOTION);
        let s = crate::motion::twist(A::MOTION, 1.0);
        // U = I S, D = Sᵀ U.
        let u = ia.joint_column::<A>();
        assert_eq!(u, ia.apply(&s), "{name}");
        let d = A::project(&u);
        assert_eq!(d, crate::motion::project(A::MOTION, &u), "{name}");
        // I^a = I − U Uᵀ/D, which annihilates S.
        let reduced = ia.sub_rank_one::<A>(&u, &(u * (1.0 / d)));
        assert_eq!(reduced.apply(&s), Wrench::ZERO, "{name}");
        let uv = u.to_vec6();
        let mut want = ia.matrix();
        for r in 0..6 {
            for c in 0..6 {
                want.0[r][c] -= uv.0[r] * uv.0[c] / d;
            }
        }
        assert!(max_diff(&reduced.matrix(), &want) < 1e-15, "{name}");
        // I c for a velocity product, and V × S x.
        let v = Twist::new(DVec3::new(0.3, -0.7, 1.1), DVec3::new(-0.4, 0.9, 0.25));
        let c = A::velocity_product(&v, 1.3);
        assert_eq!(c, v.ad(&crate::motion::twist(A::MOTION, 1.3)), "{name}");
        let ic = reduced.apply_velocity_product::<A>(&c);
        assert!((ic - reduced.apply(&c)).norm() < 1e-15, "{name}");
        assert_eq!(
            A::add_screw(&v, 1.3),
            v + crate::motion::twist(A::MOTION, 1.3)
        );
        // Ad_{X⁻¹}ᵀ I Ad_{X⁻¹}, with both joint-frame representations.
        let placement = Se3::from_translation(DVec3::new(0.04, -0.07, 0.3));
        for q in [0.0, 0.4, -2.9] {
            let axis = <AxisTransform as JointFrame>::build_axis::<A>(&placement, q);
            let x = axis.to_se3();
            assert_eq!(axis.se3_axis::<A>(), x, "{name}");
            let general = <Se3 as JointFrame>::build_axis::<A>(&placement, q);
            assert!(general.rotation.abs_diff_eq(x.rotation, 1e-15), "{name}");
            assert!(
                general.translation.abs_diff_eq(x.translation, 1e-15),
                "{name}"
            );
            let ad = x.adjoint_inverse_matrix();
            let want = ad.transpose() * ia.matrix() * ad;
            let got = ia.expressed_in_parent(&x).matrix();
            assert!(
                max_diff(&got, &want) < 1e-14,
                "{name} {q}: {got:?} vs {want:?}"
            );
            let want = ad.transpose() * reduced.matrix() * ad;
            let fast = reduced.reduced_in_parent_axis::<AxisTransform, A>(&axis);
            let slow = reduced.reduced_in_parent_axis::<Se3, A>(&x);
            for got in [fast.matrix(), slow.matrix()] {
                assert!(
                    max_diff(&got, &want) < 1e-14,
                    "{name} {q}: {got:?} vs {want:?}"
                );
            }
            let xi = Twist::new(DVec3::new(0.2, 0.1, -0.5), DVec3::new(0.7, -0.3, 0.6));
            let f = Wrench::new(xi.v, xi.w);
            let a = crate::motion::inverse_act_axis::<AxisTransform, A>(&axis, &xi);
            assert!((a - x.adjoint_inverse_act(&xi)).norm() < 1e-15, "{name}");
            let w = crate::motion::act_wrench_axis::<AxisTransform, A>(&axis, &f);
            assert!((w - x.act_wrench(&f)).norm() < 1e-15, "{name}");
        }
    }

    #[test]
    fn joint_kind_fast_paths_match_the_six_by_six_formulas() {
        check_kind::<Prismatic<0>>();
        check_kind::<Prismatic<1>>();
        check_kind::<Prismatic<2>>();
        check_kind::<Revolute<0>>();
        check_kind::<Revolute<1>>();
        check_kind::<Revolute<2>>();
    }
}
