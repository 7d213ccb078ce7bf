//! Experiment `e8-tuned`: E8 revisited with tuned gains. The printed gains leave law B behind
//! SMC in tracking (E8 C1 not reproduced); is that the gains' fault or the law's? Law B and
//! boundary-layer SMC are each tuned by NSGA-II (`fixtures/tuning/e8-law-b.toml`,
//! `e8-smc.toml`: the same E8 task, ±10 % draws and eq. 78) and compared at equal chattering.

use crate::figures::{Series, front_plot};
use crate::output::write_atomic;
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
    /// Wall time of both searches (s): a measurement.
    pub wall_time_s: f64,
    /// The claims.
    pub claims: Vec<Claim>,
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
    let mut laws = Vec::new();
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
    }
    let cmp = at_equal_chattering(&laws[0].front, &laws[1].front);
    let better = cmp.first_better();
    let printed_worse = laws[0].printed.objectives[0] > laws[1].printed.objectives[0];
    let knee_ratio = |l: &TunedLaw| {
        l.knee.as_ref().map_or(f64::NAN, |k| {
            l.printed.objectives[0] / k.assessment.objectives[0]
        })
    };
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
    )];
    Ok(E8Tuned {
        laws,
        budget,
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
            "# E8 with tuned gains\n\nEach law searched by NSGA-II (population {}, {} generations, {} draws of ±10 %; {:.0} s). Fronts: `fronts.csv`.\n\n| law | printed: error, chattering | knee: error, chattering |\n|---|---|---|\n",
            self.budget.0, self.budget.1, self.budget.2, self.wall_time_s
        );
        for l in &self.laws {
            let _ = writeln!(
                md,
                "| {} | {:.3e}, {:.3e} | {} |",
                l.label,
                l.printed.objectives[0],
                l.printed.objectives[1],
                l.knee.as_ref().map_or("-".into(), |k| format!(
                    "{:.3e}, {:.3e}",
                    k.assessment.objectives[0], k.assessment.objectives[1]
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
    }
}
