//! Experiment `single-link` (SPEC E8): one 3-DOF module tracking the cosine references with
//! conventional SMC, boundary-layer SMC, both BELBIC-SMC laws and LQR tracking, against a
//! +10 % plant with the eq. 78 disturbances at h = 10⁻⁵ s; 20 seeded uncertainty draws;
//! claims C1–C4.

use crate::figures::{Panel, Series, panels};
use crate::output::write_atomic;
use crate::reproduce::{Claim, Config, Error, Outcome, verdict};
use modex_dynamics::perturb::{ParameterFactors, perturbed_model};
use modex_kinematics::Model;
use modex_sim::e8::{self, CONTROLLERS, DURATION, PERIOD, options};
use modex_sim::monte_carlo::{MonteCarloRun, SingleLinkMonteCarlo, SingleLinkMonteCarloConfig};
use modex_sim::{CosineReference, JointReference, RunReport, RunStatus};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// Uncertainty draws of the Monte-Carlo part (seeds 0..DRAWS).
pub const DRAWS: u64 = 20;
/// Worst-case uncertainty (+10 % on every length and mass).
pub const WORST_CASE: f64 = 0.10;
/// Half-width of the window around each direction reversal for claim C4 (s).
pub const REVERSAL_WINDOW: f64 = 0.15;
/// The first uncertainty draw's seed (draw k uses seed k).
pub const DRAW_SEED: u64 = 0;

/// E8's result: the worst-case runs of every controller, the Monte-Carlo statistics and the
/// claims C1–C4.
#[derive(Clone, Debug, Serialize)]
pub struct SingleLinkComparison {
    /// The uncertainty draws' seeds.
    pub seed: DrawSeeds,
    /// The step, duration and plant.
    pub settings: SingleLinkSettings,
    /// One entry per controller of `e8::CONTROLLERS`, on the +10 % plant.
    pub worst_case: Vec<WorstCaseRun>,
    /// Per controller: the distribution over the uncertainty draws.
    pub monte_carlo: Vec<MonteCarloSummary>,
    /// E8's claims.
    pub claims: Vec<Claim>,
    /// The worst-case runs' logs and robust-input series, which the figures and time-series
    /// CSVs draw (not in the summary).
    #[serde(skip)]
    pub runs: Vec<RunReport>,
}

/// The uncertainty draws' seeds.
#[derive(Clone, Debug, Serialize)]
pub struct DrawSeeds {
    /// `first..end`.
    pub uncertainty_draws: String,
}

/// E8's fixed settings.
#[derive(Clone, Debug, Serialize)]
pub struct SingleLinkSettings {
    /// Plant step (s).
    pub h: f64,
    /// Simulated time (s).
    pub duration_s: f64,
    /// The reference's period (s).
    pub period_s: f64,
    /// The worst-case uncertainty (+ fraction on lengths and masses).
    pub worst_case: f64,
    /// The disturbance model.
    pub disturbance: &'static str,
}

/// One controller on the worst-case plant.
#[derive(Clone, Debug, Serialize)]
pub struct WorstCaseRun {
    /// The controller's label.
    pub controller: &'static str,
    /// How it ended and its per-joint metrics.
    pub metrics: WorstCaseMetrics,
}

/// A run's ending and metrics.
#[derive(Clone, Debug, Serialize)]
pub struct WorstCaseMetrics {
    /// Completed, or where it diverged.
    pub status: StatusSummary,
    /// Per joint.
    pub joints: Vec<modex_sim::JointMetrics>,
}

/// Whether a run completed, and where the guard stopped it when not.
#[derive(Clone, Debug, Serialize)]
pub struct StatusSummary {
    /// It simulated the whole duration.
    pub completed: bool,
    /// When it diverged (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diverged_at_s: Option<f64>,
    /// The quantity that left the guard's bounds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    /// Its joint, when it is a joint's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint: Option<usize>,
    /// Its value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// The guard's message.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
}

