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
    if let Some(index) = modex_lie::finite::first_non_finite(qs) {
        return Err(KinematicsError::NotFinite {
            what: "qs",
            index,
            value: qs[index],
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
            // The kernel reads each joint's values a lane tile at a time: rearrange the rows
            // once. (One buffer per 4096 rows.)
            let mut tiled = vec![0.0; o.len().next_multiple_of(LANES) * n];
            tile_rows(q, n, &mut tiled);
            tool_positions_tiled(model, &tiled, o);
        });
    Ok(())
}

/// Rows whose sines and cosines are evaluated together (one AVX-512 vector of f64), and the
/// tile of the layout [`tool_positions_tiled`] reads.
pub(crate) const LANES: usize = 8;

/// Rearranges row-major configurations (n values per row) into the lane-tiled layout of
/// [`tool_positions_tiled`], padding a short last tile with copies of the last row.
fn tile_rows(rows: &[f64], n: usize, tiled: &mut [f64]) {
    let count = rows.len() / n;
    for (t, tile) in tiled.chunks_exact_mut(LANES * n).enumerate() {
        for l in 0..LANES {
            let r = (t * LANES + l).min(count - 1);
            for (j, &q) in rows[r * n..(r + 1) * n].iter().enumerate() {
                tile[j * LANES + l] = q;
            }
        }
    }
}

/// Lane tiles per pass of the tiled kernel: its three coordinate arrays (12 KB) stay in L1.
const PASS_TILES: usize = 64;

crate::simd::widest_fn! {
/// Tool positions of `out.len()` configurations in the lane-tiled layout:
/// `tiled[(t * n + j) * LANES + l]` is joint j of row t·LANES + l, for ⌈rows / LANES⌉ whole
/// tiles (a short last tile padded with finite values, e.g. copies of its last row; the values
/// must be finite). By the backward recursion v ← M_i e^{[S_i] q_i} v from the tool point to
/// the base.
///
/// Only the point is carried, never a rotation matrix, so a revolute joint costs a plane
/// rotation of one vector (4 products) where the forward chain rotates two matrix columns
/// (12). The recursion runs one joint at a time over a pass of tiles, each coordinate an
/// array of lane vectors: every loop is a plain vector loop, with no dispatch on the joint
/// type inside it, and each joint's values are read a cache line at a time. A row's result
/// depends on that row alone.
pub(crate) fn tool_positions_tiled / tool_positions_tiled_baseline(model: &Model, tiled: &[f64], out: &mut [DVec3]) {
    let n = model.nq();
    let (lanes, _) = tiled.as_chunks::<LANES>();
    let tiles = out.len().div_ceil(LANES);
    let t = model.last_from_tool.translation;
    let rotated_placements = !model.translation_placements;
    let mut x = [[0.0; LANES]; PASS_TILES];
    let mut y = [[0.0; LANES]; PASS_TILES];
    let mut z = [[0.0; LANES]; PASS_TILES];
    for first in (0..tiles).step_by(PASS_TILES) {
        let count = (tiles - first).min(PASS_TILES);
        let (x, y, z) = (&mut x[..count], &mut y[..count], &mut z[..count]);
        x.fill([t.x; LANES]);
        y.fill([t.y; LANES]);
        z.fill([t.z; LANES]);
        for (ji, j) in model.joints.iter().enumerate().rev() {
            let q = |k: usize| &lanes[(first + k) * n + ji];
            match j.motion {
                JointMotion::RevoluteX => rotate_pass(y, z, q),
                // R_y rotates the (z, x) plane.
                JointMotion::RevoluteY => rotate_pass(z, x, q),
                JointMotion::RevoluteZ => rotate_pass(x, y, q),
                JointMotion::PrismaticX => shift_pass(x, q),
                JointMotion::PrismaticY => shift_pass(y, q),
                JointMotion::PrismaticZ => shift_pass(z, q),
            }
            place_pass(x, y, z, &j.parent_from_joint, rotated_placements);
        }
        place_pass(x, y, z, &model.world_from_base, true);
        let end = ((first + count) * LANES).min(out.len());
        let rows = &mut out[first * LANES..end];
        for (r, o) in rows.iter_mut().enumerate() {
            let (k, l) = (r / LANES, r % LANES);
            *o = DVec3::new(x[k][l], y[k][l], z[k][l]);
        }
    }
}
}

/// One coordinate of `LANES` rows.
type Lanes = [f64; LANES];

/// (a, b) ← (c a − s b, s a + c b) lane by lane: the rotation by q in the (a, b) plane.
#[inline(always)]
fn rotate_pass<'q>(a: &mut [Lanes], b: &mut [Lanes], q: impl Fn(usize) -> &'q Lanes) {
    for (k, (a, b)) in a.iter_mut().zip(b).enumerate() {
        let (s, c) = sin_cos_lanes(q(k));
        for l in 0..LANES {
            let (va, vb) = (a[l], b[l]);
            a[l] = c[l] * va - s[l] * vb;
            b[l] = s[l] * va + c[l] * vb;
        }
    }
}

/// a ← a + q lane by lane: a prismatic joint along one axis.
#[inline(always)]
fn shift_pass<'q>(a: &mut [Lanes], q: impl Fn(usize) -> &'q Lanes) {
    for (k, a) in a.iter_mut().enumerate() {
        let q = q(k);
        for l in 0..LANES {
            a[l] += q[l];
        }
    }
}

/// v ← R v + p lane by lane (v + p when `rotate` is false: a translation-only placement).
#[inline(always)]
fn place_pass(x: &mut [Lanes], y: &mut [Lanes], z: &mut [Lanes], g: &Se3, rotate: bool) {
    let (r, p) = (g.rotation, g.translation);
    // Flat loops over the coordinates: nested per-tile loops were vectorised across tiles,
    // with gathers and scatters.
    let (x, y, z) = (
        x.as_flattened_mut(),
        y.as_flattened_mut(),
        z.as_flattened_mut(),
    );
    if rotate {
        for ((x, y), z) in x.iter_mut().zip(y.iter_mut()).zip(z.iter_mut()) {
            let (vx, vy, vz) = (*x, *y, *z);
            *x = r.x_axis.x * vx + r.y_axis.x * vy + r.z_axis.x * vz + p.x;
            *y = r.x_axis.y * vx + r.y_axis.y * vy + r.z_axis.y * vz + p.y;
            *z = r.x_axis.z * vx + r.y_axis.z * vy + r.z_axis.z * vz + p.z;
        }
    } else {
        for (c, offset) in [(x, p.x), (y, p.y), (z, p.z)] {
            for v in c.iter_mut() {
                *v += offset;
            }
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
        let mut tiled = vec![0.0; rows.next_multiple_of(LANES) * n];
        tile_rows(&q, n, &mut tiled);
        let mut base = vec![DVec3::ZERO; rows];
        tool_positions_tiled_baseline(&model, &tiled, &mut base);
        let mut wide = vec![DVec3::ZERO; rows];
        tool_positions_tiled(&model, &tiled, &mut wide);
        assert_eq!(base, wide);
    }
}
