//! `cargo xtask bench --vs mujoco`: one closed-loop step on the 7-DOF robot (SMC with the
//! nominal-model terms, then one semi-implicit Euler plant step: ABA) against MuJoCo's
//! `mj_step` on the same exported MJCF, timed the same way in the same run
//! (`xtask/bench/mujoco_timing.c` mirrors [`crate::bench::time_per_call`]).

use crate::bench::{STATES, States, Timing, time_per_call};
use crate::{output, robots};
use modex_control::{ControlInput, Controller, Smc, SmcParams};
use modex_sim::{Integrator, Plant, PlantState};
use serde_json::{Value, json};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The `mujoco` wheel's folder (headers in `include/`, `libmujoco.so.*` beside them).
fn find_mujoco() -> Result<(PathBuf, PathBuf), String> {
    let out = Command::new("python3")
        .args([
            "-c",
            "import mujoco, os; print(os.path.dirname(mujoco.__file__))",
        ])
        .output()
        .map_err(|e| format!("MuJoCo not found: cannot run python3 ({e})"))?;
    if !out.status.success() {
        return Err("MuJoCo not found: python3 cannot import mujoco (pip install mujoco)".into());
    }
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    let lib = std::fs::read_dir(&dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .find(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("libmujoco.so"))
        })
        .ok_or_else(|| format!("no libmujoco.so* in {}", dir.display()))?;
    if !dir.join("include/mujoco/mujoco.h").exists() {
        return Err(format!("no include/mujoco/mujoco.h in {}", dir.display()));
    }
    Ok((dir, lib))
}

/// Compiles the timing program unless the binary is up to date.
fn compile(root: &Path, out: &Path) -> Result<(PathBuf, String), String> {
    let (dir, lib) = find_mujoco()?;
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let src = root.join("xtask/bench/mujoco_timing.c");
    let bin = out.join("mujoco_timing");
    let source = std::fs::read(&src).map_err(|e| format!("{}: {e}", src.display()))?;
    let args = vec![
        "-O3".to_string(),
        "-march=native".to_string(),
        format!("-I{}", dir.join("include").display()),
        src.display().to_string(),
        "-o".to_string(),
        bin.display().to_string(),
        lib.display().to_string(),
        format!("-Wl,-rpath,{}", dir.display()),
        "-lm".to_string(),
    ];
    let line = format!("{cc} {}", args.join(" "));
    let stamp_path = out.join("mujoco_timing.stamp");
    let stamp = format!("{:016x} {line}\n", modex_sweep::fnv1a64(&source));
    if bin.exists() && std::fs::read_to_string(&stamp_path).is_ok_and(|s| s == stamp) {
        return Ok((bin, line));
    }
    eprintln!("compiling {}", src.display());
    let status = Command::new(&cc)
        .args(&args)
        .status()
        .map_err(|e| format!("cannot run {cc}: {e} (install a C compiler, or set CC)"))?;
    if !status.success() {
        return Err(format!(
            "compiling the MuJoCo timing program failed: {line}"
        ));
    }
    output::write_atomic(&stamp_path, stamp.as_bytes())?;
    Ok((bin, line))
}

/// ns per closed-loop step (SMC + one plant step) over the precomputed states.
fn time_closed_loop(
    model: &modex_kinematics::Model,
    s: &States,
    timing: Timing,
    integrator: Integrator,
) -> Result<f64, String> {
    let n = s.n;
    let mut smc = Smc::new(model, SmcParams::e9()).map_err(|e| e.to_string())?;
    let mut plant = Plant::new(model, s.row(&s.q, 0), s.row(&s.v, 0)).map_err(|e| e.to_string())?;
    let states: Vec<PlantState> = (0..STATES)
        .map(|k| PlantState {
            time: 0.0,
            steps: 0,
            q: s.row(&s.q, k).to_vec(),
            qd: s.row(&s.v, k).to_vec(),
        })
        .collect();
    // The reference: a small offset from each state, so s ≠ 0 and the switch is exercised.
    let q_desired: Vec<f64> = s.q.iter().map(|q| q + 0.01).collect();
    let h = 1e-5;
    let mut failed = None;
    let ns = time_per_call(
        |k| {
            if plant.restore(&states[k]).is_err() {
                failed = Some(k);
                return;
            }
            let input = ControlInput {
                q: plant.q(),
                qd: plant.qd(),
                q_desired: &q_desired[k * n..(k + 1) * n],
                qd_desired: s.row(&s.v, k),
                qdd_desired: s.row(&s.a, k),
                sample_time: h,
            };
            let tau = match smc.step(&input) {
                Ok(out) => out.tau.as_slice(),
                Err(_) => {
                    failed = Some(k);
                    return;
                }
            };
            // The plant borrows `tau` from the controller's buffer: no copy, no allocation.
            if plant.step(integrator, h, black_box(tau)).is_err() {
                failed = Some(k);
            }
        },
        STATES,
        timing,
    );
    match failed {
        Some(k) => Err(format!("the closed-loop step failed on state {k}")),
        None => Ok(ns),
    }
}

