//! `cargo xtask reproduce`: regenerates the dissertation's results into `target/reproduce/`.

pub mod case_study;
pub mod control_scaling;
pub mod design;
pub mod dynamics;
pub mod e8_tuned;
pub mod kinematics;
pub mod manipulability;
pub mod planning;
pub mod robustness;
pub mod single_link;
pub mod singularity;
pub mod workspace;

use crate::output::{experiment_dir, write_json};
use modex_kinematics::Model;
use serde::Serialize;
use serde_json::{Value, json};
use std::path::Path;

/// Whether a dissertation claim is reproduced: always decided by the evidence the
/// experiment computed, never written as a literal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Verdict {
    /// The claim holds as stated.
    #[serde(rename = "reproduced")]
    Reproduced,
    /// The claim holds under the spec's stated assumptions (the missing data it fills in).
    #[serde(rename = "reproduced under stated assumptions")]
    UnderAssumptions,
    /// The claim does not hold.
    #[serde(rename = "not reproduced")]
    NotReproduced,
}

impl Verdict {
    /// The words written to summaries and reports.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::UnderAssumptions => "reproduced under stated assumptions",
            Verdict::NotReproduced => "not reproduced",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A claim's verdict from the evidence that decides it.
pub mod verdict {
    use super::Verdict;

    /// Reproduced when `holds`, else not reproduced.
    #[must_use]
    pub fn reproduced_if(holds: bool) -> Verdict {
        if holds {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        }
    }

    /// Reproduced under stated assumptions when `holds`, else not reproduced.
    #[must_use]
    pub fn under_assumptions_if(holds: bool) -> Verdict {
        if holds {
            Verdict::UnderAssumptions
        } else {
            Verdict::NotReproduced
        }
    }
}

/// A dissertation claim and whether it is reproduced.
#[derive(Clone, Debug, Serialize)]
pub struct Claim {
    /// Short identifier.
    pub id: String,
    /// What the dissertation claims.
    #[serde(rename = "claim")]
    pub statement: String,
    /// Whether it holds.
    pub verdict: Verdict,
    /// The numbers and the reason.
    pub evidence: String,
}

impl Claim {
    /// A claim with its verdict.
    pub fn new(id: &str, statement: &str, verdict: Verdict, evidence: String) -> Self {
        Self {
            id: id.into(),
            statement: statement.into(),
            verdict,
            evidence,
        }
    }
}

/// A printed equation or table entry the experiment shows to be wrong (SPEC Appendix B).
#[derive(Clone, Debug, Serialize)]
pub struct Erratum {
    /// The SPEC's erratum identifier (e.g. "D2.2").
    pub id: String,
    /// Which equation and entry.
    pub equation: String,
    /// What the dissertation prints.
    pub printed: String,
    /// What it should be.
    pub corrected: String,
    /// The number that shows it.
    pub evidence: String,
}

impl Erratum {
    /// An erratum: `id`, the `equation` it is in, what is `printed`, what is `corrected`, and
    /// the `evidence` that shows it.
    #[must_use]
    pub fn new(id: &str, equation: &str, printed: &str, corrected: &str, evidence: String) -> Self {
        Self {
            id: id.into(),
            equation: equation.into(),
            printed: printed.into(),
            corrected: corrected.into(),
            evidence,
        }
    }
}

/// Why an experiment could not run.
#[derive(Debug)]
pub enum Error {
    /// An input it needs (a robot, a scenario file) is missing or unusable.
    Input(String),
    /// A library routine failed on the experiment's own inputs.
    Computation(String),
    /// Its results could not be written.
    Output(String),
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::Input(m) => write!(f, "input: {m}"),
            Error::Computation(m) => write!(f, "{m}"),
            Error::Output(m) => write!(f, "writing results: {m}"),
        }
    }
}

impl std::error::Error for Error {}

impl From<String> for Error {
    fn from(message: String) -> Self {
        Error::Computation(message)
    }
}

impl From<&str> for Error {
    fn from(message: &str) -> Self {
        Error::Computation(message.to_string())
    }
}

