//! Static (gravity) torques over a motion range (SPEC E2, Figs. 4–5).

use crate::data::Data;
use crate::error::DynamicsError;
use crate::rnea::generalized_gravity;
use modex_kinematics::{JointKind, Model};

/// Static torques φ(q(a)) along the sweep in which every revolute joint is set to the same
/// angle a (prismatic joints held at `prismatic`), for each angle in `angles` (rad).
/// Returns one row of n torques per angle (N for prismatic joints, N·m for revolute ones).
pub fn static_torque_sweep(
    model: &Model,
    angles: &[f64],
    prismatic: f64,
) -> Result<Vec<Vec<f64>>, DynamicsError> {
    let mut data = Data::new(model);
    angles
        .iter()
        .map(|&a| {
            let q: Vec<f64> = model
                .joints
                .iter()
                .map(|j| {
                    if j.motion.kind() == JointKind::Revolute {
                        a
                    } else {
                        prismatic
                    }
                })
                .collect();
            Ok(generalized_gravity(model, &mut data, &q)?.to_vec())
        })
        .collect()
}

/// The largest |φ_joint| over a sweep (the design objective T of SPEC §2.14 for joint index 2).
pub fn max_static_torque(
    model: &Model,
    joint: usize,
    angles: &[f64],
) -> Result<f64, DynamicsError> {
    if joint >= model.nq() {
        return Err(modex_kinematics::KinematicsError::IndexOutOfRange {
            what: "joint",
            index: joint,
            len: model.nq(),
        }
        .into());
    }
    Ok(static_torque_sweep(model, angles, 0.0)?
        .iter()
        .map(|t| t[joint].abs())
        .fold(0.0, f64::max))
}