/// Runs the comparison and writes `vs_mujoco.{md,json}` into `out`.
pub fn compare(root: &Path, out: &Path, quick: bool) -> Result<(), String> {
    let (bin, line) = compile(root, out)?;
    let timing = Timing::new(quick);
    let model = robots::model("dissertation-7dof")?;
    let xml = out.join("dissertation-7dof.mjcf.xml");
    output::write_atomic(&xml, modex_kinematics::export::to_mjcf(&model).as_bytes())?;
    let states = States::draw(&model);
    let states_file = out.join("dissertation-7dof.mujoco-states.txt");
    output::write_atomic(&states_file, states.to_text().as_bytes())?;
    let ours_euler = time_closed_loop(&model, &states, timing, Integrator::SemiImplicitEuler)?;
    let ours_rk4 = time_closed_loop(&model, &states, timing, Integrator::Rk4)?;
    let result = Command::new(&bin)
        .arg(&xml)
        .arg(&states_file)
        .arg(timing.reps.to_string())
        .arg(timing.rep_seconds.to_string())
        .output()
        .map_err(|e| format!("cannot run {}: {e}", bin.display()))?;
    if !result.status.success() {
        return Err(format!(
            "{} failed: {}",
            bin.display(),
            String::from_utf8_lossy(&result.stderr)
        ));
    }
    let theirs: Value = serde_json::from_slice(&result.stdout)
        .map_err(|e| format!("unreadable MuJoCo timing output: {e}"))?;
    let num = |k: &str| {
        theirs[k]
            .as_f64()
            .ok_or_else(|| format!("MuJoCo output lacks {k}"))
    };
    let (mj_euler, mj_rk4) = (num("mj_step_euler_ns")?, num("mj_step_rk4_ns")?);
    let version = theirs["mujoco_version"].as_str().unwrap_or("unknown");
    let md = format!(
        "# modex vs MuJoCo {version}: one closed-loop step, 7-DOF robot\n\n\
         modex: SMC (nominal M₀, f₀ via RNEA) + one plant step (ABA); MuJoCo: `mj_step` (no contacts,\n\
         `qfrc_applied` set) on the exported MJCF. Same {STATES} states, same loop and calibration{}.\n\n\
         | step | modex | MuJoCo | ratio (modex / MuJoCo) |\n| --- | ---: | ---: | ---: |\n\
         | semi-implicit Euler | {ours_euler:.0} ns | {mj_euler:.0} ns | {:.2} |\n\
         | RK4 | {ours_rk4:.0} ns | {mj_rk4:.0} ns | {:.2} |\n\n\
         Compiled with: `{line}`\n",
        if quick { " (`--quick`)" } else { "" },
        ours_euler / mj_euler,
        ours_rk4 / mj_rk4
    );
    let js = json!({
        "mujoco_version": version, "quick": quick, "states": STATES,
        "modex_closed_loop_euler_ns": ours_euler, "modex_closed_loop_rk4_ns": ours_rk4,
        "mj_step_euler_ns": mj_euler, "mj_step_rk4_ns": mj_rk4,
        "ratio_euler": ours_euler / mj_euler, "ratio_rk4": ours_rk4 / mj_rk4,
    });
    output::write_atomic(&out.join("vs_mujoco.md"), md.as_bytes())?;
    output::write_json(&out.join("vs_mujoco.json"), &js)?;
    println!("\n{md}");
    Ok(())
}
