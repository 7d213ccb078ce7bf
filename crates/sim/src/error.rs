//! The error type of modex-sim.

use modex_dynamics::DynamicsError;
use modex_kinematics::KinematicsError;

/// What can go wrong setting up or running a simulation. A run that diverges is not an error
/// of the caller: it is reported through `guard::Divergence`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A vector has the wrong length.
    #[error("{what} has {got} entries, expected {expected}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// An input value is outside its allowed range.
    #[error("{field} = {value:?} is invalid: {allowed}")]
    InvalidParameter {
        /// The offending field.
        field: String,
        /// Its value.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// The dynamics rejected an input.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The kinematics rejected an input.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// A controller rejected its parameters or input.
    #[error(transparent)]
    Control(#[from] modex_control::ControlError),
    /// The planner rejected an input.
    #[error(transparent)]
    Planner(#[from] modex_planner::PlannerError),
    /// The redundancy resolver rejected an input.
    #[error(transparent)]
    Redundancy(#[from] modex_redundancy::RedundancyError),
    /// A controller label that names no controller.
    #[error("controller `{label}` is unknown; known: {}", known.join(", "))]
    UnknownController {
        /// The label as given.
        label: String,
        /// The labels that exist.
        known: Vec<String>,
    },
    /// A controller's parameters were rejected when building it.
    #[error("controller `{label}`: {source}")]
    InvalidController {
        /// The controller's label.
        label: String,
        /// Why its parameters were rejected.
        #[source]
        source: modex_control::ControlError,
    },
    /// A mission cannot be set up as described.
    #[error("mission `{field}`: {problem}")]
    InvalidMission {
        /// The offending setting, e.g. `start` or `plant.disturbance`.
        field: String,
        /// What is wrong and what is allowed.
        problem: String,
    },
    /// A joint trajectory CSV (the `trajectory_file` module's format) cannot be read or used.
    #[error("{file}{}: {problem}", line.map_or(String::new(), |l| format!(": line {l}")))]
    TrajectoryFile {
        /// The file.
        file: String,
        /// Its line (1-based; the header is line 1), when one is at fault.
        line: Option<usize>,
        /// What is wrong.
        problem: String,
    },
}

/// Checks that `x` has `n` finite entries.
pub(crate) fn check_vector(what: &'static str, x: &[f64], n: usize) -> Result<(), SimError> {
    if x.len() != n {
        return Err(SimError::DimensionMismatch {
            what,
            expected: n,
            got: x.len(),
        });
    }
    if let Some(i) = modex_lie::finite::first_non_finite(x) {
        return Err(SimError::InvalidParameter {
            field: format!("{what}[{i}]"),
            value: x[i],
            allowed: "a finite number",
        });
    }
    Ok(())
}

/// Checks that a step size is positive and finite.
pub(crate) fn check_step(field: &str, h: f64) -> Result<(), SimError> {
    if h > 0.0 && h.is_finite() {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            field: field.into(),
            value: h,
            allowed: "a positive, finite step (s)",
        })
    }
}
