//! Articulated-body algorithm: forward dynamics q̈ = M⁻¹(τ − h) in O(n) (Featherstone), body
//! frames, (v, ω) order, exploiting the one-coordinate motion subspaces of module joints: U_i is
//! a column of I^A_i, D_i one of its entries, I^A_i − U_i U_iᵀ/D_i a rank-1 update of the
//! distinct entries, and the move to the parent's frame a rotation in one coordinate plane and
//! a change of origin in 3×3 blocks (see `articulated.rs`).
//!
//! Each pass dispatches once per joint on its kind (`with_axis!`) into a step monomorphised
//! over it, so the axis is a constant inside: no further branches on the kind, and the sparse
//! S, Sᵀ and V × S are written out.

use crate::articulated::{ArticulatedFrame, ArticulatedInertia};
use crate::data::{Data, StoredFrame, check_lengths};
use crate::error::DynamicsError;
use crate::motion::{self, Axis, AxisTransform, with_axis};
use crate::rnea::{base_acceleration, check};
use modex_kinematics::Model;
use modex_lie::{Se3, Twist, Wrench};

/// Forward dynamics q̈ for (q, q̇, τ). Writes `data.qdd` (and `data.velocity`,
/// `data.acceleration`, `data.parent_from_joint`). A `data` made for another model is a
/// `DimensionMismatch` error.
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
    aba_passes(model, data, q, qd, tau)?;
    Ok(&data.qdd)
}

modex_kinematics::widest_fn! {
/// ABA's three passes with the frame representation the model allows, compiled for the widest
/// vector unit of the CPU (the same bits as the baseline build). The lengths are checked in
/// here, where LLVM can use them to drop the bounds checks.
fn aba_passes / aba_passes_baseline(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<(), DynamicsError> {
    check_aba_lengths(model, data, [q, qd, tau])?;
    if model.translation_placements {
        aba_with::<AxisTransform>(model, data, q, qd, tau)
    } else {
        aba_with::<Se3>(model, data, q, qd, tau)
    }
}
}

/// Every length ABA's passes index with (see [`check_lengths`]).
#[inline(always)]
fn check_aba_lengths(model: &Model, data: &Data, inputs: [&[f64]; 3]) -> Result<(), DynamicsError> {
    check_lengths(
        model.joints.len(),
        [
            ("q", inputs[0].len()),
            ("qd", inputs[1].len()),
            ("tau", inputs[2].len()),
            ("data.velocity", data.velocity.len()),
            ("data.acceleration", data.acceleration.len()),
            ("data.bias", data.bias.len()),
            ("data.u_over_d", data.u_over_d.len()),
            ("data.qdd_free", data.qdd_free.len()),
            ("data.inv_d", data.inv_d.len()),
            ("data.qdd", data.qdd.len()),
            ("data.parent_from_joint", data.parent_from_joint.len()),
            ("data.axis_transform", data.axis_transform.len()),
            ("data.body_inertia", data.body_inertia.len()),
        ],
    )
}

#[inline(always)]
fn aba_with<X: ArticulatedFrame + StoredFrame>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<(), DynamicsError> {
    velocity_pass::<X>(model, data, q, qd);
    articulated_pass::<X>(model, data, tau)?;
    acceleration_pass::<X>(model, data);
    Ok(())
}

/// Pass 1, base to tip: [`velocity_step`] at each joint.
#[inline(always)]
fn velocity_pass<X: ArticulatedFrame + StoredFrame>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
) {
    let mut v = Twist::ZERO;
    for (i, j) in model.joints.iter().enumerate() {
        v = with_axis!(
            j.motion,
            velocity_step::<X>(data, i, &j.parent_from_joint, q[i], qd[i], &v)
        );
    }
}

/// Pass 2, tip to base: [`articulated_step`] at each joint. The chain is serial, so what body
/// i passes to its parent is carried in locals.
#[inline(always)]
fn articulated_pass<X: ArticulatedFrame + StoredFrame>(
    model: &Model,
    data: &mut Data,
    tau: &[f64],
) -> Result<(), DynamicsError> {
    let mut from_child = (ArticulatedInertia::ZERO, Wrench::ZERO);
    for i in (0..model.nq()).rev() {
        with_axis!(
            model.joints[i].motion,
            articulated_step::<X>(data, i, tau[i], &mut from_child)
        )?;
    }
    Ok(())
}

/// Pass 3, base to tip: [`acceleration_step`] at each joint.
#[inline(always)]
fn acceleration_pass<X: ArticulatedFrame + StoredFrame>(model: &Model, data: &mut Data) {
    let mut a = base_acceleration(model, true);
    for i in 0..model.nq() {
        a = with_axis!(model.joints[i].motion, acceleration_step::<X>(data, i, &a));
    }
}

