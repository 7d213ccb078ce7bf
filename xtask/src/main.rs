//! The modex command line (`cargo xtask …`).

use xtask::{bench, eval, output, reproduce, robots, run, sweep, tune, view};

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "cargo xtask",
    about = "modex: reproduce the dissertation, export robots, evaluate states"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Regenerate the dissertation's results into target/reproduce/ (all experiments by default).
    #[command(after_help = experiments_help())]
    Reproduce {
        /// Experiments to run (default: all).
        experiments: Vec<String>,
        /// Output folder (default: <workspace>/target/reproduce, or target/reproduce-quick with --quick).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace results an output folder holds from another configuration.
        #[arg(long)]
        force: bool,
        /// A fast smoke run of every experiment (small sample counts; its numbers are not evidence).
        #[arg(long)]
        quick: bool,
        /// Do not write the 3-D views (target/reproduce/view/), which need npm for three.js.
        #[arg(long)]
        no_views: bool,
    },
    /// Run the mission a scenario file describes (sense, re-plan, resolve, control) on its
    /// robot and scene; writes target/run/<scenario>/ (summary.json, steps.csv, figures, report.md).
    Run {
        /// The scenario (mission) file.
        scenario: PathBuf,
        /// Output folder (default: <workspace>/target/run/<file stem>, or target/run-quick with --quick).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Cap every mission at 0.5 s (a smoke run; its numbers are not the mission's).
        #[arg(long)]
        quick: bool,
        /// Replace the results of another configuration in the output folder.
        #[arg(long)]
        force: bool,
    },
    /// Write a self-contained 3-D view (one HTML file, three.js inlined, works offline) of a
    /// robot, a scenario's obstacles and a run's motions; default target/view/<name>.html.
    View(view::ViewArgs),
    /// Export a robot as URDF or MJCF.
    Export {
        /// Format.
        #[arg(value_enum)]
        format: ExportFormat,
        /// Robot file, embedded fixture name or hyper-N.
        robot: String,
        /// Output file (default: standard output). An existing file is not overwritten unless --force.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Overwrite an existing output file.
        #[arg(long)]
        force: bool,
    },
    /// Evaluate FK, Jacobians, dynamics terms and their derivatives for the states of a JSON file; prints JSON.
    Eval {
        /// Robot file, embedded fixture name or hyper-N.
        #[arg(long, default_value = "dissertation-7dof")]
        robot: String,
        /// JSON file: [{"q": [...], "qd": [...], "qdd": [...]}, ...].
        #[arg(long)]
        states: PathBuf,
    },
    /// Tune a controller's parameters (NSGA-II over closed-loop Monte Carlo): the error-chattering front and tuned [[controller]] tables.
    Tune(tune::TuneArgs),
    /// Run one shard of a sweep (kind "design" or "single-link-monte-carlo"): tasks t mod N == I, one file per shard.
    Sweep {
        /// The sweep config (TOML; see docs/cluster/README.md).
        config: PathBuf,
        /// The shard `I/N` (0-based); default: SLURM_ARRAY_TASK_ID / JOB_COMPLETION_INDEX
        /// (with SLURM_ARRAY_TASK_COUNT or MODEX_SHARD_COUNT), else the whole sweep.
        #[arg(long)]
        shard: Option<String>,
        /// Folder of the shard files (default: <workspace>/target/sweep).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Merge a sweep's shard files: every task exactly once, one config hash; writes the table and a manifest.
    Merge {
        /// The folder of the shard files.
        dir: PathBuf,
        /// The sweep config, to check the shards belong to it.
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Run the criterion benches (summary in target/bench/); `--vs pinocchio|mujoco` adds a same-run comparison.
    Bench {
        /// Also time Pinocchio (C++) or MuJoCo (C) the same way on the same robot and states.
        #[arg(long, value_enum)]
        vs: Option<bench::Versus>,
        /// Shorter runs (criterion --quick; fewer, shorter repetitions).
        #[arg(long)]
        quick: bool,
        /// Skip the criterion benches: only the `--vs` comparison.
        #[arg(long)]
        only_vs: bool,
    },
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ExportFormat {
    Urdf,
    Mjcf,
}

fn experiments_help() -> String {
    let mut s = String::from("Experiments:\n");
    for (n, d) in reproduce::EXPERIMENTS {
        s.push_str(&format!("  {n:<16} {d}\n"));
    }
    s
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Reproduce {
            experiments,
            out,
            force,
            quick,
            no_views,
        } => {
            let budget = if quick {
                reproduce::Budget::Quick
            } else {
                reproduce::Budget::Full
            };
            let default = budget.pick("target/reproduce", "target/reproduce-quick");
            let out = out.unwrap_or_else(|| output::workspace_root().join(default));
            reproduce::check_output_folder(&out, force, budget)?;
            reproduce::run(&experiments, &out, budget, !no_views).map_err(|e| e.to_string())
        }
        Command::Export {
            format,
            robot,
            output: path,
            force,
        } => {
            let model = robots::model(&robot)?;
            let text = match format {
                ExportFormat::Urdf => modex_kinematics::export::to_urdf(&model),
                ExportFormat::Mjcf => modex_kinematics::export::to_mjcf(&model),
            };
            match path {
                Some(p) => {
                    if p.exists() && !force {
                        return Err(format!(
                            "{} exists; pass --force to overwrite it",
                            p.display()
                        ));
                    }
                    output::write_atomic(&p, text.as_bytes())
                }
                None => {
                    print!("{text}");
                    Ok(())
                }
            }
        }
        Command::Run { .. } | Command::View(_) | Command::Tune(_) => Err("handled in main".into()),
        Command::Sweep { config, shard, out } => sweep::run(
            &config,
            shard.as_deref(),
            &out.unwrap_or_else(|| output::workspace_root().join("target/sweep")),
        ),
        Command::Merge { dir, config } => sweep::merge(&dir, config.as_ref()),
        Command::Bench { vs, quick, only_vs } => bench::run(vs, quick, only_vs),
        Command::Eval { robot, states } => {
            let model = robots::model(&robot)?;
            let file = states.display().to_string();
            let text = std::fs::read_to_string(&states)
                .map_err(|e| format!("{file}: cannot read: {e}"))?;
            let states = eval::parse_states(&text, &file)?;
            let out = eval::eval(&model, &states)?;
            println!(
                "{}",
                serde_json::to_string(&out).map_err(|e| e.to_string())?
            );
            Ok(())
        }
    }
}

/// Bad input exits with 2 (and writes nothing), a failure while working with 1.
fn exit(result: Result<(), output::CommandError>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let (message, code) = e.report();
            eprintln!("error: {message}");
            ExitCode::from(code)
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Command::Run {
        scenario,
        out,
        quick,
        force,
    } = &cli.command
    {
        return exit(run::run(scenario, out.as_deref(), *quick, *force));
    }
    if let Command::Tune(args) = &cli.command {
        return exit(tune::run(args).map(|path| println!("{}", path.display())));
    }
    if let Command::View(args) = &cli.command {
        return exit(view::run(args).map(|path| println!("{}", path.display())));
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
