//! `cargo xtask sweep <config.toml> [--shard I/N] [--out DIR]` and `cargo xtask merge DIR`:
//! the sharding contract of DESIGN §9 over modex-design-opt's `sweep` module. A shard runs the
//! tasks `t mod N == I` and writes one file atomically; a finished shard is skipped on re-run;
//! `merge` checks that every task appears exactly once under one config hash and writes the
//! table and a manifest with the git revision. Every kind takes the same path: the config's
//! `kind` picks the `Sweep` to build, then the shared `run_shard` / `merge_dir` run it; the kind
//! is recorded in the shard files, so `merge` needs no config to pick the table's columns
//! (files from before the kind was recorded are design sweeps). A shard killed part-way leaves
//! no `shard-*.json`, at most a hidden temporary file that `merge` ignores and reports; a
//! re-run runs only the shards without a finished file.
//!
//! Config (TOML), `kind = "design"`: evaluate design candidates.
//! ```toml
//! kind = "design"            # evaluate design candidates (module count + parameters)
//! [candidates]               # NSGA-II's seeded initial population of this size
//! population = 100
//! seed = 0
//! [problem]                  # optional: any DesignProblemConfig field (defaults otherwise)
//! workspace_samples = 100000
//! ```
//!
//! `kind = "single-link-monte-carlo"`: the E8 Monte Carlo (`SingleLinkMonteCarlo`), task t =
//! controller `t mod C` on uncertainty draw `t / C`; the table has one row per run.
//! ```toml
//! kind = "single-link-monte-carlo"
//! [monte-carlo]
//! # E8 controllers by label, or a custom one: { label = "x", params = { smc = { ... } } }
//! controllers = ["smc-sign", "belbic-smc-law-b", "belbic-smc-law-a"]
//! draws = 100                # uncertainty draws per controller (tasks = controllers × draws)
//! seed = 1000                # draw d uses seed + d
//! max_uncertainty = 0.10     # optional (SPEC E8: 0.10): parameters × (1 + δ), |δ| ≤ this
//! duration = 7.5             # optional (SPEC E8: 7.5 s): simulated time per run
//! ```

use crate::output::{git_revision, write_atomic, write_json};
use modex_control::ControllerParams;
use modex_design_opt::design_problem::{OBJECTIVES, SENSES};
use modex_design_opt::{DesignProblemConfig, DesignSweep, DesignSweepConfig, Nsga2, Nsga2Options};
use modex_sim::e8;
use modex_sim::monte_carlo::{SingleLinkMonteCarlo, SingleLinkMonteCarloConfig};
use modex_sweep::{
    ConfigHash, Shard, ShardOutcome, Sweep, config_hash, merge_dir, run_shard, temporary_files,
};
use serde::Deserialize;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The kinds this version runs, as written in configs and shard files.
const KINDS: [&str; 2] = [DesignSweep::KIND, SingleLinkMonteCarlo::KIND];

fn known_kinds() -> String {
    KINDS.map(|k| format!("{k:?}")).join(", ")
}

/// Only the kind, to pick the config's full schema (other keys are checked by that schema).
#[derive(Deserialize)]
struct KindOnly {
    kind: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Candidates {
    population: usize,
    seed: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DesignFile {
    #[allow(
        dead_code,
        reason = "read by KindOnly; listed so that it is a known key"
    )]
    kind: String,
    candidates: Candidates,
    #[serde(default)]
    problem: Option<DesignProblemConfig>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MonteCarloFile {
    #[allow(
        dead_code,
        reason = "read by KindOnly; listed so that it is a known key"
    )]
    kind: String,
    #[serde(rename = "monte-carlo")]
    monte_carlo: MonteCarloSection,
}

/// `[monte-carlo]`: SingleLinkMonteCarloConfig, with controllers by E8 label or custom.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MonteCarloSection {
    /// Each entry a label of `e8::CONTROLLERS` or a `{ label, params }` table.
    controllers: Vec<toml::Value>,
    draws: u64,
    seed: u64,
    max_uncertainty: Option<f64>,
    duration: Option<f64>,
}

/// A controller that is not one of E8's: its label and `ControllerParams`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CustomController {
    label: String,
    params: ControllerParams,
}

/// A sweep of one of the known kinds, ready to run.
enum Loaded {
    Design(DesignSweep),
    MonteCarlo(SingleLinkMonteCarlo),
}

impl Loaded {
    fn kind(&self) -> &'static str {
        match self {
            Self::Design(_) => DesignSweep::KIND,
            Self::MonteCarlo(_) => SingleLinkMonteCarlo::KIND,
        }
    }

    fn hash(&self) -> Result<ConfigHash, String> {
        match self {
            Self::Design(s) => config_hash(s.config()),
            Self::MonteCarlo(s) => config_hash(s.config()),
        }
        .map_err(|e| e.to_string())
    }
}

