//! The continuous design search beyond the dissertation: how many Extendable3 modules (1–8)
//! and which module parameters (body lengths, stroke, masses; every module alike), judged on
//! four physically computed objectives:
//!
//! 1. reachable-workspace volume (maximised): voxel count of N seeded Monte-Carlo tool
//!    positions (SPEC §2.15; N = 10⁵, 5 mm voxels by default);
//! 2. the largest static torque at any revolute joint over the E2 sweep "every revolute joint
//!    0 → 30° together, extensions at 0" (minimised);
//! 3. total mass (minimised);
//! 4. mean Yoshikawa manipulability √det(J̃J̃ᵀ) of the velocity-scaled tip Jacobian
//!    J̃ = J_t diag(q̇_max) (eq. 24) over a seeded subset of in-limit configurations
//!    (maximised; 0 for a single module, which has fewer than 6 joints).
//!
//! Every random draw of design `item` comes from `ChaCha8Rng::seed_from_u64(seed)` with
//! `set_stream(item)`: first the workspace seed, then the manipulability configurations. An
//! evaluation depends on (config, design, item) only, never on the thread or the shard.

use crate::error::{DesignError, check_positive};
use crate::nsga2::{Candidate, Problem, Variable};
use crate::numeric::sweep_angles;
use crate::pareto::Sense;
use crate::units::{Torque, Volume};
use modex_dynamics::static_torque_sweep;
use modex_kinematics::analysis::manipulability::yoshikawa;
use modex_kinematics::analysis::workspace::{sample_tool_positions, voxel_volume};
use modex_kinematics::jacobian::jacobian_tip;
use modex_kinematics::module::{Module, RobotDescription, defaults};
use modex_kinematics::{Data, JointKind, Model};
use modex_lie::Twist;
use modex_sweep::Sweep;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Most modules a design may have (the search's compute grows linearly with it).
pub const MAX_MODULES: usize = 64;

/// The objectives' senses, in the order of [`DesignEvaluation::objectives`].
pub const SENSES: [Sense; 4] = [
    Sense::Maximise,
    Sense::Minimise,
    Sense::Minimise,
    Sense::Maximise,
];

/// Names of the objectives, in the same order.
pub const OBJECTIVES: [&str; 4] = [
    "workspace_volume",
    "max_static_torque",
    "total_mass",
    "mean_manipulability",
];

/// An interval [lower, upper] of a continuous design variable.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
}

impl Bounds {
    const fn new(lower: f64, upper: f64) -> Self {
        Self { lower, upper }
    }
}

/// The search box: bounds of every decision variable (SI). The defaults span ½× to 1.5× the
/// SPEC §1.4 module (stroke 10–50 mm around the 30 mm default).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpace {
    /// Smallest number of modules.
    pub modules_min: usize,
    /// Largest number of modules.
    pub modules_max: usize,
    /// Extension (carriage) body length (m); default body 80 mm.
    pub extension_length: Bounds,
    /// Roll body length, up to the pitch axis (m); default 70 mm.
    pub roll_length: Bounds,
    /// Pitch (distal) body length (m); default 30 mm.
    pub pitch_length: Bounds,
    /// Extension stroke (m); default 30 mm.
    pub stroke: Bounds,
    /// Extension body mass (kg); default 0.30 kg.
    pub extension_mass: Bounds,
    /// Roll body mass (kg); default 0.30 kg.
    pub roll_mass: Bounds,
    /// Pitch body mass (kg); default 0.15 kg.
    pub pitch_mass: Bounds,
}

impl Default for DesignSpace {
    fn default() -> Self {
        Self {
            modules_min: 1,
            modules_max: 8,
            extension_length: Bounds::new(0.040, 0.120),
            roll_length: Bounds::new(0.035, 0.105),
            pitch_length: Bounds::new(0.015, 0.045),
            stroke: Bounds::new(0.010, 0.050),
            extension_mass: Bounds::new(0.15, 0.45),
            roll_mass: Bounds::new(0.15, 0.45),
            pitch_mass: Bounds::new(0.075, 0.225),
        }
    }
}