macro_rules! computation_errors {
    ($($t:ty),*) => {$(
        impl From<$t> for Error {
            fn from(e: $t) -> Self {
                Error::Computation(e.to_string())
            }
        }
    )*};
}
computation_errors!(
    modex_kinematics::KinematicsError,
    modex_dynamics::DynamicsError,
    modex_control::ControlError,
    modex_sim::SimError,
    modex_redundancy::RedundancyError,
    modex_planner::PlannerError,
    modex_design_opt::DesignError
);

/// What every experiment is run with.
#[derive(Clone, Debug)]
pub struct Config {
    /// How much work to do.
    pub budget: Budget,
    /// The dissertation's 7-DOF arm (the embedded fixture), for the experiments about it.
    pub robot: Model,
}

impl Config {
    /// The embedded 7-DOF arm at `budget`.
    pub fn new(budget: Budget) -> Result<Self, Error> {
        Ok(Self {
            budget,
            robot: crate::robots::model("dissertation-7dof").map_err(Error::Input)?,
        })
    }
}

/// A typed experiment result: serialised as its `summary.json`, written by [`write`].
pub trait Outcome: Serialize {
    /// The experiment's name (its output folder).
    const NAME: &'static str;

    /// Its claims, each with a verdict computed from the evidence.
    fn claims(&self) -> &[Claim];

    /// Writes the report, tables and figures (everything but `summary.json`) into `dir`.
    fn write_files(&self, dir: &Path) -> Result<(), String>;

    /// Its 3-D views, written to `view/<experiment>--<name>.html` when three.js is at hand.
    fn views(&self) -> &[ExperimentView] {
        &[]
    }

    /// The summary: the result as JSON, with `experiment` naming it.
    fn summary(&self) -> Value {
        let mut v = serde_json::to_value(self)
            .unwrap_or_else(|e| json!({"serialisation_error": e.to_string()}));
        if let Some(o) = v.as_object_mut() {
            o.insert("experiment".into(), json!(Self::NAME));
        }
        v
    }
}

/// Writes `result` into `dir`: `summary.json` (the result, its name and `budget`) and the
/// report, tables and figures of [`Outcome::write_files`].
pub fn write<R: Outcome>(result: &R, dir: &Path, budget: Budget) -> Result<Experiment, Error> {
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::Output(format!("cannot create {}: {e}", dir.display())))?;
    let mut summary = result.summary();
    if let Some(o) = summary.as_object_mut() {
        o.insert("budget".into(), json!(budget.name()));
    }
    write_json(&dir.join("summary.json"), &summary).map_err(Error::Output)?;
    result.write_files(dir).map_err(Error::Output)?;
    Ok(Experiment {
        name: R::NAME.to_string(),
        claims: result.claims().to_vec(),
        summary,
    })
}

/// A 3-D view an experiment offers (see `crate::view`).
#[derive(Clone, Debug)]
pub struct ExperimentView {
    /// File name part: `view/<experiment>--<name>.html`.
    pub name: &'static str,
    /// One line for the report.
    pub caption: String,
    /// What it shows.
    pub view: crate::view::View,
}

/// Writes the experiments' 3-D views into `<out>/view/` (with a PNG still each when Chromium
/// is there) and `view/index.json`, which the report reads; without three.js (no npm) it says
/// once that the views were skipped and the rest of the run goes on.
struct ViewWriter {
    enabled: bool,
    dir: std::path::PathBuf,
    three: Option<Result<crate::view::three::ThreeJs, String>>,
    chromium: Option<std::path::PathBuf>,
    index: Vec<Value>,
}

impl ViewWriter {
    fn new(out: &Path, enabled: bool) -> Self {
        Self {
            enabled,
            dir: out.join("view"),
            three: None,
            chromium: crate::chromium::find(),
            index: Vec::new(),
        }
    }

