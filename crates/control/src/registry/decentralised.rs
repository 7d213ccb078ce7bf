//! Decentralised per-module control (the dissertation's future work: "a distributed control
//! strategy to have fewer side effects" as the number of control variables grows).
//!
//! Each module runs its own instance of a law on its own joints with a model of **its own
//! module alone**: its bodies, as if its base were fixed, with no load beyond its tip. What the
//! rest of the arm does to it — the distal modules' weight and inertia, the proximal modules'
//! motion — is left to the law's robust part, as a disturbance. The one thing a module needs
//! from outside is where "down" is: gravity in its base frame, R_baseᵀ g, which an
//! inclinometer at the module's base would measure; here it is the orientation of the
//! module's base frame by forward kinematics of the measured joint angles on the nominal
//! chain. With a single module this is the centralised law exactly (bit for bit).
//!
//! The parameters are the centralised law's, per joint over the whole arm: module m takes the
//! slice of its joints (see [`ControllerParams::restricted`]).

use crate::error::ControlError;
use crate::law::{ControlInput, ControlOutput, Controller, Law};
use crate::registry::{
    ControlLaw, ControllerParams, ControllerState, Registered, TunableController,
};
use modex_kinematics::module::RobotDescription;
use modex_kinematics::{Data as KinematicsData, Model, forward_kinematics};
use std::ops::Range;

/// One module's controller and the joints it drives.
#[derive(Debug)]
struct Local {
    joints: Range<usize>,
    controller: Box<dyn TunableController>,
}

/// A law run per module on each module's own model (see the module docs).
#[derive(Debug)]
pub struct Decentralised {
    params: ControllerParams,
    /// The whole nominal chain: only its forward kinematics are used (module base frames).
    chain: Model,
    frames: KinematicsData,
    modules: Vec<Local>,
    output: ControlOutput,
}

impl Decentralised {
    /// One controller of `params`' law per module of `nominal`, each on a model of its module
    /// alone (base at the origin, the robot's gravity) with its joints' slice of `params`.
    pub fn new(nominal: &Model, params: ControllerParams) -> Result<Self, ControlError> {
        let n = nominal.nq();
        if matches!(params, ControllerParams::Decentralised(_)) {
            return Err(ControlError::InvalidParameter {
                field: "decentralised".into(),
                value: f64::NAN,
                allowed: "a law of the family, not another decentralised controller",
            });
        }
        params.validate(n)?;
        let mut modules = Vec::with_capacity(nominal.modules.len());
        let mut start = 0;
        for (m, module) in nominal.modules.iter().enumerate() {
            let count = nominal.joints.iter().filter(|j| j.module == m).count();
            let joints = start..start + count;
            start += count;
            let local_model = Model::from_description(&RobotDescription {
                name: format!("{} module {}", nominal.name, m + 1),
                base_translation: [0.0; 3],
                base_rpy: [0.0; 3],
                gravity: nominal.gravity.to_array(),
                modules: vec![module.clone()],
            })
            .map_err(modex_dynamics::DynamicsError::from)?;
            let controller = params.restricted(joints.clone())?.build(&local_model)?;
            modules.push(Local { joints, controller });
        }
        Ok(Self {
            params,
            chain: nominal.clone(),
            frames: nominal.create_data(),
            modules,
            output: ControlOutput::new(n),
        })
    }

    /// Number of modules (each with its own controller).
    #[must_use]
    pub fn modules(&self) -> usize {
        self.modules.len()
    }

    /// Gravity in the base frame of the module whose first joint is `first` (its parent
    /// joint's frame; the robot's base for the first module), from the last forward
    /// kinematics.
    fn local_gravity(&self, first: usize) -> [f64; 3] {
        let rotation = if first == 0 {
            self.chain.world_from_base.rotation
        } else {
            self.frames.world_from_joint[first - 1].rotation
        };
        (rotation.transpose() * self.chain.gravity).to_array()
    }
}

impl Controller for Decentralised {
    fn dof(&self) -> usize {
        self.chain.nq()
    }

