//! `cargo xtask tune CONFIG.toml`: controller tuning of `modex-design-opt` with its outputs —
//! `report.json` (the front, the final population, the base controller's score, seeds,
//! config hash), `front.csv`, the error–chattering figure `front.svg` with the base
//! controller marked, the knee and the extreme controllers of the front as scenario-file
//! `[[controller]]` tables (`<label>-knee.toml`, …), and `checkpoint.json`, from which an
//! interrupted run continues.
//!
//! On a cluster the same run advances one generation at a time: `--shard I/N` runs shard I of
//! the pending generation's candidates × draws into `generation-G/` (every shard reads the
//! same checkpoint, so they agree on the candidates), and `--merge` checks that every task
//! is there exactly once, advances the checkpoint, and after the last generation writes the
//! outputs — the same bits as one process (docs/cluster/slurm-tune.sh chains the steps).

use crate::figures::{Series, front_plot};
use crate::output::{CommandError, write_atomic, write_json};
use modex_design_opt::tuning::{
    self, OBJECTIVES, TunedController, TuningConfig, TuningRun, TuningTaskOutput,
};
use modex_design_opt::{TuningProblem, load_tuning_file};
use modex_sweep::{Merged, Shard, config_hash, merge_dir};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The `--quick` budget: population, generations, draws, and the simulated time (s) at most.
pub const QUICK: (usize, usize, u64, f64) = (8, 2, 2, 2.5);

/// Options of `cargo xtask tune`.
#[derive(clap::Args, Clone, Debug)]
pub struct TuneArgs {
    /// The tuning config (see fixtures/tuning/ and modex_design_opt::tuning::file).
    pub config: PathBuf,
    /// Output folder (default: target/tune/<name>, target/tune-quick/<name> with --quick).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// A small budget for CI: population 8, 2 generations, 2 draws, at most one 2.5 s cycle.
    #[arg(long)]
    pub quick: bool,
    /// Start over: ignore (and replace) a checkpoint of this config in the output folder.
    #[arg(long)]
    pub fresh: bool,
    /// Write into an output folder that holds files of something else (not a tuning run).
    #[arg(long)]
    pub force: bool,
    /// Run shard `I/N` (0-based) of the pending generation only, into `<out>/generation-G/`;
    /// then `--merge`.
    #[arg(long, conflicts_with_all = ["merge", "fresh"])]
    pub shard: Option<String>,
    /// Merge the pending generation's shard files, advance the checkpoint by one generation,
    /// and write the outputs after the last.
    #[arg(long, conflicts_with = "fresh")]
    pub merge: bool,
}

/// The config with the `--quick` budget applied.
#[must_use]
pub fn quick(mut config: TuningConfig) -> TuningConfig {
    let (population, generations, draws, seconds) = QUICK;
    config.search.population = population;
    config.search.generations = generations;
    config.task.draws = config.task.draws.min(draws);
    if config.task.options.duration > seconds {
        config.task.options.duration = seconds;
        // The error is the last complete cycle's: keep at least one.
        if let Some(c) = config.task.options.cycle
            && c > seconds
        {
            config.task.options.cycle = None;
        }
    }
    config
}

/// Runs the command; returns the output folder.
pub fn run(args: &TuneArgs) -> Result<PathBuf, CommandError> {
    let config = load_tuning_file(&args.config).map_err(|e| CommandError::Input(e.to_string()))?;
    let config = if args.quick { quick(config) } else { config };
    let problem = TuningProblem::new(config)
        .map_err(|e| CommandError::Input(format!("{}: {e}", args.config.display())))?;
    let config = problem.config();
    let out = args.out.clone().unwrap_or_else(|| {
        crate::output::workspace_root()
            .join(if args.quick {
                "target/tune-quick"
            } else {
                "target/tune"
            })
            .join(&config.name)
    });
    // A tuning run's folder: its checkpoint, its report, or (a run in shards before its
    // first merge) generation 0's shard folder.
    let holds_other_files = std::fs::read_dir(&out).is_ok_and(|mut d| d.next().is_some())
        && !out.join("checkpoint.json").exists()
        && !out.join("report.json").exists()
        && !generation_dir(&out, 0).is_dir();
    if holds_other_files && !args.force {
        return Err(CommandError::Input(format!(
            "{} is not empty and holds no tuning run (no checkpoint.json, report.json or generation-0/); pass --force to write into it or --out to write elsewhere",
            out.display()
        )));
    }
    std::fs::create_dir_all(&out)
        .map_err(|e| CommandError::Failed(format!("{}: {e}", out.display())))?;
    let checkpoint = out.join("checkpoint.json");
    if let Some(shard) = &args.shard {
        return shard_step(&problem, shard, &out);
    }
    if args.merge {
        return merge_step(&problem, &out);
    }
    if args.fresh && checkpoint.exists() {
        std::fs::remove_file(&checkpoint)
            .map_err(|e| CommandError::Failed(format!("{}: {e}", checkpoint.display())))?;
    }
    let generations = config.search.generations + 1;
    eprintln!(
        "tuning {} ({}): {} candidates × {} generations × {} draws",
        config.name, config.label, config.search.population, generations, config.task.draws
    );
    let start = std::time::Instant::now();
    let report = tuning::tune(&problem, Some(&checkpoint), |g, scored| {
        let feasible = scored.iter().filter(|(_, _, a)| a.feasible()).count();
        eprintln!(
            "  generation {g}/{}: {feasible}/{} feasible ({:.1} s)",
            generations - 1,
            scored.len(),
            start.elapsed().as_secs_f64()
        );
    })
    .map_err(design_error)?;
    let seconds = start.elapsed().as_secs_f64();
    write_outputs(&problem, &report, &out, seconds)?;
    Ok(out)
}

