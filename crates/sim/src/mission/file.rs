//! Mission files: a scenario file of `modex-planner` (robot, start, waypoints, goal,
//! obstacles, sensors, planner) with the mission loop's own sections, in the same strict TOML
//! with located errors:
//!
//! ```toml
//! [mission]                     # optional; these defaults
//! dt_s = 0.001                  # sensing / planning / resolver period
//! sense_at = "reference"        # or "plant": the sensors read the plant's measured q
//! oca = true                    # obstacle rows in the resolver
//! v_max_mm_s = 50.0             # timed tool reference: speed, acceleration, angular rate
//! a_max_m_s2 = 0.2
//! omega_max_rad_s = 0.5
//! keep_robust_series = false    # keep u_robust at every control sample (spectra, windowed TV)
//! log_every = 100               # closed-loop log row every N control samples (0: none)
//!
//! [[controller]]                # any number; none: a kinematic mission
//! label = "smc-sign"
//! law = "smc"                   # none | smc | belbic-smc-a | belbic-smc-b | computed-torque
//! sliding_slope = 10.0          # per-joint values: one number for all, or one per joint
//! switching_gain = [10.0, 5.0, 5.0, 10.0, 5.0, 2.5, 2.5]
//! # boundary_layer = 0.5        # smc: K sat(s/Φ) instead of K sign(s)
//! # decentralised = true        # any law: one controller per module on its own model
//!
//! [[plant]]                     # any number (each controller runs on each plant)
//! label = "seeded ±5 %"
//! uncertainty = 0.05            # relative, on lengths and masses (SPEC Q23)
//! draw = "seeded"               # nominal | seeded | worst_case
//! seed = 0
//! disturbance = "eq79"          # none | eq78 (3 joints) | eq79 (7 joints)
//! disturbance_seed = 1
//! disturbance_hold_s = 0.001
//! integrator = "semi_implicit_euler"   # or rk4
//! step_s = 1e-5
//! control_substeps = 1          # plant steps per control sample
//! max_position = 50.0           # divergence guard on |q| (m or rad)
//! ```
//!
//! BELBIC-SMC laws take `sliding_slope`, `emotional_gain`, optional `sensory_weight`,
//! `cue_control_weight`, `amygdala_rate`, `orbitofrontal_rate`, `normalised_learning` (SPEC
//! §2.12 defaults of each law), law A `cue_error_weight` (`absolute_error` |
//! `state_increment`), law B `boundary_layer`; computed torque `proportional_gain` and
//! `derivative_gain`; LQR (`law = "lqr"`) `position_weight`, `torque_weight`, optional
//! `velocity_weight` (default 0) and `gain_period_s` (default 0.01 s).

use super::{ControlSetup, DisturbanceModel, Mission, PlantSpec, SenseAt, Uncertainty};
use crate::error::SimError;
use crate::guard::DivergenceGuard;
use crate::plant::Integrator;
use modex_control::belbic::{BelbicLearning, BelbicParams};
use modex_control::belbic_smc::CueErrorWeight;
use modex_control::smc::SwitchingFunction;
use modex_control::{
    BelbicSmcLawAParams, BelbicSmcLawBParams, ComputedTorqueParams, ControllerParams, LqrParams,
    SmcParams,
};
use modex_kinematics::Scene;
use modex_planner::{
    MissionSections, Scenario, ScenarioFileError, TimingOptions, parse_mission_str,
    read_scenario_source,
};
use modex_redundancy::{IkOptions, IkStatus, OcaOptions, PoseIk, ResolverOptions};
use serde::Deserialize;
use std::fmt;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// A mission file: its scenario and the missions it describes (each controller on each plant,
/// or one kinematic mission).
#[derive(Clone, Debug)]
pub struct MissionFile {
    /// The scenario part.
    pub scenario: Scenario,
    /// The missions, controller-major.
    pub missions: Vec<Mission>,
    /// Whether the duration was defaulted (no `duration_s`): 2 × the first plan's reference
    /// time + 1 s.
    pub duration_defaulted: bool,
}

/// One number for every joint, or one per joint.
#[derive(Clone, Debug, PartialEq)]
enum PerJoint {
    All(f64),
    Each(Vec<f64>),
}