/// Pass 1 at joint i: the frame f_{i−1,i}(q_i) (the only trigonometry), the velocity
/// V_i = Ad_{X⁻¹} V_{i−1} + S_i q̇_i, the velocity product c_i = V_i × S_i q̇_i (into
/// `data.acceleration`) and the bias wrench p_i = −ad*_{V_i}(I_i V_i). Returns V_i.
#[inline(always)]
fn velocity_step<X: ArticulatedFrame + StoredFrame, A: Axis>(
    data: &mut Data,
    i: usize,
    placement: &Se3,
    q: f64,
    qd: f64,
    v_parent: &Twist,
) -> Twist {
    let x = X::build_axis::<A>(placement, q);
    x.store(data, i);
    let v = A::add_screw(&motion::inverse_act_axis::<X, A>(&x, v_parent), qd);
    data.velocity[i] = v;
    data.acceleration[i] = A::velocity_product(&v, qd);
    data.bias[i] = -v.ad_dual(&data.body_inertia[i].apply(&v));
    v
}

/// Pass 2 at joint i: I^A_i and p^A_i from the body and what its child passes on, then
/// U_i = I^A_i S_i, D_i = S_iᵀ U_i, u_i = τ_i − S_iᵀ p^A_i (kept as U_i/D_i and u_i/D_i for
/// pass 3), and what body i passes to its parent, in the parent's frame:
/// I^a_i = I^A_i − U_i U_iᵀ/D_i and p^a_i = p^A_i + I^a_i c_i + U_i u_i/D_i.
#[inline(always)]
fn articulated_step<X: ArticulatedFrame + StoredFrame, A: Axis>(
    data: &mut Data,
    i: usize,
    tau: f64,
    from_child: &mut (ArticulatedInertia, Wrench),
) -> Result<(), DynamicsError> {
    let mut ia = from_child.0;
    ia.add_rigid(&data.body_inertia[i]);
    let pa = data.bias[i] + from_child.1;
    let u_col = ia.joint_column::<A>();
    let d = A::project(&u_col);
    let inv_d = 1.0 / d;
    // D > 0 and finite, i.e. 1/D > 0 too (both false for NaN). Written with 1/D rather than
    // `d.is_finite()` since LLVM lowers the latter to integer bit tests.
    if !(d > 0.0) | !(inv_d > 0.0) {
        return Err(DynamicsError::NotPositiveDefinite { pivot: i, value: d });
    }
    let u_over_d = u_col * inv_d;
    let qdd_free = (tau - A::project(&pa)) * inv_d;
    data.u_over_d[i] = u_over_d;
    data.qdd_free[i] = qdd_free;
    data.inv_d[i] = inv_d;
    if i > 0 {
        let reduced = ia.sub_rank_one::<A>(&u_col, &u_over_d);
        let pa = pa + reduced.apply_velocity_product::<A>(&data.acceleration[i]) + u_col * qdd_free;
        let x = X::load(data, i);
        *from_child = (
            reduced.reduced_in_parent_axis::<X, A>(&x),
            motion::act_wrench_axis::<X, A>(&x, &pa),
        );
    }
    Ok(())
}

/// ABA's pass 2 without the bias wrenches (which M⁻¹ does not need): the articulated inertias
/// at q, kept as U_i/D_i and 1/D_i in `data.u_over_d` and `data.inv_d`, with the joint frames
/// f_{i−1,i}(q_i) in the frame representation's buffer. Inputs are checked by the caller.
#[inline(always)]
pub(crate) fn articulated_inertias(
    model: &Model,
    data: &mut Data,
    q: &[f64],
) -> Result<(), DynamicsError> {
    if model.translation_placements {
        articulated_inertias_with::<AxisTransform>(model, data, q)
    } else {
        articulated_inertias_with::<Se3>(model, data, q)
    }
}

#[inline(always)]
fn articulated_inertias_with<X: ArticulatedFrame + StoredFrame>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
) -> Result<(), DynamicsError> {
    for (i, j) in model.joints.iter().enumerate() {
        with_axis!(
            j.motion,
            frame_step::<X>(data, i, &j.parent_from_joint, q[i])
        );
    }
    let mut from_child = ArticulatedInertia::ZERO;
    for i in (0..model.nq()).rev() {
        with_axis!(
            model.joints[i].motion,
            inertia_step::<X>(data, i, &mut from_child)
        )?;
    }
    Ok(())
}

/// f_{i−1,i}(q_i) into the data's frame buffer.
#[inline(always)]
fn frame_step<X: ArticulatedFrame + StoredFrame, A: Axis>(
    data: &mut Data,
    i: usize,
    placement: &Se3,
    q: f64,
) {
    X::build_axis::<A>(placement, q).store(data, i);
}