/// A library error as the command reports it: a foreign checkpoint is the user's to fix.
fn design_error(e: modex_design_opt::DesignError) -> CommandError {
    match e {
        modex_design_opt::DesignError::Checkpoint { .. } => {
            CommandError::Input(format!("{e} (or pass --fresh to start over)"))
        }
        e => CommandError::Failed(e.to_string()),
    }
}

/// The folder of generation `g`'s shard files.
fn generation_dir(out: &Path, g: u32) -> PathBuf {
    out.join(format!("generation-{g}"))
}

/// `--shard I/N`: one shard of the pending generation.
fn shard_step(problem: &TuningProblem, shard: &str, out: &Path) -> Result<PathBuf, CommandError> {
    let shard: Shard = shard
        .parse()
        .map_err(|e| CommandError::Input(format!("--shard {shard}: {e}")))?;
    let run = TuningRun::open(problem, Some(&out.join("checkpoint.json"))).map_err(design_error)?;
    if run.is_finished() {
        eprintln!(
            "{}: every generation is merged (see {}); nothing to run",
            problem.config().name,
            out.join("report.json").display()
        );
        return Ok(out.to_path_buf());
    }
    let sweep = run.pending().map_err(design_error)?;
    let dir = generation_dir(out, run.generation());
    std::fs::create_dir_all(&dir)
        .map_err(|e| CommandError::Failed(format!("{}: {e}", dir.display())))?;
    eprintln!(
        "tuning {}: generation {}/{}",
        problem.config().name,
        run.generation(),
        problem.config().search.generations
    );
    crate::sweep::run_one(&sweep, shard, &dir).map_err(CommandError::Failed)?;
    Ok(out.to_path_buf())
}

/// `--merge`: the pending generation's shards into the checkpoint; the outputs after the last.
fn merge_step(problem: &TuningProblem, out: &Path) -> Result<PathBuf, CommandError> {
    let start = std::time::Instant::now();
    let checkpoint = out.join("checkpoint.json");
    let mut run = TuningRun::open(problem, Some(&checkpoint)).map_err(design_error)?;
    if !run.is_finished() {
        let g = run.generation();
        let sweep = run.pending().map_err(design_error)?;
        let dir = generation_dir(out, g);
        let hash = config_hash(modex_sweep::Sweep::config(&sweep))
            .map_err(|e| CommandError::Failed(e.to_string()))?;
        let merged: Merged<TuningTaskOutput> = merge_dir(&dir, Some(hash))
            .map_err(|e| CommandError::Input(format!("{}: {e}", dir.display())))?;
        let mut manifest = merged.manifest;
        manifest.git_revision = Some(crate::output::git_revision());
        let manifest_json =
            serde_json::to_value(&manifest).map_err(|e| CommandError::Failed(e.to_string()))?;
        write_json(&dir.join("manifest.json"), &manifest_json)?;
        let scored = run.advance(&sweep, &merged.results).map_err(design_error)?;
        let feasible = scored.iter().filter(|(_, _, a)| a.feasible()).count();
        let count = scored.len();
        run.save(&checkpoint).map_err(design_error)?;
        eprintln!(
            "tuning {}: generation {g}/{} merged from {} shard files: {feasible}/{count} feasible",
            problem.config().name,
            problem.config().search.generations,
            manifest.shard_files.len(),
        );
        if !run.is_finished() {
            eprintln!(
                "  next: generation {}'s shards (--shard I/N), then --merge",
                run.generation()
            );
            return Ok(out.to_path_buf());
        }
    }
    let (_, baseline) = problem
        .evaluate(&problem.config().controller)
        .map_err(design_error)?;
    let report = run.report(baseline).map_err(design_error)?;
    write_outputs(problem, &report, out, start.elapsed().as_secs_f64())?;
    Ok(out.to_path_buf())
}

