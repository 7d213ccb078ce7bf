//! Experiment `control-scaling`: the dissertation's closing conjecture — "if the number of
//! DOFs … or trajectories' speed is increasing, our controller will show the good
//! performance, compared to conventional SMC" — as a computed verdict, and its future-work
//! "distributed control strategy" measured next to it.
//!
//! Law B and sign-SMC with E8's printed gains (per module) track E8's cosine (every module's
//! joints (15 mm, π/4, π/8), the end effector π/8) on hyper-N chains, N ∈ {2, 5, 10, 33}, at
//! ×1, ×2, ×4 and ×8 E8's speed (period 2.5 s / speed, three cycles), on one seeded ±10 % plant
//! — each law centralised (the whole arm's nominal model) and decentralised (one controller
//! per module on its own module's model). Scored as tuning scores a controller: the worst
//! joint's last-cycle RMS error (1 mm / 0.01 rad = 1) and the summed total variation per
//! second of the robust input.

use crate::figures::{Panel, Series, panels};
use crate::output::write_atomic;
use crate::reproduce::{Claim, Config, Error, Outcome, verdict};
use modex_control::{BelbicSmcLawBParams, ControlInput, ControllerParams, SmcParams};
use modex_design_opt::tuning::{
    Aggregate, EqualChattering, GainCondition, Scale, Scoring, TaskEvaluator, TrackingReference,
    TrackingTask, TunedController, TunedParameter, TuningDisturbance, at_equal_chattering, knee,
    tune,
};
use modex_design_opt::{Nsga2Options, TuningConfig, TuningProblem};
use modex_kinematics::module::defaults::hyper_chain;
use modex_sim::{CosineReference, LoopOptions, RunStatus};
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

/// Modules of the chains (3N + 1 joints).
pub const MODULES: [usize; 4] = [2, 5, 10, 33];
/// Speeds, as multiples of E8's (period 2.5 s / speed).
pub const SPEEDS: [f64; 4] = [1.0, 2.0, 4.0, 8.0];
/// The laws compared.
pub const LAWS: [&str; 2] = ["smc-sign", "belbic-smc-law-b"];
/// Seed of the plant's uncertainty draw.
pub const SEED: u64 = 1600;
/// Seed of the plant the gains are tuned on (not the one they are scored on).
pub const TUNING_SEED: u64 = SEED + 1;
/// Population and generations of each tuning in a full run.
pub const TUNING: (usize, usize) = (8, 3);
/// E8's period (s).
const PERIOD: f64 = 2.5;
/// A run *tracks* when it completes with a scaled error at most this (100: 0.1 m on an
/// extension, 1 rad on a revolute joint); a run that completes further off has lost the
/// reference (joints spinning under gravity) without tripping the guard.
pub const TRACKING_BOUND: f64 = 100.0;

/// One run: a law, centralised or not, on one chain at one speed.
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    /// Modules N.
    pub modules: usize,
    /// Joints 3N + 1.
    pub dof: usize,
    /// Speed factor.
    pub speed: f64,
    /// The law.
    pub law: String,
    /// One controller per module (true) or one for the arm.
    pub decentralised: bool,
    /// "printed" (E8's gains per module) or "tuned" (the knee of this chain's tuning).
    pub gains: String,
    /// Whether the run completed (the guard |q| ≤ 50 never tripped).
    pub completed: bool,
    /// When it diverged (s), if it did.
    pub diverged_at_s: Option<f64>,
    /// What tripped the guard (`q[97]`, `qd[3]`, `controller output …`), if it did.
    pub diverged_on: Option<String>,
    /// Completed with a tracking error ≤ [`TRACKING_BOUND`].
    pub tracks: bool,
    /// Worst joint's last-cycle RMS error, scaled (completed runs only).
    pub tracking_error: Option<f64>,
    /// Total variation per second of the robust input, summed over the joints (completed
    /// runs only).
    pub chattering: Option<f64>,
    /// Mean wall time of one control step at the reference (ms): a measurement.
    pub controller_step_time_ms: f64,
}