fn load(path: &Path) -> Result<Loaded, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let kind = toml::from_str::<KindOnly>(&text)
        .map_err(|e| at(&e))?
        .kind
        .ok_or_else(|| at(&format!("`kind` is missing (known: {})", known_kinds())))?;
    let loaded = match kind.as_str() {
        k if k == DesignSweep::KIND => toml::from_str(&text)
            .map_err(|e| e.to_string())
            .and_then(load_design)
            .map(Loaded::Design),
        k if k == SingleLinkMonteCarlo::KIND => toml::from_str(&text)
            .map_err(|e| e.to_string())
            .and_then(load_monte_carlo)
            .map(Loaded::MonteCarlo),
        other => Err(format!(
            "kind = {other:?} is not a sweep this version runs (known: {})",
            known_kinds()
        )),
    };
    loaded.map_err(|e| at(&e))
}

fn load_design(file: DesignFile) -> Result<DesignSweep, String> {
    let problem = file.problem.unwrap_or_default();
    let problem_check =
        modex_design_opt::DesignProblem::new(problem).map_err(|e| format!("[problem] {e}"))?;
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
    .map_err(|e| format!("[candidates] {e}"))?;
    let candidates = nsga.ask().to_vec();
    DesignSweep::new(DesignSweepConfig {
        problem,
        candidates,
    })
    .map_err(|e| e.to_string())
}

fn load_monte_carlo(file: MonteCarloFile) -> Result<SingleLinkMonteCarlo, String> {
    let section = file.monte_carlo;
    let mut controllers: Vec<(String, ControllerParams)> = Vec::new();
    for (k, entry) in section.controllers.into_iter().enumerate() {
        let field = format!("[monte-carlo] controllers[{k}]");
        let (label, params) = match entry {
            toml::Value::String(label) => {
                if !e8::CONTROLLERS.contains(&label.as_str()) {
                    return Err(format!(
                        "{field} = {label:?} is not an E8 controller (known: {}; or give a \
                         table {{ label = \"...\", params = {{ smc = {{ ... }} }} }})",
                        e8::CONTROLLERS.join(", ")
                    ));
                }
                let params = e8::controller_params(&label).map_err(|e| format!("{field}: {e}"))?;
                (label, params)
            }
            toml::Value::Table(t) => {
                let c: CustomController = toml::Value::Table(t)
                    .try_into()
                    .map_err(|e| format!("{field}: {e}"))?;
                (c.label, c.params)
            }
            other => {
                return Err(format!(
                    "{field} = {other}: expected an E8 controller label ({}) or a table \
                     {{ label = \"...\", params = {{ smc = {{ ... }} }} }}",
                    e8::CONTROLLERS.join(", ")
                ));
            }
        };
        // Rows are reported by label: two controllers with one label would be ambiguous.
        if controllers.iter().any(|(l, _)| *l == label) {
            return Err(format!("{field}: label {label:?} appears twice"));
        }
        controllers.push((label, params));
    }
    let e8 = SingleLinkMonteCarloConfig::e8(&[], 1, 0).map_err(|e| e.to_string())?;
    let config = SingleLinkMonteCarloConfig {
        controllers,
        draws: section.draws,
        max_uncertainty: section.max_uncertainty.unwrap_or(e8.max_uncertainty),
        seed: section.seed,
        duration: section.duration.unwrap_or(e8.duration),
    };
    SingleLinkMonteCarlo::new(config).map_err(|e| format!("[monte-carlo] {e}"))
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
    let loaded = load(config)?;
    let shard = shard(shard_arg)?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    match &loaded {
        Loaded::Design(s) => run_one(s, shard, out),
        Loaded::MonteCarlo(s) => run_one(s, shard, out),
    }
}

/// The one code path every kind takes (and the tuner's generations).
pub(crate) fn run_one<S: Sweep>(sweep: &S, shard: Shard, out: &Path) -> Result<(), String> {
    let hash = config_hash(sweep.config()).map_err(|e| e.to_string())?;
    let start = std::time::Instant::now();
    let bar = crate::output::progress_bar(shard.tasks(sweep.task_count()).count() as u64);
    bar.set_message(format!("shard {}/{}", shard.index, shard.count));
    let outcome = run_shard(
        &crate::output::WithProgress {
            sweep,
            bar: bar.clone(),
        },
        shard,
        out,
    );
    bar.finish_and_clear();
    match outcome.map_err(|e| e.to_string())? {
        ShardOutcome::Written { path, .. } => eprintln!(
            "sweep {hash} ({}): shard {}/{} ({} of {} tasks) in {:.2} s -> {}",
            S::KIND,
            shard.index,
            shard.count,
            shard.tasks(sweep.task_count()).count(),
            sweep.task_count(),
            start.elapsed().as_secs_f64(),
            path.display()
        ),
        ShardOutcome::Skipped { path, .. } => eprintln!(
            "sweep {hash} ({}): shard {}/{} already finished ({}), skipped",
            S::KIND,
            shard.index,
            shard.count,
            path.display()
        ),
    }
    Ok(())
}

