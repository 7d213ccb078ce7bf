//! Analytical derivatives of inverse and forward dynamics (Carpentier & Mansard, "Analytical
//! Derivatives of Rigid Body Dynamics Algorithms", RSS 2018), worked out for serial chains of
//! one-coordinate joints: ∂τ/∂q and ∂τ/∂q̇ of RNEA in O(n²) (∂τ/∂q̈ = M), ∂g/∂q, and
//! ∂q̈/∂q, ∂q̈/∂q̇ of ABA (∂q̈/∂τ = M⁻¹).
//!
//! Everything is in world coordinates, where a joint's screw s_k moves with the joints before it
//! and nothing else: V_i = Σ_{j≤i} s_j q̇_j, ṡ_i = V_i × s_i, A_i = A₀ + Σ_{j≤i}(s_j q̈_j + ṡ_j q̇_j)
//! with A₀ = (−g, 0), the body wrench f_i = I_i A_i + V_i ×* I_i V_i, F_j = Σ_{i≥j} f_i and
//! τ_j = s_jᵀF_j.
//!
//! Turning joint k by δ moves bodies k… rigidly by e^{δ s_k}. Were their velocities and
//! accelerations carried along with them, every wrench beyond k would be carried too and every
//! τ_j with j ≥ k would not change (the pairing s_jᵀF_j is invariant); τ_j with j < k sees
//! F_k carried, s_k ×* F_k. What is not carried: V_{k−1} and A_{k−1} stay put, so beyond k the
//! velocities differ from carried ones by ṡ_k and the accelerations by c_k + ṡ_k × V_i, with
//! c_k = A_{k−1} × s_k − ṡ_k × V_{k−1}. That changes f_i by I_i c_k + 2B_i ṡ_k, B_i = B(V_i)
//! the operator of `coriolis_matrix` (I(x × V) + x ×* IV + V ×* Ix = 2B(V)x). With the
//! composites I^c_j = Σ_{i≥j} I_i and B^c_j:
//!
//! ∂τ_j/∂q_k = (I^c_j s_j)ᵀc_k + 2(B^c_jᵀ s_j)ᵀṡ_k                (j ≥ k)
//! ∂τ_j/∂q_k = s_jᵀ(s_k ×* F_k + I^c_k c_k + 2B^c_k ṡ_k)           (j < k)
//!
//! and, from ∂V_i/∂q̇_k = s_k and ∂A_i/∂q̇_k = 2ṡ_k − V_i × s_k (i ≥ k),
//!
//! ∂τ_j/∂q̇_k = 2(I^c_j s_j)ᵀṡ_k + 2(B^c_jᵀ s_j)ᵀs_k                (j ≥ k)
//! ∂τ_j/∂q̇_k = 2 s_jᵀ(I^c_k ṡ_k + B^c_k s_k)                       (j < k)
//!
//! which is 2C for the Christoffel-consistent C (C q̇ is quadratic with symmetric Christoffel
//! symbols). Each entry is one or two 6-vector products of per-joint terms: ~24 flops, against
//! ~600 flops per column for a finite difference. Forward dynamics follow from
//! M(q) q̈ + h(q, q̇) = τ: ∂q̈/∂x = −M⁻¹ ∂τ/∂x at q̈ = ABA(q, q̇, τ), with M⁻¹ from the
//! articulated factorisation (`minverse`).

use crate::crba::world_pass;
use crate::data::{CoriolisBlocks, Data, JointTerms};
use crate::error::DynamicsError;
use crate::minverse::{ArticulatedFactor, inverse_from_articulated, solve_negated};
use crate::rnea::check;
use glam::DVec3;
use modex_kinematics::Model;
use modex_lie::Twist;

/// What [`aba_derivatives`] returns: (∂q̈/∂q, ∂q̈/∂q̇, M⁻¹), each n×n row-major.
pub type AbaDerivatives<'d> = (&'d [f64], &'d [f64], &'d [f64]);

/// ∂τ/∂q and ∂τ/∂q̇ of inverse dynamics τ = RNEA(q, q̇, q̈) (∂τ/∂q̈ is M, from `crba`), n×n
/// row-major with entry (i, j) = ∂τ_i/∂q_j. Writes `data.dtau_dq`, `data.dtau_dqd` and
/// `data.tau` (τ itself).
pub fn rnea_derivatives<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<(&'d [f64], &'d [f64]), DynamicsError> {
    check(model, "q", q)?;
    check(model, "qd", qd)?;
    check(model, "qdd", qdd)?;
    data.check_sizes(model)?;
    rnea_derivative_passes(model, data, q, qd, qdd);
    Ok((&data.dtau_dq, &data.dtau_dqd))
}

