//! Jacobians: spatial (dissertation eq. 15), body, tip (hybrid) and point Jacobians.

use crate::error::KinematicsError;
use crate::fk::forward_kinematics;
use crate::model::{Data, JointMotion, Model};
use glam::DVec3;
use modex_lie::{Se3, Twist};

/// Column i of the spatial Jacobian from joint frame i: Ad_{world_from_joint_i} S_i.
#[inline(always)]
#[must_use]
pub fn space_column(frame: &Se3, motion: JointMotion) -> Twist {
    let r = frame.rotation;
    let p = frame.translation;
    match motion {
        JointMotion::RevoluteX => Twist::new(p.cross(r.x_axis), r.x_axis),
        JointMotion::RevoluteY => Twist::new(p.cross(r.y_axis), r.y_axis),
        JointMotion::RevoluteZ => Twist::new(p.cross(r.z_axis), r.z_axis),
        JointMotion::PrismaticX => Twist::new(r.x_axis, DVec3::ZERO),
        JointMotion::PrismaticY => Twist::new(r.y_axis, DVec3::ZERO),
        JointMotion::PrismaticZ => Twist::new(r.z_axis, DVec3::ZERO),
    }
}

/// Spatial Jacobian J_s(q) = [ξ'_1 … ξ'_n], ξ'_i = Ad_{e^{ξ̂₁q₁}⋯e^{ξ̂_{i−1}q_{i−1}}} ξ_i
/// (dissertation eq. 15): maps q̇ to the spatial twist (v_s, ω_s) of the tool. Runs
/// [`forward_kinematics`] first; writes `data.jacobian_space`.
pub fn jacobian_space<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d [Twist], KinematicsError> {
    forward_kinematics(model, data, q)?;
    Ok(jacobian_space_from_frames(model, data))
}

/// The spatial Jacobian from the frames already in `data` (after [`forward_kinematics`]).
pub fn jacobian_space_from_frames<'d>(model: &Model, data: &'d mut Data) -> &'d [Twist] {
    for ((col, frame), j) in data
        .jacobian_space
        .iter_mut()
        .zip(&data.world_from_joint)
        .zip(&model.joints)
    {
        *col = space_column(frame, j.motion);
    }
    &data.jacobian_space
}

/// Body Jacobian J_b = Ad_{g_st}⁻¹ J_s: the tool's body twist, in the tool frame.
/// Writes `data.jacobian_space` and `data.jacobian_body`.
pub fn jacobian_body<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d [Twist], KinematicsError> {
    jacobian_space(model, data, q)?;
    let g = data.world_from_tool;
    for (b, s) in data.jacobian_body.iter_mut().zip(&data.jacobian_space) {
        *b = g.adjoint_inverse_act(s);
    }
    Ok(&data.jacobian_body)
}

/// Tip (hybrid) Jacobian J_t = [[I, −p̂_t], [0, I]] J_s: maps q̇ to (ṗ_t, ω_s), the tool-tip
/// velocity and the angular velocity, both in world axes (SPEC §2.3).
/// Writes `data.jacobian_space` and `data.jacobian_tip`.
pub fn jacobian_tip<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d [Twist], KinematicsError> {
    jacobian_space(model, data, q)?;
    Ok(jacobian_tip_from_space(data))
}

/// The tip Jacobian from `data.jacobian_space` and `data.world_from_tool`.
pub fn jacobian_tip_from_space(data: &mut Data) -> &[Twist] {
    let p = data.world_from_tool.translation;
    for (t, s) in data.jacobian_tip.iter_mut().zip(&data.jacobian_space) {
        *t = Twist::new(s.v + s.w.cross(p), s.w);
    }
    &data.jacobian_tip
}

/// Point Jacobian J_p(x) = [J_s,v − x̂ J_s,ω] for the world point `point` moving with body
/// `body`: column i is the point's velocity per unit q̇_i, zero for joints after `body`
/// (SPEC §2.3). Uses the frames of the last [`forward_kinematics`]; writes `data.jacobian_point`.
pub fn jacobian_point<'d>(
    model: &Model,
    data: &'d mut Data,
    body: usize,
    point: DVec3,
) -> Result<&'d [DVec3], KinematicsError> {
    if body >= model.nq() {
        return Err(KinematicsError::IndexOutOfRange {
            what: "body",
            index: body,
            len: model.nq(),
        });
    }
    if !point.is_finite() {
        return Err(KinematicsError::NotFinite {
            what: "point",
            index: 0,
            value: f64::NAN,
        });
    }
    for (i, (col, (frame, j))) in data
        .jacobian_point
        .iter_mut()
        .zip(data.world_from_joint.iter().zip(&model.joints))
        .enumerate()
    {
        *col = if i > body {
            DVec3::ZERO
        } else {
            let s = space_column(frame, j.motion);
            s.v + s.w.cross(point)
        };
    }
    Ok(&data.jacobian_point)
}

/// A Jacobian (list of columns) as 6 rows of n values, rows ordered (v, ω).
#[must_use]
pub fn to_rows(columns: &[Twist]) -> [Vec<f64>; 6] {
    std::array::from_fn(|r| columns.iter().map(|c| c.to_vec6().0[r]).collect())
}
