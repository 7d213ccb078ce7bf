//! The controller's nominal model: M₀ and f₀ = C₀q̇ + g₀ of SPEC §2.9, evaluated through the
//! same PBP code as the plant (`modex-dynamics`) in buffers the controller owns.

use crate::error::ControlError;
use modex_dynamics::{Data, rnea};
use modex_kinematics::Model;

/// The nominal model (M₀, f₀) a controller or monitor evaluates, with its own dynamics buffers.
///
/// The model and its [`Data`] live together because `Data` copies the model's inertias: pairing
/// a `Data` with another model (say the perturbed plant) would silently mix parameters.
#[derive(Clone, Debug)]
pub struct NominalModel {
    model: Model,
    data: Data,
}

impl NominalModel {
    /// Owns a copy of `model` (the controller's nominal parameters) and buffers for it.
    #[must_use]
    pub fn new(model: &Model) -> Self {
        Self {
            model: model.clone(),
            data: Data::new(model),
        }
    }

    /// The nominal model.
    #[must_use]
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Number of joints n.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.model.nq()
    }

    /// f₀(q, q̇) + M₀(q)·a into `out`, by one RNEA pass: the equivalent control of eq. 57 with
    /// a = q̈_d + Λė costs O(n) and needs neither M₀ nor its factor.
    pub fn inverse_dynamics(
        &mut self,
        q: &[f64],
        qd: &[f64],
        a: &[f64],
        out: &mut [f64],
    ) -> Result<(), ControlError> {
        if out.len() != self.dof() {
            return Err(ControlError::DimensionMismatch {
                what: "out",
                expected: self.dof(),
                got: out.len(),
            });
        }
        let tau = rnea(&self.model, &mut self.data, q, qd, a)?;
        out.copy_from_slice(tau);
        Ok(())
    }

    /// Sets the gravitational acceleration (m/s², in the model's world frame): for a
    /// controller whose base turns, e.g. one module of a decentralised arm.
    pub fn set_gravity(&mut self, gravity: [f64; 3]) -> Result<(), ControlError> {
        if let Some(index) = gravity.iter().position(|g| !g.is_finite()) {
            return Err(ControlError::NotFinite {
                what: "gravity",
                index,
                value: gravity[index],
            });
        }
        self.model.gravity = glam::DVec3::from_array(gravity);
        Ok(())
    }

    /// The model and its buffers, for the other `modex-dynamics` algorithms (CRBA, h).
    pub fn parts_mut(&mut self) -> (&Model, &mut Data) {
        (&self.model, &mut self.data)
    }
}
