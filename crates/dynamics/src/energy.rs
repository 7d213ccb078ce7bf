//! Kinetic and potential energy.

use crate::crba::world_pass;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::rnea::{check, check_rnea_lengths, forward_pass};
use modex_kinematics::Model;
use modex_lie::Twist;

/// Kinetic energy T = Σ_i ½ V_iᵀ J_i V_i (body twists). Writes `data.velocity`.
pub fn kinetic_energy(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<f64, DynamicsError> {
    check(model, "q", q)?;
    check(model, "qd", qd)?;
    check_rnea_lengths(model, data, q, Some(qd), None)?;
    forward_pass(model, data, q, Some(qd), None, Twist::ZERO);
    Ok(data
        .velocity
        .iter()
        .zip(&data.body_inertia)
        .map(|(v, i)| 0.5 * i.apply(v).dot(v))
        .sum())
}

/// Potential energy U = −Σ_i m_i gᵀ c_i (world-frame centres of mass; zero at the base origin).
/// Writes `data.world_from_joint`.
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64, DynamicsError> {
    check(model, "q", q)?;
    world_pass(model, data, q);
    Ok(model
        .joints
        .iter()
        .zip(&data.world_from_joint)
        .map(|(j, g)| -j.inertia.mass * model.gravity.dot(g.transform_point(j.inertia.com)))
        .sum())
}