/// The study: every cell, the conjecture's verdict, and where each controller stays stable.
#[derive(Clone, Debug, Serialize)]
pub struct ControlScaling {
    /// Seed of the uncertainty draw (the same plant for every law).
    pub seed: u64,
    /// Relative uncertainty of lengths and masses.
    pub uncertainty: f64,
    /// Cycles simulated per run.
    pub cycles: usize,
    /// Plant step (s).
    pub step_s: f64,
    /// The runs, by N, speed, law, centralised first.
    pub cells: Vec<Cell>,
    /// Per law and decentralisation: the largest N that tracks at every speed (`None`: not
    /// even the smallest).
    pub largest_stable: Vec<LargestStable>,
    /// Seed of the plant draw the gains are tuned on.
    pub tuning_seed: u64,
    /// Population and generations of each tuning.
    pub tuning_budget: (usize, usize),
    /// Every tuning: per chain, law and structure.
    pub tunings: Vec<TunedChain>,
    /// Per N and speed: law B's tuned front against SMC's at equal chattering (centralised,
    /// on the tuning draw).
    pub equal_chattering: Vec<(usize, f64, EqualChattering)>,
    /// The cells where law B tracks and SMC does not, or both track and law B has both the
    /// smaller error and the lower chattering (centralised, printed gains).
    pub law_b_dominates: Vec<(usize, f64)>,
    /// The same with tuned gains.
    pub law_b_dominates_tuned: Vec<(usize, f64)>,
    /// Wall time of the whole study (s): a measurement.
    pub wall_time_s: f64,
    /// The claims.
    pub claims: Vec<Claim>,
}

/// One law tuned on one chain (for one speed).
#[derive(Clone, Debug, Serialize)]
pub struct TunedChain {
    /// Modules N.
    pub modules: usize,
    /// Speed factor.
    pub speed: f64,
    /// The law.
    pub law: String,
    /// Per module or not.
    pub decentralised: bool,
    /// Candidates evaluated.
    pub evaluations: usize,
    /// Feasible candidates in the final population (no divergence, gain condition met).
    pub feasible: usize,
    /// The front's knee (`None`: no feasible candidate).
    pub knee: Option<TunedController>,
    /// The feasible front.
    pub front: Vec<TunedController>,
}

/// The largest chain a controller keeps stable at every speed.
#[derive(Clone, Debug, Serialize)]
pub struct LargestStable {
    /// The law.
    pub law: String,
    /// Decentralised or not.
    pub decentralised: bool,
    /// "printed" or "tuned".
    pub gains: String,
    /// The largest N of the study that tracks at every speed.
    pub modules: Option<usize>,
}

/// E8's printed gains, repeated per module, for a chain of `n` modules and the end effector.
fn printed(law: &str, modules: usize) -> ControllerParams {
    let per_module = |v: [f64; 3], last: f64| -> Vec<f64> {
        let mut out: Vec<f64> = (0..modules).flat_map(|_| v).collect();
        out.push(last);
        out
    };
    let n = 3 * modules + 1;
    match law {
        "smc-sign" => ControllerParams::Smc(SmcParams {
            sliding_slope: vec![5.0; n],
            switching_gain: per_module([4.0, 2.0, 1.5], 1.5),
            ..SmcParams::e8()
        }),
        _ => {
            let mut b = BelbicSmcLawBParams::e8();
            b.sliding_slope = vec![5.0; n];
            b.emotional_gain = per_module([4.0, 2.0, 1.5], 1.5);
            b.boundary_layer = per_module([0.05, 0.5, 0.5], 0.5);
            b.belbic.sensory_weight = vec![b.belbic.sensory_weight[0]; n];
            b.belbic.cue_control_weight = vec![b.belbic.cue_control_weight[0]; n];
            ControllerParams::BelbicSmcLawB(b)
        }
    }
}