fn write_outputs(
    problem: &TuningProblem,
    report: &tuning::TuningReport,
    out: &Path,
    seconds: f64,
) -> Result<(), CommandError> {
    let config = problem.config();
    let names: Vec<String> = config.parameters.iter().map(|p| p.name()).collect();
    // The front as a table: one row per controller, its searched values and its score.
    let mut csv = format!(
        "generation,index,{},{},violation,diverged_draws,torque_utilisation,gain_ratio\n",
        names.join(","),
        OBJECTIVES.join(",")
    );
    let row = |csv: &mut String, t: &TunedController| {
        let a = &t.assessment;
        let values: Vec<String> = t.values.iter().map(|v| format!("{v:e}")).collect();
        let _ = writeln!(
            csv,
            "{},{},{},{:e},{:e},{},{},{},{}",
            t.id.generation,
            t.id.index,
            values.join(","),
            a.objectives[0],
            a.objectives[1],
            a.violation,
            a.diverged_draws,
            a.torque_utilisation
                .map_or(String::new(), |u| format!("{u:.4}")),
            a.gain_ratio.map_or(String::new(), |r| format!("{r:.4}"))
        );
    };
    for t in &report.front {
        row(&mut csv, t);
    }
    write_atomic(&out.join("front.csv"), csv.as_bytes())?;
    let mut chosen = Vec::new();
    let picks = [
        ("knee", tuning::knee(&report.front)),
        ("least-error", report.front.first()),
        ("least-chattering", report.front.last()),
    ];
    for (what, pick) in picks {
        if let Some(t) = pick {
            let file = format!("{}-{what}.toml", config.label);
            let label = format!("{} (tuned, {what})", config.label);
            let text = format!(
                "# {} tuned by `cargo xtask tune` ({}, config hash {}): the {what} of the front,\n\
                 # candidate {}/{}; tracking error {:e}, chattering {:e}.\n\
                 # Paste into a scenario file: it is a [[controller]] table.\n{}",
                config.label,
                config.name,
                report.config_hash,
                t.id.generation,
                t.id.index,
                t.assessment.objectives[0],
                t.assessment.objectives[1],
                modex_sim::controller_table(&label, &t.params)
            );
            write_atomic(&out.join(&file), text.as_bytes())?;
            chosen.push(json!({ "pick": what, "file": file, "id": t.id }));
        }
    }
    let points = |front: &[TunedController]| -> Vec<(f64, f64)> {
        front
            .iter()
            .map(|t| (t.assessment.objectives[0], t.assessment.objectives[1]))
            .collect()
    };
    let base = &report.baseline;
    let mut marks = Vec::new();
    if base.feasible() {
        marks.push((
            "base controller".to_string(),
            (base.objectives[0], base.objectives[1]),
        ));
    }
    let figure_note = if report.front.is_empty() {
        Some(
            "no feasible controller: every candidate diverged, exceeded a torque limit or fell short of the gain condition",
        )
    } else {
        None
    };
    front_plot(
        &out.join("front.svg"),
        &format!("{}: tracking error vs chattering", config.label),
        "tracking error (worst joint, last cycle, scaled)",
        "chattering (total variation of the robust input, 1/s)",
        &[Series {
            label: format!("front ({} controllers)", report.front.len()),
            points: points(&report.front),
        }],
        &marks,
    )?;
    let summary = json!({
        "name": config.name,
        "label": config.label,
        "config_hash": report.config_hash,
        "git_revision": crate::output::git_revision(),
        "search_seed": config.search.seed,
        "draw_seed": config.task.seed,
        "draws": config.task.draws,
        "generations": report.generations,
        "evaluations": report.evaluations,
        "wall_time_s": seconds,
        "threads": rayon::current_num_threads(),
        "baseline": report.baseline,
        "chosen": chosen,
        "figure_note": figure_note,
        "front": report.front,
        "population": report.population,
        "config": config,
    });
    write_json(&out.join("report.json"), &summary)?;
    println!(
        "{}: {} controllers on the front ({} evaluations, {:.1} s); base controller: error {}, chattering {}{}",
        config.label,
        report.front.len(),
        report.evaluations,
        seconds,
        fmt_objective(base.objectives[0], base.feasible()),
        fmt_objective(base.objectives[1], base.feasible()),
        if base.feasible() {
            String::new()
        } else {
            format!(" (infeasible: {} diverged draws)", base.diverged_draws)
        }
    );
    if let Some(k) = tuning::knee(&report.front) {
        println!(
            "  knee: error {:.4e}, chattering {:.4e} ({})",
            k.assessment.objectives[0],
            k.assessment.objectives[1],
            names
                .iter()
                .zip(&k.values)
                .map(|(n, v)| format!("{n} = {v:.4e}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(())
}

fn fmt_objective(v: f64, feasible: bool) -> String {
    if feasible {
        format!("{v:.4e}")
    } else {
        "-".into()
    }
}