impl<'de> Deserialize<'de> for PerJoint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = PerJoint;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number (for every joint) or a list of numbers (one per joint)")
            }
            fn visit_f64<E>(self, v: f64) -> Result<PerJoint, E> {
                Ok(PerJoint::All(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<PerJoint, E> {
                Ok(PerJoint::All(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<PerJoint, A::Error> {
                let mut out = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    out.push(x);
                }
                Ok(PerJoint::Each(out))
            }
        }
        d.deserialize_any(V)
    }
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
enum Law {
    None,
    Smc,
    BelbicSmcA,
    BelbicSmcB,
    ComputedTorque,
    Lqr,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileMission {
    dt_s: Option<Spanned<f64>>,
    sense_at: Option<SenseAt>,
    oca: Option<bool>,
    v_max_mm_s: Option<Spanned<f64>>,
    a_max_m_s2: Option<Spanned<f64>>,
    omega_max_rad_s: Option<Spanned<f64>>,
    keep_robust_series: Option<bool>,
    log_every: Option<Spanned<i64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileController {
    label: Option<Spanned<String>>,
    law: Spanned<Law>,
    sliding_slope: Option<Spanned<PerJoint>>,
    switching_gain: Option<Spanned<PerJoint>>,
    boundary_layer: Option<Spanned<PerJoint>>,
    emotional_gain: Option<Spanned<PerJoint>>,
    sensory_weight: Option<Spanned<PerJoint>>,
    cue_control_weight: Option<Spanned<PerJoint>>,
    amygdala_rate: Option<Spanned<f64>>,
    orbitofrontal_rate: Option<Spanned<f64>>,
    normalised_learning: Option<bool>,
    cue_error_weight: Option<Spanned<CueErrorWeight>>,
    proportional_gain: Option<Spanned<PerJoint>>,
    derivative_gain: Option<Spanned<PerJoint>>,
    position_weight: Option<Spanned<PerJoint>>,
    velocity_weight: Option<Spanned<PerJoint>>,
    torque_weight: Option<Spanned<PerJoint>>,
    gain_period_s: Option<Spanned<f64>>,
    decentralised: Option<Spanned<bool>>,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Draw {
    Nominal,
    Seeded,
    WorstCase,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum FileDisturbance {
    None,
    Eq78,
    Eq79,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FilePlant {
    label: Option<Spanned<String>>,
    uncertainty: Option<Spanned<f64>>,
    draw: Option<Spanned<Draw>>,
    seed: Option<Spanned<i64>>,
    disturbance: Option<Spanned<FileDisturbance>>,
    disturbance_seed: Option<Spanned<i64>>,
    disturbance_hold_s: Option<Spanned<f64>>,
    integrator: Option<Integrator>,
    step_s: Option<Spanned<f64>>,
    control_substeps: Option<Spanned<i64>>,
    max_position: Option<Spanned<f64>>,
}

type Located = Box<ScenarioFileError>;

/// Located errors in the mission sections (the shared located-file helper, plus the
/// per-joint values only these sections have).
type Ctx<'a> = modex_kinematics::error::SourceText<'a>;

trait PerJointValues {
    /// n finite values ≥ 0 (`> 0` when `strict`).
    fn per_joint(
        &self,
        v: &Spanned<PerJoint>,
        key: &str,
        n: usize,
        strict: bool,
    ) -> Result<Vec<f64>, Located>;
}

impl PerJointValues for Ctx<'_> {
    fn per_joint(
        &self,
        v: &Spanned<PerJoint>,
        key: &str,
        n: usize,
        strict: bool,
    ) -> Result<Vec<f64>, Located> {
        let values = match v.get_ref() {
            PerJoint::All(x) => vec![*x; n],
            PerJoint::Each(xs) => {
                if xs.len() != n {
                    return Err(self.error(
                        &v.span(),
                        key,
                        format!("{xs:?}"),
                        format!(
                            "needs one value per joint ({n}), or a single number for all; got {}",
                            xs.len()
                        ),
                    ));
                }
                xs.clone()
            }
        };
        for (i, &x) in values.iter().enumerate() {
            let ok = x.is_finite() && if strict { x > 0.0 } else { x >= 0.0 };
            if !ok {
                return Err(self.error(
                    &v.span(),
                    format!("{key}[{i}]"),
                    format!("{x:?}"),
                    if strict {
                        "must be finite and > 0"
                    } else {
                        "must be finite and ≥ 0"
                    },
                ));
            }
        }
        Ok(values)
    }
}

/// A scenario file's `[[controller]]` table (label, law and the law's parameters, as the
/// module docs list them), for other files that embed one: a tuning config's base controller.
/// Deserialise it from the file's text, then read it with [`ControllerTable::params`].
#[derive(Deserialize)]
#[serde(transparent)]
pub struct ControllerTable(Spanned<FileController>);

impl ControllerTable {
    /// The label and parameters for a robot of `dof` joints (`None` for `law = "none"`);
    /// errors are located in `text` (the whole file named `file` the table was read from)
    /// and their keys start with `key` (e.g. `controller`).
    pub fn params(
        &self,
        file: &str,
        text: &str,
        key: &str,
        dof: usize,
    ) -> Result<Option<(String, ControllerParams)>, Box<modex_kinematics::error::LocatedError>>
    {
        controller_params(&Ctx { file, text }, key, &self.0, dof)
    }
}

/// The `[[controller]]` table of `params` under `label`, in the scenario files' form: a
/// mission file that holds it runs that controller, and [`ControllerTable::params`] reads it
/// back bit for bit (values are written in Rust's shortest round-trip form).
#[must_use]
pub fn controller_table(label: &str, params: &ControllerParams) -> String {
    use std::fmt::Write;
    let mut out = String::from("[[controller]]\n");
    let list = |v: &[f64]| {
        let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
        format!("[{}]", items.join(", "))
    };
    let mut line = |k: &str, v: String| {
        let _ = writeln!(out, "{k} = {v}");
    };
    line("label", format!("{label:?}"));
    let params = match params {
        ControllerParams::Decentralised(inner) => {
            line("decentralised", "true".into());
            &**inner
        }
        p => p,
    };
    let belbic = |line: &mut dyn FnMut(&str, String), b: &BelbicParams| {
        line("sensory_weight", list(&b.sensory_weight));
        line("cue_control_weight", list(&b.cue_control_weight));
        line("amygdala_rate", format!("{:?}", b.learning.amygdala_rate));
        line(
            "orbitofrontal_rate",
            format!("{:?}", b.learning.orbitofrontal_rate),
        );
        line("normalised_learning", b.learning.normalised.to_string());
    };
    match params {
        ControllerParams::Smc(p) => {
            line("law", "\"smc\"".into());
            line("sliding_slope", list(&p.sliding_slope));
            line("switching_gain", list(&p.switching_gain));
            if let SwitchingFunction::Saturation { boundary_layer } = &p.switching {
                line("boundary_layer", list(boundary_layer));
            }
        }
        ControllerParams::BelbicSmcLawA(p) => {
            line("law", "\"belbic-smc-a\"".into());
            line("sliding_slope", list(&p.sliding_slope));
            line("emotional_gain", list(&p.emotional_gain));
            belbic(&mut line, &p.belbic);
            line(
                "cue_error_weight",
                match p.cue_error_weight {
                    CueErrorWeight::AbsoluteError => "\"absolute_error\"",
                    CueErrorWeight::StateIncrement => "\"state_increment\"",
                }
                .into(),
            );
        }
        ControllerParams::BelbicSmcLawB(p) => {
            line("law", "\"belbic-smc-b\"".into());
            line("sliding_slope", list(&p.sliding_slope));
            line("emotional_gain", list(&p.emotional_gain));
            belbic(&mut line, &p.belbic);
            line("boundary_layer", list(&p.boundary_layer));
        }
        ControllerParams::ComputedTorque(p) => {
            line("law", "\"computed-torque\"".into());
            line("proportional_gain", list(&p.proportional_gain));
            line("derivative_gain", list(&p.derivative_gain));
        }
        ControllerParams::Lqr(p) => {
            line("law", "\"lqr\"".into());
            line("position_weight", list(&p.position_weight));
            line("velocity_weight", list(&p.velocity_weight));
            line("torque_weight", list(&p.torque_weight));
            line("gain_period_s", format!("{:?}", p.gain_period));
        }
        // Nested decentralisation is refused by `validate`; nothing more to write.
        ControllerParams::Decentralised(_) => {}
    }
    out
}

fn controller_params(
    ctx: &Ctx,
    prefix: &str,
    c: &Spanned<FileController>,
    n: usize,
) -> Result<Option<(String, ControllerParams)>, Located> {
    let f = c.get_ref();
    let law = *f.law.get_ref();
    let key = |k: &str| format!("{prefix}.{k}");
    let label = f.label.as_ref().map(|l| l.get_ref().trim().to_string());
    if let Some(l) = &f.label
        && l.get_ref().trim().is_empty()
    {
        return Err(ctx.error(&l.span(), key("label"), "\"\"", "a label must not be blank"));
    }
    // Which keys each law reads; anything else given is an error, not silently ignored.
    let allowed: &[&str] = match law {
        Law::None => &[],
        Law::Smc => &["sliding_slope", "switching_gain", "boundary_layer"],
        Law::BelbicSmcA => &[
            "sliding_slope",
            "emotional_gain",
            "sensory_weight",
            "cue_control_weight",
            "amygdala_rate",
            "orbitofrontal_rate",
            "normalised_learning",
            "cue_error_weight",
        ],
        Law::BelbicSmcB => &[
            "sliding_slope",
            "emotional_gain",
            "sensory_weight",
            "cue_control_weight",
            "amygdala_rate",
            "orbitofrontal_rate",
            "normalised_learning",
            "boundary_layer",
        ],
        Law::ComputedTorque => &["proportional_gain", "derivative_gain"],
        Law::Lqr => &[
            "position_weight",
            "velocity_weight",
            "torque_weight",
            "gain_period_s",
        ],
    };
    let given: [(&str, Option<Range<usize>>); 17] = [
        ("sliding_slope", f.sliding_slope.as_ref().map(Spanned::span)),
        (
            "switching_gain",
            f.switching_gain.as_ref().map(Spanned::span),
        ),
        (
            "boundary_layer",
            f.boundary_layer.as_ref().map(Spanned::span),
        ),
        (
            "emotional_gain",
            f.emotional_gain.as_ref().map(Spanned::span),
        ),
        (
            "sensory_weight",
            f.sensory_weight.as_ref().map(Spanned::span),
        ),
        (
            "cue_control_weight",
            f.cue_control_weight.as_ref().map(Spanned::span),
        ),
        ("amygdala_rate", f.amygdala_rate.as_ref().map(Spanned::span)),
        (
            "orbitofrontal_rate",
            f.orbitofrontal_rate.as_ref().map(Spanned::span),
        ),
        (
            "normalised_learning",
            f.normalised_learning.map(|_| c.span()),
        ),
        (
            "cue_error_weight",
            f.cue_error_weight.as_ref().map(Spanned::span),
        ),
        (
            "proportional_gain",
            f.proportional_gain.as_ref().map(Spanned::span),
        ),
        (
            "derivative_gain",
            f.derivative_gain.as_ref().map(Spanned::span),
        ),
        (
            "position_weight",
            f.position_weight.as_ref().map(Spanned::span),
        ),
        (
            "velocity_weight",
            f.velocity_weight.as_ref().map(Spanned::span),
        ),
        ("torque_weight", f.torque_weight.as_ref().map(Spanned::span)),
        ("gain_period_s", f.gain_period_s.as_ref().map(Spanned::span)),
        ("label", None),
    ];
    for (name, span) in &given {
        if let Some(span) = span
            && !allowed.contains(name)
        {
            return Err(ctx.error(
                span,
                key(name),
                "",
                format!(
                    "is not a parameter of law `{}` (its parameters: {})",
                    law_name(law),
                    if allowed.is_empty() {
                        "none".to_string()
                    } else {
                        allowed.join(", ")
                    }
                ),
            ));
        }
    }
    let required = |v: &Option<Spanned<PerJoint>>, name: &str, strict: bool| {
        v.as_ref()
            .ok_or_else(|| {
                ctx.error(
                    &c.span(),
                    key(name),
                    "",
                    format!("law `{}` needs `{name}`", law_name(law)),
                )
            })
            .and_then(|v| ctx.per_joint(v, &key(name), n, strict))
    };
    let optional = |v: &Option<Spanned<PerJoint>>, name: &str, strict: bool, default: f64| {
        v.as_ref().map_or(Ok(vec![default; n]), |v| {
            ctx.per_joint(v, &key(name), n, strict)
        })
    };
    let rate = |v: &Option<Spanned<f64>>, name: &str, default: f64| -> Result<f64, Located> {
        match v {
            Some(v) => {
                let x = *v.get_ref();
                if x.is_finite() && x >= 0.0 {
                    Ok(x)
                } else {
                    Err(ctx.error(
                        &v.span(),
                        key(name),
                        format!("{x:?}"),
                        "must be finite and ≥ 0",
                    ))
                }
            }
            None => Ok(default),
        }
    };
    // SPEC §2.12 defaults: law A μ = 1, α = 0.1, β = 0.2, δ = 0.1; law B μ = 10, α = 1,
    // β = 0.5, δ = 0; both normalised.
    let belbic = |mu: f64, alpha: f64, beta: f64, delta: f64| -> Result<BelbicParams, Located> {
        Ok(BelbicParams {
            sensory_weight: optional(&f.sensory_weight, "sensory_weight", true, mu)?,
            cue_control_weight: optional(
                &f.cue_control_weight,
                "cue_control_weight",
                false,
                delta,
            )?,
            learning: BelbicLearning {
                amygdala_rate: rate(&f.amygdala_rate, "amygdala_rate", alpha)?,
                orbitofrontal_rate: rate(&f.orbitofrontal_rate, "orbitofrontal_rate", beta)?,
                normalised: f.normalised_learning.unwrap_or(true),
            },
        })
    };
    if let (Law::None, Some(d)) = (law, &f.decentralised) {
        return Err(ctx.error(
            &d.span(),
            key("decentralised"),
            d.get_ref().to_string(),
            "law `none` has no controller to run per module",
        ));
    }
    let params = match law {
        Law::None => return Ok(None),
        Law::Smc => ControllerParams::Smc(SmcParams {
            sliding_slope: required(&f.sliding_slope, "sliding_slope", true)?,
            switching_gain: required(&f.switching_gain, "switching_gain", false)?,
            switching: match &f.boundary_layer {
                Some(b) => SwitchingFunction::Saturation {
                    boundary_layer: ctx.per_joint(b, &key("boundary_layer"), n, true)?,
                },
                None => SwitchingFunction::Sign,
            },
        }),
        Law::BelbicSmcA => ControllerParams::BelbicSmcLawA(BelbicSmcLawAParams {
            sliding_slope: required(&f.sliding_slope, "sliding_slope", true)?,
            emotional_gain: required(&f.emotional_gain, "emotional_gain", false)?,
            belbic: belbic(1.0, 0.1, 0.2, 0.1)?,
            cue_error_weight: f
                .cue_error_weight
                .as_ref()
                .map_or(CueErrorWeight::AbsoluteError, |w| *w.get_ref()),
        }),
        Law::BelbicSmcB => ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams {
            sliding_slope: required(&f.sliding_slope, "sliding_slope", true)?,
            emotional_gain: required(&f.emotional_gain, "emotional_gain", false)?,
            belbic: belbic(10.0, 1.0, 0.5, 0.0)?,
            boundary_layer: required(&f.boundary_layer, "boundary_layer", true)?,
        }),
        Law::ComputedTorque => ControllerParams::ComputedTorque(ComputedTorqueParams {
            proportional_gain: required(&f.proportional_gain, "proportional_gain", false)?,
            derivative_gain: required(&f.derivative_gain, "derivative_gain", false)?,
        }),
        Law::Lqr => ControllerParams::Lqr(LqrParams {
            position_weight: required(&f.position_weight, "position_weight", true)?,
            velocity_weight: optional(&f.velocity_weight, "velocity_weight", false, 0.0)?,
            torque_weight: required(&f.torque_weight, "torque_weight", true)?,
            gain_period: rate(&f.gain_period_s, "gain_period_s", 0.01)?,
        }),
    };
    let params = if f.decentralised.as_ref().is_some_and(|d| *d.get_ref()) {
        ControllerParams::Decentralised(Box::new(params))
    } else {
        params
    };
    params
        .validate(n)
        .map_err(|e| ctx.error(&c.span(), prefix, "", e.to_string()))?;
    Ok(Some((
        label.unwrap_or_else(|| law_name(law).to_string()),
        params,
    )))
}

fn law_name(law: Law) -> &'static str {
    match law {
        Law::None => "none",
        Law::Smc => "smc",
        Law::BelbicSmcA => "belbic-smc-a",
        Law::BelbicSmcB => "belbic-smc-b",
        Law::ComputedTorque => "computed-torque",
        Law::Lqr => "lqr",
    }
}

fn plant_spec(ctx: &Ctx, i: usize, p: &Spanned<FilePlant>, n: usize) -> Result<PlantSpec, Located> {
    let f = p.get_ref();
    let key = |k: &str| format!("plant[{i}].{k}");
    let mut spec = PlantSpec::nominal();
    let fraction = match &f.uncertainty {
        Some(u) => {
            let x = *u.get_ref();
            if !(x.is_finite() && (0.0..0.5).contains(&x)) {
                return Err(ctx.error(
                    &u.span(),
                    key("uncertainty"),
                    format!("{x:?}"),
                    "must be a relative uncertainty in [0, 0.5) (0.05 for ±5 %)",
                ));
            }
            x
        }
        None => 0.0,
    };
    let seed = match &f.seed {
        Some(s) => ctx.integer(s, &key("seed"), 0, i64::MAX)? as u64,
        None => 0,
    };
    let draw = f.draw.as_ref().map(|d| *d.get_ref());
    spec.uncertainty = match (draw, fraction) {
        (None | Some(Draw::Nominal), 0.0) => Uncertainty::Nominal,
        (Some(Draw::Nominal), _) => {
            return Err(ctx.error(
                &p.span(),
                key("draw"),
                "\"nominal\"",
                "a nominal plant takes no `uncertainty`; choose `seeded` or `worst_case`",
            ));
        }
        (None | Some(Draw::Seeded), fraction) => Uncertainty::Seeded { fraction, seed },
        (Some(Draw::WorstCase), fraction) => Uncertainty::WorstCase { fraction },
    };
    let disturbance_seed = match &f.disturbance_seed {
        Some(s) => ctx.integer(s, &key("disturbance_seed"), 0, i64::MAX)? as u64,
        None => 1,
    };
    let hold = match &f.disturbance_hold_s {
        Some(h) => ctx.positive(h, &key("disturbance_hold_s"), "s")?,
        None => 1e-3,
    };
    let dofs = |d: &Spanned<FileDisturbance>, needs: usize, name: &str| {
        if n == needs {
            Ok(())
        } else {
            Err(ctx.error(
                &d.span(),
                key("disturbance"),
                format!("{name:?}"),
                format!("{name} is written for a {needs}-joint robot; this one has {n} joints"),
            ))
        }
    };
    spec.disturbance = match &f.disturbance {
        None => DisturbanceModel::None,
        Some(d) => match d.get_ref() {
            FileDisturbance::None => DisturbanceModel::None,
            FileDisturbance::Eq78 => {
                dofs(d, 3, "eq78")?;
                DisturbanceModel::Eq78
            }
            FileDisturbance::Eq79 => {
                dofs(d, 7, "eq79")?;
                DisturbanceModel::Eq79 {
                    seed: disturbance_seed,
                    hold,
                }
            }
        },
    };
    if let Some(integrator) = f.integrator {
        spec.integrator = integrator;
    }
    if let Some(h) = &f.step_s {
        spec.step = ctx.positive(h, &key("step_s"), "s")?;
        if spec.step > 0.01 {
            return Err(ctx.error(
                &h.span(),
                key("step_s"),
                format!("{:?}", spec.step),
                "must be ≤ 0.01 s (a plant step longer than the reference period is not simulated)",
            ));
        }
    }
    if let Some(s) = &f.control_substeps {
        spec.substeps = ctx.integer(s, &key("control_substeps"), 1, 1_000_000)? as usize;
    }
    spec.guard = DivergenceGuard::default();
    if let Some(m) = &f.max_position {
        spec.guard.max_position = Some(ctx.positive(m, &key("max_position"), "m or rad")?);
    }
    spec.label = match &f.label {
        Some(l) if l.get_ref().trim().is_empty() => {
            return Err(ctx.error(&l.span(), key("label"), "\"\"", "a label must not be blank"));
        }
        Some(l) => l.get_ref().trim().to_string(),
        None => match spec.uncertainty {
            Uncertainty::Nominal => "nominal".into(),
            Uncertainty::Seeded { fraction, seed } => {
                format!("seeded ±{} % (seed {seed})", fraction * 100.0)
            }
            Uncertainty::WorstCase { fraction } => format!("worst case +{} %", fraction * 100.0),
        },
    };
    Ok(spec)
}

/// Reads a mission file (a scenario file with optional mission sections) and builds its
/// missions. The robot is found as for scenario files; a start given as a pose only gets its
/// configuration from the verified pose IK (from the home configuration, among the capsule
/// obstacles).
pub fn load_mission_file(path: &Path) -> Result<MissionFile, SimError> {
    let src = read_scenario_source(path)?;
    parse_mission_file(&src.text, &src.file, &src.robots_dir)
}

/// [`load_mission_file`] on text: `file` names it in messages, `robots_dir` is where its robot
/// is found (see `modex_planner::parse_scenario_str`).
pub fn parse_mission_file(
    text: &str,
    file: &str,
    robots_dir: &Path,
) -> Result<MissionFile, SimError> {
    let (scenario, sections): (
        Scenario,
        MissionSections<FileMission, FileController, FilePlant>,
    ) = parse_mission_str(text, file, robots_dir).map_err(modex_planner::PlannerError::from)?;
    let located = |e: Located| SimError::Planner(modex_planner::PlannerError::from(e));
    let ctx = Ctx {
        file: &sections.file,
        text: &sections.text,
    };
    let n = scenario.model.nq();
    let mut dt = 1e-3;
    let mut sense_at = SenseAt::Reference;
    let mut oca = true;
    let mut timing = TimingOptions::default();
    let (mut keep_robust_series, mut log_every) = (false, 100usize);
    if let Some(m) = &sections.mission {
        let f = m.get_ref();
        if let Some(v) = &f.dt_s {
            dt = ctx.positive(v, "mission.dt_s", "s").map_err(located)?;
        }
        if let Some(s) = f.sense_at {
            sense_at = s;
        }
        if let Some(o) = f.oca {
            oca = o;
        }
        if let Some(v) = &f.v_max_mm_s {
            timing.v_max = ctx
                .positive(v, "mission.v_max_mm_s", "mm/s")
                .map_err(located)?
                * 1e-3;
        }
        if let Some(v) = &f.a_max_m_s2 {
            timing.a_max = ctx
                .positive(v, "mission.a_max_m_s2", "m/s²")
                .map_err(located)?;
        }
        if let Some(v) = &f.omega_max_rad_s {
            timing.omega_max = ctx
                .positive(v, "mission.omega_max_rad_s", "rad/s")
                .map_err(located)?;
        }
        if let Some(k) = f.keep_robust_series {
            keep_robust_series = k;
        }
        if let Some(l) = &f.log_every {
            log_every = ctx
                .integer(l, "mission.log_every", 0, 1_000_000_000)
                .map_err(located)? as usize;
        }
    }
    let mut controllers = Vec::new();
    for (i, c) in sections.controller.iter().enumerate() {
        controllers
            .push(controller_params(&ctx, &format!("controller[{i}]"), c, n).map_err(located)?);
    }
    let mut plants = Vec::new();
    for (i, p) in sections.plant.iter().enumerate() {
        plants.push(plant_spec(&ctx, i, p, n).map_err(located)?);
    }
    if controllers.iter().all(Option::is_none)
        && let Some(p) = sections.plant.first()
    {
        return Err(located(ctx.error(
            &p.span(),
            "plant[0]",
            "",
            "a [[plant]] needs a [[controller]] to run on it (a mission without one is kinematic)",
        )));
    }
    if plants.is_empty() {
        plants.push(PlantSpec::nominal());
    }
    for (i, p) in plants.iter().enumerate() {
        let ts = p.step * p.substeps as f64;
        let ratio = dt / ts;
        if !((ratio.round() - ratio).abs() <= 1e-9 * ratio.round() && ratio.round() >= 1.0) {
            let span = sections.plant.get(i).map_or(0..0, Spanned::span);
            return Err(located(ctx.error(
                &span,
                format!("plant[{i}].step_s"),
                format!("{:?}", p.step),
                format!(
                    "the control period step_s × control_substeps = {ts:?} s must divide the mission's dt_s = {dt:?} s"
                ),
            )));
        }
    }
    let start_q = start_configuration(&scenario)?;
    let mut waypoints: Vec<_> = scenario.waypoints.iter().map(|w| w.pose).collect();
    waypoints.push(scenario.goal.pose);
    let resolver = ResolverOptions {
        oca: OcaOptions {
            enabled: oca,
            surface_of_influence: scenario.surface_of_influence,
            ..OcaOptions::default()
        },
        ..ResolverOptions::default()
    };
    let (duration, duration_defaulted) = match scenario.duration {
        Some(d) => (d, false),
        None => {
            let start = modex_kinematics::tool_pose(&scenario.model, &start_q)?;
            let field = scenario.potential_field(&scenario.planner)?;
            let plan = modex_planner::plan(&field, &start, &waypoints[0])?;
            let reference =
                modex_planner::reference_of(&plan, &start, &waypoints[0], 0.0, 0.0, &timing)?;
            (
                2.0 * reference.end_time() * waypoints.len() as f64 + 1.0,
                true,
            )
        }
    };
    let base = Mission {
        name: scenario.name.clone(),
        robot: scenario.robot.clone(),
        model: scenario.model.clone(),
        robot_description: scenario.robot_description.clone(),
        world: scenario.world.clone(),
        sensors: scenario.sensors,
        planner: scenario.planner.clone(),
        timing,
        resolver,
        start_q,
        waypoints,
        goal_reached: scenario.goal_reached,
        duration,
        dt,
        sense_at,
        control: None,
    };
    let mut missions = Vec::new();
    for c in &controllers {
        match c {
            None => missions.push(base.clone()),
            Some((label, params)) => {
                for plant in &plants {
                    missions.push(Mission {
                        control: Some(ControlSetup {
                            label: label.clone(),
                            params: params.clone(),
                            plant: plant.clone(),
                            keep_robust_series,
                            log_every,
                        }),
                        ..base.clone()
                    });
                }
            }
        }
    }
    if missions.is_empty() {
        missions.push(base);
    }
    Ok(MissionFile {
        scenario,
        missions,
        duration_defaulted,
    })
}

/// `start.q`, or the verified pose IK of `start`'s pose from home among the capsule obstacles.
fn start_configuration(s: &Scenario) -> Result<Vec<f64>, SimError> {
    if let Some(q) = &s.start.q {
        return Ok(q.clone());
    }
    let scene: Scene = s.world.capsule_scene();
    let mut ik = PoseIk::new(&s.model, IkOptions::default())?;
    let home: Vec<f64> = s
        .model
        .joints
        .iter()
        .map(|j| 0.0_f64.clamp(j.limits.lower, j.limits.upper))
        .collect();
    let report = ik.solve(&s.model, &scene, &s.start.pose, &home)?;
    if report.status != IkStatus::Converged {
        return Err(SimError::InvalidMission {
            field: "start".into(),
            problem: format!(
                "no configuration puts the tool at the start pose ({:?}: {:.3} mm, {:.4} rad off); give `start.q`",
                report.status,
                report.position_error * 1e3,
                report.orientation_error
            ),
        });
    }
    Ok(report.q)
}
