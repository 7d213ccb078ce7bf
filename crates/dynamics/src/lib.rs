#![doc = include_str!("../README.md")]

pub mod aba;
mod articulated;
pub mod coriolis;
pub mod crba;
pub mod data;
pub mod derivatives;
pub mod energy;
pub mod error;
pub mod global;
pub mod minverse;
mod motion;
pub mod perturb;
pub mod rnea;
pub mod static_torque;
#[cfg(test)]
mod test_support;

pub use aba::aba;
pub use coriolis::coriolis_matrix;
pub use crba::{crba, crba_body_frame, crba_world_frame, mass_matrix_cholesky, solve_mass_matrix};
pub use data::Data;
pub use derivatives::{AbaDerivatives, aba_derivatives, gravity_derivative, rnea_derivatives};
pub use energy::{kinetic_energy, potential_energy};
pub use error::DynamicsError;
pub use global::GlobalForm;
pub use minverse::minverse;
pub use perturb::{ParameterFactors, perturbed_description, perturbed_model};
pub use rnea::{
    generalized_gravity, nonlinear_effects, rnea, rnea_with_tool_wrench, rnea_without_gravity,
};
pub use static_torque::{max_static_torque, static_torque_sweep};
