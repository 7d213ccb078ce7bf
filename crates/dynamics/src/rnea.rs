//! Recursive Newton–Euler on SE(3) (dissertation eqs. 35–37 as corrected in SPEC §2.7;
//! Park–Bobrow–Ploen), in body frames and (v, ω) order.

use crate::data::Data;
use crate::error::DynamicsError;
use crate::motion::{self, AxisTransform, JointFrame};
use modex_kinematics::Model;
use modex_lie::{Se3, Twist, Wrench};

/// The base acceleration V̇₀ = (−g, 0) in the base frame: gravity as a fictitious upward
/// acceleration of the base (SPEC D2.15: V̇₀ = 0 would make the gravity term vanish).
#[inline]
pub(crate) fn base_acceleration(model: &Model, with_gravity: bool) -> Twist {
    if with_gravity {
        Twist::new(
            -(model.world_from_base.rotation.transpose() * model.gravity),
            glam::DVec3::ZERO,
        )
    } else {
        Twist::ZERO
    }
}

pub(crate) fn check(model: &Model, what: &'static str, x: &[f64]) -> Result<(), DynamicsError> {
    Ok(model.check_joint_vector(what, x)?)
}

/// Forward pass: f_{i−1,i}, V_i, V̇_i and the body wrench balance J_i V̇_i − ad*_{V_i} J_i V_i.
#[inline(always)]
fn forward_pass_with<X: JointFrame, const VEL: bool, const ACC: bool>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    a0: Twist,
) {
    let mut v_parent = Twist::ZERO;
    let mut a_parent = a0;
    for (i, j) in model.joints.iter().enumerate() {
        let x = X::build(&j.parent_from_joint, j.motion, q[i]);
        x.store(data, i);
        let inertia = &data.body_inertia[i];
        // Without velocities (gravity, mass-matrix columns) the twist and its products vanish.
        let (v, a, f) = if VEL {
            let sqd = motion::twist(j.motion, qd[i]);
            let v = x.inverse_act(&v_parent) + sqd;
            let mut a = x.inverse_act(&a_parent) + v.ad(&sqd);
            if ACC {
                a += motion::twist(j.motion, qdd[i]);
            }
            (v, a, inertia.apply(&a) - v.ad_dual(&inertia.apply(&v)))
        } else {
            let mut a = x.inverse_act(&a_parent);
            if ACC {
                a += motion::twist(j.motion, qdd[i]);
            }
            (Twist::ZERO, a, inertia.apply(&a))
        };
        data.wrench[i] = f;
        data.velocity[i] = v;
        data.acceleration[i] = a;
        v_parent = v;
        a_parent = a;
    }
}

/// Backward pass: F_i += Ad*_{f⁻¹_{i,i+1}} F_{i+1}, τ_i = S_iᵀ F_i; also writes the
/// `parent_from_joint` frames for the caller.
#[inline(always)]
fn backward_pass_with<X: JointFrame>(model: &Model, data: &mut Data) {
    for i in (0..model.nq()).rev() {
        let f = data.wrench[i];
        data.tau[i] = motion::project(model.joints[i].motion, &f);
        let x = X::load(data, i);
        if i > 0 {
            let moved = x.act_wrench(&f);
            data.wrench[i - 1] += moved;
        }
        data.parent_from_joint[i] = x.se3();
    }
}

/// The forward pass with the joint-frame representation chosen for the model; `None`
/// velocities or accelerations are zero and their terms are skipped at compile time.
#[inline(always)]
pub(crate) fn forward_pass(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    a0: Twist,
) {
    macro_rules! go {
        ($x:ty) => {
            match (qd, qdd) {
                (Some(v), Some(a)) => forward_pass_with::<$x, true, true>(model, data, q, v, a, a0),
                (Some(v), None) => forward_pass_with::<$x, true, false>(model, data, q, v, &[], a0),
                (None, Some(a)) => forward_pass_with::<$x, false, true>(model, data, q, &[], a, a0),
                (None, None) => forward_pass_with::<$x, false, false>(model, data, q, &[], &[], a0),
            }
        };
    }
    if model.translation_placements {
        go!(AxisTransform)
    } else {
        go!(Se3)
    }
}

/// The backward pass matching [`forward_pass`].
#[inline(always)]
pub(crate) fn backward_pass(model: &Model, data: &mut Data) {
    if model.translation_placements {
        backward_pass_with::<AxisTransform>(model, data);
    } else {
        backward_pass_with::<Se3>(model, data);
    }
}

/// The shared body of every RNEA variant: checks the inputs once, runs both passes.
fn inverse_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    with_gravity: bool,
    tool_wrench: Option<&Wrench>,
) -> Result<&'d [f64], DynamicsError> {
    check(model, "q", q)?;
    for (what, x) in [("qd", qd), ("qdd", qdd)] {
        if let Some(x) = x {
            check(model, what, x)?;
        }
    }
    if let Some(w) = tool_wrench
        && let Some((index, &value)) = w
            .to_vec6()
            .0
            .iter()
            .enumerate()
            .find(|(_, v)| !v.is_finite())
    {
        return Err(modex_kinematics::KinematicsError::NotFinite {
            what: "tool_wrench",
            index,
            value,
        }
        .into());
    }
    forward_pass(
        model,
        data,
        q,
        qd,
        qdd,
        base_acceleration(model, with_gravity),
    );
    if let (Some(w), Some(last)) = (tool_wrench, data.wrench.last_mut()) {
        *last += model.last_from_tool.act_wrench(w);
    }
    backward_pass(model, data);
    Ok(&data.tau)
}

/// Inverse dynamics τ = M(q)q̈ + C(q, q̇)q̇ + φ(q) by the recursive Newton–Euler algorithm.
/// Writes `data.tau` (and the frames, twists, accelerations and wrenches).
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    inverse_dynamics(model, data, q, Some(qd), Some(qdd), true, None)
}

/// [`rnea`] with an external wrench F_{n+1} that the tool exerts on the environment, given in
/// the tool frame (dissertation eq. 39's J_tᵀ F_t term).
pub fn rnea_with_tool_wrench<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tool_wrench: &Wrench,
) -> Result<&'d [f64], DynamicsError> {
    inverse_dynamics(model, data, q, Some(qd), Some(qdd), true, Some(tool_wrench))
}

/// Nonlinear effects h(q, q̇) = C(q, q̇)q̇ + φ(q) = RNEA(q, q̇, 0). Writes `data.tau`.
pub fn nonlinear_effects<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    inverse_dynamics(model, data, q, Some(qd), None, true, None)
}

/// Generalized gravity φ(q) = RNEA(q, 0, 0) (the static torques). Writes `data.tau`.
pub fn generalized_gravity<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    inverse_dynamics(model, data, q, None, None, true, None)
}

/// RNEA without gravity (V̇₀ = 0): M(q)q̈ + C(q, q̇)q̇. Writes `data.tau`.
pub fn rnea_without_gravity<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    inverse_dynamics(model, data, q, Some(qd), Some(qdd), false, None)
}
