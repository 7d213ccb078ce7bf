//! Articulated-body algorithm: forward dynamics q̈ = M⁻¹(τ − h) in O(n) (Featherstone), body
//! frames, (v, ω) order, exploiting the one-coordinate motion subspaces of module joints.

use crate::data::{ArticulatedInertia, Data};
use crate::error::DynamicsError;
use crate::motion::{self, AxisTransform, JointFrame};
use crate::rnea::{base_acceleration, check};
use glam::{DMat3, DVec3};
use modex_kinematics::Model;
use modex_lie::Se3;

#[inline(always)]
fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// Forward dynamics q̈ for (q, q̇, τ). Writes `data.qdd` (and `data.velocity`,
/// `data.acceleration`).
pub fn aba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    check(model, "q", q)?;
    check(model, "qd", qd)?;
    check(model, "tau", tau)?;
    if model.translation_placements {
        aba_with::<AxisTransform>(model, data, q, qd, tau)?;
    } else {
        aba_with::<Se3>(model, data, q, qd, tau)?;
    }
    Ok(&data.qdd)
}

#[inline(always)]
fn aba_with<X: JointFrame>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<(), DynamicsError> {
    let n = model.nq();
    // Pass 1: frames, velocities, velocity-product accelerations c_i, rigid inertias and biases.
    let mut v_parent = modex_lie::Twist::ZERO;
    for (i, j) in model.joints.iter().enumerate() {
        let x = X::build(&j.parent_from_joint, j.motion, q[i]);
        x.store(data, i);
        let sqd = motion::twist(j.motion, qd[i]);
        let v = x.inverse_act(&v_parent) + sqd;
        data.velocity[i] = v;
        data.acceleration[i] = v.ad(&sqd);
        let inertia = &data.body_inertia[i];
        data.articulated[i] = ArticulatedInertia::from_rigid(inertia);
        data.bias[i] = -v.ad_dual(&inertia.apply(&v));
        v_parent = v;
    }
    // Pass 2: articulated inertias and bias forces, tip to base.
    for i in (0..n).rev() {
        let m = model.joints[i].motion;
        let ia = data.articulated[i];
        let u_col = ia.apply(&motion::twist(m, 1.0));
        let d = motion::project(m, &u_col);
        if !(d > 0.0) || !d.is_finite() {
            return Err(DynamicsError::NotPositiveDefinite { pivot: i, value: d });
        }
        let u = tau[i] - motion::project(m, &data.bias[i]);
        data.u_col[i] = u_col;
        data.d_u[i] = (d, u);
        if i > 0 {
            let inv_d = 1.0 / d;
            let reduced = ArticulatedInertia {
                a: ia.a - outer(u_col.f, u_col.f) * inv_d,
                b: ia.b - outer(u_col.f, u_col.t) * inv_d,
                d: ia.d - outer(u_col.t, u_col.t) * inv_d,
            };
            let c = data.acceleration[i];
            let pa = data.bias[i] + reduced.apply(&c) + u_col * (u * inv_d);
            let x = X::load(data, i);
            let moved = reduced.expressed_in_parent_with(&x);
            data.articulated[i - 1].add_assign(&moved);
            let moved_bias = x.act_wrench(&pa);
            data.bias[i - 1] += moved_bias;
        }
    }
    // Pass 3: accelerations, base to tip.
    let mut a_parent = base_acceleration(model, true);
    for i in 0..n {
        let m = model.joints[i].motion;
        let x = X::load(data, i);
        data.parent_from_joint[i] = x.se3();
        let a = x.inverse_act(&a_parent) + data.acceleration[i];
        let (d, u) = data.d_u[i];
        let qdd = (u - data.u_col[i].dot(&a)) / d;
        data.qdd[i] = qdd;
        let a = a + motion::twist(m, qdd);
        data.acceleration[i] = a;
        a_parent = a;
    }
    Ok(())
}
