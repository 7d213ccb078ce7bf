//! Composite-rigid-body algorithm for the mass matrix M(q), in world-frame coordinates: each
//! column is F_i = I^c_i s_i and M_ij = s_jᵀ F_i, so the O(n²) part is six multiply–adds per
//! entry. Also the Cholesky factor of M and M⁻¹ applied to a vector.

use crate::data::{Data, StoredFrame};
use crate::error::DynamicsError;
use crate::motion::{self, AxisTransform, JointFrame, inertia_in_parent};
use crate::rnea::check;
use modex_kinematics::Model;
use modex_kinematics::fk::step;
use modex_kinematics::jacobian::space_column;

/// World frames g_i and world screws s_i (into `data.world_from_joint`, `data.screw_world`).
#[inline(always)]
pub(crate) fn world_frames(model: &Model, data: &mut Data, q: &[f64]) {
    let t = model.translation_placements;
    let mut g = model.world_from_base;
    for (i, j) in model.joints.iter().enumerate() {
        g = step(&g, &j.parent_from_joint, t, j.motion, q[i]);
        data.world_from_joint[i] = g;
        data.screw_world[i] = space_column(&g, j.motion);
    }
}

/// World frames g_i, world screws s_i and world-frame body inertias (into `data.composite`).
#[inline(always)]
pub(crate) fn world_pass(model: &Model, data: &mut Data, q: &[f64]) {
    let t = model.translation_placements;
    let mut g = model.world_from_base;
    for (i, j) in model.joints.iter().enumerate() {
        g = step(&g, &j.parent_from_joint, t, j.motion, q[i]);
        data.world_from_joint[i] = g;
        data.screw_world[i] = space_column(&g, j.motion);
        data.composite[i] = data.body_inertia[i].transformed(&g);
    }
}

/// Up to this many joints [`crba`] runs in body frames (composite inertias moved down the chain,
/// then each column carried up by joint transforms: i transforms for column i); beyond it, in
/// world coordinates (one inertia transform per body, then six multiply–adds per entry).
/// Measured crossover on the module chains (callgrind instruction counts): about 19 joints.
pub const CRBA_BODY_FRAME_MAX_DOF: usize = 18;

/// Mass matrix M(q) (symmetric, both triangles). Writes `data.mass_matrix` (n×n row-major).
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d [f64], DynamicsError> {
    let frames = if model.nq() <= CRBA_BODY_FRAME_MAX_DOF && model.translation_placements {
        CrbaFrames::Body
    } else {
        CrbaFrames::World
    };
    crba_in(model, data, q, frames)
}

/// [`crba`] forced to run in body frames (any size). Writes `data.mass_matrix`.
pub fn crba_body_frame<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    crba_in(model, data, q, CrbaFrames::Body)
}

/// [`crba`] forced to run in world coordinates (any size). Writes `data.mass_matrix`.
pub fn crba_world_frame<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    crba_in(model, data, q, CrbaFrames::World)
}

/// Where CRBA carries its composite inertias and columns.
#[derive(Clone, Copy, Debug)]
enum CrbaFrames {
    /// Body frames, by joint transforms (fewer operations on short chains).
    Body,
    /// World coordinates, six multiply–adds per entry.
    World,
}

fn crba_in<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    frames: CrbaFrames,
) -> Result<&'d [f64], DynamicsError> {
    check(model, "q", q)?;
    // A `Data` of another model is an error here rather than an index panic below.
    data.check_sizes(model)?;
    crba_passes(model, data, q, frames);
    Ok(&data.mass_matrix)
}

modex_kinematics::widest_fn! {
/// CRBA's passes compiled for the widest vector unit of the CPU (the same bits as the baseline
/// build).
fn crba_passes / crba_passes_baseline(model: &Model, data: &mut Data, q: &[f64], frames: CrbaFrames) {
    match frames {
        CrbaFrames::Body if model.translation_placements => {
            crba_body_frames::<AxisTransform>(model, data, q);
        }
        CrbaFrames::Body => crba_body_frames::<modex_lie::Se3>(model, data, q),
        CrbaFrames::World => crba_world(model, data, q),
    }
}
}

#[inline(always)]
fn crba_body_frames<X: JointFrame + StoredFrame>(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.nq();
    for (i, j) in model.joints.iter().enumerate() {
        X::build(&j.parent_from_joint, j.motion, q[i]).store(data, i);
        data.composite[i] = data.body_inertia[i];
    }
    for i in (1..n).rev() {
        let moved = inertia_in_parent(&X::load(data, i), &data.composite[i]);
        data.composite[i - 1] = data.composite[i - 1].add(&moved);
    }
    for i in 0..n {
        let mut f = data.composite[i].apply(&motion::twist(model.joints[i].motion, 1.0));
        data.mass_matrix[i * n + i] = motion::project(model.joints[i].motion, &f);
        for j in (0..i).rev() {
            f = X::load(data, j + 1).act_wrench(&f);
            let m = motion::project(model.joints[j].motion, &f);
            data.mass_matrix[i * n + j] = m;
            data.mass_matrix[j * n + i] = m;
        }
    }
}

#[inline(always)]
fn crba_world(model: &Model, data: &mut Data, q: &[f64]) {
    world_pass(model, data, q);
    let n = model.nq();
    for i in (1..n).rev() {
        let c = data.composite[i];
        data.composite[i - 1] = data.composite[i - 1].add(&c);
    }
    for i in 0..n {
        let f = data.composite[i].apply(&data.screw_world[i]);
        for j in 0..=i {
            let m = f.dot(&data.screw_world[j]);
            data.mass_matrix[i * n + j] = m;
            data.mass_matrix[j * n + i] = m;
        }
    }
}

/// Factors `data.mass_matrix` (from [`crba`]) as L Lᵀ into `data.mass_matrix_factor`.
pub fn mass_matrix_cholesky(model: &Model, data: &mut Data) -> Result<(), DynamicsError> {
    modex_lie::dense::cholesky(&data.mass_matrix, &mut data.mass_matrix_factor, model.nq())?;
    Ok(())
}

/// Solves M x = b in place with the factor of [`mass_matrix_cholesky`].
pub fn solve_mass_matrix(model: &Model, data: &Data, b: &mut [f64]) -> Result<(), DynamicsError> {
    check(model, "b", b)?;
    modex_lie::dense::cholesky_solve(&data.mass_matrix_factor, model.nq(), b)?;
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// M of the wide build has the baseline build's bits in both frame choices (called by the
    /// derivatives' test).
    pub(crate) fn same_crba_bits(model: &Model, data: &mut Data, q: &[f64]) {
        for frames in [CrbaFrames::Body, CrbaFrames::World] {
            crba_passes(model, data, q, frames);
            let wide = data.mass_matrix.clone();
            crba_passes_baseline(model, data, q, frames);
            for (i, (a, b)) in wide.iter().zip(&data.mass_matrix).enumerate() {
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "{frames:?} M entry {i}: {a} vs {b}"
                );
            }
        }
    }
}
