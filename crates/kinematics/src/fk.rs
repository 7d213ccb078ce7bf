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

/// (a, b) ← (c a − s b, s a + c b) lane by lane: the rotation by q in the (a, b) plane.
#[inline(always)]
fn rotate_lanes<const A: usize, const B: usize>(v: &mut [[f64; LANES]; 3], q: &[f64; LANES]) {
    let (s, c) = sin_cos_lanes(q);
    for l in 0..LANES {
        let (va, vb) = (v[A][l], v[B][l]);
        v[A][l] = c[l] * va - s[l] * vb;
        v[B][l] = s[l] * va + c[l] * vb;
    }
}

/// v ← R v + p lane by lane (v + p when `rotate` is false: a translation-only placement).
#[inline(always)]
fn place_lanes(v: &mut [[f64; LANES]; 3], g: &Se3, rotate: bool) {
    let (r, p) = (g.rotation, g.translation);
    for l in 0..LANES {
        let (x, y, z) = (v[0][l], v[1][l], v[2][l]);
        if rotate {
            v[0][l] = r.x_axis.x * x + r.y_axis.x * y + r.z_axis.x * z + p.x;
            v[1][l] = r.x_axis.y * x + r.y_axis.y * y + r.z_axis.y * z + p.y;
            v[2][l] = r.x_axis.z * x + r.y_axis.z * y + r.z_axis.z * z + p.z;
        } else {
            v[0][l] = x + p.x;
            v[1][l] = y + p.y;
            v[2][l] = z + p.z;
        }
    }
}

/// Tool positions of `LANES` configurations at once, by the backward recursion
/// v ← M_i e^{[S_i] q_i} v from the tool point to the base: only the point is carried, never a
/// rotation matrix, so a revolute joint costs a plane rotation of one vector (4 products) where
/// the forward chain rotates two matrix columns (12). Structure-of-arrays lanes so the compiler
/// vectorises across configurations.
#[inline(always)]
fn tool_positions_lanes(model: &Model, rows: &[f64], n: usize, out: &mut [DVec3]) {
    type L = [f64; LANES];
    let t = model.last_from_tool.translation;
    let mut v: [L; 3] = [[t.x; LANES], [t.y; LANES], [t.z; LANES]];
    let rotated_placements = !model.translation_placements;
    for (ji, j) in model.joints.iter().enumerate().rev() {
        // A plain loop, not `array::from_fn`: that one is not always inlined, and out of line
        // it runs at the baseline width.
        let mut q: L = [0.0; LANES];
        for (l, ql) in q.iter_mut().enumerate() {
            *ql = rows[l * n + ji];
        }
        match j.motion {
            JointMotion::RevoluteX => rotate_lanes::<1, 2>(&mut v, &q),
            // R_y rotates the (z, x) plane.
            JointMotion::RevoluteY => rotate_lanes::<2, 0>(&mut v, &q),
            JointMotion::RevoluteZ => rotate_lanes::<0, 1>(&mut v, &q),
            JointMotion::PrismaticX | JointMotion::PrismaticY | JointMotion::PrismaticZ => {
                let a = match j.motion {
                    JointMotion::PrismaticX => 0,
                    JointMotion::PrismaticY => 1,
                    _ => 2,
                };
                for l in 0..LANES {
                    v[a][l] += q[l];
                }
            }
        }
        place_lanes(&mut v, &j.parent_from_joint, rotated_placements);
    }
    place_lanes(&mut v, &model.world_from_base, true);
    for (l, o) in out.iter_mut().enumerate() {
        *o = DVec3::new(v[0][l], v[1][l], v[2][l]);
    }
}

/// Tool-tip positions of many configurations, in parallel: `qs` holds one configuration per
/// row (row-major, `out.len()` rows of n values). Each row goes through the same backward
/// recursion (a short last batch is padded), so a row's result depends on that row alone, not
/// on its neighbours or the number of threads; it agrees with `tool_pose(model, row).translation`
/// to rounding (the operations differ in order).
pub fn tool_positions(model: &Model, qs: &[f64], out: &mut [DVec3]) -> Result<(), KinematicsError> {
    let n = model.nq();
    if qs.len() != out.len() * n {
        return Err(KinematicsError::DimensionMismatch {
            what: "qs (rows × nq)",
            expected: out.len() * n,
            got: qs.len(),
        });
    }
    // An OR over the exponent fields first (it vectorises, a search does not); the search
    // only runs to name the culprit.
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let any_non_finite = qs.iter().fold(0u64, |acc, v| {
        acc | u64::from(v.to_bits() & EXPONENT == EXPONENT)
    });
    if any_non_finite != 0
        && let Some((index, &value)) = qs.iter().enumerate().find(|(_, v)| !v.is_finite())
    {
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
        .for_each(|(o, q)| positions_chunk(model, q, n, o));
    Ok(())
}

crate::simd::widest_fn! {
/// Tool positions of the rows of `q` (n values each) into `o`, `LANES` rows at a time; a
/// short last batch is padded with copies of its last row, and the padding discarded.
fn positions_chunk / positions_chunk_baseline(model: &Model, q: &[f64], n: usize, o: &mut [DVec3]) {
    let mut o_lanes = o.chunks_exact_mut(LANES);
    let mut q_lanes = q.chunks_exact(LANES * n);
    for (ol, ql) in (&mut o_lanes).zip(&mut q_lanes) {
        tool_positions_lanes(model, ql, n, ol);
    }
    let (o_rest, q_rest) = (o_lanes.into_remainder(), q_lanes.remainder());
    if !o_rest.is_empty() {
        // (One small buffer per call at most: only the last chunk has a remainder.)
        let mut buf = vec![0.0; LANES * n];
        for (l, row) in buf.chunks_exact_mut(n).enumerate() {
            let src = l.min(o_rest.len() - 1);
            row.copy_from_slice(&q_rest[src * n..(src + 1) * n]);
        }
        let mut lanes = [DVec3::ZERO; LANES];
        tool_positions_lanes(model, &buf, n, &mut lanes);
        o_rest.copy_from_slice(&lanes[..o_rest.len()]);
    }
}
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The widest build of the batch this CPU runs (AVX-512 or AVX2) gives the baseline
    /// build's bits.
    #[test]
    fn the_wide_batch_equals_the_baseline_batch() {
        let model = crate::dissertation_7dof();
        let n = model.nq();
        let rows = 1003;
        let q: Vec<f64> = (0..rows * n)
            .map(|i| ((i * 7919) % 6283) as f64 / 1000.0 - 3.1)
            .collect();
        let mut base = vec![DVec3::ZERO; rows];
        positions_chunk_baseline(&model, &q, n, &mut base);
        let mut wide = vec![DVec3::ZERO; rows];
        positions_chunk(&model, &q, n, &mut wide);
        assert_eq!(base, wide);
    }
}
