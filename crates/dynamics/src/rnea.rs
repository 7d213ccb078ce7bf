//! Recursive Newton–Euler on SE(3) (dissertation eqs. 35–37 as corrected in SPEC §2.7;
//! Park–Bobrow–Ploen), in body frames and (v, ω) order.

use crate::data::{Data, StoredFrame, check_lengths};
use crate::error::DynamicsError;
use crate::motion::{self, Axis, AxisTransform, JointFrame, with_axis};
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

/// Every length the RNEA passes index with (see [`check_lengths`]); absent rates are not read.
#[inline(always)]
pub(crate) fn check_rnea_lengths(
    model: &Model,
    data: &Data,
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
) -> Result<(), DynamicsError> {
    let n = model.joints.len();
    check_lengths(
        n,
        [
            ("q", q.len()),
            ("qd", qd.map_or(n, <[f64]>::len)),
            ("qdd", qdd.map_or(n, <[f64]>::len)),
            ("data.parent_from_joint", data.parent_from_joint.len()),
            ("data.axis_transform", data.axis_transform.len()),
            ("data.body_inertia", data.body_inertia.len()),
            ("data.velocity", data.velocity.len()),
            ("data.acceleration", data.acceleration.len()),
            ("data.wrench", data.wrench.len()),
            ("data.tau", data.tau.len()),
        ],
    )
}

/// Forward pass, base to tip: [`forward_step`] at each joint.
#[inline(always)]
fn forward_pass_with<X: JointFrame + StoredFrame, const VEL: bool, const ACC: bool>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    a0: Twist,
) {
    let mut parent = (Twist::ZERO, a0);
    for (i, j) in model.joints.iter().enumerate() {
        parent = with_axis!(
            j.motion,
            forward_step::<X, VEL, ACC>(
                data,
                i,
                &j.parent_from_joint,
                q[i],
                // Absent rates are zero: their slices are empty and not read.
                if VEL { qd[i] } else { 0.0 },
                if ACC { qdd[i] } else { 0.0 },
                &parent,
            )
        );
    }
}

/// Forward pass at joint i, for a joint of kind `A`: f_{i−1,i}(q_i), V_i = Ad_{X⁻¹} V_{i−1} +
/// S_i q̇_i, V̇_i = Ad_{X⁻¹} V̇_{i−1} + V_i × S_i q̇_i + S_i q̈_i and the body wrench balance
/// F_i = J_i V̇_i − ad*_{V_i} J_i V_i. Returns (V_i, V̇_i).
#[inline(always)]
fn forward_step<X: JointFrame + StoredFrame, A: Axis, const VEL: bool, const ACC: bool>(
    data: &mut Data,
    i: usize,
    placement: &Se3,
    q: f64,
    qd: f64,
    qdd: f64,
    parent: &(Twist, Twist),
) -> (Twist, Twist) {
    let x = X::build_axis::<A>(placement, q);
    x.store(data, i);
    let inertia = &data.body_inertia[i];
    // Without velocities (gravity, mass-matrix columns) the twist and its products vanish.
    let (v, a, f) = if VEL {
        let v = A::add_screw(&motion::inverse_act_axis::<X, A>(&x, &parent.0), qd);
        let mut a = motion::inverse_act_axis::<X, A>(&x, &parent.1) + A::velocity_product(&v, qd);
        if ACC {
            a = A::add_screw(&a, qdd);
        }
        (v, a, inertia.apply(&a) - v.ad_dual(&inertia.apply(&v)))
    } else {
        let mut a = motion::inverse_act_axis::<X, A>(&x, &parent.1);
        if ACC {
            a = A::add_screw(&a, qdd);
        }
        (Twist::ZERO, a, inertia.apply(&a))
    };
    data.wrench[i] = f;
    data.velocity[i] = v;
    data.acceleration[i] = a;
    (v, a)
}

/// Backward pass, tip to base: F_i += Ad*_{f⁻¹_{i,i+1}} F_{i+1}, τ_i = S_iᵀ F_i; also writes
/// the `parent_from_joint` frames for the caller.
#[inline(always)]
fn backward_pass_with<X: JointFrame + StoredFrame>(model: &Model, data: &mut Data) {
    let mut from_child = Wrench::ZERO;
    for i in (0..model.nq()).rev() {
        from_child = with_axis!(
            model.joints[i].motion,
            backward_step::<X>(data, i, &from_child)
        );
    }
}

