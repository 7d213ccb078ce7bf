//! Monte Carlo over uncertainty draws as a shardable sweep (DESIGN §9): task t runs
//! controller `t mod C` on the plant of draw `t / C` (lengths and masses × (1 + δ),
//! δ ~ U[−Δ, Δ] from `ChaCha8Rng::seed_from_u64(seed + draw)`), so a result depends on the task
//! only — never on the thread or the shard.

use crate::closed_loop::{JointMetrics, RunStatus};
use crate::e8;
use modex_control::ControllerParams;
use modex_dynamics::perturb::{ParameterFactors, perturbed_model};
use modex_kinematics::Model;
use modex_sweep::Sweep;
use serde::{Deserialize, Serialize};

/// The E8 Monte Carlo: controllers × uncertainty draws.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SingleLinkMonteCarloConfig {
    /// The controllers, by label, with their parameters.
    pub controllers: Vec<(String, ControllerParams)>,
    /// Uncertainty draws.
    pub draws: u64,
    /// Largest relative parameter change Δ (SPEC E8: 0.10).
    pub max_uncertainty: f64,
    /// Seed of draw 0 (draw d uses seed + d).
    pub seed: u64,
    /// Simulated duration (s).
    pub duration: f64,
}

impl SingleLinkMonteCarloConfig {
    /// SPEC E8: the given controllers, ±10 %, 7.5 s.
    pub fn e8(labels: &[&str], draws: u64, seed: u64) -> Result<Self, crate::SimError> {
        Ok(Self {
            controllers: labels
                .iter()
                .map(|l| e8::controller_params(l).map(|p| (l.to_string(), p)))
                .collect::<Result<_, _>>()?,
            draws,
            max_uncertainty: 0.10,
            seed,
            duration: e8::DURATION,
        })
    }
}

/// One Monte-Carlo run's outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloRun {
    /// Controller label.
    pub controller: String,
    /// Draw index.
    pub draw: u64,
    /// Seed of the draw's factors.
    pub seed: u64,
    /// Completed, or where it diverged.
    pub status: RunStatus,
    /// Per-joint metrics.
    pub joints: Vec<JointMetrics>,
}

/// [`SingleLinkMonteCarloConfig`] ready to run task by task.
#[derive(Clone, Debug)]
pub struct SingleLinkMonteCarlo {
    config: SingleLinkMonteCarloConfig,
    nominal: Model,
}

impl SingleLinkMonteCarlo {
    /// Checks the config (at least one controller and draw, Δ in [0, 1), positive duration).
    pub fn new(config: SingleLinkMonteCarloConfig) -> Result<Self, crate::SimError> {
        if config.controllers.is_empty() || config.draws == 0 {
            return Err(crate::SimError::InvalidParameter {
                field: "controllers × draws".into(),
                value: (config.controllers.len() as u64 * config.draws) as f64,
                allowed: "at least one controller and one draw",
            });
        }
        // Task ids are u64: controllers × draws must fit.
        if (config.controllers.len() as u64)
            .checked_mul(config.draws)
            .is_none()
        {
            return Err(crate::SimError::InvalidParameter {
                field: "draws".into(),
                value: config.draws as f64,
                allowed: "controllers × draws < 2^64 (task ids are u64)",
            });
        }
        if !(0.0..1.0).contains(&config.max_uncertainty) {
            return Err(crate::SimError::InvalidParameter {
                field: "max_uncertainty".into(),
                value: config.max_uncertainty,
                allowed: "in [0, 1)",
            });
        }
        crate::error::check_step("duration", config.duration)?;
        let nominal = Model::from_description(&e8::description())?;
        for (label, p) in &config.controllers {
            p.build(&nominal)
                .map_err(|source| crate::SimError::InvalidController {
                    label: label.clone(),
                    source,
                })?;
        }
        Ok(Self { config, nominal })
    }
}

impl Sweep for SingleLinkMonteCarlo {
    const KIND: &'static str = "single-link-monte-carlo";
    type Config = SingleLinkMonteCarloConfig;
    type Output = MonteCarloRun;
    type Error = crate::SimError;

    fn config(&self) -> &SingleLinkMonteCarloConfig {
        &self.config
    }

    fn seed(&self) -> u64 {
        self.config.seed
    }

    fn task_count(&self) -> u64 {
        self.config.controllers.len() as u64 * self.config.draws
    }

    fn run_task(&self, task: u64) -> Result<MonteCarloRun, crate::SimError> {
        let c = self.config.controllers.len() as u64;
        let (label, params) = &self.config.controllers[(task % c) as usize];
        let draw = task / c;
        let seed = self.config.seed.wrapping_add(draw);
        let n = self.nominal.nq();
        let factors = ParameterFactors::seeded(n, self.config.max_uncertainty, seed);
        let truth = perturbed_model(&e8::description(), &factors)?;
        let mut options = e8::options(false, 0);
        options.duration = self.config.duration;
        let report = e8::simulate(params, &truth, &self.nominal, &options)?;
        Ok(MonteCarloRun {
            controller: label.clone(),
            draw,
            seed,
            status: report.status,
            joints: report.joints,
        })
    }
}
