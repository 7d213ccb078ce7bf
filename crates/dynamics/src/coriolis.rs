//! The Christoffel-consistent Coriolis matrix C(q, q̇): C q̇ = h − φ and Ṁ − 2C skew-symmetric
//! (what passivity-based control needs; the same factorisation as Pinocchio's
//! `computeCoriolisMatrix`).
//!
//! With world-frame screws s_k, their rates ṡ_k = ad_{V_k} s_k and the body inertias I_i in
//! world coordinates, C = Σ_i J_iᵀ (I_i J̇_i + B_i J_i) with the skew-symmetric
//! B(V) = ½[(V×*) I − I (V×) + (I V)×̄*], where (f×̄*) v = v ×* f. Composites over the bodies
//! beyond each joint make it O(n²) with a dozen flops per entry.

use crate::crba::world_pass;
use crate::data::{CoriolisBlocks, Data};
use crate::error::DynamicsError;
use crate::rnea::check;
use glam::{DMat3, DVec3};
use modex_kinematics::Model;
use modex_lie::inertia::OriginInertia;
use modex_lie::{Twist, Wrench, hat};

impl CoriolisBlocks {
    #[inline(always)]
    pub(crate) fn new(i: &OriginInertia, v: &Twist) -> Self {
        let f = i.apply(v);
        let h = i.first_moment;
        let hw = h.cross(v.w);
        let mv = v.v * i.mass;
        let p = DMat3::from_cols(
            v.w.cross(i.inertia.x_axis),
            v.w.cross(i.inertia.y_axis),
            v.w.cross(i.inertia.z_axis),
        );
        let outer = |x: DVec3, y: DVec3| DMat3::from_cols(x * y.x, x * y.y, x * y.z);
        let d = DMat3::IDENTITY * (2.0 * h.dot(v.v)) - outer(h, v.v) - outer(v.v, h)
            + p
            + p.transpose()
            - hat(f.t);
        Self {
            a: (hw - mv - f.f) * 0.5,
            b: (mv - hw - f.f) * 0.5,
            d: d * 0.5,
        }
    }

    #[inline(always)]
    pub(crate) fn add(&self, o: &Self) -> Self {
        Self {
            a: self.a + o.a,
            b: self.b + o.b,
            d: self.d + o.d,
        }
    }

    /// B s.
    #[inline(always)]
    pub(crate) fn apply(&self, s: &Twist) -> Wrench {
        Wrench::new(self.a.cross(s.w), self.b.cross(s.v) + self.d * s.w)
    }

    /// Bᵀ s.
    #[inline(always)]
    pub(crate) fn transpose_apply(&self, s: &Twist) -> Wrench {
        Wrench::new(
            -self.b.cross(s.w),
            self.d.transpose() * s.w - self.a.cross(s.v),
        )
    }
}

/// Coriolis matrix C(q, q̇), n×n row-major. Writes `data.coriolis`.
pub fn coriolis_matrix<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    check(model, "q", q)?;
    check(model, "qd", qd)?;
    let n = model.nq();
    world_pass(model, data, q);
    // Spatial velocities, screw rates and per-body B(V) (world frame).
    let mut v = Twist::ZERO;
    for i in 0..n {
        let s = data.screw_world[i];
        v += s * qd[i];
        data.world_scratch[i] = (v, v.ad(&s));
        data.coriolis_blocks[i] = CoriolisBlocks::new(&data.composite[i], &v);
    }
    // Composites beyond each joint: I^c_i (origin form, in data.composite) and B^c_i.
    for i in (1..n).rev() {
        let (c, b) = (data.composite[i], data.coriolis_blocks[i]);
        data.composite[i - 1] = data.composite[i - 1].add(&c);
        data.coriolis_blocks[i - 1] = data.coriolis_blocks[i - 1].add(&b);
    }
    for k in 0..n {
        let (s_k, sdot_k) = (data.screw_world[k], data.world_scratch[k].1);
        // w_k = I^c_k ṡ_k + B^c_k s_k serves the entries C_jk with j ≤ k.
        let w = data.composite[k].apply(&sdot_k) + data.coriolis_blocks[k].apply(&s_k);
        for j in 0..=k {
            data.coriolis[j * n + k] = w.dot(&data.screw_world[j]);
        }
    }
    // For j > k: C_jk = (I^c_j s_j)·ṡ_k + (B^c_jᵀ s_j)·s_k.
    for j in 0..n {
        let s_j = data.screw_world[j];
        let a = data.composite[j].apply(&s_j);
        let b = data.coriolis_blocks[j].transpose_apply(&s_j);
        for k in 0..j {
            data.coriolis[j * n + k] =
                a.dot(&data.world_scratch[k].1) + b.dot(&data.screw_world[k]);
        }
    }
    Ok(&data.coriolis)
}
