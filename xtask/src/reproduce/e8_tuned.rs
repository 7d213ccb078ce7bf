//! Experiment `e8-tuned`: E8 revisited with tuned gains. The printed gains leave law B behind
//! SMC in tracking (E8 C1 not reproduced); is that the gains' fault or the law's? Law B and
//! boundary-layer SMC are each tuned by NSGA-II (`fixtures/tuning/e8-law-b.toml`,
//! `e8-smc.toml`: the same E8 task, ±10 % draws and eq. 78) and compared at equal chattering.

use crate::figures::{Series, front_plot};
use crate::output::write_atomic;
use crate::reproduce::single_link::{C2Evidence, first_last};
use crate::reproduce::{Claim, Config, Error, Outcome, verdict};
use modex_design_opt::tuning::{
    Assessment, EqualChattering, TunedController, TuningReport, at_equal_chattering, knee, tune,
};
use modex_design_opt::{TuningProblem, load_tuning_file};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// The tuning files, law B first.
pub const CONFIGS: [&str; 2] = ["e8-law-b.toml", "e8-smc.toml"];

/// The search budget of a full run: population, generations, draws (the files' own budgets,
/// 24 × 20 × 8, take ~25 min per law on 2 cores: `cargo xtask tune` runs them).
pub const FULL: (usize, usize, u64) = (12, 5, 2);

/// One law, tuned.
#[derive(Clone, Debug, Serialize)]
pub struct TunedLaw {
    /// The controller's label.
    pub label: String,
    /// Config hash of the tuning run (its search settings as run here).
    pub config_hash: String,
    /// Evaluations (each over every draw).
    pub evaluations: usize,
    /// The printed gains on the same draws.
    pub printed: Assessment,
    /// The front's knee.
    pub knee: Option<TunedController>,
    /// The front, by increasing error.
    pub front: Vec<TunedController>,
}

/// The study.
#[derive(Clone, Debug, Serialize)]
pub struct E8Tuned {
    /// Law B, then boundary-layer SMC.
    pub laws: Vec<TunedLaw>,
    /// Population, generations, draws of each search.
    pub budget: (usize, usize, u64),
    /// Law B's front against SMC's at equal chattering.
    pub equal_chattering: EqualChattering,
    /// Claim C2 on the tuned controllers, per draw.
    pub c2: TunedC2,
    /// Wall time of both searches (s): a measurement.
    pub wall_time_s: f64,
    /// The claims.
    pub claims: Vec<Claim>,
}

/// C2 on tuned gains: law B's knee against the SMC of least error that chatters no more
/// (SMC's knee when none does), run on every draw of the search.
#[derive(Clone, Debug, Serialize)]
pub struct TunedC2 {
    /// Law B's knee: its decision variables' values.
    pub law_b: Vec<f64>,
    /// Law B's knee: its (error, chattering).
    pub law_b_objectives: [f64; 2],
    /// The SMC chosen: its decision variables' values.
    pub smc: Vec<f64>,
    /// The SMC chosen: its (error, chattering).
    pub smc_objectives: [f64; 2],
    /// Per draw: law B's per-joint first and last cycle RMS errors.
    pub law_b_cycles: Vec<String>,
    /// Per draw: SMC's per-joint first and last cycle RMS errors.
    pub smc_cycles: Vec<String>,
    /// Per draw: the evidence.
    pub draws: Vec<C2Evidence>,
}

impl TunedC2 {
    fn describe(&self) -> String {
        format!(
            "law B's knee (error {:.3e}, chattering {:.3e}) first → last cycle RMS per joint {}; SMC (error {:.3e}, chattering {:.3e}) {}",
            self.law_b_objectives[0],
            self.law_b_objectives[1],
            self.law_b_cycles.join(" | "),
            self.smc_objectives[0],
            self.smc_objectives[1],
            self.smc_cycles.join(" | "),
        )
    }
}

