//! Parameter perturbation (SPEC §2.9): the "true plant" whose body lengths and masses are
//! scaled by factors 1 + δ, with the inertias recomputed from the scaled bodies.

use crate::error::DynamicsError;
use modex_kinematics::module::{JointBody, Module, RobotDescription};
use modex_kinematics::{KinematicsError, Model};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Multiplicative factors per body (in joint order): lengths and masses.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterFactors {
    /// Factor on each body's length.
    pub length: Vec<f64>,
    /// Factor on each body's mass.
    pub mass: Vec<f64>,
}

impl ParameterFactors {
    /// Every factor equal to `1 + delta` (the worst case of SPEC E8/E9: δ = +0.10, +0.05).
    #[must_use]
    pub fn uniform(n: usize, delta: f64) -> Self {
        Self {
            length: vec![1.0 + delta; n],
            mass: vec![1.0 + delta; n],
        }
    }

    /// Factors 1 + δ with δ ~ U[−max_delta, max_delta], drawn from
    /// `ChaCha8Rng::seed_from_u64(seed)`: lengths first, then masses, in joint order.
    #[must_use]
    pub fn seeded(n: usize, max_delta: f64, seed: u64) -> Self {
        Self::drawn(n, max_delta, &mut ChaCha8Rng::seed_from_u64(seed))
    }

    /// Factors 1 + δ with δ ~ U[−max_delta, max_delta] drawn from `rng` (lengths first, then
    /// masses, in joint order): one stream per draw, as DESIGN §9 asks
    /// (`seed_from_u64(seed)` then `set_stream(draw)`).
    pub fn drawn(n: usize, max_delta: f64, rng: &mut impl rand::Rng) -> Self {
        let mut draw = || {
            1.0 + if max_delta > 0.0 {
                rng.random_range(-max_delta..=max_delta)
            } else {
                0.0
            }
        };
        let length = (0..n).map(|_| draw()).collect();
        let mass = (0..n).map(|_| draw()).collect();
        Self { length, mass }
    }
}

fn scale(b: &JointBody, fl: f64, fm: f64) -> JointBody {
    JointBody {
        length: b.length * fl,
        mass: b.mass * fm,
        com: b.com.map(|c| c.map(|x| x * fl)),
        // An explicit inertia scales with the mass and the square of the length.
        inertia: b.inertia.map(|i| {
            let k = fm * fl * fl;
            modex_kinematics::module::InertiaTensor {
                ixx: i.ixx * k,
                iyy: i.iyy * k,
                izz: i.izz * k,
                ixy: i.ixy * k,
                ixz: i.ixz * k,
                iyz: i.iyz * k,
            }
        }),
        ..b.clone()
    }
}

/// The description with every body scaled; default (cuboid) inertias are recomputed by the
/// builder from the new length and mass, the cross-section is unchanged.
pub fn perturbed_description(
    desc: &RobotDescription,
    factors: &ParameterFactors,
) -> Result<RobotDescription, DynamicsError> {
    let n: usize = desc.modules.iter().map(|m| m.joints().len()).sum();
    for (what, f) in [("length", &factors.length), ("mass", &factors.mass)] {
        if f.len() != n {
            return Err(KinematicsError::DimensionMismatch {
                what: if what == "length" {
                    "factors.length"
                } else {
                    "factors.mass"
                },
                expected: n,
                got: f.len(),
            }
            .into());
        }
        if let Some((index, &value)) = f
            .iter()
            .enumerate()
            .find(|(_, x)| !(x.is_finite() && **x > 0.0))
        {
            return Err(DynamicsError::InvalidPerturbation {
                what,
                index,
                value,
                problem: "factors must be finite and > 0".into(),
            });
        }
    }
    let mut k = 0;
    let mut next = |b: &JointBody| {
        let s = scale(b, factors.length[k], factors.mass[k]);
        k += 1;
        s
    };
    let modules = desc
        .modules
        .iter()
        .map(|m| match m {
            Module::Extendable3(e) => {
                let mut e = e.clone();
                e.extension = next(&e.extension);
                e.roll = next(&e.roll);
                e.pitch = next(&e.pitch);
                Module::Extendable3(e)
            }
            Module::Serpentine2(s) => {
                let mut s = s.clone();
                s.pitch = next(&s.pitch);
                s.yaw = next(&s.yaw);
                Module::Serpentine2(s)
            }
            Module::Rigid1(r) => {
                let mut r = r.clone();
                r.joint = next(&r.joint);
                Module::Rigid1(r)
            }
            Module::EndEffector(e) => {
                let mut e = e.clone();
                e.joint = next(&e.joint);
                Module::EndEffector(e)
            }
        })
        .collect();
    Ok(RobotDescription {
        name: format!("{}-perturbed", desc.name),
        modules,
        ..desc.clone()
    })
}

/// The perturbed model ("true plant").
pub fn perturbed_model(
    desc: &RobotDescription,
    factors: &ParameterFactors,
) -> Result<Model, DynamicsError> {
    Ok(Model::from_description(&perturbed_description(
        desc, factors,
    )?)?)
}