modex_kinematics::widest_fn! {
/// [`rnea_derivatives`]' passes compiled for the widest vector unit of the CPU (the same bits
/// as the baseline build).
fn rnea_derivative_passes / rnea_derivative_passes_baseline(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) {
    world_terms(model, data, q, qd, qdd);
    fill_rnea_derivatives(model, data);
}
}

/// ∂g/∂q of the generalized gravity g(q) = RNEA(q, 0, 0) (the static torques' stiffness),
/// n×n row-major. Writes `data.dtau_dq` and `data.tau` (g itself).
pub fn gravity_derivative<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    check(model, "q", q)?;
    data.check_sizes(model)?;
    gravity_derivative_passes(model, data, q);
    Ok(&data.dtau_dq)
}

modex_kinematics::widest_fn! {
/// [`gravity_derivative`]'s passes compiled for the widest vector unit of the CPU (the same
/// bits as the baseline build).
fn gravity_derivative_passes / gravity_derivative_passes_baseline(model: &Model, data: &mut Data, q: &[f64]) {
    world_pass(model, data, q);
    let n = model.nq();
    // At rest every body accelerates as the base, A_i = A₀: ṡ_k = 0, B_i = 0, c_k = A₀ × s_k.
    let a0 = Twist::new(-model.gravity, DVec3::ZERO);
    for i in (1..n).rev() {
        let c = data.composite[i];
        data.composite[i - 1] = data.composite[i - 1].add(&c);
    }
    for k in 0..n {
        let (s, ic) = (data.screw_world[k], &data.composite[k]);
        let force = ic.apply(&a0);
        let c = a0.ad(&s);
        data.derivative_terms[k] = JointTerms {
            c,
            force,
            upper_dq: ic.apply(&c) - s.ad_dual(&force),
            ..JointTerms::default()
        };
    }
    let (terms, screws) = (&data.derivative_terms, &data.screw_world);
    for (j, row) in data.dtau_dq.chunks_exact_mut(n.max(1)).enumerate() {
        let s_j = screws[j];
        let a_j = data.composite[j].apply(&s_j);
        data.tau[j] = terms[j].force.dot(&s_j);
        let (lower, upper) = row.split_at_mut(j + 1);
        for (d, t) in lower.iter_mut().zip(terms) {
            *d = a_j.dot(&t.c);
        }
        for (d, t) in upper.iter_mut().zip(&terms[j + 1..]) {
            *d = t.upper_dq.dot(&s_j);
        }
    }
}
}

/// ∂q̈/∂q, ∂q̈/∂q̇ and ∂q̈/∂τ = M⁻¹ of forward dynamics q̈ = ABA(q, q̇, τ), n×n row-major, as
/// −M⁻¹ ∂τ/∂q and −M⁻¹ ∂τ/∂q̇ at q̈ = ABA(q, q̇, τ). Writes `data.dqdd_dq`, `data.dqdd_dqd`,
/// `data.mass_matrix_inverse`, `data.qdd` (q̈), and `data.dtau_dq`, `data.dtau_dqd` at that q̈.
pub fn aba_derivatives<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<AbaDerivatives<'d>, DynamicsError> {
    data.check_sizes(model)?;
    // Checks q, q̇, τ; leaves q̈ and the articulated factorisation (U_i/D_i, 1/D_i) at q.
    crate::aba(model, data, q, qd, tau)?;
    aba_derivative_passes(model, data, q, qd);
    Ok((&data.dqdd_dq, &data.dqdd_dqd, &data.mass_matrix_inverse))
}