impl From<&RunReport> for StatusSummary {
    fn from(r: &RunReport) -> Self {
        match &r.status {
            RunStatus::Completed => Self {
                completed: true,
                diverged_at_s: None,
                quantity: None,
                joint: None,
                value: None,
                message: None,
            },
            RunStatus::Diverged(d) => Self {
                completed: false,
                diverged_at_s: Some(d.time),
                quantity: Some(d.quantity.clone()),
                joint: d.joint,
                value: Some(d.value),
                message: Some(d.to_string()),
            },
        }
    }
}

impl std::fmt::Display for StatusSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.message {
            None => f.write_str("completed"),
            Some(m) => f.write_str(m),
        }
    }
}

/// One controller over the uncertainty draws.
#[derive(Clone, Debug, Serialize)]
pub struct MonteCarloSummary {
    /// The controller's label.
    pub controller: &'static str,
    /// Runs.
    pub runs: usize,
    /// Runs that completed (the statistics are over these).
    pub completed: usize,
    /// Per joint: the last reference cycle's RMS error.
    pub last_cycle_rms_error: Vec<JointStatistic>,
    /// Per joint: the robust input's total variation per second.
    pub robust_tv_rate: Vec<JointStatistic>,
}

/// min / mean / max of one joint's metric over the completed runs.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct JointStatistic {
    /// Smallest.
    pub min: f64,
    /// Mean.
    pub mean: f64,
    /// Largest.
    pub max: f64,
    /// The joint (1-based).
    pub joint: usize,
}

fn last_cycle(r: &RunReport, j: usize) -> f64 {
    r.joints[j]
        .cycle_rms_error
        .last()
        .copied()
        .unwrap_or(f64::NAN)
}

fn first_cycle(r: &RunReport, j: usize) -> f64 {
    r.joints[j]
        .cycle_rms_error
        .first()
        .copied()
        .unwrap_or(f64::NAN)
}

/// The three parts of claim C2 ("BELBIC-SMC starts with larger errors that converge to zero
/// through learning; SMC's do not converge") on one BELBIC-SMC run and one SMC run of the
/// same plant, read from their per-cycle RMS errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct C2Evidence {
    /// Law B's first cycle is worse than SMC's on every joint.
    pub larger_start: bool,
    /// Law B's last cycle is below 0.1 × its first on every joint.
    pub converges: bool,
    /// SMC's last cycle is above 0.5 × its first on some joint ("do not converge properly").
    pub smc_stuck: bool,
}

impl C2Evidence {
    /// The evidence of a BELBIC-SMC run and an SMC run (three joints).
    pub fn of(belbic: &RunReport, smc: &RunReport) -> Self {
        let (last, first) = (last_cycle, first_cycle);
        let n = belbic.joints.len().min(smc.joints.len());
        Self {
            larger_start: (0..n).all(|j| first(belbic, j) > first(smc, j)),
            converges: (0..n).all(|j| last(belbic, j) < 0.1 * first(belbic, j)),
            smc_stuck: (0..n).any(|j| last(smc, j) > 0.5 * first(smc, j)),
        }
    }

    /// All three parts.
    pub fn holds(&self) -> bool {
        self.larger_start && self.converges && self.smc_stuck
    }
}

/// Per joint, the first and the last cycle's RMS error of a run, formatted.
pub fn first_last(r: &RunReport) -> String {
    let n = r.joints.len();
    let row = |f: fn(&RunReport, usize) -> f64| {
        let v: Vec<String> = (0..n).map(|j| format!("{:.3e}", f(r, j))).collect();
        format!("({})", v.join(", "))
    };
    format!("{} → {}", row(first_cycle), row(last_cycle))
}

fn fmt3(f: &dyn Fn(usize) -> f64) -> String {
    format!("({:.2e}, {:.2e}, {:.2e})", f(0), f(1), f(2))
}

fn simulate(
    label: &str,
    truth: &Model,
    nominal: &Model,
    opts: &modex_sim::LoopOptions,
) -> Result<RunReport, Error> {
    let params = e8::controller_params(label)?;
    Ok(e8::simulate(&params, truth, nominal, opts)?)
}