/// Everything a design evaluation depends on besides the design and its item id. In a config
/// file every field is optional (the [`Default`] fills the rest).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DesignProblemConfig {
    /// The search box.
    pub space: DesignSpace,
    /// Side of every module's square cross-section (m).
    pub cross_section: f64,
    /// Gravitational acceleration (m/s², along −z).
    pub gravity: f64,
    /// Monte-Carlo samples of the workspace volume per design.
    pub workspace_samples: usize,
    /// Voxel edge of the workspace volume (m).
    pub voxel: f64,
    /// Configurations averaged for the manipulability objective.
    pub manipulability_samples: usize,
    /// Largest angle of the static-torque sweep (degrees).
    pub sweep_max_deg: f64,
    /// Angles of the sweep (evenly spaced from 0).
    pub sweep_steps: usize,
    /// Seed of every random stream.
    pub seed: u64,
}

impl Default for DesignProblemConfig {
    /// 10⁵ workspace samples at 5 mm, 1000 manipulability samples, sweep 0 → 30° in 1° steps,
    /// 40 mm cross-section, g = 9.81 m/s², seed 0.
    fn default() -> Self {
        Self {
            space: DesignSpace::default(),
            cross_section: defaults::CROSS_SECTION,
            gravity: 9.81,
            workspace_samples: 100_000,
            voxel: 0.005,
            manipulability_samples: 1000,
            sweep_max_deg: 30.0,
            sweep_steps: 31,
            seed: 0,
        }
    }
}

impl DesignProblemConfig {
    /// Checks bounds (finite, ordered, positive), counts and sizes; errors name the field.
    pub fn validate(&self) -> Result<(), DesignError> {
        let s = &self.space;
        if s.modules_min < 1 || s.modules_min > s.modules_max || s.modules_max > MAX_MODULES {
            return Err(DesignError::ModuleCountOutOfRange {
                what: "space.modules_min..=space.modules_max",
                value: if s.modules_min < 1 {
                    s.modules_min
                } else {
                    s.modules_max
                },
                min: 1,
                max: MAX_MODULES,
            });
        }
        for (name, b) in self.bounds() {
            check_positive(&format!("space.{name}.lower"), b.lower)?;
            if !(b.upper >= b.lower) || !b.upper.is_finite() {
                return Err(DesignError::invalid(
                    format!("space.{name}.upper"),
                    b.upper,
                    format!("finite and >= lower = {:?}", b.lower),
                ));
            }
        }
        check_positive("cross_section", self.cross_section)?;
        check_positive("gravity", self.gravity)?;
        check_positive("voxel", self.voxel)?;
        for (field, n) in [
            ("workspace_samples", self.workspace_samples),
            ("manipulability_samples", self.manipulability_samples),
        ] {
            if n == 0 {
                return Err(DesignError::invalid(field, 0.0, ">= 1"));
            }
        }
        sweep_angles(self.sweep_max_deg, self.sweep_steps)?;
        Ok(())
    }

    fn bounds(&self) -> [(&'static str, Bounds); 7] {
        let s = &self.space;
        [
            ("extension_length", s.extension_length),
            ("roll_length", s.roll_length),
            ("pitch_length", s.pitch_length),
            ("stroke", s.stroke),
            ("extension_mass", s.extension_mass),
            ("roll_mass", s.roll_mass),
            ("pitch_mass", s.pitch_mass),
        ]
    }

    /// The decision variables: `modules` (integer), then the seven continuous parameters in
    /// the order of [`ModuleDesign::from_variables`].
    #[must_use]
    pub fn variables(&self) -> Vec<Variable> {
        let s = &self.space;
        let mut v = vec![Variable::integer(
            "modules",
            s.modules_min as i64,
            s.modules_max as i64,
        )];
        v.extend(
            self.bounds()
                .iter()
                .map(|(name, b)| Variable::continuous(name, b.lower, b.upper)),
        );
        v
    }
}

/// One design: the module count and the parameters every module shares.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModuleDesign {
    /// Number of Extendable3 modules (before the end effector).
    pub modules: usize,
    /// Body lengths: extension, roll, pitch (m).
    pub lengths: [f64; 3],
    /// Extension stroke (m).
    pub stroke: f64,
    /// Body masses: extension, roll, pitch (kg).
    pub masses: [f64; 3],
}

