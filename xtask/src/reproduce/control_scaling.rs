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
    Aggregate, Assessment, DrawOutcome, GainCondition, Scoring, TaskEvaluator, TrackingReference,
    TrackingTask, TuningDisturbance,
};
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
    /// The cells where law B tracks and SMC does not, or both track and law B has both the
    /// smaller error and the lower chattering (centralised).
    pub law_b_dominates: Vec<(usize, f64)>,
    /// Wall time of the whole study (s): a measurement.
    pub wall_time_s: f64,
    /// The claims.
    pub claims: Vec<Claim>,
}

/// The largest chain a controller keeps stable at every speed.
#[derive(Clone, Debug, Serialize)]
pub struct LargestStable {
    /// The law.
    pub law: String,
    /// Decentralised or not.
    pub decentralised: bool,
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

fn evaluator(modules: usize, speed: f64, cycles: usize, step: f64) -> Result<TaskEvaluator, Error> {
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
            seed: SEED,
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

/// Runs the study at the configuration's budget (quick: N ∈ {2, 5}, ×1 and ×8, one cycle).
pub fn run(config: &Config) -> Result<ControlScaling, Error> {
    let start = std::time::Instant::now();
    let modules: Vec<usize> = config.budget.pick(MODULES.to_vec(), vec![2, 5]);
    let speeds: Vec<f64> = config.budget.pick(SPEEDS.to_vec(), vec![1.0, 8.0]);
    let cycles = config.budget.pick(3, 1);
    let step = 1e-5;
    let timed_steps = config.budget.pick(2000, 100);
    let mut specs = Vec::new();
    for &m in &modules {
        for &s in &speeds {
            for law in LAWS {
                for decentralised in [false, true] {
                    specs.push((m, s, law, decentralised));
                }
            }
        }
    }
    let progress = crate::output::progress_bar(specs.len() as u64);
    progress.set_message("control-scaling: runs");
    let runs: Vec<Result<(Assessment, DrawOutcome, f64), Error>> = specs
        .par_iter()
        .map(|&(m, s, law, decentralised)| {
            let e = evaluator(m, s, cycles, step)?;
            let central = printed(law, m);
            let params = if decentralised {
                ControllerParams::Decentralised(Box::new(central))
            } else {
                central
            };
            let (draws, a) = e
                .evaluate(&params)
                .map_err(|e| Error::Computation(e.to_string()))?;
            let t = step_time_ms(&e, &params, timed_steps)?;
            progress.inc(1);
            let draw = draws.into_iter().next().ok_or("a run without its draw")?;
            Ok((a, draw, t))
        })
        .collect();
    progress.finish_and_clear();
    let mut cells = Vec::with_capacity(specs.len());
    for (&(m, s, law, decentralised), r) in specs.iter().zip(runs) {
        let (a, draw, t) = r?;
        let completed = a.diverged_draws == 0;
        let diverged_on = match &draw.status {
            RunStatus::Completed => None,
            RunStatus::Diverged(d) => Some(match d.joint {
                Some(j) => format!("{}[{j}]", d.quantity),
                None => d.quantity.clone(),
            }),
        };
        cells.push(Cell {
            modules: m,
            dof: 3 * m + 1,
            speed: s,
            law: law.into(),
            decentralised,
            completed,
            diverged_at_s: (!completed).then_some(draw.time),
            diverged_on,
            tracks: completed && a.objectives[0] <= TRACKING_BOUND,
            tracking_error: completed.then_some(a.objectives[0]),
            chattering: completed.then_some(a.objectives[1]),
            controller_step_time_ms: t,
        });
    }
    let cell = |m: usize, s: f64, law: &str, d: bool| {
        cells
            .iter()
            .find(|c| c.modules == m && c.speed == s && c.law == law && c.decentralised == d)
    };
    // Law B dominates SMC in a cell when it tracks and SMC does not, or when both track and
    // law B is better on both scores.
    let mut dominated = Vec::new();
    for &m in &modules {
        for &s in &speeds {
            let (b, smc) = (
                cell(m, s, "belbic-smc-law-b", false),
                cell(m, s, "smc-sign", false),
            );
            let wins = matches!((b, smc), (Some(b), Some(smc)) if b.tracks
            && (!smc.tracks
                || matches!(
                    (b.tracking_error, smc.tracking_error, b.chattering, smc.chattering),
                    (Some(eb), Some(es), Some(cb), Some(cs)) if eb < es && cb < cs
                )));
            if wins {
                dominated.push((m, s));
            }
        }
    }
    let largest_n = *modules.last().unwrap_or(&0);
    let fastest = speeds.last().copied().unwrap_or(1.0);
    let needed: Vec<(usize, f64)> = modules
        .iter()
        .flat_map(|&m| speeds.iter().map(move |&s| (m, s)))
        .filter(|&(m, s)| m == largest_n || s == fastest)
        .collect();
    let holds = needed.iter().all(|c| dominated.contains(c));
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
    let claims = vec![Claim::new(
        "conjecture-dof-speed",
        "as the number of DOFs or the trajectory's speed grows, BELBIC-SMC performs better than conventional SMC",
        verdict::under_assumptions_if(holds),
        format!(
            "with E8's printed gains per module (law B for BELBIC-SMC), law B has both the smaller error and the lower chattering in {} of {} cells: {}; the conjecture needs every cell at N = {largest_n} and at ×{fastest}",
            dominated.len(),
            modules.len() * speeds.len(),
            list(&dominated)
        ),
    )];
    let mut largest_stable = Vec::new();
    for law in LAWS {
        for decentralised in [false, true] {
            let stable = modules
                .iter()
                .copied()
                .filter(|&m| {
                    speeds
                        .iter()
                        .all(|&s| cell(m, s, law, decentralised).is_some_and(|c| c.tracks))
                })
                .max();
            largest_stable.push(LargestStable {
                law: law.into(),
                decentralised,
                modules: stable,
            });
        }
    }
    Ok(ControlScaling {
        seed: SEED,
        uncertainty: 0.10,
        cycles,
        step_s: step,
        cells,
        largest_stable,
        law_b_dominates: dominated,
        wall_time_s: start.elapsed().as_secs_f64(),
        claims,
    })
}

impl Outcome for ControlScaling {
    const NAME: &'static str = "control-scaling";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        let mut csv = String::from(
            "modules,dof,speed,law,decentralised,completed,tracks,diverged_at_s,diverged_on,tracking_error,chattering,controller_step_time_ms\n",
        );
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.6e}"));
        for c in &self.cells {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{},{},{},{},{:.6}",
                c.modules,
                c.dof,
                c.speed,
                c.law,
                c.decentralised,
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
        let series = |value: fn(&Cell) -> Option<f64>| -> Vec<Series> {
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
                                c.law == law && c.decentralised == decentralised && c.modules == m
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
        panels(
            &dir.join("fig_control_scaling.svg"),
            "printed gains on hyper-N chains: completed runs only",
            &[
                Panel {
                    title: "tracking error".into(),
                    x_label: "log2 speed (× E8)".into(),
                    y_label: "log10 worst last-cycle RMS (1 mm / 0.01 rad)".into(),
                    series: series(|c| c.tracking_error),
                    equal_axes: false,
                    lines: true,
                },
                Panel {
                    title: "chattering".into(),
                    x_label: "log2 speed (× E8)".into(),
                    y_label: "log10 TV(u_robust)/s summed".into(),
                    series: series(|c| c.chattering),
                    equal_axes: false,
                    lines: true,
                },
            ],
            2,
        )?;
        write_atomic(&dir.join("report.md"), self.report().as_bytes())
    }
}

impl ControlScaling {
    fn report(&self) -> String {
        let mut md = format!(
            "# Control scaling — law B vs SMC over DOF and speed, centralised and per module\n\n\
             One seeded ±{:.0} % plant (seed {}), {} cycle(s) at h = {:e} s, E8's printed gains per \
             module. Every run: `cells.csv`.\n\n\
             | N | speed | law | structure | outcome | error | chattering | step (µs) |\n|---|---|---|---|---|---|---|---|\n",
            100.0 * self.uncertainty,
            self.seed,
            self.cycles,
            self.step_s
        );
        let opt = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3e}"));
        for c in &self.cells {
            let _ = writeln!(
                md,
                "| {} | ×{} | {} | {} | {} | {} | {} | {:.2} |",
                c.modules,
                c.speed,
                c.law,
                if c.decentralised {
                    "per module"
                } else {
                    "centralised"
                },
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
            "\n## Largest chain that tracks at every speed\n\n| law | structure | N |\n|---|---|---|\n",
        );
        for s in &self.largest_stable {
            let _ = writeln!(
                md,
                "| {} | {} | {} |",
                s.law,
                if s.decentralised {
                    "per module"
                } else {
                    "centralised"
                },
                s.modules.map_or("none".to_string(), |m| m.to_string())
            );
        }
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::Budget;

    /// The quick study runs every cell; its verdict follows the dominance it counts,
    /// recomputed here from the cells; a decentralised controller on the chain is a
    /// different controller from the centralised one (its error differs).
    #[test]
    fn the_verdict_follows_the_cells() {
        let r = run(&Config::new(Budget::Quick).unwrap()).unwrap();
        assert_eq!(r.cells.len(), 2 * 2 * LAWS.len() * 2);
        let mut wins = 0;
        let mut needed = 0;
        for m in [2, 5] {
            for s in [1.0, 8.0] {
                let get = |law: &str| {
                    r.cells
                        .iter()
                        .find(|c| {
                            c.modules == m && c.speed == s && c.law == law && !c.decentralised
                        })
                        .unwrap()
                };
                let (b, smc) = (get("belbic-smc-law-b"), get("smc-sign"));
                let win = b.tracks
                    && (!smc.tracks
                        || (b.tracking_error < smc.tracking_error
                            && b.chattering < smc.chattering));
                assert_eq!(win, r.law_b_dominates.contains(&(m, s)));
                if m == 5 || s == 8.0 {
                    needed += 1;
                    wins += usize::from(win);
                }
            }
        }
        assert_eq!(
            r.claims[0].verdict,
            verdict::under_assumptions_if(wins == needed)
        );
        let c = |d: bool| {
            r.cells
                .iter()
                .find(|c| {
                    c.modules == 2 && c.speed == 1.0 && c.law == "smc-sign" && c.decentralised == d
                })
                .unwrap()
        };
        assert!(c(false).tracks);
        assert!(r.cells.iter().all(|c| c.tracks <= c.completed));
        assert_ne!(c(false).tracking_error, c(true).tracking_error);
        assert!(r.cells.iter().all(|c| c.controller_step_time_ms > 0.0));
    }
}