/// Merges the shard files of `dir` into `merged.json`, `table.csv` and `manifest.json`.
pub fn merge(dir: &Path, config: Option<&PathBuf>) -> Result<(), String> {
    let loaded = config.map(|c| load(c)).transpose()?;
    let expected = loaded.as_ref().map(Loaded::hash).transpose()?;
    let mut merged = merge_dir::<Value>(dir, expected).map_err(|e| e.to_string())?;
    // Shard files written before the kind was recorded are design sweeps, the only kind then
    // (with --config, its hash already matched the files).
    let kind = merged
        .manifest
        .kind
        .clone()
        .or_else(|| loaded.as_ref().map(|l| l.kind().to_string()))
        .unwrap_or_else(|| DesignSweep::KIND.to_string());
    let csv = match kind.as_str() {
        k if k == DesignSweep::KIND => design_table(&merged.results),
        k if k == SingleLinkMonteCarlo::KIND => monte_carlo_table(&merged.results),
        other => {
            return Err(format!(
                "{}: the shard files are of kind {other:?}, which this version cannot tabulate \
                 (known: {})",
                dir.display(),
                known_kinds()
            ));
        }
    };
    merged.manifest.kind = Some(kind);
    merged.manifest.git_revision = Some(git_revision());
    write_atomic(&dir.join("table.csv"), csv.as_bytes())?;
    write_json(&dir.join("merged.json"), &json!(merged.results))?;
    write_json(
        &dir.join("manifest.json"),
        &serde_json::to_value(&merged.manifest).map_err(|e| e.to_string())?,
    )?;
    eprintln!(
        "merged {} tasks from {} shards ({}, config {}) -> {}",
        merged.manifest.task_count,
        merged.manifest.shard_count,
        merged.manifest.kind.as_deref().unwrap_or_default(),
        merged.manifest.config_hash,
        dir.join("table.csv").display()
    );
    let leftovers = temporary_files(dir).map_err(|e| e.to_string())?;
    if !leftovers.is_empty() {
        eprintln!(
            "note: ignored {} temporary file(s) of interrupted shard writes (safe to delete once \
             no shard runs): {}",
            leftovers.len(),
            leftovers
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(())
}

/// One row per candidate: its module count and the objectives.
fn design_table(results: &[Value]) -> String {
    let mut csv = String::from("task,modules");
    for o in OBJECTIVES {
        let _ = write!(csv, ",{o}");
    }
    csv.push('\n');
    for (t, r) in results.iter().enumerate() {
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
    csv
}

/// A number as JSON wrote it (shortest round trip), or `NaN` where JSON has `null` (a NaN or
/// infinite metric, e.g. of a diverged run) or nothing.
fn number(v: &Value) -> String {
    if v.is_number() {
        v.to_string()
    } else {
        "NaN".into()
    }
}

/// A CSV field, quoted when it holds a separator, quote or line break (custom labels may).
fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// One row per run, the columns of `reproduce robustness`'s runs.csv (at full precision).
fn monte_carlo_table(results: &[Value]) -> String {
    let joints = results
        .iter()
        .map(|r| r["joints"].as_array().map_or(0, Vec::len))
        .max()
        .unwrap_or(0);
    let mut csv = String::from("task,controller,draw,seed,completed,diverged_at_s");
    for j in 1..=joints {
        let _ = write!(csv, ",last_cycle_rms_e{j},tv_rate_{j}");
    }
    csv.push('\n');
    for (t, r) in results.iter().enumerate() {
        let completed = r["status"] == "Completed";
        let _ = write!(
            csv,
            "{t},{},{},{},{completed},{}",
            csv_field(r["controller"].as_str().unwrap_or_default()),
            r["draw"],
            r["seed"],
            number(&r["status"]["Diverged"]["time"])
        );
        for j in 0..joints {
            let m = &r["joints"][j];
            let last = m["cycle_rms_error"]
                .as_array()
                .and_then(|c| c.last())
                .unwrap_or(&Value::Null);
            let _ = write!(csv, ",{},{}", number(last), number(&m["robust_tv_rate"]));
        }
        csv.push('\n');
    }
    csv
}