    fn write(&mut self, experiment: &str, views: &[ExperimentView]) -> Result<(), Error> {
        if views.is_empty() || !self.enabled {
            return Ok(());
        }
        let three = match self.three.get_or_insert_with(crate::view::three::load) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("reproduce {experiment}: its 3-D views were skipped: {e}");
                return Ok(());
            }
        };
        std::fs::create_dir_all(&self.dir)
            .map_err(|e| Error::Output(format!("cannot create {}: {e}", self.dir.display())))?;
        for v in views {
            let file = format!("{experiment}--{}.html", v.name);
            let path = self.dir.join(&file);
            let html = v.view.html(three).map_err(Error::Output)?;
            crate::output::write_atomic(&path, html.as_bytes()).map_err(Error::Output)?;
            let still = match &self.chromium {
                Some(c) => {
                    let png = path.with_extension("png");
                    crate::chromium::screenshot(c, &path, "t=end", (1280, 800), &png)
                        .map_err(Error::Output)?;
                    png.file_name().map(|n| n.to_string_lossy().into_owned())
                }
                None => None,
            };
            self.index.push(json!({
                "experiment": experiment,
                "file": file,
                "still": still,
                "caption": v.caption,
                "bytes": html.len(),
            }));
        }
        Ok(())
    }

    /// `view/index.json`, or a note of why there are no views.
    fn finish(self) -> Result<(), Error> {
        if !self.enabled {
            return Ok(());
        }
        let skipped = match &self.three {
            Some(Err(e)) => Some(e.clone()),
            _ => None,
        };
        if self.index.is_empty() && skipped.is_none() {
            return Ok(());
        }
        std::fs::create_dir_all(&self.dir)
            .map_err(|e| Error::Output(format!("cannot create {}: {e}", self.dir.display())))?;
        write_json(
            &self.dir.join("index.json"),
            &json!({
                "views": self.index,
                "skipped": skipped,
                "stills": if self.chromium.is_some() { Value::Null } else { json!("no Chromium: no PNG stills") },
            }),
        )
        .map_err(Error::Output)
    }
}

/// Writes `result` and its views.
fn finish<R: Outcome>(
    result: &R,
    dir: &Path,
    budget: Budget,
    views: &mut ViewWriter,
) -> Result<Experiment, Error> {
    let e = write(result, dir, budget)?;
    views.write(R::NAME, result.views())?;
    Ok(e)
}

/// How much work the experiments do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Budget {
    /// The sizes the dissertation's results need (the default).
    Full,
    /// `--quick`: every code path, figure and claim with small sample counts; its numbers
    /// are a smoke test, not evidence.
    Quick,
}

impl Budget {
    /// `full` in a full run, `quick` in a smoke run.
    pub fn pick<T>(self, full: T, quick: T) -> T {
        match self {
            Budget::Full => full,
            Budget::Quick => quick,
        }
    }

    /// The name recorded with results ("full" or "quick").
    pub fn name(self) -> &'static str {
        self.pick("full", "quick")
    }
}

/// The outcome of one experiment.
pub struct Experiment {
    /// Its name (the output folder).
    pub name: String,
    /// Its claims.
    pub claims: Vec<Claim>,
    /// Its summary.
    pub summary: Value,
}

/// Every experiment, in run order, with a one-line description.
pub const EXPERIMENTS: &[(&str, &str)] = &[
    (
        "kinematics",
        "E3: closed-form vs PoE FK and Jacobians, errata of eqs. 11, 13, 16",
    ),
    (
        "dynamics",
        "E2: static torques 0 -> 30 deg (Fig. 4), global matrix form vs recursive, Chapter IV errata",
    ),
    (
        "design",
        "E1: closed-form W(i), T(i), utilities and argmax (Figs. 6-8), sensitivity, NSGA-II search",
    ),
    (
        "singularity",
        "E4: Table 2 rows tested by SVD (errata), the singular set S1 u S2",
    ),
    (
        "manipulability",
        "E5: velocity-scaled ellipsoids and condition numbers at q* vs eqs. 28-30",
    ),
    (
        "single-link",
        "E8: one 3-DOF module, SMC vs BELBIC-SMC laws A and B (Figs. 15-17), 20 uncertainty draws",
    ),
    (
        "robustness",
        "E8 Monte Carlo: every controller over 100 seeded uncertainty draws (a sweep), error and chattering distributions",
    ),
    (
        "e8-tuned",
        "E8 revisited: law B and boundary-layer SMC tuned by NSGA-II, compared at equal chattering",
    ),
    (
        "control-scaling",
        "the conjecture: law B vs SMC over DOF (hyper-N) x speed, centralised and per module, printed gains",
    ),
    (
        "planning",
        "E9 planner and IK: potential-field path with tangential escape (Fig. 22), influence window, OCA-IK, baselines",
    ),
    (
        "case-study",
        "E9 closed loop: planner -> OCA-IK -> SMC / BELBIC-SMC -> perturbed plant with eq. 79 disturbances (Figs. 22-24)",
    ),
    (
        "workspace",
        "E6-E7: module workspace (Figs. 18-19), proposed arm vs JPL serpentine (Fig. 20), volumes, IoU",
    ),
];