modex_kinematics::widest_fn! {
/// [`aba_derivatives`]' passes after ABA, compiled for the widest vector unit of the CPU (the
/// same bits as the baseline build).
fn aba_derivative_passes / aba_derivative_passes_baseline(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) {
    let qdd = std::mem::take(&mut data.qdd);
    world_terms(model, data, q, qd, &qdd);
    data.qdd = qdd;
    fill_rnea_derivatives(model, data);
    inverse_from_articulated(model, data);
    // −M⁻¹ B by the articulated passes (48 flops per entry) rather than a product with the
    // formed M⁻¹ (2n per entry): measured faster from the 7-DOF robot up (4.9 µs against
    // 5.1–6.7 µs for the whole call there, 3.1 ms against 22 ms on hyper-100).
    let factor = ArticulatedFactor {
        screws: &data.screw_world,
        u_over_d: &data.u_over_d_world,
        inv_d: &data.inv_d,
    };
    for (b, x) in [
        (&data.dtau_dq, &mut data.dqdd_dq),
        (&data.dtau_dqd, &mut data.dqdd_dqd),
    ] {
        solve_negated(
            &factor,
            b,
            x,
            &mut data.column_wrench,
            &mut data.column_twist,
        );
    }
}
}

/// Forward pass in world coordinates (screws, V, ṡ, c, f, B) and the composites I^c, B^c, F.
#[inline(always)]
fn world_terms(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], qdd: &[f64]) {
    world_pass(model, data, q);
    let n = model.nq();
    let mut v = Twist::ZERO;
    let mut a = Twist::new(-model.gravity, DVec3::ZERO);
    for i in 0..n {
        let s = data.screw_world[i];
        let sdot = v.ad(&s);
        let c = a.ad(&s) - sdot.ad(&v);
        v += s * qd[i];
        a += s * qdd[i] + sdot * qd[i];
        let inertia = &data.composite[i];
        let force = inertia.apply(&a) - v.ad_dual(&inertia.apply(&v));
        data.coriolis_blocks[i] = CoriolisBlocks::new(inertia, &v);
        data.derivative_terms[i] = JointTerms {
            sdot,
            c,
            force,
            ..JointTerms::default()
        };
    }
    for i in (1..n).rev() {
        let (c, b, f) = (
            data.composite[i],
            data.coriolis_blocks[i],
            data.derivative_terms[i].force,
        );
        data.composite[i - 1] = data.composite[i - 1].add(&c);
        data.coriolis_blocks[i - 1] = data.coriolis_blocks[i - 1].add(&b);
        data.derivative_terms[i - 1].force += f;
    }
}

