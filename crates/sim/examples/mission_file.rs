//! Runs every mission of a mission file (default: the dissertation's case study) and prints
//! each one's verdict, final errors, the plant steps it took and its wall time: the mission
//! loop from Rust, without the `cargo xtask run` writers.
//!
//! `cargo run --release -p modex-sim --example mission_file [-- FILE.toml [INDEX]]`

use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let path = args.next().map_or_else(
        || {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../fixtures/scenarios/case-study.toml")
        },
        std::path::PathBuf::from,
    );
    let only: Option<usize> = match args.next().map(|a| a.parse()) {
        None => None,
        Some(Ok(k)) => Some(k),
        Some(Err(e)) => {
            eprintln!("error: the mission index must be a number: {e}");
            return ExitCode::from(2);
        }
    };
    let file = match modex_sim::load_mission_file(&path) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if let Some(k) = only.filter(|&k| k >= file.missions.len()) {
        eprintln!(
            "error: mission index {k} is out of range: {} has {} missions",
            path.display(),
            file.missions.len()
        );
        return ExitCode::from(2);
    }
    for (k, mission) in file.missions.iter().enumerate() {
        if only.is_some_and(|o| o != k) {
            continue;
        }
        let start = std::time::Instant::now();
        let run = match modex_sim::run_mission(mission, &mut modex_sim::NoObserver) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: mission {k}: {e}");
                return ExitCode::FAILURE;
            }
        };
        let seconds = start.elapsed().as_secs_f64();
        let (position, orientation) = run.metrics.final_goal_error;
        println!(
            "{k}: {} / {} / {}: {} — goal error {:.2} mm, {:.4} rad; {} ticks, {} plant steps; {seconds:.3} s",
            run.name,
            run.controller.as_deref().unwrap_or("kinematic"),
            run.plant.as_deref().unwrap_or("no plant"),
            run.verdict,
            1e3 * position,
            orientation,
            run.ticks,
            run.closed_loop.as_ref().map_or(0, |c| c.steps),
        );
    }
    ExitCode::SUCCESS
}
