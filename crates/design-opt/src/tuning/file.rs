//! Tuning config files: strict TOML with errors located to the line and key, SI values.
//!
//! ```toml
//! name = "e8-law-b"
//!
//! [task]
//! robot = "e8"                  # "e8": the SPEC E8 module; or a robot file (relative path)
//! reference = "e8"              # "e8": SPEC E8's cosine; "cosine" (amplitude, period_s);
//!                               # "mission" (the kinematic run of `mission`, robot included);
//!                               # "file" (a joint trajectory CSV, `trajectory`, for `robot`)
//! # amplitude = [0.015, 0.785, 0.393]
//! # period_s = 2.5
//! # mission = "../scenarios/case-study.toml"
//! # trajectory = "path.csv"     # t_s, q_j (or joint names)[, qd_j, qdd_j]: evenly sampled
//! disturbance = "eq78"          # none | eq78 (3 joints) | eq79 (7 joints)
//! disturbance_hold_s = 0.001    # eq79's hold period
//! duration_s = 7.5
//! cycle_s = 2.5                 # optional: the error is the last complete cycle's
//! step_s = 1e-5
//! control_substeps = 1
//! integrator = "semi_implicit_euler"   # or rk4
//! max_position = 50.0           # divergence guard on |q| (m or rad)
//! uncertainty = 0.10            # Δ on lengths and masses
//! draws = 8
//! seed = 0
//!
//! [controller]                  # the base controller, as a scenario file's [[controller]]
//! label = "belbic-smc-law-b"
//! law = "belbic-smc-b"
//! sliding_slope = 5.0
//! emotional_gain = [4.0, 2.0, 1.5]
//! boundary_layer = [0.05, 0.5, 0.5]
//!
//! [[parameter]]                 # one per searched parameter
//! name = "sliding_slope"        # a parameter of the law
//! # joint = 0                   # one joint; absent: every joint (or the law's scalar)
//! relative = false              # true: a factor on the base value(s)
//! lower = 0.5
//! upper = 50.0
//! scale = "log"                 # or "linear"
//!
//! [scoring]
//! aggregate = "worst"           # or "mean" over the draws
//! error_scale = [0.001, 0.01, 0.01]   # m or rad that count as 1; one number for all
//! torque_limit = "robot"        # the robot's effort limits; or per-joint numbers; absent: none
//! gain_condition = "diagonal"   # the Lyapunov gain condition: diagonal | sufficient; absent:
//!                               # none (laws with a switching gain only: smc, belbic-smc-a/b)
//! reaching_rate = 0.0           # η per joint (or one number) of the condition; default 0
//!
//! [search]
//! population = 24
//! generations = 20
//! seed = 0
//! ```