/// Runs E8 (its own 3-DOF module; the configuration's robot is not used).
pub fn run(config: &Config) -> Result<SingleLinkComparison, Error> {
    let draws = config.budget.pick(DRAWS, 2);
    let desc = e8::description();
    let nominal = Model::from_description(&desc)?;
    let worst = perturbed_model(&desc, &ParameterFactors::uniform(3, WORST_CASE))?;
    // The worst-case runs, with series and logs, in parallel (order kept).
    let main: Vec<RunReport> = CONTROLLERS
        .par_iter()
        .map(|label| simulate(label, &worst, &nominal, &options(true, 250)))
        .collect::<Result<_, _>>()?;
    let by = |label: &str| -> Result<&RunReport, String> {
        CONTROLLERS
            .iter()
            .position(|l| *l == label)
            .map(|i| &main[i])
            .ok_or_else(|| format!("no run {label}"))
    };
    let (smc, law_a, law_b) = (
        by("smc-sign")?,
        by("belbic-smc-law-a")?,
        by("belbic-smc-law-b")?,
    );
    let bl = by("smc-boundary-layer")?;

    // Monte Carlo over 20 seeded ±10 % draws (seeds 0..20): the library sweep `robustness`
    // runs at a larger size.
    let mc_labels = ["smc-sign", "belbic-smc-law-b", "belbic-smc-law-a"];
    let mc_config = SingleLinkMonteCarloConfig::e8(&mc_labels, draws, DRAW_SEED)?;
    let mc: Vec<MonteCarloRun> = crate::output::run_all_with_progress(
        &SingleLinkMonteCarlo::new(mc_config)?,
        "single-link: Monte Carlo runs",
    )?;
    let completed = |r: &MonteCarloRun| matches!(r.status, RunStatus::Completed);

    // Claims.
    let (last, first) = (last_cycle, first_cycle);
    let c1 = (0..3).all(|j| last(law_b, j) < last(smc, j));
    let C2Evidence {
        larger_start: c2_larger_start,
        converges: c2_converge,
        smc_stuck: c2_smc_stuck,
    } = C2Evidence::of(law_b, smc);
    let c3 = (0..3).all(|j| law_b.joints[j].robust_tv_rate < smc.joints[j].robust_tv_rate);
    let ts = options(false, 0).control_period();
    let conc: Vec<(f64, f64)> = law_b
        .robust_series
        .iter()
        .map(|s| modex_sim::metrics::variation_near_events(s, ts, 0.5 * PERIOD, REVERSAL_WINDOW))
        .collect();
    let c4 = conc.iter().all(|(share, time)| *share > 2.0 * time);
    let law_a_diverged = !law_a.completed();
    let mc_law_a_diverged = mc
        .iter()
        .filter(|r| r.controller == "belbic-smc-law-a" && !completed(r))
        .count();
    let claims = vec![
        Claim::new(
            "E8-C1",
            "BELBIC-SMC gives smaller tracking errors than SMC (Fig. 16)",
            // Only law B (a deviation) completes, so a success could only be under assumptions.
            verdict::under_assumptions_if(c1),
            format!(
                "last-cycle RMS(e): SMC {}, law B {}, law A {}",
                fmt3(&|j| last(smc, j)),
                fmt3(&|j| last(law_b, j)),
                if law_a_diverged {
                    "diverged".to_string()
                } else {
                    fmt3(&|j| last(law_a, j))
                }
            ),
        ),
        Claim::new(
            "E8-C2",
            "BELBIC-SMC starts with larger errors that converge to zero through learning; SMC's do not converge",
            verdict::under_assumptions_if(c2_larger_start && c2_converge && c2_smc_stuck),
            format!(
                "law B first/last-cycle RMS {} → {}; SMC {} → {}; larger start: {c2_larger_start}, law B converges (last < 0.1·first): {c2_converge}, SMC stuck (last > 0.5·first on a joint): {c2_smc_stuck}{}",
                fmt3(&|j| first(law_b, j)),
                fmt3(&|j| last(law_b, j)),
                fmt3(&|j| first(smc, j)),
                fmt3(&|j| last(smc, j)),
                if c2_larger_start && !c2_converge {
                    " — only the larger initial error is reproduced (law B, a deviation)"
                } else {
                    ""
                }
            ),
        ),
        Claim::new(
            "E8-C3",
            "BELBIC-SMC chatters less than SMC (Fig. 17)",
            verdict::under_assumptions_if(c3),
            format!(
                "TV of the robust input per s: SMC {}, law B {} (law B is the sign-consistent variant; law A diverges); boundary-layer SMC {}; power above 50 Hz SMC {}, law B {}",
                fmt3(&|j| smc.joints[j].robust_tv_rate),
                fmt3(&|j| law_b.joints[j].robust_tv_rate),
                fmt3(&|j| bl.joints[j].robust_tv_rate),
                fmt3(&|j| smc.joints[j].robust_power_above_50hz.unwrap_or(f64::NAN)),
                fmt3(&|j| law_b.joints[j].robust_power_above_50hz.unwrap_or(f64::NAN))
            ),
        ),
        Claim::new(
            "E8-C4",
            "BELBIC-SMC issues large inputs only at direction reversals (t = 1.25k s)",
            verdict::under_assumptions_if(c4),
            format!(
                "share of law B's input variation within ±{REVERSAL_WINDOW} s of a reversal: ({:.2}, {:.2}, {:.2}) for windows covering {:.0} % of the time",
                conc[0].0,
                conc[1].0,
                conc[2].0,
                100.0 * conc[0].1
            ),
        ),
        Claim::new(
            "E8-lawA",
            "the literal law (eqs. 65–69) is a working controller",
            verdict::reproduced_if(!law_a_diverged && mc_law_a_diverged == 0),
            format!(
                "law A worst case: {}; diverged in {mc_law_a_diverged}/{draws} uncertainty draws (SPEC §2.12: the integral cannot correct the sign of s)",
                StatusSummary::from(law_a)
            ),
        ),
    ];
    let monte_carlo: Vec<MonteCarloSummary> = mc_labels
        .iter()
        .map(|label| {
            let runs: Vec<&MonteCarloRun> = mc.iter().filter(|r| r.controller == *label).collect();
            let done: Vec<&&MonteCarloRun> = runs.iter().filter(|r| completed(r)).collect();
            let stat = |j: usize, f: &dyn Fn(&MonteCarloRun) -> f64| {
                let v: Vec<f64> = done.iter().map(|r| f(r)).collect();
                let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
                JointStatistic {
                    min: v.iter().copied().fold(f64::INFINITY, f64::min),
                    mean,
                    max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                    joint: j + 1,
                }
            };
            MonteCarloSummary {
                controller: label,
                runs: runs.len(),
                completed: done.len(),
                last_cycle_rms_error: (0..3)
                    .map(|j| {
                        stat(j, &|r| {
                            r.joints[j]
                                .cycle_rms_error
                                .last()
                                .copied()
                                .unwrap_or(f64::NAN)
                        })
                    })
                    .collect(),
                robust_tv_rate: (0..3)
                    .map(|j| stat(j, &|r| r.joints[j].robust_tv_rate))
                    .collect(),
            }
        })
        .collect();
    Ok(SingleLinkComparison {
        seed: DrawSeeds {
            uncertainty_draws: format!("{DRAW_SEED}..{}", DRAW_SEED + draws),
        },
        settings: SingleLinkSettings {
            h: 1e-5,
            duration_s: DURATION,
            period_s: PERIOD,
            worst_case: WORST_CASE,
            disturbance: "eq. 78",
        },
        worst_case: CONTROLLERS
            .iter()
            .zip(&main)
            .map(|(l, r)| WorstCaseRun {
                controller: l,
                metrics: WorstCaseMetrics {
                    status: StatusSummary::from(r),
                    joints: r.joints.clone(),
                },
            })
            .collect(),
        monte_carlo,
        claims,
        runs: main,
    })
}

