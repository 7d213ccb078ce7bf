//! The inverse mass matrix M(q)⁻¹ computed directly from the articulated-body factorisation
//! (Carpentier & Mansard's `computeMinverse`), without forming or inverting M, and the same
//! factorisation applied to a matrix right-hand side.
//!
//! Column k of M⁻¹ is the q̈ that ABA returns for τ = e_k without velocities or gravity. All n
//! such solves share ABA's articulated inertias, so they run side by side: in world coordinates
//! (where a wrench needs no transform between bodies) the tip-to-base pass keeps one wrench
//! F_k per column, p^A_i of the solve for e_k, and gives u_ik = δ_ik − s_iᵀF_k and
//! F_k += (U_i/D_i) u_ik; the base-to-tip pass keeps one acceleration A_k per column and gives
//! M⁻¹_ik = u_ik/D_i − (U_i/D_i)ᵀA_k, A_k += s_i M⁻¹_ik. In a chain F_k and A_k are zero
//! above the diagonal's reach, so only the upper triangle k ≥ i is formed (24 flops per entry)
//! and mirrored: O(n²) in all.

use crate::aba::articulated_inertias;
use crate::crba::world_frames;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::rnea::check;
use modex_kinematics::Model;
use modex_lie::{Twist, Wrench};

/// Inverse mass matrix M(q)⁻¹ (symmetric, both triangles) from the articulated-body inertias, in
/// O(n²). Writes `data.mass_matrix_inverse` (n×n row-major).
pub fn minverse<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    check(model, "q", q)?;
    data.check_sizes(model)?;
    minverse_passes(model, data, q)?;
    Ok(&data.mass_matrix_inverse)
}

modex_kinematics::widest_fn! {
/// [`minverse`]'s passes compiled for the widest vector unit of the CPU (the same bits as the
/// baseline build).
fn minverse_passes / minverse_passes_baseline(
    model: &Model,
    data: &mut Data,
    q: &[f64],
) -> Result<(), DynamicsError> {
    articulated_inertias(model, data, q)?;
    world_frames(model, data, q);
    inverse_from_articulated(model, data);
    Ok(())
}
}

/// U_i/D_i in world coordinates, from `data.u_over_d` and `data.world_from_joint`.
#[inline(always)]
fn u_over_d_in_world(model: &Model, data: &mut Data) {
    for i in 0..model.nq() {
        data.u_over_d_world[i] = data.world_from_joint[i].act_wrench(&data.u_over_d[i]);
    }
}

/// M⁻¹ into `data.mass_matrix_inverse` from the articulated factorisation at q
/// (`data.u_over_d`, `data.inv_d`) and the world frames and screws at the same q.
#[inline(always)]
pub(crate) fn inverse_from_articulated(model: &Model, data: &mut Data) {
    let n = model.nq();
    u_over_d_in_world(model, data);
    let minv = &mut data.mass_matrix_inverse;
    let (screws, w) = (&data.screw_world, &data.u_over_d_world);
    // Tip to base. F_k for k > i holds what joints i+1… pass on for τ = e_k; F_i starts at
    // U_i/D_i (u_ii = 1, since nothing beyond i is driven by e_i's own bias).
    let f = &mut data.column_wrench;
    for i in (0..n).rev() {
        let (s, w_i, inv_d) = (screws[i], w[i], data.inv_d[i]);
        let row = &mut minv[i * n..(i + 1) * n];
        row[i] = inv_d;
        f[i] = w_i;
        for (m, f_k) in row[i + 1..].iter_mut().zip(&mut f[i + 1..]) {
            let u = -f_k.dot(&s);
            *m = u * inv_d;
            *f_k += w_i * u;
        }
    }
    // Base to tip: A_k = Σ_{j<i} s_j M⁻¹_jk, the acceleration of body i−1 for τ = e_k.
    let a = &mut data.column_twist;
    a.fill(Twist::ZERO);
    for i in 0..n {
        let (s, w_i) = (screws[i], w[i]);
        let row = &mut minv[i * n..(i + 1) * n];
        for (m, a_k) in row[i..].iter_mut().zip(&mut a[i..]) {
            let x = *m - w_i.dot(a_k);
            *m = x;
            *a_k += s * x;
        }
    }
    for i in 1..n {
        for k in 0..i {
            minv[i * n + k] = minv[k * n + i];
        }
    }
}

/// The articulated factorisation in world coordinates, as [`solve_negated`] reads it.
pub(crate) struct ArticulatedFactor<'a> {
    /// World screws s_i.
    pub(crate) screws: &'a [Twist],
    /// U_i/D_i in world coordinates.
    pub(crate) u_over_d: &'a [Wrench],
    /// 1/D_i.
    pub(crate) inv_d: &'a [f64],
}

/// X = −M⁻¹ B for an n×n row-major B, by the passes of [`inverse_from_articulated`] on the
/// columns of B (48 flops per entry; a product with a formed M⁻¹ costs 2n per entry). The
/// factor comes from a preceding [`inverse_from_articulated`] at the same q; `f` and `a` are
/// n-long scratch.
#[inline(always)]
pub(crate) fn solve_negated(
    factor: &ArticulatedFactor<'_>,
    b: &[f64],
    x: &mut [f64],
    f: &mut [Wrench],
    a: &mut [Twist],
) {
    let n = factor.screws.len();
    f.fill(Wrench::ZERO);
    for i in (0..n).rev() {
        let (s, w_i, inv_d) = (factor.screws[i], factor.u_over_d[i], factor.inv_d[i]);
        let (b_row, x_row) = (&b[i * n..(i + 1) * n], &mut x[i * n..(i + 1) * n]);
        for ((x, &b), f_k) in x_row.iter_mut().zip(b_row).zip(f.iter_mut()) {
            let u = -b - f_k.dot(&s);
            *x = u * inv_d;
            *f_k += w_i * u;
        }
    }
    a.fill(Twist::ZERO);
    for i in 0..n {
        let (s, w_i) = (factor.screws[i], factor.u_over_d[i]);
        for (x, a_k) in x[i * n..(i + 1) * n].iter_mut().zip(a.iter_mut()) {
            let m = *x - w_i.dot(a_k);
            *x = m;
            *a_k += s * m;
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// M⁻¹ of the wide build has the baseline build's bits (called by the derivatives' test).
    pub(crate) fn same_minverse_bits(model: &Model, data: &mut Data, q: &[f64]) {
        minverse_passes(model, data, q).unwrap();
        let wide = data.mass_matrix_inverse.clone();
        minverse_passes_baseline(model, data, q).unwrap();
        for (i, (a, b)) in wide.iter().zip(&data.mass_matrix_inverse).enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "M⁻¹ entry {i}: {a} vs {b}");
        }
    }
}