/// The configuration an output folder's results come from: the embedded input fixtures
/// (robot and scenario files), hashed. Code changes are not part of it: results are
/// regenerated from code, never edited, so a rebuild may overwrite them.
pub fn config_fingerprint(budget: Budget) -> String {
    fingerprint_with_scenarios(
        &crate::output::workspace_root().join("fixtures/scenarios"),
        budget,
    )
}

/// [`config_fingerprint`] with the scenario files read from `scenarios`.
fn fingerprint_with_scenarios(scenarios: &std::path::Path, budget: Budget) -> String {
    // A quick run's results are not a full run's: they never share a folder silently.
    let mut text = match budget {
        Budget::Full => String::new(),
        Budget::Quick => String::from("budget quick\n"),
    };
    for (name, body) in crate::robots::EMBEDDED {
        text.push_str(name);
        text.push('\n');
        text.push_str(body);
    }
    // The tuning files e8-tuned reads.
    let mut tuning: Vec<std::path::PathBuf> = std::fs::read_dir(scenarios.with_file_name("tuning"))
        .into_iter()
        .flatten()
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    tuning.sort();
    for p in &tuning {
        text.push_str(
            &p.file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        );
        text.push('\n');
        text.push_str(&std::fs::read_to_string(p).unwrap_or_default());
    }
    // The scenario files the planning experiments read from the fixtures folder.
    let mut files: Vec<std::path::PathBuf> = ["", "local-minima"]
        .iter()
        .filter_map(|d| std::fs::read_dir(scenarios.join(d)).ok())
        .flatten()
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    for f in files {
        // The path inside the fixtures folder, not the absolute one: the same files in another
        // checkout are the same configuration.
        let name = f.strip_prefix(scenarios).unwrap_or(&f);
        text.push_str(&name.display().to_string());
        text.push_str(&std::fs::read_to_string(&f).unwrap_or_default());
    }
    format!("{:016x}", modex_sweep::fnv1a64(text.as_bytes()))
}

/// Refuses an output folder that holds results of another configuration (or files that are
/// not a modex reproduction) unless `force`; records this configuration in `config.json`.
pub fn check_output_folder(out: &Path, force: bool, budget: Budget) -> Result<(), String> {
    let marker = out.join("config.json");
    let fingerprint = config_fingerprint(budget);
    let nonempty = std::fs::read_dir(out).is_ok_and(|mut d| d.next().is_some());
    if nonempty && !force {
        let previous = std::fs::read_to_string(&marker)
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok())
            .and_then(|v| v["fingerprint"].as_str().map(str::to_string));
        match previous {
            Some(p) if p == fingerprint => {}
            Some(p) => {
                return Err(format!(
                    "{} holds results of another configuration (fixtures fingerprint {p}, now {fingerprint}); \
                     pass --force to replace them or --out to write elsewhere",
                    out.display()
                ));
            }
            None => {
                return Err(format!(
                    "{} is not empty and has no config.json (not a modex reproduction, or one from an older \
                     version); pass --force to write into it or --out to write elsewhere",
                    out.display()
                ));
            }
        }
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    write_json(
        &marker,
        &json!({"fingerprint": fingerprint, "budget": budget.name(), "fixtures": crate::robots::EMBEDDED.iter().map(|(n, _)| *n).collect::<Vec<_>>()}),
    )
}