impl Outcome for SingleLinkComparison {
    const NAME: &'static str = "single-link";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        self.figures(dir)?;
        // CSV time series (decimated logs).
        for (label, r) in CONTROLLERS.iter().zip(&self.runs) {
            let mut csv =
                String::from("t,q1,q2,q3,qd1,qd2,qd3,s1,s2,s3,u1,u2,u3,robust1,robust2,robust3\n");
            for row in &r.log {
                let _ = write!(csv, "{}", row.time);
                for v in row
                    .q
                    .iter()
                    .chain(&row.q_desired)
                    .chain(&row.sliding)
                    .chain(&row.tau)
                    .chain(&row.robust)
                {
                    let _ = write!(csv, ",{v:.10e}");
                }
                csv.push('\n');
            }
            write_atomic(&dir.join(format!("timeseries_{label}.csv")), csv.as_bytes())?;
        }
        let mut report = String::from(
            "# E8 — single 3-DOF module, SMC vs BELBIC-SMC (and LQR tracking, not in the dissertation)\n\nThe robust input is K sign(s) or K sat(s/Phi) for SMC, u_p for BELBIC-SMC and the feedback K [e; de] for LQR; the effort is RMS(tau).\n\n| controller | status | last-cycle RMS(e) | TV(u_robust)/s | RMS(tau) |\n|---|---|---|---|---|\n",
        );
        for (run, r) in self.worst_case.iter().zip(&self.runs) {
            let _ = writeln!(
                report,
                "| {} | {} | {} | {} | {} |",
                run.controller,
                run.metrics.status,
                fmt3(&|j| last_cycle(r, j)),
                fmt3(&|j| r.joints[j].robust_tv_rate),
                fmt3(&|j| r.joints[j].effort_rms)
            );
        }
        write_atomic(&dir.join("report.md"), report.as_bytes())
    }
}

