//! Parameter checks shared by the control laws: one place that words the allowed ranges.

use crate::error::ControlError;

/// Allowed range of gains that may be zero (a zero gain switches its term off).
pub(crate) const NON_NEGATIVE: &str = "a finite number >= 0";
/// Allowed range of slopes, widths and weights that must act.
pub(crate) const POSITIVE: &str = "a finite number > 0";

pub(crate) fn is_non_negative(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

pub(crate) fn is_positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// A scalar parameter satisfying `ok`.
pub(crate) fn scalar(
    field: &str,
    value: f64,
    ok: fn(f64) -> bool,
    allowed: &'static str,
) -> Result<(), ControlError> {
    if ok(value) {
        Ok(())
    } else {
        Err(ControlError::InvalidParameter {
            field: field.to_string(),
            value,
            allowed,
        })
    }
}

/// A per-joint parameter vector of length `dof` whose entries satisfy `ok`; `prefix` names
/// the enclosing parameter group (`"belbic."`, or `""`).
pub(crate) fn per_joint(
    prefix: &str,
    field: &'static str,
    values: &[f64],
    dof: usize,
    ok: fn(f64) -> bool,
    allowed: &'static str,
) -> Result<(), ControlError> {
    if values.len() != dof {
        return Err(ControlError::ParameterLength {
            field,
            expected: dof,
            got: values.len(),
        });
    }
    match values.iter().position(|&v| !ok(v)) {
        None => Ok(()),
        Some(i) => Err(ControlError::InvalidParameter {
            field: format!("{prefix}{field}[{i}]"),
            value: values[i],
            allowed,
        }),
    }
}

/// A saved per-joint state vector of length `dof` with finite entries.
pub(crate) fn state_vector(
    field: &'static str,
    values: &[f64],
    dof: usize,
) -> Result<(), ControlError> {
    if values.len() != dof {
        return Err(ControlError::InvalidState {
            field,
            problem: format!("has {} entries, expected {dof}", values.len()),
        });
    }
    if let Some(i) = modex_lie::finite::first_non_finite(values) {
        return Err(ControlError::InvalidState {
            field,
            problem: format!("entry {i} = {:?} is not finite", values[i]),
        });
    }
    Ok(())
}

/// An input vector of `len` finite entries (a control sample's q, a Riccati equation's A, …).
pub(crate) fn input_vector(what: &'static str, x: &[f64], len: usize) -> Result<(), ControlError> {
    if x.len() != len {
        return Err(ControlError::DimensionMismatch {
            what,
            expected: len,
            got: x.len(),
        });
    }
    if let Some(index) = modex_lie::finite::first_non_finite(x) {
        return Err(ControlError::NotFinite {
            what,
            index,
            value: x[index],
        });
    }
    Ok(())
}