/// [`articulated_step`] without p^A_i: I^A_i, U_i/D_i, 1/D_i and I^a_i in the parent's frame.
#[inline(always)]
fn inertia_step<X: ArticulatedFrame + StoredFrame, A: Axis>(
    data: &mut Data,
    i: usize,
    from_child: &mut ArticulatedInertia,
) -> Result<(), DynamicsError> {
    let mut ia = *from_child;
    ia.add_rigid(&data.body_inertia[i]);
    let u_col = ia.joint_column::<A>();
    let d = A::project(&u_col);
    let inv_d = 1.0 / d;
    if !(d > 0.0) | !(inv_d > 0.0) {
        return Err(DynamicsError::NotPositiveDefinite { pivot: i, value: d });
    }
    let u_over_d = u_col * inv_d;
    data.u_over_d[i] = u_over_d;
    data.inv_d[i] = inv_d;
    if i > 0 {
        let reduced = ia.sub_rank_one::<A>(&u_col, &u_over_d);
        *from_child = reduced.reduced_in_parent_axis::<X, A>(&X::load(data, i));
    }
    Ok(())
}

/// Pass 3 at joint i: q̈_i = (u_i − U_iᵀ a′_i)/D_i with a′_i = Ad_{X⁻¹} a_{i−1} + c_i, and
/// a_i = a′_i + S_i q̈_i (into `data.acceleration`). Returns a_i.
#[inline(always)]
fn acceleration_step<X: ArticulatedFrame + StoredFrame, A: Axis>(
    data: &mut Data,
    i: usize,
    a_parent: &Twist,
) -> Twist {
    let x = X::load(data, i);
    data.parent_from_joint[i] = x.se3_axis::<A>();
    let a = motion::inverse_act_axis::<X, A>(&x, a_parent) + data.acceleration[i];
    let qdd = data.qdd_free[i] - data.u_over_d[i].dot(&a);
    data.qdd[i] = qdd;
    let a = A::add_screw(&a, qdd);
    data.acceleration[i] = a;
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use modex_kinematics::module::defaults;

    /// The general-placement path (`Se3` frames) on a module robot, where both paths apply:
    /// the same q̈ as the axis-specialised one, and the inverse of RNEA.
    #[test]
    fn general_frames_agree_with_axis_frames_and_invert_rnea() {
        for desc in [defaults::dissertation_7dof(), defaults::hyper_chain(4)] {
            let model = Model::from_description(&desc).unwrap();
            let mut data = Data::new(&model);
            let n = model.nq();
            let q: Vec<f64> = (0..n).map(|i| 0.3 - 0.17 * i as f64).collect();
            let qd: Vec<f64> = (0..n).map(|i| 0.2 + 0.11 * i as f64).collect();
            let qdd: Vec<f64> = (0..n).map(|i| 0.5 - 0.13 * i as f64).collect();
            let tau = crate::rnea(&model, &mut data, &q, &qd, &qdd)
                .unwrap()
                .to_vec();
            aba_with::<AxisTransform>(&model, &mut data, &q, &qd, &tau).unwrap();
            let fast = data.qdd.clone();
            let frames = data.parent_from_joint.clone();
            aba_with::<Se3>(&model, &mut data, &q, &qd, &tau).unwrap();
            for i in 0..n {
                let scale = 1.0 + qdd[i].abs();
                assert!((data.qdd[i] - fast[i]).abs() < 1e-12 * scale, "{i}");
                assert!((data.qdd[i] - qdd[i]).abs() < 1e-10 * scale, "{i}");
                let (a, b) = (frames[i], data.parent_from_joint[i]);
                assert!(a.rotation.abs_diff_eq(b.rotation, 1e-15), "{i}");
                assert!(a.translation.abs_diff_eq(b.translation, 1e-15), "{i}");
            }
        }
    }

    /// The build for this CPU's widest vector unit gives the baseline build's bits.
    #[test]
    fn wide_build_matches_the_baseline_bit_for_bit() {
        for model in crate::test_support::robots() {
            let mut data = Data::new(&model);
            let n = model.nq();
            for k in 0..16 {
                let x = |c| crate::test_support::wave(n, c, k);
                let (q, qd, tau) = (x(1.3), x(0.7), x(2.9));
                aba_passes(&model, &mut data, &q, &qd, &tau).unwrap();
                let wide = data.qdd.clone();
                aba_passes_baseline(&model, &mut data, &q, &qd, &tau).unwrap();
                for i in 0..n {
                    assert_eq!(wide[i].to_bits(), data.qdd[i].to_bits(), "{k} {i}");
                }
            }
        }
    }

    #[test]
    fn data_of_another_model_is_an_error_not_a_panic() {
        let small = Model::from_description(&defaults::hyper_chain(2)).unwrap();
        let big = Model::from_description(&defaults::hyper_chain(3)).unwrap();
        let mut data = Data::new(&small);
        let x = vec![0.0; big.nq()];
        let e = aba(&big, &mut data, &x, &x, &x).unwrap_err();
        assert!(
            matches!(
                e,
                DynamicsError::Kinematics(modex_kinematics::KinematicsError::DimensionMismatch {
                    what: "data.velocity",
                    expected: 10,
                    got: 7,
                })
            ),
            "{e:?}"
        );
    }
}