/// Runs the named experiments (all when empty) and writes the index; with `views`, also their
/// 3-D views.
pub fn run(names: &[String], out: &Path, budget: Budget, views: bool) -> Result<(), Error> {
    let selected: Vec<&str> = if names.is_empty() || names.iter().any(|n| n == "all") {
        EXPERIMENTS.iter().map(|(n, _)| *n).collect()
    } else {
        for n in names {
            if !EXPERIMENTS.iter().any(|(e, _)| e == n) {
                let known: Vec<&str> = EXPERIMENTS.iter().map(|(n, _)| *n).collect();
                return Err(Error::Input(format!(
                    "unknown experiment `{n}`; known: all, {}",
                    known.join(", ")
                )));
            }
        }
        names.iter().map(String::as_str).collect()
    };
    let config = Config::new(budget)?;
    let run_start = std::time::Instant::now();
    let progress = crate::output::progress_bar(selected.len() as u64);
    let mut results = Vec::new();
    let mut views = ViewWriter::new(out, views);
    for name in selected {
        let start = std::time::Instant::now();
        progress.set_message(name.to_string());
        let dir = experiment_dir(out, name).map_err(Error::Output)?;
        let v = &mut views;
        let exp = match name {
            "kinematics" => finish(&kinematics::run(&config)?, &dir, budget, v)?,
            "dynamics" => finish(&dynamics::run(&config)?, &dir, budget, v)?,
            "design" => finish(&design::run(&config)?, &dir, budget, v)?,
            "singularity" => finish(&singularity::run(&config)?, &dir, budget, v)?,
            "manipulability" => finish(&manipulability::run(&config)?, &dir, budget, v)?,
            "workspace" => finish(&workspace::run(&config)?, &dir, budget, v)?,
            "single-link" => finish(&single_link::run(&config)?, &dir, budget, v)?,
            "robustness" => finish(&robustness::run(&config)?, &dir, budget, v)?,
            "e8-tuned" => finish(&e8_tuned::run(&config)?, &dir, budget, v)?,
            "control-scaling" => finish(&control_scaling::run(&config)?, &dir, budget, v)?,
            "planning" => finish(&planning::run(&config)?, &dir, budget, v)?,
            "case-study" => finish(&case_study::run(&config)?, &dir, budget, v)?,
            other => {
                return Err(Error::Input(format!(
                    "experiment `{other}` is listed but not wired"
                )));
            }
        };
        progress.suspend(|| {
            eprintln!(
                "reproduce {name}: done in {:.2} s -> {}",
                start.elapsed().as_secs_f64(),
                dir.display()
            );
            for c in &exp.claims {
                eprintln!("  [{}] {}: {}", c.verdict, c.statement, c.evidence);
            }
        });
        progress.inc(1);
        results.push(exp);
    }
    progress.finish_and_clear();
    views.finish()?;
    let index = json!({
        "budget": budget.name(),
        "experiments": results.iter().map(|e| json!({"name": e.name, "seed": e.summary.get("seed"), "claims": e.claims})).collect::<Vec<_>>(),
    });
    write_json(&out.join("index.json"), &index).map_err(Error::Output)?;
    let info = crate::report::RunInfo {
        budget,
        revision: crate::output::git_revision(),
        seconds: run_start.elapsed().as_secs_f64(),
        ran: results.iter().map(|e| e.name.clone()).collect(),
    };
    let (experiments, figures) = crate::report::write_index(out, &info).map_err(Error::Output)?;
    eprintln!(
        "report: {} ({experiments} experiments, {figures} figures)",
        out.join("index.html").display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same scenario files in two checkouts give one fingerprint; an edited file another.
    #[test]
    fn the_fingerprint_depends_on_the_files_not_on_where_they_are() {
        let root = std::env::temp_dir().join(format!("modex-fingerprint-{}", std::process::id()));
        let (a, b) = (root.join("a/scenarios"), root.join("elsewhere/b/scenarios"));
        for dir in [&a, &b] {
            std::fs::create_dir_all(dir.join("local-minima")).unwrap();
            std::fs::write(dir.join("case.toml"), "name = \"x\"\n").unwrap();
            std::fs::write(dir.join("local-minima/trap.toml"), "name = \"y\"\n").unwrap();
        }
        let fa = fingerprint_with_scenarios(&a, Budget::Full);
        assert_eq!(fa, fingerprint_with_scenarios(&b, Budget::Full));
        assert_ne!(fa, fingerprint_with_scenarios(&a, Budget::Quick));
        std::fs::write(b.join("local-minima/trap.toml"), "name = \"z\"\n").unwrap();
        assert_ne!(fa, fingerprint_with_scenarios(&b, Budget::Full));
        std::fs::remove_dir_all(&root).unwrap();
    }
}