impl ModuleDesign {
    /// From a decision vector [modules, l_ext, l_roll, l_pitch, stroke, m_ext, m_roll, m_pitch].
    pub fn from_variables(x: &[f64]) -> Result<Self, DesignError> {
        if x.len() != 8 {
            return Err(DesignError::DimensionMismatch {
                what: "design variables".into(),
                expected: 8,
                got: x.len(),
            });
        }
        if let Some(index) = modex_lie::finite::first_non_finite(x) {
            return Err(DesignError::NotFinite {
                what: "design variables".into(),
                index,
                value: x[index],
            });
        }
        if x[0] < 1.0 || x[0].fract() != 0.0 || x[0] > MAX_MODULES as f64 {
            return Err(DesignError::invalid(
                "modules",
                x[0],
                format!("an integer in 1..={MAX_MODULES}"),
            ));
        }
        Ok(Self {
            modules: x[0] as usize,
            lengths: [x[1], x[2], x[3]],
            stroke: x[4],
            masses: [x[5], x[6], x[7]],
        })
    }

    /// The SPEC §1.4 module (80, 70, 30 mm; 30 mm stroke; 0.30, 0.30, 0.15 kg), `modules` times.
    #[must_use]
    pub fn spec_default(modules: usize) -> Self {
        Self {
            modules,
            lengths: [0.08, 0.07, 0.03],
            stroke: defaults::STROKE,
            masses: [0.30, 0.30, 0.15],
        }
    }

    /// The robot: `modules` Extendable3 modules with these parameters, then the SPEC §1.5 end
    /// effector. Not validated here (`Model::from_description` does that).
    #[must_use]
    pub fn robot(&self, cross_section: f64, gravity: f64) -> RobotDescription {
        let module = match defaults::extendable3(self.lengths, self.masses) {
            Module::Extendable3(mut e) => {
                e.cross_section = cross_section;
                e.extension.upper = Some(self.stroke);
                Module::Extendable3(e)
            }
            other => other,
        };
        let mut modules = vec![module; self.modules];
        modules.push(defaults::end_effector());
        RobotDescription {
            name: format!("design-{}", self.modules),
            base_translation: [0.0; 3],
            base_rpy: [0.0; 3],
            gravity: [0.0, 0.0, -gravity],
            modules,
        }
    }
}

/// The objectives of one design and what they were computed from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DesignEvaluation {
    /// The item id that seeded the evaluation.
    pub item: u64,
    /// The design.
    pub design: ModuleDesign,
    /// Reachable-workspace volume (m³).
    pub workspace_volume: Volume,
    /// The largest static torque over the sweep at any revolute joint (N·m).
    pub max_static_torque: Torque,
    /// Index of the joint that carries it (0-based).
    pub most_loaded_joint: usize,
    /// Total mass of the robot, end effector included (kg).
    pub total_mass: f64,
    /// Mean Yoshikawa manipulability of J̃ = J_t diag(q̇_max) (m³/s³·rad³/s³: three linear and
    /// three angular rows).
    pub mean_manipulability: f64,
    /// Seed handed to `sample_tool_positions`.
    pub workspace_seed: u64,
    /// Workspace samples used.
    pub workspace_samples: usize,
    /// Voxel edge used (m).
    pub voxel: f64,
}

impl DesignEvaluation {
    /// The objectives in the order and senses of [`SENSES`].
    #[must_use]
    pub fn objectives(&self) -> [f64; 4] {
        [
            self.workspace_volume.cubic_metres(),
            self.max_static_torque.newton_metres(),
            self.total_mass,
            self.mean_manipulability,
        ]
    }
}

