//! Forward kinematics: the product of exponentials evaluated recursively,
//! g_st(q) = e^{ξ̂₁q₁} ⋯ e^{ξ̂ₙqₙ} g_st(0) (dissertation eq. 7, corrected), computed as the
//! equivalent chain of local transforms M_i e^{[S_i] q_i} specialised on axis-aligned joints.

use crate::error::KinematicsError;
use crate::model::{Data, JointMotion, Model};
use glam::{DMat3, DVec3};
use modex_lie::Se3;
use modex_lie::trig::{sin_cos, sin_cos_lanes};
use rayon::prelude::*;

/// world_from_joint_i = world_from_parent · parent_from_joint · e^{[S_i] q}, without general
/// 3×3 products: an axis-aligned joint rotates two columns or shifts the origin.
#[inline(always)]
pub fn step(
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
            let (s, c) = sin_cos(q);
            Se3::from_rotation_translation(DMat3::from_cols(x, y * c + z * s, z * c - y * s), p)
        }
        JointMotion::RevoluteY => {
            let (s, c) = sin_cos(q);
            Se3::from_rotation_translation(DMat3::from_cols(x * c - z * s, y, x * s + z * c), p)
        }
        JointMotion::RevoluteZ => {
            let (s, c) = sin_cos(q);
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

/// Rows of configurations evaluated together by [`tool_positions`] (one SIMD-friendly batch).
const LANES: usize = 8;

/// Tool positions of `LANES` configurations at once, in structure-of-arrays form so the
/// compiler vectorises across configurations. Same operations, same order as [`chain`]:
/// the result equals the scalar FK bit for bit.
#[inline(always)]
fn tool_positions_lanes(model: &Model, rows: &[f64], n: usize, out: &mut [DVec3]) {
    type L = [f64; LANES];
    let b = &model.world_from_base;
    let splat = |v: f64| -> L { [v; LANES] };
    let mut x: [L; 3] = [
        splat(b.rotation.x_axis.x),
        splat(b.rotation.x_axis.y),
        splat(b.rotation.x_axis.z),
    ];
    let mut y: [L; 3] = [
        splat(b.rotation.y_axis.x),
        splat(b.rotation.y_axis.y),
        splat(b.rotation.y_axis.z),
    ];
    let mut z: [L; 3] = [
        splat(b.rotation.z_axis.x),
        splat(b.rotation.z_axis.y),
        splat(b.rotation.z_axis.z),
    ];
    let mut p: [L; 3] = [
        splat(b.translation.x),
        splat(b.translation.y),
        splat(b.translation.z),
    ];
    let translate = |p: &mut [L; 3], x: &[L; 3], y: &[L; 3], z: &[L; 3], t: DVec3| {
        for a in 0..3 {
            for l in 0..LANES {
                p[a][l] += x[a][l] * t.x + y[a][l] * t.y + z[a][l] * t.z;
            }
        }
    };
    for (ji, j) in model.joints.iter().enumerate() {
        if model.translation_placements {
            translate(&mut p, &x, &y, &z, j.parent_from_joint.translation);
        } else {
            // General placements: compose lane by lane through Se3 (rare for modular chains).
            for l in 0..LANES {
                let g = Se3::from_rotation_translation(
                    DMat3::from_cols(
                        DVec3::new(x[0][l], x[1][l], x[2][l]),
                        DVec3::new(y[0][l], y[1][l], y[2][l]),
                        DVec3::new(z[0][l], z[1][l], z[2][l]),
                    ),
                    DVec3::new(p[0][l], p[1][l], p[2][l]),
                ) * j.parent_from_joint;
                for a in 0..3 {
                    x[a][l] = g.rotation.x_axis[a];
                    y[a][l] = g.rotation.y_axis[a];
                    z[a][l] = g.rotation.z_axis[a];
                    p[a][l] = g.translation[a];
                }
            }
        }
        let q: L = std::array::from_fn(|l| rows[l * n + ji]);
        let rotate = |u: &mut [L; 3], v: &mut [L; 3], s: &L, c: &L| {
            // (u, v) ← (u c + v s, v c − u s)
            for a in 0..3 {
                for l in 0..LANES {
                    let (ua, va) = (u[a][l], v[a][l]);
                    u[a][l] = ua * c[l] + va * s[l];
                    v[a][l] = va * c[l] - ua * s[l];
                }
            }
        };
        match j.motion {
            JointMotion::RevoluteX => {
                let (s, c) = sin_cos_lanes(&q);
                rotate(&mut y, &mut z, &s, &c);
            }
            JointMotion::RevoluteY => {
                let (s, c) = sin_cos_lanes(&q);
                rotate(&mut z, &mut x, &s, &c);
            }
            JointMotion::RevoluteZ => {
                let (s, c) = sin_cos_lanes(&q);
                rotate(&mut x, &mut y, &s, &c);
            }
            JointMotion::PrismaticX | JointMotion::PrismaticY | JointMotion::PrismaticZ => {
                let axis = match j.motion {
                    JointMotion::PrismaticX => &x,
                    JointMotion::PrismaticY => &y,
                    _ => &z,
                };
                for a in 0..3 {
                    for l in 0..LANES {
                        p[a][l] += axis[a][l] * q[l];
                    }
                }
            }
        }
    }
    translate(&mut p, &x, &y, &z, model.last_from_tool.translation);
    for (l, o) in out.iter_mut().enumerate() {
        *o = DVec3::new(p[0][l], p[1][l], p[2][l]);
    }
}

/// Tool-tip positions of many configurations, in parallel: `qs` holds one configuration per
/// row (row-major, `out.len()` rows of n values). Rows are independent, so the result does not
/// depend on the number of threads, and each equals `tool_pose(model, row).translation`.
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
    if n == 0 {
        out.fill(
            model
                .world_from_base
                .transform_point(model.last_from_tool.translation),
        );
        return Ok(());
    }
    const ROWS: usize = 4096;
    out.par_chunks_mut(ROWS)
        .zip(qs.par_chunks(ROWS * n))
        .for_each(|(o, q)| {
            let mut o_lanes = o.chunks_exact_mut(LANES);
            let mut q_lanes = q.chunks_exact(LANES * n);
            for (ol, ql) in (&mut o_lanes).zip(&mut q_lanes) {
                tool_positions_lanes(model, ql, n, ol);
            }
            for (pos, row) in o_lanes
                .into_remainder()
                .iter_mut()
                .zip(q_lanes.remainder().chunks_exact(n))
            {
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