/// Runs the controllers C2 compares on every draw (an empty study when a front is empty).
fn c2_runs(laws: &[TunedLaw], problems: &[TuningProblem]) -> Result<TunedC2, Error> {
    let mut c2 = TunedC2 {
        law_b: Vec::new(),
        law_b_objectives: [f64::NAN; 2],
        smc: Vec::new(),
        smc_objectives: [f64::NAN; 2],
        law_b_cycles: Vec::new(),
        smc_cycles: Vec::new(),
        draws: Vec::new(),
    };
    let Some(b) = &laws[0].knee else {
        return Ok(c2);
    };
    let chattering = b.assessment.objectives[1];
    // The front is sorted by increasing error: the first that chatters no more is the best.
    let Some(smc) = laws[1]
        .front
        .iter()
        .find(|t| t.assessment.objectives[1] <= chattering)
        .or(laws[1].knee.as_ref())
    else {
        return Ok(c2);
    };
    (c2.law_b, c2.law_b_objectives) = (b.values.clone(), b.assessment.objectives);
    (c2.smc, c2.smc_objectives) = (smc.values.clone(), smc.assessment.objectives);
    for d in 0..problems[0].config().task.draws {
        let rb = problems[0].evaluator().run_report(&b.params, d)?;
        let rs = problems[1].evaluator().run_report(&smc.params, d)?;
        c2.law_b_cycles.push(first_last(&rb));
        c2.smc_cycles.push(first_last(&rs));
        c2.draws.push(C2Evidence::of(&rb, &rs));
    }
    Ok(c2)
}

fn tuned(report: TuningReport, label: String) -> TunedLaw {
    TunedLaw {
        label,
        config_hash: report.config_hash,
        evaluations: report.evaluations,
        printed: report.baseline,
        knee: knee(&report.front).cloned(),
        front: report.front,
    }
}

/// Runs both searches at the configuration's budget (quick: population 4, the initial
/// population only, one draw, one 2.5 s cycle).
pub fn run(config: &Config) -> Result<E8Tuned, Error> {
    let start = std::time::Instant::now();
    let budget = config.budget.pick(FULL, (4, 0, 1));
    let dir = crate::output::workspace_root().join("fixtures/tuning");
    let (mut laws, mut problems) = (Vec::new(), Vec::new());
    for file in CONFIGS {
        let mut c = load_tuning_file(&dir.join(file)).map_err(|e| Error::Input(e.to_string()))?;
        (c.search.population, c.search.generations, c.task.draws) = budget;
        if config.budget == crate::reproduce::Budget::Quick {
            c.task.options.duration = 2.5;
        }
        let label = c.label.clone();
        let problem = TuningProblem::new(c)?;
        let report = tune(&problem, None, |_, _| {})?;
        laws.push(tuned(report, label));
        problems.push(problem);
    }
    let c2 = c2_runs(&laws, &problems)?;
    let cmp = at_equal_chattering(&laws[0].front, &laws[1].front);
    let better = cmp.first_better();
    let printed_worse = laws[0].printed.objectives[0] > laws[1].printed.objectives[0];
    let knee_ratio = |l: &TunedLaw| {
        l.knee.as_ref().map_or(f64::NAN, |k| {
            l.printed.objectives[0] / k.assessment.objectives[0]
        })
    };
    let c2_holds = !c2.draws.is_empty() && c2.draws.iter().all(C2Evidence::holds);
    let claims = vec![Claim::new(
        "E8-C1-tuned",
        "BELBIC-SMC gives smaller tracking errors than SMC (both tuned, at equal chattering)",
        verdict::under_assumptions_if(!cmp.levels.is_empty() && better == cmp.levels.len()),
        format!(
            "law B has the smaller error at {better} of {} chattering levels both tuned fronts span ({} and {} evaluations of {} draws); with the printed gains law B's error is {:.3} vs SMC's {:.3} ({}); tuning improves the error {:.0}× (law B) and {:.0}× (SMC) at the knee",
            cmp.levels.len(),
            laws[0].evaluations,
            laws[1].evaluations,
            budget.2,
            laws[0].printed.objectives[0],
            laws[1].printed.objectives[0],
            if printed_worse { "worse" } else { "better" },
            knee_ratio(&laws[0]),
            knee_ratio(&laws[1]),
        ),
    ), Claim::new(
        "E8-C2-tuned",
        "BELBIC-SMC starts with larger errors that converge to zero through learning; SMC's do not converge (tuned: law B's knee against the best SMC at no more chattering)",
        verdict::under_assumptions_if(c2_holds),
        format!(
            "{}; the same C2 criteria as E8 on each of the {} draws: {}",
            c2.describe(),
            c2.draws.len(),
            c2.draws
                .iter()
                .enumerate()
                .map(|(d, e)| format!(
                    "draw {d}: larger start {}, law B converges (last < 0.1·first) {}, SMC stuck (last > 0.5·first on a joint) {}",
                    e.larger_start, e.converges, e.smc_stuck
                ))
                .collect::<Vec<_>>()
                .join("; ")
        ),
    )];
    Ok(E8Tuned {
        laws,
        budget,
        c2,
        equal_chattering: cmp,
        wall_time_s: start.elapsed().as_secs_f64(),
        claims,
    })
}