/// Reusable buffers of the manipulability objective for one model.
#[derive(Clone, Debug)]
pub struct ManipulabilityWorkspace {
    data: Data,
    q: Vec<f64>,
    scaled: Vec<Twist>,
    /// (offset, span, q̇_max) per joint: q = offset + span·u.
    maps: Vec<(f64, f64, f64)>,
}

impl ManipulabilityWorkspace {
    /// Buffers sized for `model`.
    #[must_use]
    pub fn new(model: &Model) -> Self {
        let maps = model
            .joints
            .iter()
            .map(|j| {
                let (offset, span) = if j.limits.is_continuous() {
                    (-std::f64::consts::PI, 2.0 * std::f64::consts::PI)
                } else {
                    (j.limits.lower, j.limits.upper - j.limits.lower)
                };
                (offset, span, j.limits.velocity)
            })
            .collect();
        Self {
            data: model.create_data(),
            q: vec![0.0; model.nq()],
            scaled: vec![Twist::ZERO; model.nq()],
            maps,
        }
    }
}

/// Mean over `samples` configurations drawn uniformly within the limits from `rng` (joint
/// order, continuous joints over [−π, π)) of Yoshikawa's √det(J̃J̃ᵀ), J̃ = J_t diag(q̇_max).
/// Allocates nothing.
pub fn mean_manipulability(
    model: &Model,
    ws: &mut ManipulabilityWorkspace,
    rng: &mut ChaCha8Rng,
    samples: usize,
) -> Result<f64, DesignError> {
    if samples == 0 {
        return Err(DesignError::invalid("samples", 0.0, ">= 1"));
    }
    if ws.q.len() != model.nq() {
        return Err(DesignError::DimensionMismatch {
            what: "manipulability workspace (joints)".into(),
            expected: model.nq(),
            got: ws.q.len(),
        });
    }
    // Fewer than 6 joints: J̃J̃ᵀ has rank < 6 and w ≡ 0; the determinant would give rounding
    // noise (~1e-20) instead.
    if model.nq() < 6 {
        return Ok(0.0);
    }
    let mut sum = 0.0;
    for _ in 0..samples {
        for (q, &(offset, span, _)) in ws.q.iter_mut().zip(&ws.maps) {
            *q = offset + span * rng.random::<f64>();
        }
        let jt = jacobian_tip(model, &mut ws.data, &ws.q)?;
        for ((s, c), &(_, _, qd_max)) in ws.scaled.iter_mut().zip(jt).zip(&ws.maps) {
            *s = Twist::new(c.v * qd_max, c.w * qd_max);
        }
        sum += yoshikawa(&ws.scaled);
    }
    Ok(sum / samples as f64)
}

/// Evaluates one design with the random streams of `item` (see the module docs). A design the
/// robot builder rejects is an error naming the item.
pub fn evaluate_design(
    config: &DesignProblemConfig,
    design: &ModuleDesign,
    item: u64,
) -> Result<DesignEvaluation, DesignError> {
    config.validate()?;
    if design.modules == 0 || design.modules > MAX_MODULES {
        return Err(DesignError::ModuleCountOutOfRange {
            what: "design.modules",
            value: design.modules,
            min: 1,
            max: MAX_MODULES,
        });
    }
    let model = Model::from_description(&design.robot(config.cross_section, config.gravity))
        .map_err(|source| DesignError::InvalidDesign { item, source })?;
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    rng.set_stream(item);
    let workspace_seed = rng.random::<u64>();
    let points = sample_tool_positions(&model, config.workspace_samples, workspace_seed)?;
    let volume = voxel_volume(&points, config.voxel)?;
    drop(points);

    let angles = sweep_angles(config.sweep_max_deg, config.sweep_steps)?;
    let sweep = static_torque_sweep(&model, &angles, 0.0)?;
    let (mut most_loaded_joint, mut max_torque) = (0, 0.0);
    for (j, joint) in model.joints.iter().enumerate() {
        if joint.motion.kind() != JointKind::Revolute {
            continue;
        }
        let t = sweep.iter().map(|row| row[j].abs()).fold(0.0, f64::max);
        if t > max_torque {
            (most_loaded_joint, max_torque) = (j, t);
        }
    }

    let mut ws = ManipulabilityWorkspace::new(&model);
    let manipulability =
        mean_manipulability(&model, &mut ws, &mut rng, config.manipulability_samples)?;
    Ok(DesignEvaluation {
        item,
        design: *design,
        workspace_volume: Volume::from_cubic_metres(volume),
        max_static_torque: Torque::from_newton_metres(max_torque),
        most_loaded_joint,
        total_mass: model.total_mass(),
        mean_manipulability: manipulability,
        workspace_seed,
        workspace_samples: config.workspace_samples,
        voxel: config.voxel,
    })
}