fn evaluator(
    modules: usize,
    speed: f64,
    cycles: usize,
    step: f64,
    seed: u64,
) -> Result<TaskEvaluator, Error> {
    let period = PERIOD / speed;
    let mut amplitude: Vec<f64> = (0..modules)
        .flat_map(|_| [0.015, PI / 4.0, PI / 8.0])
        .collect();
    amplitude.push(PI / 8.0);
    let n = amplitude.len();
    let mut options = LoopOptions::continuous(cycles as f64 * period);
    options.step = step;
    options.cycle = Some(period);
    options.log_every = 0;
    options.guard.max_position = Some(50.0);
    let mut error_scale: Vec<f64> = (0..modules).flat_map(|_| [1e-3, 1e-2, 1e-2]).collect();
    error_scale.push(1e-2);
    let e = TaskEvaluator::new(
        TrackingTask {
            robot: hyper_chain(modules),
            reference: TrackingReference::Cosine(CosineReference { amplitude, period }),
            disturbance: TuningDisturbance::None,
            options,
            uncertainty: 0.10,
            draws: 1,
            seed,
        },
        Scoring {
            aggregate: Aggregate::Worst,
            error_scale,
            torque_limit: None,
            gain_condition: GainCondition::None,
        },
    )
    .map_err(|e| Error::Computation(e.to_string()))?;
    debug_assert_eq!(e.nominal().nq(), n);
    Ok(e)
}

/// Mean wall time (ms) of `steps` control steps of `params` at the reference's t = 0.
fn step_time_ms(e: &TaskEvaluator, params: &ControllerParams, steps: usize) -> Result<f64, Error> {
    let n = e.nominal().nq();
    let mut c = params.build(e.nominal())?;
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    e.task()
        .reference
        .as_reference()
        .sample(0.3, &mut q, &mut qd, &mut qdd);
    let measured: Vec<f64> = q.iter().map(|x| x + 1e-3).collect();
    let input = ControlInput {
        q: &measured,
        qd: &qd,
        q_desired: &q,
        qd_desired: &qd,
        qdd_desired: &qdd,
        sample_time: e.task().options.step,
    };
    c.step(&input)?;
    let start = std::time::Instant::now();
    for _ in 0..steps {
        std::hint::black_box(c.step(&input)?);
    }
    Ok(start.elapsed().as_secs_f64() * 1e3 / steps as f64)
}

