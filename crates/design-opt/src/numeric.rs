//! Physically computed counterparts of W(i) and T(i) (SPEC §2.14, "recommended extra"):
//! W_num(i), the Monte-Carlo reachable volume of the i-module-plus-end-effector arm (§2.15), and
//! T_num(i), the largest |τ₃| = |φ₃(q)| over the quasi-static sweep "every revolute joint
//! 0 → 30° together" (E2), for the robot built from the same module parameters.
//!
//! The arm is `modules` Extendable3 modules with body lengths (L₁, L₂, L₃) and masses
//! (M₁, M₂, M₃) — the module of `defaults::hyper_chain` at the defaults — followed by the SPEC
//! §1.5 end effector; gravity is (0, 0, −g). L₀ does not enter: the built module's nominal
//! length is L₁ + L₂ + L₃ (= L₀ at the defaults).

use crate::closed_form::{Alternative, DesignParameters};
use crate::error::DesignError;
use crate::units::{Torque, Volume};
use modex_dynamics::max_static_torque;
use modex_kinematics::Model;
use modex_kinematics::analysis::workspace::{VolumeEstimate, volume_with_convergence};
use modex_kinematics::module::{RobotDescription, defaults};
use serde::{Deserialize, Serialize};

/// Index of joint 3 (the first pitch joint), the joint T(i) is about.
pub const JOINT_3: usize = 2;

/// Sampling and sweep settings of the numeric objectives.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NumericConfig {
    /// N, Monte-Carlo samples of the volume estimate (SPEC §2.15: 10⁶).
    pub samples: usize,
    /// Voxel edge h (m; SPEC §2.15: 5 mm for the 7-DOF arms).
    pub voxel: f64,
    /// Seed of the joint samples (the same for every module count).
    pub seed: u64,
    /// Largest angle of the quasi-static sweep (degrees, at the I/O edge).
    pub sweep_max_deg: f64,
    /// Number of sweep angles, evenly spaced from 0 to `sweep_max_deg` (31: 1° steps).
    pub sweep_steps: usize,
}

impl Default for NumericConfig {
    /// N = 10⁶, h = 5 mm, seed 0, sweep 0 → 30° in 1° steps.
    fn default() -> Self {
        Self {
            samples: 1_000_000,
            voxel: 0.005,
            seed: 0,
            sweep_max_deg: 30.0,
            sweep_steps: 31,
        }
    }
}

/// The sweep angles (rad): `steps` values evenly spaced over [0, max_deg] degrees.
pub fn sweep_angles(max_deg: f64, steps: usize) -> Result<Vec<f64>, DesignError> {
    if !(max_deg > 0.0) || max_deg > 180.0 {
        return Err(DesignError::invalid(
            "sweep_max_deg",
            max_deg,
            "in (0, 180]",
        ));
    }
    if steps < 2 {
        return Err(DesignError::invalid("sweep_steps", steps as f64, ">= 2"));
    }
    Ok((0..steps)
        .map(|s| (max_deg * s as f64 / (steps - 1) as f64).to_radians())
        .collect())
}

/// The i-module-plus-end-effector arm of the design parameters (see the module docs).
pub fn design_robot(p: &DesignParameters, modules: usize) -> Result<RobotDescription, DesignError> {
    p.validate()?;
    if modules == 0 {
        return Err(DesignError::ModuleCountOutOfRange {
            what: "design_robot",
            value: 0,
            min: 1,
            max: usize::MAX,
        });
    }
    let mut list: Vec<_> = (0..modules)
        .map(|_| defaults::extendable3([p.l1, p.l2, p.l3], [p.m1, p.m2, p.m3]))
        .collect();
    list.push(defaults::end_effector());
    Ok(RobotDescription {
        name: format!("design-{modules}"),
        base_translation: [0.0; 3],
        base_rpy: [0.0; 3],
        gravity: [0.0, 0.0, -p.g],
        modules: list,
    })
}

/// W_num(i) and T_num(i) of one module count, with what they were computed from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NumericAlternative {
    /// Number of modules i.
    pub modules: usize,
    /// W_num(i) at (N, h), with the N → 2N and h → h/2 convergence check of SPEC §2.15.
    pub volume: VolumeEstimate,
    /// T_num(i) = max over the sweep of |φ₃| (N·m).
    pub torque: Torque,
    /// The seed of the joint samples.
    pub seed: u64,
    /// The sweep angles used for T_num (rad).
    pub sweep_angles: Vec<f64>,
}

impl NumericAlternative {
    /// The (W_num, T_num) pair as an alternative for the utilities.
    #[must_use]
    pub fn alternative(&self) -> Alternative {
        Alternative {
            modules: self.modules,
            volume: Volume::from_cubic_metres(self.volume.volume),
            torque: self.torque,
        }
    }
}

/// W_num(i), T_num(i) for each module count in `modules` (each ≥ 1).
pub fn numeric_alternatives(
    p: &DesignParameters,
    modules: &[usize],
    config: &NumericConfig,
) -> Result<Vec<NumericAlternative>, DesignError> {
    let angles = sweep_angles(config.sweep_max_deg, config.sweep_steps)?;
    modules
        .iter()
        .map(|&i| {
            let model = Model::from_description(&design_robot(p, i)?)?;
            let volume =
                volume_with_convergence(&model, config.samples, config.voxel, config.seed)?;
            let torque = max_static_torque(&model, JOINT_3, &angles)?;
            Ok(NumericAlternative {
                modules: i,
                volume,
                torque: Torque::from_newton_metres(torque),
                seed: config.seed,
                sweep_angles: angles.clone(),
            })
        })
        .collect()
}
