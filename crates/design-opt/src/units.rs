//! Physical quantities of the design objectives, SI inside.
//!
//! A volume or a torque is never a bare `f64` in this crate's API: it is built from a value
//! *with its unit* (`Volume::from_cubic_centimetres(1500.0)`) and read back the same way, so a
//! workspace in cm³ cannot be compared with a requirement in m³ by accident (SPEC check 50).
//! Serialised, both are their SI value.

use serde::{Deserialize, Serialize};

/// A volume, stored in m³.
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Volume(f64);

impl Volume {
    /// A volume of `v` m³.
    #[must_use]
    pub const fn from_cubic_metres(v: f64) -> Self {
        Self(v)
    }

    /// A volume of `v` cm³ (the dissertation's unit for W).
    #[must_use]
    pub fn from_cubic_centimetres(v: f64) -> Self {
        Self(v / 1e6)
    }

    /// A volume of `v` mm³.
    #[must_use]
    pub fn from_cubic_millimetres(v: f64) -> Self {
        Self(v / 1e9)
    }

    /// The value in m³.
    #[must_use]
    pub const fn cubic_metres(self) -> f64 {
        self.0
    }

    /// The value in cm³ (for display and reports).
    #[must_use]
    pub fn cubic_centimetres(self) -> f64 {
        self.0 * 1e6
    }

    /// The dimensionless ratio self / other.
    #[must_use]
    pub fn ratio(self, other: Self) -> f64 {
        self.0 / other.0
    }
}

/// A torque, stored in N·m.
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Torque(f64);

impl Torque {
    /// A torque of `t` N·m.
    #[must_use]
    pub const fn from_newton_metres(t: f64) -> Self {
        Self(t)
    }

    /// A torque of `t` N·mm (a pipeline run in millimetres).
    #[must_use]
    pub fn from_newton_millimetres(t: f64) -> Self {
        Self(t / 1e3)
    }

    /// The value in N·m.
    #[must_use]
    pub const fn newton_metres(self) -> f64 {
        self.0
    }

    /// The dimensionless ratio self / other.
    #[must_use]
    pub fn ratio(self, other: Self) -> f64 {
        self.0 / other.0
    }
}

/// Serde helper: a [`Volume`] field written in cm³ (config fields named `…_cm3`).
pub mod cubic_centimetres {
    use super::Volume;
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes the volume in cm³.
    pub fn serialize<S: Serializer>(v: &Volume, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_f64(v.cubic_centimetres())
    }

    /// Reads a volume given in cm³.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Volume, D::Error> {
        f64::deserialize(d).map(Volume::from_cubic_centimetres)
    }
}
