//! `cargo xtask sweep <config.toml> [--shard I/N] [--out DIR]` and `cargo xtask merge DIR`:
//! the sharding contract of DESIGN §9 over modex-design-opt's `sweep` module. A shard runs the
//! tasks `t mod N == I` and writes one file atomically; a finished shard is skipped on re-run;
//! `merge` checks that every task appears exactly once under one config hash and writes the
//! table and a manifest with the git revision.
//!
//! Config (TOML):
//! ```toml
//! kind = "design"            # evaluate design candidates (module count + parameters)
//! [candidates]               # NSGA-II's seeded initial population of this size
//! population = 100
//! seed = 0
//! [problem]                  # optional: any DesignProblemConfig field (defaults otherwise)
//! workspace_samples = 100000
//! ```

use crate::output::{git_revision, write_atomic, write_json};
use modex_design_opt::design_problem::{OBJECTIVES, SENSES};
use modex_design_opt::sweep::ShardOutcome;
use modex_design_opt::{
    DesignProblemConfig, DesignSweep, DesignSweepConfig, Nsga2, Nsga2Options, Shard, Sweep,
    config_hash, merge_dir, run_shard,
};
use serde::Deserialize;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Candidates {
    population: usize,
    seed: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    kind: String,
    candidates: Candidates,
    #[serde(default)]
    problem: Option<DesignProblemConfig>,
}

fn load(path: &Path) -> Result<DesignSweep, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let file: SweepFile = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    if file.kind != "design" {
        return Err(format!(
            "{}: kind = {:?} is not a sweep this version runs (known: \"design\")",
            path.display(),
            file.kind
        ));
    }
    let problem = file.problem.unwrap_or_default();
    let problem_check = modex_design_opt::DesignProblem::new(problem)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let options = Nsga2Options {
        population: file.candidates.population,
        seed: file.candidates.seed,
        ..Nsga2Options::default()
    };
    let mut nsga = Nsga2::new(
        modex_design_opt::Problem::variables(&problem_check).to_vec(),
        SENSES.to_vec(),
        options,
    )
    .map_err(|e| format!("{}: [candidates] {e}", path.display()))?;
    let candidates = nsga.ask().to_vec();
    DesignSweep::new(DesignSweepConfig {
        problem,
        candidates,
    })
    .map_err(|e| format!("{}: {e}", path.display()))
}

/// The shard from `--shard I/N`, else from the scheduler's variables, else the whole sweep.
fn shard(arg: Option<&str>) -> Result<Shard, String> {
    if let Some(s) = arg {
        return s.parse::<Shard>().map_err(|e| format!("--shard {s}: {e}"));
    }
    let count = std::env::var("MODEX_SHARD_COUNT")
        .ok()
        .map(|c| {
            c.parse::<u64>()
                .map_err(|_| format!("MODEX_SHARD_COUNT={c} is not a positive integer"))
        })
        .transpose()?;
    Ok(Shard::from_env(count)
        .map_err(|e| e.to_string())?
        .unwrap_or(Shard { index: 0, count: 1 }))
}

/// Runs one shard of a sweep into `out`.
pub fn run(config: &Path, shard_arg: Option<&str>, out: &Path) -> Result<(), String> {
    let sweep = load(config)?;
    let shard = shard(shard_arg)?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let hash = config_hash(sweep.config()).map_err(|e| e.to_string())?;
    let start = std::time::Instant::now();
    match run_shard(&sweep, shard, out).map_err(|e| e.to_string())? {
        ShardOutcome::Written { path, .. } => eprintln!(
            "sweep {}: shard {}/{} ({} of {} tasks) in {:.2} s -> {}",
            hash,
            shard.index,
            shard.count,
            shard.tasks(sweep.task_count()).count(),
            sweep.task_count(),
            start.elapsed().as_secs_f64(),
            path.display()
        ),
        ShardOutcome::Skipped { path, .. } => eprintln!(
            "sweep {hash}: shard {}/{} already finished ({}), skipped",
            shard.index,
            shard.count,
            path.display()
        ),
    }
    Ok(())
}

/// Merges the shard files of `dir` into `merged.json`, `table.csv` and `manifest.json`.
pub fn merge(dir: &Path, config: Option<&PathBuf>) -> Result<(), String> {
    let expected = match config {
        Some(c) => Some(config_hash(load(c)?.config()).map_err(|e| e.to_string())?),
        None => None,
    };
    let mut merged = merge_dir::<Value>(dir, expected).map_err(|e| e.to_string())?;
    merged.manifest.git_revision = Some(git_revision());
    let mut csv = String::from("task,modules");
    for o in OBJECTIVES {
        let _ = write!(csv, ",{o}");
    }
    csv.push('\n');
    for (t, r) in merged.results.iter().enumerate() {
        let _ = write!(csv, "{t},{}", r["design"]["modules"]);
        for key in [
            "workspace_volume",
            "max_static_torque",
            "total_mass",
            "mean_manipulability",
        ] {
            let _ = write!(csv, ",{}", r[key]);
        }
        csv.push('\n');
    }
    write_atomic(&dir.join("table.csv"), csv.as_bytes())?;
    write_json(&dir.join("merged.json"), &json!(merged.results))?;
    write_json(
        &dir.join("manifest.json"),
        &serde_json::to_value(&merged.manifest).map_err(|e| e.to_string())?,
    )?;
    eprintln!(
        "merged {} tasks from {} shards (config {}) -> {}",
        merged.manifest.task_count,
        merged.manifest.shard_count,
        merged.manifest.config_hash,
        dir.join("table.csv").display()
    );
    Ok(())
}