use super::{
    Aggregate, GainCondition, Scale, Scoring, TrackingReference, TrackingTask, TunedParameter,
    TuningConfig, TuningDisturbance,
};
use crate::error::DesignError;
use crate::nsga2::Nsga2Options;
use modex_kinematics::error::{LocatedError, SourceText};
use modex_kinematics::{Model, RobotDescription};
use modex_sim::trajectory_file::read_joint_trajectory;
use modex_sim::{
    ControllerTable, CosineReference, DivergenceGuard, Integrator, LoopOptions, MissionObserver,
    MissionStep, SampledJointReference,
};
use serde::Deserialize;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileTuning {
    name: Spanned<String>,
    task: Spanned<FileTask>,
    controller: ControllerTable,
    parameter: Vec<Spanned<FileParameter>>,
    scoring: Option<Spanned<FileScoring>>,
    search: Option<Spanned<FileSearch>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileTask {
    robot: Option<Spanned<String>>,
    reference: Spanned<String>,
    amplitude: Option<Spanned<Vec<f64>>>,
    period_s: Option<Spanned<f64>>,
    mission: Option<Spanned<String>>,
    trajectory: Option<Spanned<String>>,
    disturbance: Option<Spanned<String>>,
    disturbance_hold_s: Option<Spanned<f64>>,
    duration_s: Option<Spanned<f64>>,
    cycle_s: Option<Spanned<f64>>,
    step_s: Option<Spanned<f64>>,
    control_substeps: Option<Spanned<i64>>,
    integrator: Option<Integrator>,
    max_position: Option<Spanned<f64>>,
    uncertainty: Option<Spanned<f64>>,
    draws: Option<Spanned<i64>>,
    seed: Option<Spanned<i64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileParameter {
    name: Spanned<String>,
    joint: Option<Spanned<i64>>,
    relative: Option<bool>,
    lower: Spanned<f64>,
    upper: Spanned<f64>,
    scale: Option<Scale>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum PerJointOrName {
    All(f64),
    Each(Vec<f64>),
    Name(String),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileScoring {
    aggregate: Option<Aggregate>,
    error_scale: Option<Spanned<PerJointOrName>>,
    torque_limit: Option<Spanned<PerJointOrName>>,
    gain_condition: Option<Spanned<String>>,
    reaching_rate: Option<Spanned<PerJointOrName>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSearch {
    population: Option<Spanned<i64>>,
    generations: Option<Spanned<i64>>,
    seed: Option<Spanned<i64>>,
}

/// A tuning file's text, its name and its folder (relative paths in it are resolved there).
struct Ctx<'a> {
    source: SourceText<'a>,
    dir: &'a Path,
}

impl Ctx<'_> {
    fn error(
        &self,
        span: &Range<usize>,
        key: impl Into<String>,
        value: impl Into<String>,
        problem: impl Into<String>,
    ) -> DesignError {
        DesignError::File(self.source.error(span, key, value, problem))
    }

    fn positive(&self, v: &Spanned<f64>, key: &str) -> Result<f64, DesignError> {
        self.source.positive(v, key, "").map_err(DesignError::File)
    }

    fn integer(&self, v: &Spanned<i64>, key: &str, lo: i64, hi: i64) -> Result<i64, DesignError> {
        self.source
            .integer(v, key, lo, hi)
            .map_err(DesignError::File)
    }
}

/// Reads a tuning file (see the module docs) into a config ready for
/// [`super::TuningProblem::new`]. A mission reference is the mission's kinematic run (its
/// reference q, q̇, q̈ at every tick), computed here once.
pub fn load_tuning_file(path: &Path) -> Result<TuningConfig, DesignError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        DesignError::File(Box::new(LocatedError {
            file: path.display().to_string(),
            line: 0,
            column: 0,
            key: String::new(),
            value: String::new(),
            problem: format!("cannot read the file: {e}"),
        }))
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse_tuning_str(&text, &path.display().to_string(), &dir)
}

/// [`load_tuning_file`] on text: `file` names it in messages, `dir` resolves its relative
/// paths.
pub fn parse_tuning_str(text: &str, file: &str, dir: &Path) -> Result<TuningConfig, DesignError> {
    let ctx = Ctx {
        source: SourceText { file, text },
        dir,
    };
    let raw: FileTuning = ctx.source.parse_toml().map_err(DesignError::File)?;
    let name = raw.name.get_ref().trim().to_string();
    if name.is_empty() || name.contains(['/', '\\']) {
        return Err(ctx.error(
            &raw.name.span(),
            "name",
            format!("{:?}", raw.name.get_ref()),
            "must be a non-blank name without path separators (it names the output folder)",
        ));
    }
    let task = raw.task.get_ref();
    let (robot, reference) = reference(&ctx, task, &raw.task.span())?;
    let n = Model::from_description(&robot)
        .map_err(|e| ctx.error(&raw.task.span(), "task.robot", "", e.to_string()))?
        .nq();
    let options = loop_options(&ctx, task, &reference)?;
    let disturbance = match task.disturbance.as_ref().map(|d| (d.get_ref().as_str(), d)) {
        None | Some(("none", _)) => TuningDisturbance::None,
        Some(("eq78", _)) => TuningDisturbance::Eq78,
        Some(("eq79", _)) => TuningDisturbance::Eq79 {
            hold: match &task.disturbance_hold_s {
                Some(h) => ctx.positive(h, "task.disturbance_hold_s")?,
                None => 1e-3,
            },
        },
        Some((other, d)) => {
            return Err(ctx.error(
                &d.span(),
                "task.disturbance",
                format!("{other:?}"),
                "must be one of none, eq78, eq79",
            ));
        }
    };
    let uncertainty = match &task.uncertainty {
        Some(u) => {
            let x = *u.get_ref();
            if !(0.0..1.0).contains(&x) {
                return Err(ctx.error(
                    &u.span(),
                    "task.uncertainty",
                    format!("{x:?}"),
                    "must be in [0, 1) (a relative change of lengths and masses)",
                ));
            }
            x
        }
        None => 0.0,
    };
    let draws = match &task.draws {
        Some(d) => ctx.integer(d, "task.draws", 1, i64::from(u32::MAX))? as u64,
        None => 1,
    };
    let seed = match &task.seed {
        Some(s) => ctx.integer(s, "task.seed", 0, i64::MAX)? as u64,
        None => 0,
    };
    let (label, controller) = raw
        .controller
        .params(file, text, "controller", n)
        .map_err(DesignError::File)?
        .ok_or_else(|| {
            ctx.error(
                &raw.task.span(),
                "controller.law",
                "\"none\"",
                "a tuning run needs a control law",
            )
        })?;
    let mut parameters = Vec::new();
    for (i, p) in raw.parameter.iter().enumerate() {
        let f = p.get_ref();
        let key = |k: &str| format!("parameter[{i}].{k}");
        let pname = f.name.get_ref().clone();
        let per_joint = controller.is_per_joint(&pname).map_err(|e| {
            ctx.error(
                &f.name.span(),
                key("name"),
                format!("{pname:?}"),
                e.to_string(),
            )
        })?;
        let joint = match &f.joint {
            Some(j) if !per_joint => {
                return Err(ctx.error(
                    &j.span(),
                    key("joint"),
                    j.get_ref().to_string(),
                    format!("`{pname}` is one number for the law: give no joint"),
                ));
            }
            Some(j) => Some(ctx.integer(j, &key("joint"), 0, n as i64 - 1)? as usize),
            None => None,
        };
        let scale = f.scale.unwrap_or(Scale::Linear);
        let (lower, upper) = (*f.lower.get_ref(), *f.upper.get_ref());
        for (k, v, s) in [
            ("lower", lower, f.lower.span()),
            ("upper", upper, f.upper.span()),
        ] {
            if !v.is_finite() || (scale == Scale::Log && v <= 0.0) {
                return Err(ctx.error(
                    &s,
                    key(k),
                    format!("{v:?}"),
                    if scale == Scale::Log {
                        "must be finite and > 0 (scale = \"log\")"
                    } else {
                        "must be finite"
                    },
                ));
            }
        }
        if !(upper > lower) {
            return Err(ctx.error(
                &f.upper.span(),
                key("upper"),
                format!("{upper:?}"),
                format!("must be > lower = {lower:?}"),
            ));
        }
        parameters.push(TunedParameter {
            parameter: pname,
            joint,
            relative: f.relative.unwrap_or(false),
            lower,
            upper,
            scale,
        });
    }
    if parameters.is_empty() {
        return Err(ctx.error(
            &(0..0),
            "parameter",
            "",
            "at least one [[parameter]] to search is needed",
        ));
    }
    let scoring = scoring(&ctx, raw.scoring.as_ref(), &robot, n)?;
    let mut search = Nsga2Options {
        population: 24,
        generations: 20,
        ..Nsga2Options::default()
    };
    if let Some(s) = &raw.search {
        let s = s.get_ref();
        if let Some(p) = &s.population {
            search.population = ctx.integer(p, "search.population", 4, 1 << 20)? as usize;
            if !search.population.is_multiple_of(2) {
                return Err(ctx.error(
                    &p.span(),
                    "search.population",
                    search.population.to_string(),
                    "must be even (offspring come in pairs)",
                ));
            }
        }
        if let Some(g) = &s.generations {
            search.generations = ctx.integer(g, "search.generations", 0, 1 << 20)? as usize;
        }
        if let Some(sd) = &s.seed {
            search.seed = ctx.integer(sd, "search.seed", 0, i64::MAX)? as u64;
        }
    }
    Ok(TuningConfig {
        name,
        task: TrackingTask {
            robot,
            reference,
            disturbance,
            options,
            uncertainty,
            draws,
            seed,
        },
        label,
        controller,
        parameters,
        scoring,
        search,
    })
}

fn reference(
    ctx: &Ctx,
    task: &FileTask,
    task_span: &Range<usize>,
) -> Result<(RobotDescription, TrackingReference), DesignError> {
    let kind = task.reference.get_ref().as_str();
    // A key given (its span) that this reference kind does not read.
    let forbid = |given: Option<Range<usize>>, key: &str| match given {
        Some(span) => Err(ctx.error(
            &span,
            format!("task.{key}"),
            "",
            format!("is not read with reference = {kind:?}"),
        )),
        None => Ok(()),
    };
    let robot = |required: bool| -> Result<Option<RobotDescription>, DesignError> {
        match &task.robot {
            Some(r) if r.get_ref() == "e8" => Ok(Some(modex_sim::e8::description())),
            Some(r) => {
                let path = ctx.dir.join(r.get_ref());
                modex_kinematics::load_robot_file(&path)
                    .map(|l| Some(l.description))
                    .map_err(|e| {
                        ctx.error(
                            &r.span(),
                            "task.robot",
                            format!("{:?}", r.get_ref()),
                            e.to_string(),
                        )
                    })
            }
            None if required => Err(ctx.error(
                task_span,
                "task.robot",
                "",
                format!("reference = {kind:?} needs a robot (\"e8\" or a robot file)"),
            )),
            None => Ok(None),
        }
    };
    match kind {
        "e8" => {
            forbid(task.trajectory.as_ref().map(Spanned::span), "trajectory")?;
            forbid(task.amplitude.as_ref().map(Spanned::span), "amplitude")?;
            forbid(task.period_s.as_ref().map(Spanned::span), "period_s")?;
            forbid(task.mission.as_ref().map(Spanned::span), "mission")?;
            let robot = robot(false)?.unwrap_or_else(modex_sim::e8::description);
            Ok((robot, TrackingReference::Cosine(CosineReference::e8())))
        }
        "cosine" => {
            forbid(task.mission.as_ref().map(Spanned::span), "mission")?;
            forbid(task.trajectory.as_ref().map(Spanned::span), "trajectory")?;
            let robot = robot(true)?.unwrap_or_else(modex_sim::e8::description);
            let amplitude = task.amplitude.as_ref().ok_or_else(|| {
                ctx.error(
                    task_span,
                    "task.amplitude",
                    "",
                    "reference = \"cosine\" needs amplitude (one per joint, m or rad)",
                )
            })?;
            if let Some(a) = amplitude.get_ref().iter().find(|a| !a.is_finite()) {
                return Err(ctx.error(
                    &amplitude.span(),
                    "task.amplitude",
                    format!("{a:?}"),
                    "must be finite",
                ));
            }
            let period = match &task.period_s {
                Some(p) => ctx.positive(p, "task.period_s")?,
                None => {
                    return Err(ctx.error(
                        task_span,
                        "task.period_s",
                        "",
                        "reference = \"cosine\" needs period_s",
                    ));
                }
            };
            Ok((
                robot,
                TrackingReference::Cosine(CosineReference {
                    amplitude: amplitude.get_ref().clone(),
                    period,
                }),
            ))
        }
        "mission" => {
            forbid(task.amplitude.as_ref().map(Spanned::span), "amplitude")?;
            forbid(task.trajectory.as_ref().map(Spanned::span), "trajectory")?;
            forbid(
                task.robot.as_ref().map(Spanned::span),
                "robot (the mission names it)",
            )?;
            let m = task.mission.as_ref().ok_or_else(|| {
                ctx.error(
                    task_span,
                    "task.mission",
                    "",
                    "reference = \"mission\" needs mission (a mission or scenario file)",
                )
            })?;
            let path: PathBuf = ctx.dir.join(m.get_ref());
            mission_reference(&path).map_err(|e| {
                ctx.error(
                    &m.span(),
                    "task.mission",
                    format!("{:?}", m.get_ref()),
                    e.to_string(),
                )
            })
        }
        "file" => {
            forbid(task.amplitude.as_ref().map(Spanned::span), "amplitude")?;
            forbid(task.period_s.as_ref().map(Spanned::span), "period_s")?;
            forbid(task.mission.as_ref().map(Spanned::span), "mission")?;
            let robot = robot(true)?.unwrap_or_else(modex_sim::e8::description);
            let t = task.trajectory.as_ref().ok_or_else(|| {
                ctx.error(
                    task_span,
                    "task.trajectory",
                    "",
                    "reference = \"file\" needs trajectory (a joint trajectory CSV)",
                )
            })?;
            let located = |e: &dyn std::fmt::Display| {
                ctx.error(
                    &t.span(),
                    "task.trajectory",
                    format!("{:?}", t.get_ref()),
                    e.to_string(),
                )
            };
            let model = Model::from_description(&robot).map_err(|e| located(&e))?;
            let names: Vec<&str> = model.joints.iter().map(|j| j.name.as_str()).collect();
            let reference = read_joint_trajectory(&ctx.dir.join(t.get_ref()), &names)
                .and_then(|tr| tr.to_reference())
                .map_err(|e| located(&e))?;
            Ok((robot, TrackingReference::Sampled(reference)))
        }
        other => Err(ctx.error(
            &task.reference.span(),
            "task.reference",
            format!("{other:?}"),
            "must be one of e8, cosine, mission, file",
        )),
    }
}

/// The joint reference of a mission's kinematic run: q, q̇, q̈ at every tick, and the robot.
pub fn mission_reference(
    path: &Path,
) -> Result<(RobotDescription, TrackingReference), DesignError> {
    struct Recorder(Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<f64>>);
    impl MissionObserver for Recorder {
        fn step(&mut self, s: &MissionStep<'_>) {
            self.0.push(s.q_reference.to_vec());
            self.1.push(s.qd_reference.to_vec());
            self.2.push(s.qdd_reference.to_vec());
        }
    }
    let file = modex_sim::load_mission_file(path)?;
    let mut mission = file.missions.into_iter().next().ok_or(DesignError::Empty {
        what: "missions in the mission file",
    })?;
    mission.control = None;
    let mut rec = Recorder(Vec::new(), Vec::new(), Vec::new());
    modex_sim::run_mission(&mission, &mut rec)?;
    let reference = SampledJointReference::new(mission.dt, rec.0, rec.1, rec.2)?;
    Ok((
        mission.robot_description,
        TrackingReference::Sampled(reference),
    ))
}

fn loop_options(
    ctx: &Ctx,
    task: &FileTask,
    reference: &TrackingReference,
) -> Result<LoopOptions, DesignError> {
    let duration = match (&task.duration_s, reference) {
        (Some(d), _) => ctx.positive(d, "task.duration_s")?,
        (None, TrackingReference::Sampled(s)) => s.duration(),
        (None, TrackingReference::Cosine(c)) => 3.0 * c.period,
    };
    let mut o = LoopOptions::continuous(duration);
    o.log_every = 0;
    if let Some(h) = &task.step_s {
        o.step = ctx.positive(h, "task.step_s")?;
    }
    if let Some(k) = &task.control_substeps {
        o.substeps = ctx.integer(k, "task.control_substeps", 1, 1_000_000)? as usize;
    }
    if let Some(i) = task.integrator {
        o.integrator = i;
    }
    o.cycle = match (&task.cycle_s, reference) {
        (Some(c), _) => Some(ctx.positive(c, "task.cycle_s")?),
        (None, TrackingReference::Cosine(c)) => Some(c.period),
        (None, TrackingReference::Sampled(_)) => None,
    };
    o.guard = DivergenceGuard {
        max_position: match &task.max_position {
            Some(m) => Some(ctx.positive(m, "task.max_position")?),
            None => Some(50.0),
        },
        ..DivergenceGuard::default()
    };
    Ok(o)
}

fn scoring(
    ctx: &Ctx,
    s: Option<&Spanned<FileScoring>>,
    robot: &RobotDescription,
    n: usize,
) -> Result<Scoring, DesignError> {
    let values = |v: &Spanned<PerJointOrName>, key: &str| -> Result<Vec<f64>, DesignError> {
        let out = match v.get_ref() {
            PerJointOrName::All(x) => vec![*x; n],
            PerJointOrName::Each(xs) if xs.len() == n => xs.clone(),
            PerJointOrName::Each(xs) => {
                return Err(ctx.error(
                    &v.span(),
                    key,
                    format!("{xs:?}"),
                    format!(
                        "needs one value per joint ({n}) or a single number; got {}",
                        xs.len()
                    ),
                ));
            }
            PerJointOrName::Name(other) => {
                return Err(ctx.error(&v.span(), key, format!("{other:?}"), "must be numbers"));
            }
        };
        if let Some((i, x)) = out
            .iter()
            .enumerate()
            .find(|(_, x)| !(x.is_finite() && **x > 0.0))
        {
            return Err(ctx.error(
                &v.span(),
                format!("{key}[{i}]"),
                format!("{x:?}"),
                "must be finite and > 0",
            ));
        }
        Ok(out)
    };
    let f = s.map(Spanned::get_ref);
    let error_scale = match f.and_then(|f| f.error_scale.as_ref()) {
        Some(v) => values(v, "scoring.error_scale")?,
        None => vec![1.0; n],
    };
    let torque_limit = match f.and_then(|f| f.torque_limit.as_ref()) {
        None => None,
        Some(v) => match v.get_ref() {
            PerJointOrName::Name(name) if name == "robot" => {
                let model = Model::from_description(robot)
                    .map_err(|e| ctx.error(&v.span(), "scoring.torque_limit", "", e.to_string()))?;
                let limits: Option<Vec<f64>> =
                    model.joints.iter().map(|j| j.limits.effort).collect();
                Some(limits.ok_or_else(|| {
                    ctx.error(
                        &v.span(),
                        "scoring.torque_limit",
                        "\"robot\"",
                        "the robot file gives no effort limit for some joint: give the limits here",
                    )
                })?)
            }
            _ => Some(values(v, "scoring.torque_limit")?),
        },
    };
    let reaching_rate = match f.and_then(|f| f.reaching_rate.as_ref()) {
        None => vec![0.0; n],
        Some(v) => match v.get_ref() {
            // η = 0 is allowed (no finite-time margin), so the positive-values helper does
            // not apply.
            PerJointOrName::All(x) => vec![*x; n],
            PerJointOrName::Each(xs) if xs.len() == n => xs.clone(),
            other => {
                return Err(ctx.error(
                    &v.span(),
                    "scoring.reaching_rate",
                    match other {
                        PerJointOrName::Name(s) => format!("{s:?}"),
                        PerJointOrName::Each(xs) => format!("{xs:?}"),
                        PerJointOrName::All(x) => format!("{x:?}"),
                    },
                    format!("needs one number ≥ 0 per joint ({n}) or a single number"),
                ));
            }
        },
    };
    if let Some((i, x)) = reaching_rate
        .iter()
        .enumerate()
        .find(|(_, x)| !(x.is_finite() && **x >= 0.0))
    {
        let span = f
            .and_then(|f| f.reaching_rate.as_ref())
            .map_or(0..0, Spanned::span);
        return Err(ctx.error(
            &span,
            format!("scoring.reaching_rate[{i}]"),
            format!("{x:?}"),
            "must be finite and ≥ 0",
        ));
    }
    let gain_condition = match f.and_then(|f| f.gain_condition.as_ref()) {
        None => GainCondition::None,
        Some(g) => match g.get_ref().as_str() {
            "diagonal" => GainCondition::Diagonal { reaching_rate },
            "sufficient" => GainCondition::Sufficient { reaching_rate },
            "none" => GainCondition::None,
            other => {
                return Err(ctx.error(
                    &g.span(),
                    "scoring.gain_condition",
                    format!("{other:?}"),
                    "must be one of diagonal, sufficient, none",
                ));
            }
        },
    };
    if let Some(r) = f.and_then(|f| f.reaching_rate.as_ref())
        && gain_condition.is_none()
    {
        return Err(ctx.error(
            &r.span(),
            "scoring.reaching_rate",
            "",
            "is read only with gain_condition = \"diagonal\" or \"sufficient\"",
        ));
    }
    Ok(Scoring {
        aggregate: f.and_then(|f| f.aggregate).unwrap_or(Aggregate::Worst),
        error_scale,
        torque_limit,
        gain_condition,
    })
}