/// The two O(n²) fills of ∂τ/∂q and ∂τ/∂q̇ from [`world_terms`], and τ_j = s_jᵀF_j.
#[inline(always)]
fn fill_rnea_derivatives(model: &Model, data: &mut Data) {
    let n = model.nq();
    for k in 0..n {
        let (s, ic, bc) = (
            data.screw_world[k],
            &data.composite[k],
            &data.coriolis_blocks[k],
        );
        let t = &mut data.derivative_terms[k];
        t.upper_dq = ic.apply(&t.c) + bc.apply(&t.sdot) * 2.0 - s.ad_dual(&t.force);
        t.upper_dqd = (ic.apply(&t.sdot) + bc.apply(&s)) * 2.0;
    }
    let (terms, screws) = (&data.derivative_terms, &data.screw_world);
    let rows = data
        .dtau_dq
        .chunks_exact_mut(n.max(1))
        .zip(data.dtau_dqd.chunks_exact_mut(n.max(1)));
    for (j, (dq, dqd)) in rows.enumerate() {
        let s_j = screws[j];
        // (I^c_j s_j) and 2 B^c_jᵀ s_j serve the whole row up to the diagonal.
        let a_j = data.composite[j].apply(&s_j);
        let b_j = data.coriolis_blocks[j].transpose_apply(&s_j) * 2.0;
        data.tau[j] = terms[j].force.dot(&s_j);
        let (dq_lower, dq_upper) = dq.split_at_mut(j + 1);
        let (dqd_lower, dqd_upper) = dqd.split_at_mut(j + 1);
        for (((x, y), t), s_k) in dq_lower.iter_mut().zip(dqd_lower).zip(terms).zip(screws) {
            *x = a_j.dot(&t.c) + b_j.dot(&t.sdot);
            *y = 2.0 * a_j.dot(&t.sdot) + b_j.dot(s_k);
        }
        for ((x, y), t) in dq_upper.iter_mut().zip(dqd_upper).zip(&terms[j + 1..]) {
            *x = t.upper_dq.dot(&s_j);
            *y = t.upper_dqd.dot(&s_j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use modex_kinematics::module::defaults;

    /// X = −A B for n×n row-major A, B: row i of X accumulates rows of B, so the inner loop runs
    /// over contiguous memory.
    fn negated_product(n: usize, a: &[f64], b: &[f64], x: &mut [f64]) {
        for (a_row, x_row) in a.chunks_exact(n.max(1)).zip(x.chunks_exact_mut(n.max(1))) {
            x_row.fill(0.0);
            for (&a_ik, b_row) in a_row.iter().zip(b.chunks_exact(n.max(1))) {
                for (x, &b) in x_row.iter_mut().zip(b_row) {
                    *x -= a_ik * b;
                }
            }
        }
    }

    /// The builds for this CPU's widest vector unit give the baseline builds' bits: every
    /// derivative, M⁻¹ and M.
    #[test]
    fn wide_builds_match_the_baselines_bit_for_bit() {
        fn same(what: &str, wide: &[f64], base: &[f64]) {
            assert_eq!(wide.len(), base.len(), "{what}");
            for (i, (a, b)) in wide.iter().zip(base).enumerate() {
                assert_eq!(a.to_bits(), b.to_bits(), "{what} entry {i}: {a} vs {b}");
            }
        }
        for model in crate::test_support::robots() {
            let n = model.nq();
            let mut data = Data::new(&model);
            for k in 0..8 {
                let x = |c| crate::test_support::wave(n, c, k);
                let (q, qd, a) = (x(0.7), x(1.3), x(2.1));
                rnea_derivative_passes(&model, &mut data, &q, &qd, &a);
                let wide = (
                    data.dtau_dq.clone(),
                    data.dtau_dqd.clone(),
                    data.tau.clone(),
                );
                rnea_derivative_passes_baseline(&model, &mut data, &q, &qd, &a);
                same("rnea ∂τ/∂q", &wide.0, &data.dtau_dq);
                same("rnea ∂τ/∂q̇", &wide.1, &data.dtau_dqd);
                same("rnea τ", &wide.2, &data.tau);

                gravity_derivative_passes(&model, &mut data, &q);
                let wide = data.dtau_dq.clone();
                gravity_derivative_passes_baseline(&model, &mut data, &q);
                same("∂g/∂q", &wide, &data.dtau_dq);

                crate::aba(&model, &mut data, &q, &qd, &a).unwrap();
                aba_derivative_passes(&model, &mut data, &q, &qd);
                let wide = (data.dqdd_dq.clone(), data.dqdd_dqd.clone());
                crate::aba(&model, &mut data, &q, &qd, &a).unwrap();
                aba_derivative_passes_baseline(&model, &mut data, &q, &qd);
                same("∂q̈/∂q", &wide.0, &data.dqdd_dq);
                same("∂q̈/∂q̇", &wide.1, &data.dqdd_dqd);

                crate::minverse::tests::same_minverse_bits(&model, &mut data, &q);
                crate::crba::tests::same_crba_bits(&model, &mut data, &q);
            }
        }
    }

    /// The articulated solve of −M⁻¹ ∂τ/∂x agrees with the product by the formed M⁻¹.
    #[test]
    fn product_and_articulated_solve_agree() {
        for modules in [3, 10] {
            let model = Model::from_description(&defaults::hyper_chain(modules)).unwrap();
            let n = model.nq();
            let mut data = Data::new(&model);
            let x = |k: f64| -> Vec<f64> { (0..n).map(|i| (k * (i as f64 + 1.0)).sin()).collect() };
            let (q, qd, tau) = (x(0.7), x(1.3), x(2.1));
            aba_derivatives(&model, &mut data, &q, &qd, &tau).unwrap();
            for b in [data.dtau_dq.clone(), data.dtau_dqd.clone()] {
                let mut product = vec![0.0; n * n];
                negated_product(n, &data.mass_matrix_inverse, &b, &mut product);
                let mut solved = vec![0.0; n * n];
                let factor = ArticulatedFactor {
                    screws: &data.screw_world,
                    u_over_d: &data.u_over_d_world,
                    inv_d: &data.inv_d,
                };
                solve_negated(
                    &factor,
                    &b,
                    &mut solved,
                    &mut data.column_wrench,
                    &mut data.column_twist,
                );
                let scale = product.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                for (i, (a, b)) in product.iter().zip(&solved).enumerate() {
                    assert!(
                        (a - b).abs() <= 1e-12 * scale,
                        "{n} joints, entry {i}: {a} vs {b}"
                    );
                }
            }
        }
    }
}