    fn step(&mut self, input: &ControlInput<'_>) -> Result<&ControlOutput, ControlError> {
        input.check(self.dof())?;
        forward_kinematics(&self.chain, &mut self.frames, input.q)
            .map_err(modex_dynamics::DynamicsError::from)?;
        for k in 0..self.modules.len() {
            let joints = self.modules[k].joints.clone();
            let gravity = self.local_gravity(joints.start);
            let local = &mut self.modules[k];
            local.controller.set_gravity(gravity)?;
            let j = joints.clone();
            let out = local.controller.step(&ControlInput {
                q: &input.q[j.clone()],
                qd: &input.qd[j.clone()],
                q_desired: &input.q_desired[j.clone()],
                qd_desired: &input.qd_desired[j.clone()],
                qdd_desired: &input.qdd_desired[j],
                sample_time: input.sample_time,
            })?;
            let o = &mut self.output;
            for (whole, part) in [
                (&mut o.tau, &out.tau),
                (&mut o.equivalent, &out.equivalent),
                (&mut o.robust, &out.robust),
                (&mut o.emotional, &out.emotional),
                (&mut o.error, &out.error),
                (&mut o.error_rate, &out.error_rate),
                (&mut o.sliding, &out.sliding),
                (&mut o.reference_acceleration, &out.reference_acceleration),
            ] {
                whole[joints.clone()].copy_from_slice(part);
            }
        }
        Ok(&self.output)
    }

    fn output(&self) -> &ControlOutput {
        &self.output
    }

    fn reset(&mut self) {
        for m in &mut self.modules {
            m.controller.reset();
        }
    }
}

impl Law for Decentralised {
    type Params = ControllerParams;
    type State = Vec<ControllerState>;

    fn params(&self) -> &ControllerParams {
        &self.params
    }

    fn set_params(&mut self, params: &ControllerParams) -> Result<(), ControlError> {
        params.validate(self.dof())?;
        let slices = self
            .modules
            .iter()
            .map(|m| params.restricted(m.joints.clone()))
            .collect::<Result<Vec<_>, _>>()?;
        // Every module must accept its slice before any changes (on error nothing changes).
        for (m, p) in self.modules.iter().zip(&slices) {
            p.validate(m.joints.len())?;
            if p.kind() != m.controller.parameters().kind() {
                return Err(ControlError::LawMismatch {
                    what: "parameters",
                    expected: "the law the decentralised controller was built with",
                    got: params.kind(),
                });
            }
        }
        for (m, p) in self.modules.iter_mut().zip(&slices) {
            m.controller.set_parameters(p)?;
        }
        self.params = params.clone();
        Ok(())
    }

    fn state(&self) -> Vec<ControllerState> {
        self.modules
            .iter()
            .map(|m| m.controller.save_state())
            .collect()
    }

    fn restore(&mut self, state: &Vec<ControllerState>) -> Result<(), ControlError> {
        if state.len() != self.modules.len() {
            return Err(ControlError::InvalidState {
                field: "modules",
                problem: format!(
                    "{} module states for {} modules",
                    state.len(),
                    self.modules.len()
                ),
            });
        }
        // Check every module's state on a copy first, so that an error changes nothing.
        let saved = self.state();
        for (m, s) in self.modules.iter_mut().zip(state) {
            if let Err(e) = m.controller.restore_state(s) {
                for (m, s) in self.modules.iter_mut().zip(&saved) {
                    let _ = m.controller.restore_state(s);
                }
                return Err(e);
            }
        }
        Ok(())
    }
}

impl Registered for Decentralised {
    const KIND: &'static str = "decentralised";

    fn label(&self) -> ControlLaw {
        ControlLaw::Decentralised
    }

    fn wrap_params(params: &ControllerParams) -> ControllerParams {
        ControllerParams::Decentralised(Box::new(params.clone()))
    }

    fn unwrap_params(params: &ControllerParams) -> Option<&ControllerParams> {
        match params {
            ControllerParams::Decentralised(inner) => Some(inner),
            _ => None,
        }
    }

    fn wrap_state(state: Vec<ControllerState>) -> ControllerState {
        ControllerState::Decentralised(state)
    }

    fn unwrap_state(state: &ControllerState) -> Option<&Vec<ControllerState>> {
        match state {
            ControllerState::Decentralised(s) => Some(s),
            _ => None,
        }
    }

    /// The arm's gravity: each module's is this, turned into its base frame at every step.
    fn set_gravity(&mut self, gravity: [f64; 3]) -> Result<(), ControlError> {
        if let Some(index) = gravity.iter().position(|g| !g.is_finite()) {
            return Err(ControlError::NotFinite {
                what: "gravity",
                index,
                value: gravity[index],
            });
        }
        self.chain.gravity = glam::DVec3::from_array(gravity);
        Ok(())
    }
}
