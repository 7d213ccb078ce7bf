//! Experiment `robustness` (SPEC E8 as a Monte Carlo): every E8 controller over 100 seeded
//! ±10 % uncertainty draws, run as a sweep (the same task list `cargo xtask sweep` shards), with
//! the distributions of the last-cycle tracking error and of the chattering.

use crate::figures::{Panel, Series, panels};
use crate::output::write_atomic;
use crate::reproduce::{Claim, Config, Error, Outcome, verdict};
use modex_sim::RunStatus;
use modex_sim::monte_carlo::{MonteCarloRun, SingleLinkMonteCarlo, SingleLinkMonteCarloConfig};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// Draws per controller.
pub const DRAWS: u64 = 100;
/// Seed of draw 0.
pub const SEED: u64 = 1000;
/// The controllers compared (law A diverges within a second, so it costs little).
pub const LABELS: [&str; 3] = ["smc-sign", "belbic-smc-law-b", "belbic-smc-law-a"];

/// The Monte Carlo's result: per controller and joint, the distributions of the last-cycle
/// tracking error and of the robust input's variation, and the claims compared draw by draw.
#[derive(Clone, Debug, Serialize)]
pub struct RobustnessStudy {
    /// The seeds: draw d uses `first_draw_seed + d`.
    pub seed: DrawSeeds,
    /// The sweep's configuration (controllers, draws, uncertainty, duration).
    pub config: SingleLinkMonteCarloConfig,
    /// Runs (controllers × draws).
    pub tasks: usize,
    /// Wall-clock time of the sweep (s): a measurement, not a result.
    pub wall_time_s: f64,
    /// Per controller, in [`LABELS`] order.
    pub controllers: Vec<ControllerStats>,
    /// The claims.
    pub claims: Vec<Claim>,
    /// Every run, in task order, for `runs.csv` (not in the summary).
    #[serde(skip)]
    pub runs: Vec<MonteCarloRun>,
}

/// The draws' seeds.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct DrawSeeds {
    /// The seed of draw 0.
    pub first_draw_seed: u64,
    /// Draws per controller.
    pub draws: u64,
}

/// One controller over the draws.
#[derive(Clone, Debug, Serialize)]
pub struct ControllerStats {
    /// Its label.
    pub controller: String,
    /// Runs.
    pub runs: usize,
    /// Of which completed (did not diverge).
    pub completed: usize,
    /// Per joint, over the completed runs.
    pub joints: Vec<JointStats>,
}

/// One joint's distributions over a controller's completed runs.
#[derive(Clone, Debug, Serialize)]
pub struct JointStats {
    /// The joint (1-based).
    pub joint: usize,
    /// RMS(e) over the last cycle (m or rad).
    pub last_cycle_rms_error: Quantiles,
    /// TV(u_robust) per second.
    pub robust_tv_rate: Quantiles,
    /// The last-cycle RMS errors, sorted, for the error distribution figure (not in the
    /// summary).
    #[serde(skip)]
    pub last_cycle_rms_errors: Vec<f64>,
}

/// Order statistics of a sample (NaN when it is empty).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Quantiles {
    /// The smallest.
    pub min: f64,
    /// The median (nearest rank).
    pub median: f64,
    /// The 95th percentile (nearest rank).
    pub p95: f64,
    /// The largest.
    pub max: f64,
}

impl Quantiles {
    /// Of `sorted`, ascending.
    fn of(sorted: &[f64]) -> Self {
        Self {
            min: quantile(sorted, 0.0),
            median: quantile(sorted, 0.5),
            p95: quantile(sorted, 0.95),
            max: quantile(sorted, 1.0),
        }
    }
}

fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[k]
}