/// A law, centralised or per module, as the study names it.
type Spec = (usize, &'static str, bool);

/// Scores `params(m, law, decentralised)` (when it gives one) at every speed: the cells of
/// one set of gains, in the order of `specs` × `speeds`.
fn cells_of(
    specs: &[Spec],
    speeds: &[f64],
    gains: &str,
    params: &dyn Fn(&Spec, f64) -> Option<ControllerParams>,
    cycles: usize,
    step: f64,
    timed_steps: usize,
) -> Result<Vec<Cell>, Error> {
    let runs: Vec<(Spec, f64, ControllerParams)> = specs
        .iter()
        .flat_map(|spec| {
            speeds
                .iter()
                .filter_map(move |&s| params(spec, s).map(|p| (*spec, s, p)))
        })
        .collect();
    let progress = crate::output::progress_bar(runs.len() as u64);
    progress.set_message(format!("control-scaling: {gains} gains"));
    let scored: Vec<Result<Cell, Error>> = runs
        .par_iter()
        .map(|&((m, law, decentralised), s, ref params)| {
            let e = evaluator(m, s, cycles, step, SEED)?;
            let (draws, a) = e
                .evaluate(params)
                .map_err(|e| Error::Computation(e.to_string()))?;
            let t = step_time_ms(&e, params, timed_steps)?;
            progress.inc(1);
            let draw = draws.into_iter().next().ok_or("a run without its draw")?;
            let completed = a.diverged_draws == 0;
            Ok(Cell {
                modules: m,
                dof: 3 * m + 1,
                speed: s,
                law: law.into(),
                decentralised,
                gains: gains.into(),
                completed,
                diverged_at_s: (!completed).then_some(draw.time),
                diverged_on: match &draw.status {
                    RunStatus::Completed => None,
                    RunStatus::Diverged(d) => Some(match d.joint {
                        Some(j) => format!("{}[{j}]", d.quantity),
                        None => d.quantity.clone(),
                    }),
                },
                tracks: completed && a.objectives[0] <= TRACKING_BOUND,
                tracking_error: completed.then_some(a.objectives[0]),
                chattering: completed.then_some(a.objectives[1]),
                controller_step_time_ms: t,
            })
        })
        .collect();
    progress.finish_and_clear();
    scored.into_iter().collect()
}

/// The tuning of one law on one chain: SPEC E8's printed slope and layer as the base, the
/// switching gains sized by [`TaskEvaluator::nominal_gain_bound`] (the neighbours' coupling
/// included when per module); searched: the slope, a common factor on those gains and (law
/// B) on the layer, on another plant draw than the one scored, for one cycle at `speed`,
/// subject to no divergence and the diagonal gain condition (η = 0.1).
fn tuning_problem(
    spec: &Spec,
    speed: f64,
    step: f64,
    budget: (usize, usize),
) -> Result<TuningProblem, Error> {
    let &(m, law, decentralised) = spec;
    let e = evaluator(m, speed, 1, step, TUNING_SEED)?;
    let n = e.nominal().nq();
    let wrap = |p: ControllerParams| {
        if decentralised {
            ControllerParams::Decentralised(Box::new(p))
        } else {
            p
        }
    };
    let gain_name = if law == "smc-sign" {
        "switching_gain"
    } else {
        "emotional_gain"
    };
    let mut base = wrap(printed(law, m));
    let bound = e
        .nominal_gain_bound(&base)
        .map_err(|e| Error::Computation(e.to_string()))?;
    for (j, b) in bound.iter().enumerate() {
        base.set_parameter(gain_name, Some(j), *b)?;
    }
    let searched = |name: &str, relative: bool, lower: f64, upper: f64| TunedParameter {
        parameter: name.into(),
        joint: None,
        relative,
        lower,
        upper,
        scale: Scale::Log,
    };
    let mut parameters = vec![
        searched("sliding_slope", false, 0.5, 50.0),
        searched(gain_name, true, 0.1, 10.0),
    ];
    if law != "smc-sign" {
        parameters.push(searched("boundary_layer", true, 0.01, 10.0));
    }
    let mut scoring = e.scoring().clone();
    scoring.gain_condition = GainCondition::Diagonal {
        reaching_rate: vec![0.1; n],
    };
    let config = TuningConfig {
        name: format!(
            "control-scaling-{law}-n{m}-x{speed}{}",
            if decentralised { "-per-module" } else { "" }
        ),
        task: e.task().clone(),
        label: law.into(),
        controller: base,
        parameters,
        scoring,
        search: Nsga2Options {
            population: budget.0,
            generations: budget.1,
            seed: 0,
            ..Nsga2Options::default()
        },
    };
    Ok(TuningProblem::new(config)?)
}

/// Runs the study at the configuration's budget (quick: N ∈ {2, 5}, ×1 and ×8, one cycle,
/// tuning on the initial population of 4 only).
pub fn run(config: &Config) -> Result<ControlScaling, Error> {
    let start = std::time::Instant::now();
    let modules: Vec<usize> = config.budget.pick(MODULES.to_vec(), vec![2, 5]);
    let speeds: Vec<f64> = config.budget.pick(SPEEDS.to_vec(), vec![1.0, 8.0]);
    let cycles = config.budget.pick(3, 1);
    let step = 1e-5;
    let timed_steps = config.budget.pick(2000, 100);
    let tuning_budget = config.budget.pick(TUNING, (4, 0));
    let mut specs: Vec<Spec> = Vec::new();
    for &m in &modules {
        for law in LAWS {
            for decentralised in [false, true] {
                specs.push((m, law, decentralised));
            }
        }
    }
    let mut cells = cells_of(
        &specs,
        &speeds,
        "printed",
        &|&(m, law, d), _| {
            let p = printed(law, m);
            Some(if d {
                ControllerParams::Decentralised(Box::new(p))
            } else {
                p
            })
        },
        cycles,
        step,
        timed_steps,
    )?;
    // Tune every law and structure on every chain (each search runs its generation's
    // candidates in parallel), then score the knees like the printed gains.
    // Gains are tuned for the fastest reference (the hardest, and its cycle the shortest to
    // simulate) and kept at every speed, as a designer sizing for the worst case would.
    let tuning_speed = speeds.iter().copied().fold(1.0, f64::max);
    let mut tunings = Vec::with_capacity(specs.len());
    let progress = crate::output::progress_bar(specs.len() as u64);
    progress.set_message("control-scaling: tuning");
    for spec in &specs {
        let speed = tuning_speed;
        let problem = tuning_problem(spec, speed, step, tuning_budget)?;
        let report = tune(&problem, None, |_, _| {})?;
        progress.inc(1);
        tunings.push(TunedChain {
            modules: spec.0,
            speed,
            law: spec.1.into(),
            decentralised: spec.2,
            evaluations: report.evaluations,
            feasible: report
                .population
                .iter()
                .filter(|t| t.assessment.feasible())
                .count(),
            knee: knee(&report.front).cloned(),
            front: report.front,
        });
    }
    progress.finish_and_clear();
    let tuned_of = |spec: &Spec, _speed: f64| {
        tunings
            .iter()
            .find(|t| (t.modules, t.law.as_str(), t.decentralised) == (spec.0, spec.1, spec.2))
            .and_then(|t| t.knee.as_ref().map(|k| k.params.clone()))
    };
    cells.extend(cells_of(
        &specs,
        &speeds,
        "tuned",
        &tuned_of,
        cycles,
        step,
        timed_steps,
    )?);
    let equal_chattering: Vec<(usize, f64, EqualChattering)> = modules
        .iter()
        .map(|&m| (m, tuning_speed))
        .filter_map(|(m, s)| {
            let front = |law: &str| {
                tunings
                    .iter()
                    .find(|t| t.modules == m && t.speed == s && t.law == law && !t.decentralised)
                    .map(|t| &t.front)
            };
            let (b, smc) = (front("belbic-smc-law-b")?, front("smc-sign")?);
            Some((m, s, at_equal_chattering(b, smc)))
        })
        .collect();

    let largest_n = *modules.last().unwrap_or(&0);
    let fastest = speeds.last().copied().unwrap_or(1.0);
    let needed: Vec<(usize, f64)> = modules
        .iter()
        .flat_map(|&m| speeds.iter().map(move |&s| (m, s)))
        .filter(|&(m, s)| m == largest_n || s == fastest)
        .collect();
    let list = |cs: &[(usize, f64)]| -> String {
        if cs.is_empty() {
            "none".into()
        } else {
            cs.iter()
                .map(|(m, s)| format!("N = {m} at ×{s}"))
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    let dominated = law_b_dominates(&cells, "printed", &modules, &speeds);
    let dominated_tuned = law_b_dominates(&cells, "tuned", &modules, &speeds);
    let holds = |d: &[(usize, f64)]| needed.iter().all(|c| d.contains(c));
    let tracked = |gains: &str, law: &str| {
        cells
            .iter()
            .filter(|c| c.gains == gains && c.law == law && !c.decentralised && c.tracks)
            .count()
    };
    let claims = vec![
        Claim::new(
            "conjecture-dof-speed",
            "as the number of DOFs or the trajectory's speed grows, BELBIC-SMC performs better than conventional SMC",
            verdict::under_assumptions_if(holds(&dominated)),
            format!(
                "with E8's printed gains per module (law B for BELBIC-SMC), law B has both the smaller error and the lower chattering in {} of {} cells: {}; the conjecture needs every cell at N = {largest_n} and at ×{fastest}",
                dominated.len(),
                modules.len() * speeds.len(),
                list(&dominated)
            ),
        ),
        Claim::new(
            "conjecture-dof-speed-tuned",
            "the same conjecture with both laws tuned per chain (NSGA-II knees for the fastest reference; gains sized by the nominal model, within the gain condition)",
            verdict::under_assumptions_if(holds(&dominated_tuned)),
            format!(
                "tuned at ×{tuning_speed} per chain (on another plant draw) and kept at every speed, law B dominates SMC in {} of {} cells: {}; centralised cells that track: law B {}, SMC {}; on the tuning draw, law B's front has the smaller error at equal chattering at {}",
                dominated_tuned.len(),
                modules.len() * speeds.len(),
                list(&dominated_tuned),
                tracked("tuned", "belbic-smc-law-b"),
                tracked("tuned", "smc-sign"),
                equal_chattering
                    .iter()
                    .map(|(m, s, c)| if c.levels.is_empty() {
                        format!("no common chattering level (N = {m}, ×{s})")
                    } else {
                        format!(
                            "{} of {} levels (N = {m}, ×{s})",
                            c.first_better(),
                            c.levels.len()
                        )
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ),
    ];
    let mut largest_stable = Vec::new();
    for gains in ["printed", "tuned"] {
        for law in LAWS {
            for decentralised in [false, true] {
                let stable = modules
                    .iter()
                    .copied()
                    .filter(|&m| {
                        speeds.iter().all(|&s| {
                            cells.iter().any(|c| {
                                (
                                    c.modules,
                                    c.speed,
                                    c.law.as_str(),
                                    c.decentralised,
                                    c.gains.as_str(),
                                ) == (m, s, law, decentralised, gains)
                                    && c.tracks
                            })
                        })
                    })
                    .max();
                largest_stable.push(LargestStable {
                    law: law.into(),
                    decentralised,
                    gains: gains.into(),
                    modules: stable,
                });
            }
        }
    }
    Ok(ControlScaling {
        seed: SEED,
        tuning_seed: TUNING_SEED,
        uncertainty: 0.10,
        cycles,
        step_s: step,
        tuning_budget,
        cells,
        tunings,
        equal_chattering,
        largest_stable,
        law_b_dominates: dominated,
        law_b_dominates_tuned: dominated_tuned,
        wall_time_s: start.elapsed().as_secs_f64(),
        claims,
    })
}

/// The (N, speed) cells where law B tracks and SMC does not, or both track and law B is
/// better on both scores (centralised, one set of gains).
fn law_b_dominates(
    cells: &[Cell],
    gains: &str,
    modules: &[usize],
    speeds: &[f64],
) -> Vec<(usize, f64)> {
    let cell = |m: usize, s: f64, law: &str| {
        cells.iter().find(|c| {
            c.modules == m && c.speed == s && c.law == law && !c.decentralised && c.gains == gains
        })
    };
    let mut out = Vec::new();
    for &m in modules {
        for &s in speeds {
            let (b, smc) = (cell(m, s, "belbic-smc-law-b"), cell(m, s, "smc-sign"));
            // A law without tuned gains (no feasible candidate) has no cell: it does not track.
            let wins = match (b, smc) {
                (Some(b), None) => b.tracks,
                (Some(b), Some(smc)) => {
                    b.tracks
                        && (!smc.tracks
                            || matches!(
                                (b.tracking_error, smc.tracking_error, b.chattering, smc.chattering),
                                (Some(eb), Some(es), Some(cb), Some(cs)) if eb < es && cb < cs
                            ))
                }
                _ => false,
            };
            if wins {
                out.push((m, s));
            }
        }
    }
    out
}

impl Outcome for ControlScaling {
    const NAME: &'static str = "control-scaling";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        let mut csv = String::from(
            "modules,dof,speed,law,decentralised,gains,completed,tracks,diverged_at_s,diverged_on,tracking_error,chattering,controller_step_time_ms\n",
        );
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.6e}"));
        for c in &self.cells {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{},{},{},{},{},{:.6}",
                c.modules,
                c.dof,
                c.speed,
                c.law,
                c.decentralised,
                c.gains,
                c.completed,
                c.tracks,
                opt(c.diverged_at_s),
                c.diverged_on.as_deref().unwrap_or(""),
                opt(c.tracking_error),
                opt(c.chattering),
                c.controller_step_time_ms
            );
        }
        write_atomic(&dir.join("cells.csv"), csv.as_bytes())?;
        // Error and chattering against the speed, one series per law, chain and structure.
        let series = |gains: &str, value: fn(&Cell) -> Option<f64>| -> Vec<Series> {
            let mut out = Vec::new();
            for law in LAWS {
                for decentralised in [false, true] {
                    let mut modules: Vec<usize> = self.cells.iter().map(|c| c.modules).collect();
                    modules.dedup();
                    for m in modules {
                        let points: Vec<(f64, f64)> = self
                            .cells
                            .iter()
                            .filter(|c| {
                                c.law == law
                                    && c.decentralised == decentralised
                                    && c.modules == m
                                    && c.gains == gains
                            })
                            .filter_map(|c| value(c).map(|v| (c.speed.log2(), v.log10())))
                            .collect();
                        if !points.is_empty() {
                            out.push(Series {
                                label: format!(
                                    "{law}{} N={m}",
                                    if decentralised { " (per module)" } else { "" }
                                ),
                                points,
                            });
                        }
                    }
                }
            }
            out
        };
        for (gains, file) in [
            ("printed", "fig_control_scaling.svg"),
            ("tuned", "fig_control_scaling_tuned.svg"),
        ] {
            panels(
                &dir.join(file),
                &format!("{gains} gains on hyper-N chains: completed runs only"),
                &[
                    Panel {
                        title: "tracking error".into(),
                        x_label: "log2 speed (× E8)".into(),
                        y_label: "log10 worst last-cycle RMS (1 mm / 0.01 rad)".into(),
                        series: series(gains, |c| c.tracking_error),
                        equal_axes: false,
                        lines: true,
                    },
                    Panel {
                        title: "chattering".into(),
                        x_label: "log2 speed (× E8)".into(),
                        y_label: "log10 TV(u_robust)/s summed".into(),
                        series: series(gains, |c| c.chattering),
                        equal_axes: false,
                        lines: true,
                    },
                ],
                2,
            )?;
        }
        write_atomic(&dir.join("report.md"), self.report().as_bytes())
    }
}

/// How a cell's controller is structured, in words.
fn structure(decentralised: bool) -> &'static str {
    if decentralised {
        "per module"
    } else {
        "centralised"
    }
}

impl ControlScaling {
    fn report(&self) -> String {
        let mut md = format!(
            "# Control scaling — law B vs SMC over DOF and speed, centralised and per module\n\n\
             One seeded ±{:.0} % plant (seed {}), {} cycle(s) at h = {:e} s; E8's printed gains per \
             module, and each chain's tuned gains (NSGA-II, population {}, {} generations, for one \
             cycle of the fastest reference on another ±{:.0} % draw, seed {}, kept at every speed: \
             the slope, a factor on gains sized by \
             the nominal model, and law B's layer; no divergence and the diagonal gain condition as \
             constraints). Every run: `cells.csv`.\n\n\
             | N | speed | law | structure | gains | outcome | error | chattering | step (µs) |\n|---|---|---|---|---|---|---|---|---|\n",
            100.0 * self.uncertainty,
            self.seed,
            self.cycles,
            self.step_s,
            self.tuning_budget.0,
            self.tuning_budget.1,
            100.0 * self.uncertainty,
            self.tuning_seed,
        );
        let opt = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3e}"));
        for c in &self.cells {
            let _ = writeln!(
                md,
                "| {} | ×{} | {} | {} | {} | {} | {} | {} | {:.2} |",
                c.modules,
                c.speed,
                c.law,
                structure(c.decentralised),
                c.gains,
                match (c.tracks, c.completed) {
                    (true, _) => "tracks".to_string(),
                    (false, true) => "completed, lost the reference".to_string(),
                    (false, false) => format!(
                        "diverged at {:.3} s ({})",
                        c.diverged_at_s.unwrap_or(f64::NAN),
                        c.diverged_on.as_deref().unwrap_or("?")
                    ),
                },
                opt(c.tracking_error),
                opt(c.chattering),
                1e3 * c.controller_step_time_ms
            );
        }
        md.push_str(
            "\n## Largest chain that tracks at every speed\n\n| law | structure | gains | N |\n|---|---|---|---|\n",
        );
        for s in &self.largest_stable {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} |",
                s.law,
                structure(s.decentralised),
                s.gains,
                s.modules.map_or("none".to_string(), |m| m.to_string())
            );
        }
        md.push_str(
            "\n## Tunings\n\n| N | speed | law | structure | evaluations | feasible (final population) | knee: values | knee: error, chattering, gain ratio |\n|---|---|---|---|---|---|---|---|\n",
        );
        for t in &self.tunings {
            let _ = writeln!(
                md,
                "| {} | ×{} | {} | {} | {} | {} | {} | {} |",
                t.modules,
                t.speed,
                t.law,
                structure(t.decentralised),
                t.evaluations,
                t.feasible,
                t.knee.as_ref().map_or("-".to_string(), |k| k
                    .values
                    .iter()
                    .map(|v| format!("{v:.3e}"))
                    .collect::<Vec<_>>()
                    .join(", ")),
                t.knee
                    .as_ref()
                    .map_or("no feasible gains".to_string(), |k| format!(
                        "{:.3e}, {:.3e}, {}",
                        k.assessment.objectives[0],
                        k.assessment.objectives[1],
                        k.assessment
                            .gain_ratio
                            .map_or("-".to_string(), |r| format!("{r:.3}"))
                    ))
            );
        }
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::Budget;

    /// The quick study runs every cell; both verdicts follow the dominance they count,
    /// recomputed here from the cells; the tuned cells are the feasible knees' (each within
    /// its gain condition); a decentralised controller on the chain is a different
    /// controller from the centralised one (its error differs).
    #[test]
    fn the_verdict_follows_the_cells() {
        let r = run(&Config::new(Budget::Quick).unwrap()).unwrap();
        let printed = r.cells.iter().filter(|c| c.gains == "printed").count();
        assert_eq!(printed, 2 * 2 * LAWS.len() * 2);
        for (claim, gains) in [(0, "printed"), (1, "tuned")] {
            let mut wins = 0;
            let mut needed = 0;
            for m in [2, 5] {
                for s in [1.0, 8.0] {
                    let get = |law: &str| {
                        r.cells.iter().find(|c| {
                            c.modules == m
                                && c.speed == s
                                && c.law == law
                                && !c.decentralised
                                && c.gains == gains
                        })
                    };
                    let win = match (get("belbic-smc-law-b"), get("smc-sign")) {
                        (Some(b), None) => b.tracks,
                        (Some(b), Some(smc)) => {
                            b.tracks
                                && (!smc.tracks
                                    || (b.tracking_error < smc.tracking_error
                                        && b.chattering < smc.chattering))
                        }
                        (None, _) => false,
                    };
                    let listed = if gains == "printed" {
                        &r.law_b_dominates
                    } else {
                        &r.law_b_dominates_tuned
                    };
                    assert_eq!(win, listed.contains(&(m, s)), "{gains} N = {m} ×{s}");
                    if m == 5 || s == 8.0 {
                        needed += 1;
                        wins += usize::from(win);
                    }
                }
            }
            assert_eq!(
                r.claims[claim].verdict,
                verdict::under_assumptions_if(wins == needed)
            );
        }
        assert_eq!(
            r.tunings.len(),
            2 * LAWS.len() * 2,
            "one per chain, law and structure"
        );
        for t in &r.tunings {
            assert_eq!(t.speed, 8.0, "tuned for the fastest reference");
            let scored = r
                .cells
                .iter()
                .filter(|c| {
                    c.gains == "tuned"
                        && (c.modules, c.law.as_str(), c.decentralised)
                            == (t.modules, t.law.as_str(), t.decentralised)
                })
                .count();
            assert_eq!(scored, if t.knee.is_some() { 2 } else { 0 }, "every speed");
            if let Some(k) = &t.knee {
                assert!(k.assessment.feasible());
                assert!(k.assessment.gain_ratio.unwrap() <= 1.0);
            }
        }
        let c = |d: bool| {
            r.cells
                .iter()
                .find(|c| {
                    c.modules == 2
                        && c.speed == 1.0
                        && c.law == "smc-sign"
                        && c.decentralised == d
                        && c.gains == "printed"
                })
                .unwrap()
        };
        assert!(c(false).tracks);
        assert!(r.cells.iter().all(|c| c.tracks <= c.completed));
        assert_ne!(c(false).tracking_error, c(true).tracking_error);
        assert!(r.cells.iter().all(|c| c.controller_step_time_ms > 0.0));
    }
}
