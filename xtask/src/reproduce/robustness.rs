//! Experiment `robustness` (SPEC E8 as a Monte Carlo): every E8 controller over 100 seeded
//! ±10 % uncertainty draws, run as a sweep (the same task list `cargo xtask sweep` shards), with
//! the distributions of the last-cycle tracking error and of the chattering.

use crate::figures::{Panel, Series, panels};
use crate::output::{write_atomic, write_json};
use crate::reproduce::{Budget, Claim, Experiment, verdict};
use modex_sim::RunStatus;
use modex_sim::monte_carlo::{MonteCarloRun, SingleLinkMonteCarlo, SingleLinkMonteCarloConfig};
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;

/// Draws per controller.
pub const DRAWS: u64 = 100;
/// Seed of draw 0.
pub const SEED: u64 = 1000;
/// The controllers compared (law A diverges within a second, so it costs little).
pub const LABELS: [&str; 3] = ["smc-sign", "belbic-smc-law-b", "belbic-smc-law-a"];

fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[k]
}

/// Runs the Monte Carlo.
pub fn run(dir: &Path, budget: Budget) -> Result<Experiment, String> {
    let draws = budget.pick(DRAWS, 3);
    let config = SingleLinkMonteCarloConfig::e8(&LABELS, draws, SEED).map_err(|e| e.to_string())?;
    let sweep = SingleLinkMonteCarlo::new(config.clone()).map_err(|e| e.to_string())?;
    let start = std::time::Instant::now();
    let runs: Vec<MonteCarloRun> =
        crate::output::run_all_with_progress(&sweep, "robustness: Monte Carlo runs")?;
    let seconds = start.elapsed().as_secs_f64();
    let mut csv = String::from("controller,draw,seed,completed,diverged_at_s");
    for j in 1..=3 {
        let _ = write!(csv, ",last_cycle_rms_e{j},tv_rate_{j}");
    }
    csv.push('\n');
    for r in &runs {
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
    write_atomic(&dir.join("runs.csv"), csv.as_bytes())?;
    // Distributions per controller and joint over the completed runs.
    let mut stats = Vec::new();
    let mut ecdf_panels: Vec<Panel> = (0..3)
        .map(|j| Panel {
            title: format!("last-cycle RMS error, joint {}", j + 1),
            x_label: format!(
                "log10 RMS(e{}) ({})",
                j + 1,
                if j == 0 { "m" } else { "rad" }
            ),
            y_label: "fraction of draws".into(),
            series: Vec::new(),
            equal_axes: false,
            lines: true,
        })
        .collect();
    let mut completed = Vec::new();
    for label in LABELS {
        let mine: Vec<&MonteCarloRun> = runs.iter().filter(|r| r.controller == label).collect();
        let done: Vec<&&MonteCarloRun> = mine
            .iter()
            .filter(|r| matches!(r.status, RunStatus::Completed))
            .collect();
        completed.push((label, done.len(), mine.len()));
        let mut per_joint = Vec::new();
        for j in 0..3 {
            let mut e: Vec<f64> = done
                .iter()
                .filter_map(|r| r.joints[j].cycle_rms_error.last().copied())
                .collect();
            e.sort_by(f64::total_cmp);
            let mut tv: Vec<f64> = done.iter().map(|r| r.joints[j].robust_tv_rate).collect();
            tv.sort_by(f64::total_cmp);
            if !e.is_empty() {
                ecdf_panels[j].series.push(Series {
                    label: label.into(),
                    points: e
                        .iter()
                        .enumerate()
                        .map(|(k, v)| (v.log10(), (k + 1) as f64 / e.len() as f64))
                        .collect(),
                });
            }
            per_joint.push(json!({
                "joint": j + 1,
                "last_cycle_rms_error": {"min": quantile(&e, 0.0), "median": quantile(&e, 0.5), "p95": quantile(&e, 0.95), "max": quantile(&e, 1.0)},
                "robust_tv_rate": {"min": quantile(&tv, 0.0), "median": quantile(&tv, 0.5), "p95": quantile(&tv, 0.95), "max": quantile(&tv, 1.0)},
            }));
        }
        stats.push(json!({"controller": label, "runs": mine.len(), "completed": done.len(), "joints": per_joint}));
    }
    panels(
        &dir.join("fig_robustness_error_cdf.svg"),
        &format!("E8 over {draws} uncertainty draws (±10 %): distribution of the last-cycle error"),
        &ecdf_panels,
        3,
    )?;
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
    let law_a_done = completed
        .iter()
        .find(|c| c.0 == "belbic-smc-law-a")
        .map_or(0, |c| c.1);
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
    let summary = json!({
        "experiment": "robustness",
        "seed": {"first_draw_seed": SEED, "draws": draws},
        "config": config,
        "tasks": runs.len(),
        "wall_time_s": seconds,
        "controllers": stats,
        "claims": claims,
    });
    write_json(&dir.join("summary.json"), &summary)?;
    let mut md = format!(
        "# E8 Monte Carlo — {draws} draws of ±10 % uncertainty per controller\n\n{} runs in {seconds:.1} s (seeds {SEED}..{}). Per run: `runs.csv`.\n\n| controller | completed | median last-cycle RMS(e) (j1, j2, j3) | median TV/s |\n|---|---|---|---|\n",
        runs.len(),
        SEED + draws - 1
    );
    for s in summary["controllers"].as_array().into_iter().flatten() {
        let med = |key: &str| -> String {
            s["joints"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|j| format!("{:.2e}", j[key]["median"].as_f64().unwrap_or(f64::NAN)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            md,
            "| {} | {}/{} | {} | {} |",
            s["controller"].as_str().unwrap_or(""),
            s["completed"],
            s["runs"],
            med("last_cycle_rms_error"),
            med("robust_tv_rate")
        );
    }
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    Ok(Experiment {
        name: "robustness".into(),
        claims,
        summary,
    })
}
