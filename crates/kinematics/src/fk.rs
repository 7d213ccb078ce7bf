//! Forward kinematics: the product of exponentials evaluated recursively,
//! g_st(q) = e^{ξ̂₁q₁} ⋯ e^{ξ̂ₙqₙ} g_st(0) (dissertation eq. 7, corrected), computed as the
//! equivalent chain of local transforms M_i e^{[S_i] q_i} specialised on axis-aligned joints.

use crate::error::KinematicsError;
use crate::model::{Data, JointMotion, Model};
use glam::{DMat3, DVec3};
use modex_lie::Se3;
use rayon::prelude::*;

/// world_from_joint_i = world_from_parent · parent_from_joint · e^{[S_i] q}, without general
/// 3×3 products: an axis-aligned joint rotates two columns or shifts the origin.
#[inline(always)]
pub(crate) fn step(
    parent: &Se3,
    placement: &Se3,
    translation_only: bool,
    motion: JointMotion,
    q: f64,
) -> Se3 {
    let (r, p) = if translation_only {
        (
            parent.rotation,
            parent.rotation * placement.translation + parent.translation,
        )
    } else {
        let g = *parent * *placement;
        (g.rotation, g.translation)
    };
    apply_motion(r, p, motion, q)
}

#[inline(always)]
fn apply_motion(r: DMat3, p: DVec3, motion: JointMotion, q: f64) -> Se3 {
    let (x, y, z) = (r.x_axis, r.y_axis, r.z_axis);
    match motion {
        JointMotion::RevoluteX => {
            let (s, c) = q.sin_cos();
            Se3::from_rotation_translation(DMat3::from_cols(x, y * c + z * s, z * c - y * s), p)
        }
        JointMotion::RevoluteY => {
            let (s, c) = q.sin_cos();
            Se3::from_rotation_translation(DMat3::from_cols(x * c - z * s, y, x * s + z * c), p)
        }
        JointMotion::RevoluteZ => {
            let (s, c) = q.sin_cos();
            Se3::from_rotation_translation(DMat3::from_cols(x * c + y * s, y * c - x * s, z), p)
        }
        JointMotion::PrismaticX => Se3::from_rotation_translation(r, p + x * q),
        JointMotion::PrismaticY => Se3::from_rotation_translation(r, p + y * q),
        JointMotion::PrismaticZ => Se3::from_rotation_translation(r, p + z * q),
    }
}

#[inline(always)]
fn chain<F: FnMut(usize, &Se3)>(model: &Model, q: &[f64], mut visit: F) -> Se3 {
    let mut g = model.world_from_base;
    let t = model.translation_placements;
    for (i, (j, &qi)) in model.joints.iter().zip(q).enumerate() {
        g = step(&g, &j.parent_from_joint, t, j.motion, qi);
        visit(i, &g);
    }
    g * model.last_from_tool
}

/// Forward kinematics: writes every joint frame (`data.world_from_joint`) and the tool pose
/// (`data.world_from_tool`), and returns the tool pose g_st(q).
pub fn forward_kinematics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d Se3, KinematicsError> {
    model.check_joint_vector("q", q)?;
    let frames = &mut data.world_from_joint;
    data.world_from_tool = chain(model, q, |i, g| frames[i] = *g);
    Ok(&data.world_from_tool)
}

/// The tool pose g_st(q) alone: no buffers, nothing stored.
pub fn tool_pose(model: &Model, q: &[f64]) -> Result<Se3, KinematicsError> {
    model.check_joint_vector("q", q)?;
    Ok(chain(model, q, |_, _| {}))
}

/// Tool-tip positions of many configurations, in parallel: `qs` holds one configuration per
/// row (row-major, `out.len()` rows of n values). Rows are independent, so the result does not
/// depend on the number of threads.
pub fn tool_positions(model: &Model, qs: &[f64], out: &mut [DVec3]) -> Result<(), KinematicsError> {
    let n = model.nq();
    if qs.len() != out.len() * n {
        return Err(KinematicsError::DimensionMismatch {
            what: "qs (rows × nq)",
            expected: out.len() * n,
            got: qs.len(),
        });
    }
    if let Some((index, &value)) = qs.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(KinematicsError::NotFinite {
            what: "qs",
            index,
            value,
        });
    }
    const ROWS: usize = 4096;
    out.par_chunks_mut(ROWS)
        .zip(qs.par_chunks(ROWS * n.max(1)))
        .for_each(|(o, q)| {
            for (pos, row) in o.iter_mut().zip(q.chunks_exact(n.max(1))) {
                *pos = chain(model, row, |_, _| {}).translation;
            }
        });
    Ok(())
}

/// Pose of a point of body `body` given in that body's frame, from the frames of the last
/// [`forward_kinematics`].
pub fn body_point(
    model: &Model,
    data: &Data,
    body: Option<usize>,
    local: DVec3,
) -> Result<DVec3, KinematicsError> {
    match body {
        None => Ok(model.world_from_base.transform_point(local)),
        Some(b) if b < model.nq() => Ok(data.world_from_joint[b].transform_point(local)),
        Some(b) => Err(KinematicsError::IndexOutOfRange {
            what: "body",
            index: b,
            len: model.nq(),
        }),
    }
}