/// Runs the Monte Carlo at the configuration's budget ([`DRAWS`] draws per controller, 3 when
/// quick) as a sweep, with a progress bar.
pub fn run(config: &Config) -> Result<RobustnessStudy, Error> {
    let draws = config.budget.pick(DRAWS, 3);
    let mc = SingleLinkMonteCarloConfig::e8(&LABELS, draws, SEED)?;
    let sweep = SingleLinkMonteCarlo::new(mc.clone())?;
    let start = std::time::Instant::now();
    let runs: Vec<MonteCarloRun> =
        crate::output::run_all_with_progress(&sweep, "robustness: Monte Carlo runs")?;
    let seconds = start.elapsed().as_secs_f64();
    // Distributions per controller and joint over the completed runs.
    let mut stats = Vec::new();
    for label in LABELS {
        let mine: Vec<&MonteCarloRun> = runs.iter().filter(|r| r.controller == label).collect();
        let done: Vec<&&MonteCarloRun> = mine
            .iter()
            .filter(|r| matches!(r.status, RunStatus::Completed))
            .collect();
        let mut per_joint = Vec::new();
        for j in 0..3 {
            let mut e: Vec<f64> = done
                .iter()
                .filter_map(|r| r.joints[j].cycle_rms_error.last().copied())
                .collect();
            e.sort_by(f64::total_cmp);
            let mut tv: Vec<f64> = done.iter().map(|r| r.joints[j].robust_tv_rate).collect();
            tv.sort_by(f64::total_cmp);
            per_joint.push(JointStats {
                joint: j + 1,
                last_cycle_rms_error: Quantiles::of(&e),
                robust_tv_rate: Quantiles::of(&tv),
                last_cycle_rms_errors: e,
            });
        }
        stats.push(ControllerStats {
            controller: label.into(),
            runs: mine.len(),
            completed: done.len(),
            joints: per_joint,
        });
    }
    // Claims across draws: law B vs SMC, draw by draw.
    let pair = |a: &str, b: &str, f: &dyn Fn(&MonteCarloRun, &MonteCarloRun) -> bool| -> usize {
        (0..draws)
            .filter(|&d| {
                let x = runs.iter().find(|r| r.controller == a && r.draw == d);
                let y = runs.iter().find(|r| r.controller == b && r.draw == d);
                matches!((x, y), (Some(x), Some(y)) if f(x, y))
            })
            .count()
    };
    let last = |r: &MonteCarloRun, j: usize| {
        r.joints[j]
            .cycle_rms_error
            .last()
            .copied()
            .unwrap_or(f64::INFINITY)
    };
    let smaller_error = pair("belbic-smc-law-b", "smc-sign", &|b, s| {
        matches!(b.status, RunStatus::Completed) && (0..3).all(|j| last(b, j) < last(s, j))
    });
    let less_chatter = pair("belbic-smc-law-b", "smc-sign", &|b, s| {
        matches!(b.status, RunStatus::Completed)
            && (0..3).all(|j| b.joints[j].robust_tv_rate < s.joints[j].robust_tv_rate)
    });
    let law_a_done = stats
        .iter()
        .find(|c| c.controller == "belbic-smc-law-a")
        .map_or(0, |c| c.completed);
    let claims = vec![
        Claim::new(
            "E8-C1-mc",
            "BELBIC-SMC gives smaller tracking errors than SMC, robustly over the uncertainty",
            verdict::reproduced_if(smaller_error == draws as usize),
            format!(
                "law B has a smaller last-cycle RMS error than SMC on every joint in {smaller_error}/{draws} draws"
            ),
        ),
        Claim::new(
            "E8-C3-mc",
            "BELBIC-SMC chatters less than SMC, robustly over the uncertainty",
            verdict::under_assumptions_if(less_chatter == draws as usize),
            format!(
                "law B (the sign-consistent variant) has less input variation than SMC on every joint in {less_chatter}/{draws} draws"
            ),
        ),
        Claim::new(
            "E8-lawA-mc",
            "the literal BELBIC-SMC law is stable under the stated uncertainty",
            verdict::reproduced_if(law_a_done == draws as usize),
            format!("law A completed {law_a_done}/{draws} draws (the others diverged)"),
        ),
    ];
    Ok(RobustnessStudy {
        seed: DrawSeeds {
            first_draw_seed: mc.seed,
            draws,
        },
        config: mc,
        tasks: runs.len(),
        wall_time_s: seconds,
        controllers: stats,
        claims,
        runs,
    })
}

impl Outcome for RobustnessStudy {
    const NAME: &'static str = "robustness";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        write_atomic(&dir.join("runs.csv"), self.csv().as_bytes())?;
        // One panel per joint: the empirical distribution of log10 of the last-cycle error.
        let ecdf_panels: Vec<Panel> = (0..3)
            .map(|j| Panel {
                title: format!("last-cycle RMS error, joint {}", j + 1),
                x_label: format!(
                    "log10 RMS(e{}) ({})",
                    j + 1,
                    if j == 0 { "m" } else { "rad" }
                ),
                y_label: "fraction of draws".into(),
                series: self
                    .controllers
                    .iter()
                    .filter_map(|c| {
                        let e = &c.joints[j].last_cycle_rms_errors;
                        (!e.is_empty()).then(|| Series {
                            label: c.controller.clone(),
                            points: e
                                .iter()
                                .enumerate()
                                .map(|(k, v)| (v.log10(), (k + 1) as f64 / e.len() as f64))
                                .collect(),
                        })
                    })
                    .collect(),
                equal_axes: false,
                lines: true,
            })
            .collect();
        panels(
            &dir.join("fig_robustness_error_cdf.svg"),
            &format!(
                "E8 over {} uncertainty draws (±10 %): distribution of the last-cycle error",
                self.seed.draws
            ),
            &ecdf_panels,
            3,
        )?;
        write_atomic(&dir.join("report.md"), self.report().as_bytes())
    }
}