impl SingleLinkComparison {
    /// The worst-case run of `label`.
    pub fn run_of(&self, label: &str) -> Result<&RunReport, String> {
        CONTROLLERS
            .iter()
            .position(|l| *l == label)
            .and_then(|i| self.runs.get(i))
            .ok_or_else(|| format!("no run {label}"))
    }

    /// Figs. 15–17 from the logs.
    fn figures(&self, dir: &Path) -> Result<(), String> {
        let (smc, law_b, bl, lqr) = (
            self.run_of("smc-sign")?,
            self.run_of("belbic-smc-law-b")?,
            self.run_of("smc-boundary-layer")?,
            self.run_of("lqr")?,
        );
        let reference = CosineReference::e8();
        let joints = ["q1 (m)", "q2 (rad)", "q3 (rad)"];
        let times: Vec<f64> = (0..=3000)
            .map(|k| f64::from(k) * DURATION / 3000.0)
            .collect();
        let mut q = [0.0; 3];
        let (mut qd, mut qdd) = ([0.0; 3], [0.0; 3]);
        let refs: Vec<[f64; 3]> = times
            .iter()
            .map(|&t| {
                reference.sample(t, &mut q, &mut qd, &mut qdd);
                q
            })
            .collect();
        let fig15: Vec<Panel> = (0..3)
            .map(|j| Panel {
                title: format!("reference {}", joints[j]),
                x_label: "t (s)".into(),
                y_label: joints[j].into(),
                series: vec![Series {
                    label: "q_d".into(),
                    points: times.iter().zip(&refs).map(|(t, r)| (*t, r[j])).collect(),
                }],
                equal_axes: false,
                lines: true,
            })
            .collect();
        panels(
            &dir.join("fig15_references.svg"),
            "Fig. 15: reference trajectories (T_p = 2.5 s)",
            &fig15,
            3,
        )?;
        let series_of =
            |r: &RunReport, label: &str, f: &dyn Fn(&modex_sim::LogRow) -> f64| Series {
                label: label.into(),
                points: r
                    .log
                    .iter()
                    .map(|row| (row.time, f(row)))
                    .filter(|p| p.1.is_finite() && p.1.abs() < 1e3)
                    .collect(),
            };
        let fig16: Vec<Panel> = (0..3)
            .map(|j| Panel {
                title: format!("tracking error, joint {}", j + 1),
                x_label: "t (s)".into(),
                y_label: format!("e{} ({})", j + 1, if j == 0 { "m" } else { "rad" }),
                series: vec![
                    series_of(smc, "SMC", &|r| r.q_desired[j] - r.q[j]),
                    series_of(law_b, "BELBIC-SMC law B", &|r| r.q_desired[j] - r.q[j]),
                    series_of(bl, "SMC boundary layer", &|r| r.q_desired[j] - r.q[j]),
                    series_of(lqr, "LQR tracking", &|r| r.q_desired[j] - r.q[j]),
                ],
                equal_axes: false,
                lines: true,
            })
            .collect();
        panels(
            &dir.join("fig16_errors.svg"),
            "Fig. 16: tracking errors (+10 % plant, eq. 78 disturbances)",
            &fig16,
            3,
        )?;
        let fig17: Vec<Panel> = (0..3)
            .flat_map(|j| {
                [
                    Panel {
                        title: format!("SMC u_r, joint {}", j + 1),
                        x_label: "t (s)".into(),
                        y_label: "u_r".into(),
                        series: vec![series_of(smc, "u_r = K sign(s)", &|r| r.robust[j])],
                        equal_axes: false,
                        lines: true,
                    },
                    Panel {
                        title: format!("BELBIC-SMC law B u_p, joint {}", j + 1),
                        x_label: "t (s)".into(),
                        y_label: "u_p".into(),
                        series: vec![series_of(law_b, "u_p", &|r| r.robust[j])],
                        equal_axes: false,
                        lines: true,
                    },
                ]
            })
            .collect();
        panels(
            &dir.join("fig17_robust_inputs.svg"),
            "Fig. 17: robust control inputs (log every 2.5 ms)",
            &fig17,
            2,
        )?;

        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{Budget, Verdict};

    /// E8 on the quick budget (2 draws; the worst-case runs are the full ones): law B chatters
    /// less than SMC (C3), the literal law A diverges (SPEC §2.12) and says where, and each
    /// verdict is the one its numbers give (C1 holds only if law B's last-cycle errors are all
    /// below SMC's: in this reproduction they are not).
    #[test]
    fn e8_law_b_chatters_less_and_law_a_diverges() {
        let r = run(&Config::new(Budget::Quick).unwrap()).unwrap();
        assert_eq!(r.worst_case.len(), CONTROLLERS.len());
        assert_eq!(r.runs.len(), CONTROLLERS.len());
        let (smc, law_b) = (
            r.run_of("smc-sign").unwrap(),
            r.run_of("belbic-smc-law-b").unwrap(),
        );
        assert!(smc.completed() && law_b.completed());
        let c1 = (0..3).all(|j| last_cycle(law_b, j) < last_cycle(smc, j));
        let c3 = (0..3).all(|j| law_b.joints[j].robust_tv_rate < smc.joints[j].robust_tv_rate);
        let verdict = |id: &str| r.claims.iter().find(|c| c.id == id).unwrap().verdict;
        assert!(c3);
        assert_eq!(verdict("E8-C3"), Verdict::UnderAssumptions);
        let c1_verdict = if c1 {
            Verdict::UnderAssumptions
        } else {
            Verdict::NotReproduced
        };
        assert_eq!(verdict("E8-C1"), c1_verdict);
        let law_a = r
            .worst_case
            .iter()
            .find(|w| w.controller == "belbic-smc-law-a")
            .unwrap();
        assert!(!law_a.metrics.status.completed);
        let t = law_a.metrics.status.diverged_at_s.unwrap();
        assert!(t.is_finite() && t > 0.0 && t < DURATION, "{t}");
        assert_eq!(verdict("E8-lawA"), Verdict::NotReproduced);
        let mc_b = r
            .monte_carlo
            .iter()
            .find(|m| m.controller == "belbic-smc-law-b")
            .unwrap();
        assert_eq!((mc_b.runs, mc_b.completed), (2, 2));
        assert!(
            mc_b.last_cycle_rms_error
                .iter()
                .all(|s| s.min <= s.mean && s.mean <= s.max)
        );
        assert_eq!(r.seed.uncertainty_draws, "0..2");
    }
}