impl Outcome for E8Tuned {
    const NAME: &'static str = "e8-tuned";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        let mut csv = String::from("law,generation,index,tracking_error,chattering\n");
        for l in &self.laws {
            for t in &l.front {
                let _ = writeln!(
                    csv,
                    "{},{},{},{:e},{:e}",
                    l.label,
                    t.id.generation,
                    t.id.index,
                    t.assessment.objectives[0],
                    t.assessment.objectives[1]
                );
            }
        }
        write_atomic(&dir.join("fronts.csv"), csv.as_bytes())?;
        let series: Vec<Series> = self
            .laws
            .iter()
            .map(|l| Series {
                label: format!("{} (tuned)", l.label),
                points: l
                    .front
                    .iter()
                    .map(|t| (t.assessment.objectives[0], t.assessment.objectives[1]))
                    .collect(),
            })
            .collect();
        let marks: Vec<(String, (f64, f64))> = self
            .laws
            .iter()
            .filter(|l| l.printed.feasible())
            .map(|l| {
                (
                    format!("{} (printed gains)", l.label),
                    (l.printed.objectives[0], l.printed.objectives[1]),
                )
            })
            .collect();
        front_plot(
            &dir.join("fig_e8_tuned_fronts.svg"),
            "E8: tuned law B vs tuned boundary-layer SMC",
            "tracking error (worst joint, last cycle; 1 mm / 0.01 rad)",
            "chattering (TV of the robust input per s, summed)",
            &series,
            &marks,
        )?;
        let mut md = format!(
            "# E8 with tuned gains\n\nEach law searched by NSGA-II (population {}, {} generations, {} draws of ±10 %; {:.0} s). Fronts: `fronts.csv`. Gain ratio: the switching gain the Lyapunov condition asks for over the one used (worst joint and draw; the search keeps it ≤ 1).\n\n| law | printed: error, chattering, gain ratio | knee: error, chattering, gain ratio |\n|---|---|---|\n",
            self.budget.0, self.budget.1, self.budget.2, self.wall_time_s
        );
        for l in &self.laws {
            let ratio = |a: &Assessment| a.gain_ratio.map_or("-".into(), |r| format!("{r:.3}"));
            let _ = writeln!(
                md,
                "| {} | {:.3e}, {:.3e}, {} | {} |",
                l.label,
                l.printed.objectives[0],
                l.printed.objectives[1],
                ratio(&l.printed),
                l.knee.as_ref().map_or("-".into(), |k| format!(
                    "{:.3e}, {:.3e}, {}",
                    k.assessment.objectives[0],
                    k.assessment.objectives[1],
                    ratio(&k.assessment)
                ))
            );
        }
        md.push_str("\n## At equal chattering\n\n| chattering ≤ | law B error | SMC error |\n|---|---|---|\n");
        let c = &self.equal_chattering;
        for k in 0..c.levels.len() {
            let _ = writeln!(
                md,
                "| {:.6e} | {:.3e} | {:.3e} |",
                c.levels[k], c.first_error[k], c.second_error[k]
            );
        }
        let _ = write!(md, "\n## C2 on tuned gains\n\n{}\n", self.c2.describe());
        write_atomic(&dir.join("report.md"), md.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::Budget;

    /// The quick study tunes both laws; its verdict follows the equal-chattering comparison,
    /// recomputed here from the fronts.
    #[test]
    fn the_verdict_follows_the_fronts() {
        let r = run(&Config::new(Budget::Quick).unwrap()).unwrap();
        assert_eq!(r.laws.len(), 2);
        let cmp = at_equal_chattering(&r.laws[0].front, &r.laws[1].front);
        assert_eq!(cmp, r.equal_chattering);
        let all = !cmp.levels.is_empty()
            && cmp
                .first_error
                .iter()
                .zip(&cmp.second_error)
                .all(|(b, s)| b < s);
        assert_eq!(r.claims[0].verdict, verdict::under_assumptions_if(all));
        // C2 from its per-draw evidence, each of which follows the cycles it reports.
        assert_eq!(r.c2.draws.len(), 1);
        assert_eq!(
            r.claims[1].verdict,
            verdict::under_assumptions_if(r.c2.draws.iter().all(C2Evidence::holds))
        );
    }
}