impl RobustnessStudy {
    /// `runs.csv`: one row per run.
    fn csv(&self) -> String {
        let mut csv = String::from("controller,draw,seed,completed,diverged_at_s");
        for j in 1..=3 {
            let _ = write!(csv, ",last_cycle_rms_e{j},tv_rate_{j}");
        }
        csv.push('\n');
        for r in &self.runs {
            let (done, at) = match &r.status {
                RunStatus::Completed => (true, f64::NAN),
                RunStatus::Diverged(d) => (false, d.time),
            };
            let _ = write!(csv, "{},{},{},{done},{at}", r.controller, r.draw, r.seed);
            for m in &r.joints {
                let last = m.cycle_rms_error.last().copied().unwrap_or(f64::NAN);
                let _ = write!(csv, ",{last:.6e},{:.6e}", m.robust_tv_rate);
            }
            csv.push('\n');
        }
        csv
    }

    /// `report.md`.
    fn report(&self) -> String {
        let DrawSeeds {
            first_draw_seed,
            draws,
        } = self.seed;
        let mut md = format!(
            "# E8 Monte Carlo — {draws} draws of ±10 % uncertainty per controller\n\n{} runs in {:.1} s (seeds {first_draw_seed}..{}). Per run: `runs.csv`.\n\n| controller | completed | median last-cycle RMS(e) (j1, j2, j3) | median TV/s |\n|---|---|---|---|\n",
            self.tasks,
            self.wall_time_s,
            first_draw_seed + draws - 1
        );
        for s in &self.controllers {
            let med = |q: fn(&JointStats) -> f64| -> String {
                s.joints
                    .iter()
                    .map(|j| format!("{:.2e}", q(j)))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let _ = writeln!(
                md,
                "| {} | {}/{} | {} | {} |",
                s.controller,
                s.completed,
                s.runs,
                med(|j| j.last_cycle_rms_error.median),
                med(|j| j.robust_tv_rate.median)
            );
        }
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{Budget, Verdict};

    /// E8 as a Monte Carlo on the quick budget (3 draws per controller) against the E8
    /// references: SMC's last-cycle RMS error within SPEC §4 check 40's bounds on every draw,
    /// law B's input variation below 1e-3 of SMC's (check 44), law B not beating SMC's error
    /// (C1 not reproduced) and law A diverging (check 42 records it); each verdict follows the
    /// per-draw comparison it counts, recomputed here from the runs.
    #[test]
    fn e8_monte_carlo_law_b_chatters_less_but_does_not_track_better() {
        let r = run(&Config::new(Budget::Quick).unwrap()).unwrap();
        let draws = r.seed.draws as usize;
        assert_eq!(r.tasks, LABELS.len() * draws);
        let stats = |label: &str| {
            r.controllers
                .iter()
                .find(|c| c.controller == label)
                .unwrap()
        };
        let (smc, law_b, law_a) = (
            stats("smc-sign"),
            stats("belbic-smc-law-b"),
            stats("belbic-smc-law-a"),
        );
        assert_eq!((smc.completed, law_b.completed), (draws, draws));
        for (j, bound) in smc.joints.iter().zip([5e-5, 1.2e-2, 1e-3]) {
            assert!(
                j.last_cycle_rms_error.max <= bound,
                "joint {}: {:?}",
                j.joint,
                j.last_cycle_rms_error
            );
        }
        for (b, s) in law_b.joints.iter().zip(&smc.joints) {
            assert!(
                b.robust_tv_rate.max < 1e-3 * s.robust_tv_rate.min,
                "joint {}",
                b.joint
            );
            assert!(
                b.last_cycle_rms_error.min > s.last_cycle_rms_error.max,
                "joint {}",
                b.joint
            );
        }
        assert_eq!(law_a.completed, 0);
        // The verdicts, from the draw-by-draw counts recomputed from the runs.
        let run_of = |label: &str, d: u64| {
            r.runs
                .iter()
                .find(|x| x.controller == label && x.draw == d)
                .unwrap()
        };
        let last = |x: &MonteCarloRun, j: usize| *x.joints[j].cycle_rms_error.last().unwrap();
        let (mut smaller, mut calmer) = (0, 0);
        for d in 0..r.seed.draws {
            let (b, s) = (run_of("belbic-smc-law-b", d), run_of("smc-sign", d));
            smaller += usize::from((0..3).all(|j| last(b, j) < last(s, j)));
            calmer += usize::from(
                (0..3).all(|j| b.joints[j].robust_tv_rate < s.joints[j].robust_tv_rate),
            );
        }
        let claim = |id: &str| r.claims.iter().find(|c| c.id == id).unwrap().verdict;
        assert_eq!(claim("E8-C1-mc"), verdict::reproduced_if(smaller == draws));
        assert_eq!(claim("E8-C1-mc"), Verdict::NotReproduced);
        assert_eq!(
            claim("E8-C3-mc"),
            verdict::under_assumptions_if(calmer == draws)
        );
        assert_eq!(claim("E8-C3-mc"), Verdict::UnderAssumptions);
        assert_eq!(
            claim("E8-lawA-mc"),
            verdict::reproduced_if(law_a.completed == draws)
        );
        assert_eq!(claim("E8-lawA-mc"), Verdict::NotReproduced);
    }
}