/// The design search as an NSGA-II [`Problem`].
#[derive(Clone, Debug)]
pub struct DesignProblem {
    config: DesignProblemConfig,
    variables: Vec<Variable>,
}

impl DesignProblem {
    /// The problem of a validated config.
    pub fn new(config: DesignProblemConfig) -> Result<Self, DesignError> {
        config.validate()?;
        Ok(Self {
            variables: config.variables(),
            config,
        })
    }

    /// The config.
    #[must_use]
    pub fn config(&self) -> &DesignProblemConfig {
        &self.config
    }

    /// The full evaluation of a candidate (its decoded variables, seeded by its item id).
    pub fn evaluate_candidate(
        &self,
        candidate: &Candidate,
    ) -> Result<DesignEvaluation, DesignError> {
        let design = ModuleDesign::from_variables(&candidate.variables)?;
        evaluate_design(&self.config, &design, candidate.id.item())
    }
}

impl Problem for DesignProblem {
    fn variables(&self) -> &[Variable] {
        &self.variables
    }

    fn senses(&self) -> &[Sense] {
        &SENSES
    }

    fn evaluate(&self, candidate: &Candidate, objectives: &mut [f64]) -> Result<(), DesignError> {
        if objectives.len() != SENSES.len() {
            return Err(DesignError::DimensionMismatch {
                what: "design objectives".into(),
                expected: SENSES.len(),
                got: objectives.len(),
            });
        }
        objectives.copy_from_slice(&self.evaluate_candidate(candidate)?.objectives());
        Ok(())
    }
}

/// One NSGA-II generation's evaluations as a sweep: the problem config and the candidates of
/// one `Nsga2::ask`. Task t evaluates `candidates[t]` (seeded by its item id).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSweepConfig {
    /// The problem.
    pub problem: DesignProblemConfig,
    /// The candidates to evaluate.
    pub candidates: Vec<Candidate>,
}

/// [`DesignSweepConfig`] ready to run shard by shard.
#[derive(Clone, Debug)]
pub struct DesignSweep {
    config: DesignSweepConfig,
    problem: DesignProblem,
}

impl DesignSweep {
    /// Validates the problem config and every candidate's decision vector.
    pub fn new(config: DesignSweepConfig) -> Result<Self, DesignError> {
        let problem = DesignProblem::new(config.problem)?;
        for c in &config.candidates {
            ModuleDesign::from_variables(&c.variables)?;
        }
        Ok(Self { config, problem })
    }
}

impl Sweep for DesignSweep {
    const KIND: &'static str = "design";
    type Config = DesignSweepConfig;
    type Output = DesignEvaluation;
    type Error = DesignError;

    fn config(&self) -> &DesignSweepConfig {
        &self.config
    }

    fn seed(&self) -> u64 {
        self.config.problem.seed
    }

    fn task_count(&self) -> u64 {
        self.config.candidates.len() as u64
    }

    fn run_task(&self, task: u64) -> Result<DesignEvaluation, DesignError> {
        let candidate = usize::try_from(task)
            .ok()
            .and_then(|t| self.config.candidates.get(t))
            .ok_or(DesignError::DimensionMismatch {
                what: "task id (one per candidate)".into(),
                expected: self.config.candidates.len(),
                got: usize::try_from(task).unwrap_or(usize::MAX),
            })?;
        self.problem.evaluate_candidate(candidate)
    }
}