/// Backward pass at joint i, for a joint of kind `A`: adds what the child passes on, writes
/// τ_i and the frame, and returns F_i in the parent's frame.
#[inline(always)]
fn backward_step<X: JointFrame + StoredFrame, A: Axis>(
    data: &mut Data,
    i: usize,
    from_child: &Wrench,
) -> Wrench {
    let f = data.wrench[i] + *from_child;
    data.wrench[i] = f;
    data.tau[i] = A::project(&f);
    let x = X::load(data, i);
    data.parent_from_joint[i] = x.se3_axis::<A>();
    motion::act_wrench_axis::<X, A>(&x, &f)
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
        && let entries = w.to_vec6().0
        && let Some(index) = modex_lie::finite::first_non_finite(&entries)
    {
        return Err(modex_kinematics::KinematicsError::NotFinite {
            what: "tool_wrench",
            index,
            value: entries[index],
        }
        .into());
    }
    rnea_passes(
        model,
        data,
        q,
        qd,
        qdd,
        base_acceleration(model, with_gravity),
        tool_wrench,
    )?;
    Ok(&data.tau)
}

modex_kinematics::widest_fn! {
/// Both RNEA passes (the tool wrench added at the tip between them), compiled for the widest
/// vector unit of the CPU (the same bits as the baseline build). The lengths are checked in
/// here, where LLVM can use them to drop the bounds checks.
fn rnea_passes / rnea_passes_baseline(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    a0: Twist,
    tool_wrench: Option<&Wrench>,
) -> Result<(), DynamicsError> {
    check_rnea_lengths(model, data, q, qd, qdd)?;
    forward_pass(model, data, q, qd, qdd, a0);
    if let (Some(w), Some(last)) = (tool_wrench, data.wrench.last_mut()) {
        *last += model.last_from_tool.act_wrench(w);
    }
    backward_pass(model, data);
    Ok(())
}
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

#[cfg(test)]
mod tests {
    use super::*;
    use modex_kinematics::module::defaults;

    /// The build for this CPU's widest vector unit gives the baseline build's bits, with and
    /// without the rate terms and the tool wrench.
    #[test]
    fn wide_build_matches_the_baseline_bit_for_bit() {
        let wrench = Wrench::new(
            glam::DVec3::new(0.3, -1.2, 2.0),
            glam::DVec3::new(0.05, 0.1, -0.2),
        );
        for model in crate::test_support::robots() {
            let mut data = Data::new(&model);
            let n = model.nq();
            for k in 0..16 {
                let x = |c| crate::test_support::wave(n, c, k);
                let (q, qd, qdd) = (x(1.3), x(0.7), x(2.9));
                let a0 = base_acceleration(&model, k % 2 == 0);
                let tool = (k % 3 == 0).then_some(&wrench);
                for (v, a) in [
                    (Some(&qd[..]), Some(&qdd[..])),
                    (Some(&qd[..]), None),
                    (None, None),
                ] {
                    rnea_passes(&model, &mut data, &q, v, a, a0, tool).unwrap();
                    let wide = data.tau.clone();
                    rnea_passes_baseline(&model, &mut data, &q, v, a, a0, tool).unwrap();
                    for i in 0..n {
                        assert_eq!(wide[i].to_bits(), data.tau[i].to_bits(), "{k} {i}");
                    }
                }
            }
        }
    }

    /// A `Data` made for a shorter chain: every RNEA entry point (and the kinetic energy,
    /// which runs its forward pass, and CRBA) names the buffer instead of indexing past it.
    #[test]
    fn data_of_another_model_is_an_error_not_a_panic() {
        let small = Model::from_description(&defaults::hyper_chain(2)).unwrap();
        let big = Model::from_description(&defaults::hyper_chain(3)).unwrap();
        let mut data = Data::new(&small);
        let x = vec![0.1; big.nq()];
        let mismatch = |e: DynamicsError| {
            assert!(
                matches!(
                    e,
                    DynamicsError::Kinematics(
                        modex_kinematics::KinematicsError::DimensionMismatch {
                            what: "data.parent_from_joint",
                            expected: 10,
                            got: 7,
                        }
                    )
                ),
                "{e:?}"
            );
        };
        mismatch(rnea(&big, &mut data, &x, &x, &x).unwrap_err());
        mismatch(nonlinear_effects(&big, &mut data, &x, &x).unwrap_err());
        mismatch(generalized_gravity(&big, &mut data, &x).unwrap_err());
        mismatch(crate::kinetic_energy(&big, &mut data, &x, &x).unwrap_err());
        mismatch(crate::crba(&big, &mut data, &x).unwrap_err());
        mismatch(crate::crba_world_frame(&big, &mut data, &x).unwrap_err());
    }
}
