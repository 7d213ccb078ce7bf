//! `cargo xtask bench [--vs pinocchio] [--quick]`: the criterion benches of modex-kinematics
//! and modex-dynamics with a summary table, and optionally a same-run comparison with Pinocchio.
//!
//! The comparison times both libraries the same way: [`time_per_call`] here and its mirror in
//! `xtask/bench/pinocchio_timing.cpp` run the same loop over the same [`STATES`] precomputed
//! states (written to a file the C++ program reads), calibrate the same way, and report the
//! minimum over the repetitions of the mean time per call. See `docs/benchmarks.md`.

use crate::{output, robots};
use modex_kinematics::Model;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Instant, SystemTime};

/// The library to compare with (`--vs`).
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Versus {
    /// Pinocchio (C++), from the `pin` pip wheels.
    Pinocchio,
    /// MuJoCo's C API (`mj_step`), from the `mujoco` pip wheel.
    Mujoco,
}

/// The robots of the comparison, as `cargo xtask export urdf` names them.
pub const ROBOTS: [&str; 5] = [
    "dissertation-7dof",
    "hyper-5",
    "hyper-10",
    "hyper-33",
    "hyper-100",
];

/// Precomputed states per robot; the timed loop cycles through them.
pub const STATES: usize = 64;

/// The comparison's rows: (name, what modex runs, what Pinocchio runs).
pub const ALGORITHMS: [(&str, &str, &str); 15] = [
    (
        "fk_tool_pose",
        "tool_pose",
        "forwardKinematics + updateFramePlacement(tool)",
    ),
    ("fk_all_frames", "forward_kinematics", "forwardKinematics"),
    (
        "fk_jacobian_space",
        "jacobian_space",
        "computeJointJacobians(q) + getFrameJacobian(tool, WORLD)",
    ),
    ("rnea", "rnea", "rnea"),
    ("crba", "crba", "crba (LOCAL)"),
    ("crba_world", "crba", "crba (Convention::WORLD)"),
    ("aba", "aba", "aba (LOCAL)"),
    ("aba_world", "aba", "aba (Convention::WORLD)"),
    ("nonlinear_effects", "nonlinear_effects", "nonLinearEffects"),
    (
        "generalized_gravity",
        "generalized_gravity",
        "computeGeneralizedGravity",
    ),
    (
        "coriolis_matrix",
        "coriolis_matrix",
        "computeCoriolisMatrix",
    ),
    (
        "rnea_derivatives",
        "rnea_derivatives",
        "computeRNEADerivatives",
    ),
    (
        "aba_derivatives",
        "aba_derivatives",
        "computeABADerivatives",
    ),
    ("minverse", "minverse", "computeMinverse"),
    (
        "gravity_derivative",
        "gravity_derivative",
        "computeGeneralizedGravityDerivatives",
    ),
];

/// Repetitions and the length of one repetition (seconds) of [`time_per_call`].
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    /// Timed repetitions; the result is the fastest.
    pub reps: usize,
    /// Target duration of one repetition.
    pub rep_seconds: f64,
}

impl Timing {
    /// ~0.2 s per algorithm, or ~0.03 s with `--quick`. The C++ program's defaults are the same.
    #[must_use]
    pub fn new(quick: bool) -> Self {
        if quick {
            Self {
                reps: 5,
                rep_seconds: 0.004,
            }
        } else {
            Self {
                reps: 10,
                rep_seconds: 0.015,
            }
        }
    }
}

/// Runs `cargo xtask bench`.
pub fn run(vs: Option<Versus>, quick: bool, only_vs: bool) -> Result<(), String> {
    let root = output::workspace_root();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let out = target.join("bench");
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;

    if only_vs && vs.is_none() {
        return Err("--only-vs needs --vs pinocchio or --vs mujoco".into());
    }
    if !only_vs {
        let started = SystemTime::now();
        run_criterion(&root, quick)?;
        let rows = criterion_summary(&target.join("criterion"), started)?;
        let (md, js) = summary_tables(&rows, quick);
        output::write_atomic(&out.join("summary.md"), md.as_bytes())?;
        output::write_json(&out.join("summary.json"), &js)?;
        println!("\n{md}");
        println!("wrote {}", out.join("summary.{md,json}").display());
    }

    match vs {
        Some(Versus::Pinocchio) => compare_with_pinocchio(&root, &out, quick)?,
        Some(Versus::Mujoco) => crate::bench_mujoco::compare(&root, &out, quick)?,
        None => {}
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Criterion

fn run_criterion(root: &Path, quick: bool) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let mut cmd = Command::new(&cargo);
    cmd.current_dir(root).arg("bench");
    // Only the criterion targets: the libraries' own test harnesses would reject `--quick`.
    for (package, bench) in [
        (
            "modex-kinematics",
            "crates/kinematics/benches/kinematics.rs",
        ),
        ("modex-dynamics", "crates/dynamics/benches/dynamics.rs"),
        ("modex-design-opt", "crates/design-opt/benches/design.rs"),
        (
            "modex-redundancy",
            "crates/redundancy/benches/redundancy.rs",
        ),
        ("modex-planner", "crates/planner/benches/planner.rs"),
        ("modex-control", "crates/control/benches/control.rs"),
        ("modex-sim", "crates/sim/benches/sim.rs"),
    ] {
        if root.join(bench).exists() {
            let name = Path::new(bench)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            cmd.args(["-p", package, "--bench", &name]);
        }
    }
    if quick {
        cmd.args(["--", "--quick"]);
    }
    eprintln!("running {cmd:?}");
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run {cargo}: {e}"))?;
    if !status.success() {
        return Err(format!("cargo bench failed ({status})"));
    }
    Ok(())
}

/// One criterion result.
#[derive(Debug)]
struct CriterionRow {
    id: String,
    median_ns: f64,
    mean_ns: f64,
}

/// Reads every `<criterion>/**/new/estimates.json` written since `since` (this run's).
fn criterion_summary(dir: &Path, since: SystemTime) -> Result<Vec<CriterionRow>, String> {
    let mut files = Vec::new();
    collect_estimates(dir, &mut files);
    let mut rows = Vec::new();
    for est in files {
        let fresh = std::fs::metadata(&est)
            .and_then(|m| m.modified())
            .is_ok_and(|t| t >= since);
        if !fresh {
            continue;
        }
        let read = |p: &Path| -> Result<Value, String> {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))
        };
        let e = read(&est)?;
        let new_dir = est.parent().unwrap_or(dir);
        let id = read(&new_dir.join("benchmark.json"))
            .ok()
            .and_then(|b| b["full_id"].as_str().map(str::to_string))
            .unwrap_or_else(|| {
                new_dir
                    .parent()
                    .and_then(|p| p.strip_prefix(dir).ok())
                    .map(|p| p.display().to_string())
                    .unwrap_or_default()
            });
        let point = |k: &str| e[k]["point_estimate"].as_f64().unwrap_or(f64::NAN);
        rows.push(CriterionRow {
            id,
            median_ns: point("median"),
            mean_ns: point("mean"),
        });
    }
    rows.sort_by_cached_key(|r| natural_key(&r.id));
    Ok(rows)
}

/// Sort key that orders embedded numbers by value: `hyper-5` < `hyper-10` < `hyper-100`.
fn natural_key(s: &str) -> Vec<(String, u64)> {
    let mut key = Vec::new();
    let mut text = String::new();
    let mut digits = String::new();
    for c in s.chars() {
        if c.is_ascii_digit() {
            digits.push(c);
        } else {
            if !digits.is_empty() {
                key.push((
                    std::mem::take(&mut text),
                    digits.parse().unwrap_or(u64::MAX),
                ));
                digits.clear();
            }
            text.push(c);
        }
    }
    key.push((text, digits.parse().unwrap_or(0)));
    key
}

fn collect_estimates(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            collect_estimates(&path, out);
        } else if path.file_name().is_some_and(|n| n == "estimates.json")
            && path
                .parent()
                .and_then(Path::file_name)
                .is_some_and(|n| n == "new")
        {
            out.push(path);
        }
    }
}

fn summary_tables(rows: &[CriterionRow], quick: bool) -> (String, Value) {
    let mut md = String::from("# modex criterion benchmarks\n\n");
    let _ = writeln!(
        md,
        "Point estimates from `target/criterion/**/new/estimates.json`{}.\n",
        if quick { " (criterion `--quick`)" } else { "" }
    );
    md.push_str("| benchmark | median | mean |\n| --- | ---: | ---: |\n");
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} |",
            r.id,
            fmt_ns(r.median_ns),
            fmt_ns(r.mean_ns)
        );
    }
    if rows.is_empty() {
        md.push_str("| (no benchmark ran) | | |\n");
    }
    let js = json!({
        "quick": quick,
        "unit": "ns",
        "benchmarks": rows.iter().map(|r| json!({
            "id": r.id, "median_ns": r.median_ns, "mean_ns": r.mean_ns,
        })).collect::<Vec<_>>(),
    });
    (md, js)
}

/// Nanoseconds with 3 significant digits, in ns, µs or ms.
fn fmt_ns(ns: f64) -> String {
    if !ns.is_finite() {
        return "n/a".to_string();
    }
    let (v, unit) = if ns >= 1e6 {
        (ns / 1e6, "ms")
    } else if ns >= 1e3 {
        (ns / 1e3, "µs")
    } else {
        (ns, "ns")
    };
    let digits = if v >= 100.0 {
        0
    } else if v >= 10.0 {
        1
    } else {
        2
    };
    format!("{v:.digits$} {unit}")
}

// ---------------------------------------------------------------------------------------------
// The timing loop (mirrored in xtask/bench/pinocchio_timing.cpp)

/// One pass: `outer` times over all `count` states; seconds.
fn pass<F: FnMut(usize)>(f: &mut F, outer: u64, count: usize) -> f64 {
    let t0 = Instant::now();
    for _ in 0..outer {
        for k in 0..count {
            f(k);
        }
    }
    t0.elapsed().as_secs_f64()
}

/// Calibrates (doubling the passes until one takes a quarter of `rep_seconds`, which also warms
/// up), scales to `rep_seconds`, runs one untimed pass, then `reps` timed passes: the minimum
/// over the repetitions of the mean time per call, in ns. `f(k)` runs the algorithm on state k.
pub fn time_per_call<F: FnMut(usize)>(mut f: F, count: usize, timing: Timing) -> f64 {
    let mut outer: u64 = 1;
    let mut dt;
    loop {
        dt = pass(&mut f, outer, count);
        if dt >= 0.25 * timing.rep_seconds || outer >= 1 << 40 {
            break;
        }
        outer *= 2;
    }
    outer = ((outer as f64 * timing.rep_seconds / dt.max(1e-9)).round() as u64).max(1);
    pass(&mut f, outer, count);
    let mut best = f64::INFINITY;
    for _ in 0..timing.reps {
        let t = pass(&mut f, outer, count);
        best = best.min(t / (outer as f64 * count as f64));
    }
    best * 1e9
}

/// The precomputed states of one robot, flat (state k is `[k * n..(k + 1) * n]`).
pub struct States {
    /// Degrees of freedom.
    pub n: usize,
    /// Configurations, uniform within the joint limits (continuous joints in [−π, π)).
    pub q: Vec<f64>,
    /// Velocities, uniform in [−1, 1).
    pub v: Vec<f64>,
    /// Accelerations, uniform in [−1, 1).
    pub a: Vec<f64>,
    /// Torques, uniform in [−1, 1).
    pub tau: Vec<f64>,
}

impl States {
    /// [`STATES`] states drawn from a fixed seed.
    #[must_use]
    pub fn draw(model: &Model) -> Self {
        let n = model.nq();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut q = Vec::with_capacity(STATES * n);
        for _ in 0..STATES {
            let u: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
            q.extend(model.configuration_from_unit(&u));
        }
        let mut sym = || -> Vec<f64> {
            (0..STATES * n)
                .map(|_| 2.0 * rng.random::<f64>() - 1.0)
                .collect()
        };
        let (v, a, tau) = (sym(), sym(), sym());
        Self { n, q, v, a, tau }
    }

    pub(crate) fn row<'s>(&self, x: &'s [f64], k: usize) -> &'s [f64] {
        &x[k * self.n..(k + 1) * self.n]
    }

    /// The file `pinocchio_timing --states` reads: "S n", then S rows each of q, v, a, tau.
    #[must_use]
    pub fn to_text(&self) -> String {
        let mut s = format!("{STATES} {}\n", self.n);
        for x in [&self.q, &self.v, &self.a, &self.tau] {
            for k in 0..STATES {
                let row: Vec<String> = self.row(x, k).iter().map(f64::to_string).collect();
                s.push_str(&row.join(" "));
                s.push('\n');
            }
        }
        s
    }
}

/// Times modex's algorithms on `model`: ns per call, by [`ALGORITHMS`] name.
pub fn time_modex(
    model: &Model,
    s: &States,
    timing: Timing,
) -> Result<Vec<(&'static str, f64)>, String> {
    use modex_dynamics as dy;
    use modex_kinematics as ki;
    let mut kd = model.create_data();
    let mut dd = dy::Data::new(model);
    let e = |e: &dyn std::fmt::Display| e.to_string();
    // Once outside the timing, so an error is reported rather than timed.
    let (q, v, a, tau) = (
        s.row(&s.q, 0),
        s.row(&s.v, 0),
        s.row(&s.a, 0),
        s.row(&s.tau, 0),
    );
    ki::tool_pose(model, q).map_err(|x| e(&x))?;
    ki::jacobian_space(model, &mut kd, q).map_err(|x| e(&x))?;
    dy::rnea(model, &mut dd, q, v, a).map_err(|x| e(&x))?;
    dy::crba(model, &mut dd, q).map_err(|x| e(&x))?;
    dy::aba(model, &mut dd, q, v, tau).map_err(|x| e(&x))?;
    dy::coriolis_matrix(model, &mut dd, q, v).map_err(|x| e(&x))?;
    dy::aba_derivatives(model, &mut dd, q, v, tau).map_err(|x| e(&x))?;

    fn st(n: usize, x: &[f64], k: usize) -> &[f64] {
        black_box(&x[k * n..(k + 1) * n])
    }
    let n = s.n;
    let mut t = Vec::new();
    t.push((
        "fk_tool_pose",
        time_per_call(
            |k| {
                let _ = black_box(ki::tool_pose(model, st(n, &s.q, k)));
            },
            STATES,
            timing,
        ),
    ));
    t.push((
        "fk_all_frames",
        time_per_call(
            |k| {
                let _ = black_box(ki::forward_kinematics(model, &mut kd, st(n, &s.q, k)));
            },
            STATES,
            timing,
        ),
    ));
    t.push((
        "fk_jacobian_space",
        time_per_call(
            |k| {
                let _ = black_box(ki::jacobian_space(model, &mut kd, st(n, &s.q, k)));
            },
            STATES,
            timing,
        ),
    ));
    t.push((
        "rnea",
        time_per_call(
            |k| {
                let r = dy::rnea(
                    model,
                    &mut dd,
                    st(n, &s.q, k),
                    st(n, &s.v, k),
                    st(n, &s.a, k),
                );
                let _ = black_box(r);
            },
            STATES,
            timing,
        ),
    ));
    let crba = time_per_call(
        |k| {
            let _ = black_box(dy::crba(model, &mut dd, st(n, &s.q, k)));
        },
        STATES,
        timing,
    );
    t.push(("crba", crba));
    t.push(("crba_world", crba));
    let aba = time_per_call(
        |k| {
            let r = dy::aba(
                model,
                &mut dd,
                st(n, &s.q, k),
                st(n, &s.v, k),
                st(n, &s.tau, k),
            );
            let _ = black_box(r);
        },
        STATES,
        timing,
    );
    t.push(("aba", aba));
    t.push(("aba_world", aba));
    t.push((
        "nonlinear_effects",
        time_per_call(
            |k| {
                let r = dy::nonlinear_effects(model, &mut dd, st(n, &s.q, k), st(n, &s.v, k));
                let _ = black_box(r);
            },
            STATES,
            timing,
        ),
    ));
    t.push((
        "generalized_gravity",
        time_per_call(
            |k| {
                let _ = black_box(dy::generalized_gravity(model, &mut dd, st(n, &s.q, k)));
            },
            STATES,
            timing,
        ),
    ));
    t.push((
        "coriolis_matrix",
        time_per_call(
            |k| {
                let r = dy::coriolis_matrix(model, &mut dd, st(n, &s.q, k), st(n, &s.v, k));
                let _ = black_box(r);
            },
            STATES,
            timing,
        ),
    ));
    t.push((
        "rnea_derivatives",
        time_per_call(
            |k| {
                let r = dy::rnea_derivatives(
                    model,
                    &mut dd,
                    st(n, &s.q, k),
                    st(n, &s.v, k),
                    st(n, &s.a, k),
                );
                let _ = black_box(r);
            },
            STATES,
            timing,
        ),
    ));
    t.push((
        "aba_derivatives",
        time_per_call(
            |k| {
                let r = dy::aba_derivatives(
                    model,
                    &mut dd,
                    st(n, &s.q, k),
                    st(n, &s.v, k),
                    st(n, &s.tau, k),
                );
                let _ = black_box(r);
            },
            STATES,
            timing,
        ),
    ));
    t.push((
        "minverse",
        time_per_call(
            |k| {
                let _ = black_box(dy::minverse(model, &mut dd, st(n, &s.q, k)));
            },
            STATES,
            timing,
        ),
    ));
    t.push((
        "gravity_derivative",
        time_per_call(
            |k| {
                let _ = black_box(dy::gravity_derivative(model, &mut dd, st(n, &s.q, k)));
            },
            STATES,
            timing,
        ),
    ));
    Ok(t)
}

/// modex's values at state 0 for the keys of the C++ program's `check` object.
fn modex_check_values(model: &Model, s: &States) -> Result<Vec<(&'static str, Vec<f64>)>, String> {
    use modex_dynamics as dy;
    use modex_kinematics as ki;
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let n = s.n;
    let (q, v, a, tau) = (
        s.row(&s.q, 0),
        s.row(&s.v, 0),
        s.row(&s.a, 0),
        s.row(&s.tau, 0),
    );
    let mut kd = model.create_data();
    let mut dd = dy::Data::new(model);
    let p = ki::tool_pose(model, q).map_err(|x| e(&x))?.translation;
    let j = *ki::jacobian_space(model, &mut kd, q)
        .map_err(|x| e(&x))?
        .last()
        .ok_or("a robot without joints")?;
    Ok(vec![
        ("tool_position", p.to_array().to_vec()),
        (
            "jacobian_last_column",
            [j.v.to_array(), j.w.to_array()].concat(),
        ),
        (
            "rnea",
            dy::rnea(model, &mut dd, q, v, a)
                .map_err(|x| e(&x))?
                .to_vec(),
        ),
        (
            "crba_first_row",
            dy::crba(model, &mut dd, q).map_err(|x| e(&x))?[..n].to_vec(),
        ),
        (
            "aba",
            dy::aba(model, &mut dd, q, v, tau)
                .map_err(|x| e(&x))?
                .to_vec(),
        ),
        (
            "generalized_gravity",
            dy::generalized_gravity(model, &mut dd, q)
                .map_err(|x| e(&x))?
                .to_vec(),
        ),
        (
            "coriolis_first_row",
            dy::coriolis_matrix(model, &mut dd, q, v).map_err(|x| e(&x))?[..n].to_vec(),
        ),
        (
            "rnea_dq_first_row",
            dy::rnea_derivatives(model, &mut dd, q, v, a)
                .map_err(|x| e(&x))?
                .0[..n]
                .to_vec(),
        ),
        (
            "aba_dq_first_row",
            dy::aba_derivatives(model, &mut dd, q, v, tau)
                .map_err(|x| e(&x))?
                .0[..n]
                .to_vec(),
        ),
        (
            "minverse_first_row",
            dy::minverse(model, &mut dd, q).map_err(|x| e(&x))?[..n].to_vec(),
        ),
        (
            "gravity_dq_first_row",
            dy::gravity_derivative(model, &mut dd, q).map_err(|x| e(&x))?[..n].to_vec(),
        ),
    ])
}

/// max |a − b| / max |b| (or the absolute difference where b is all zeros).
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    let scale = b.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    if scale > 0.0 { diff / scale } else { diff }
}

// ---------------------------------------------------------------------------------------------
// Pinocchio

/// Where the Pinocchio headers and libraries are.
struct Pinocchio {
    cxx: String,
    prefix: PathBuf,
    eigen: PathBuf,
    urdf_headers: PathBuf,
    version: String,
}

/// Finds g++ and the Pinocchio, Eigen, Boost and urdfdom headers of the `pin` pip wheels
/// (`<site-packages>/cmeel.prefix`, or `$PINOCCHIO_PREFIX`). `Err` says what is missing.
fn find_pinocchio() -> Result<Pinocchio, String> {
    let cxx = std::env::var("CXX").unwrap_or_else(|_| "g++".to_string());
    let ok = Command::new(&cxx)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        return Err(format!(
            "no C++ compiler: `{cxx} --version` failed (install g++, or set CXX)"
        ));
    }
    let prefix = match std::env::var_os("PINOCCHIO_PREFIX") {
        Some(p) => PathBuf::from(p),
        None => {
            let script = "import os, cmeel; \
                print(os.path.join(os.path.dirname(os.path.dirname(cmeel.__file__)), 'cmeel.prefix'))";
            let out = Command::new("python3")
                .args(["-c", script])
                .output()
                .map_err(|e| format!("Pinocchio not found: cannot run python3 ({e})"))?;
            if !out.status.success() {
                return Err(
                    "Pinocchio not found: python3 cannot import cmeel (pip install pin)"
                        .to_string(),
                );
            }
            PathBuf::from(String::from_utf8_lossy(&out.stdout).trim())
        }
    };
    let inc = prefix.join("include");
    let first = |cands: &[PathBuf], probe: &str| -> Option<PathBuf> {
        cands.iter().find(|d| d.join(probe).exists()).cloned()
    };
    let mut missing = Vec::new();
    for (probe, pkg) in [
        ("include/pinocchio/algorithm/rnea.hpp", "pin"),
        ("include/pinocchio/parsers/urdf.hpp", "pin"),
        ("lib/libpinocchio_parsers.so", "pin"),
        ("include/boost/version.hpp", "cmeel-boost"),
    ] {
        if !prefix.join(probe).exists() {
            missing.push(format!("{probe} (pip install {pkg})"));
        }
    }
    let eigen = first(
        &[inc.join("eigen3"), PathBuf::from("/usr/include/eigen3")],
        "Eigen/Core",
    );
    if eigen.is_none() {
        missing.push("Eigen headers, include/eigen3/Eigen/Core (pip install cmeel-eigen)".into());
    }
    let urdf_headers = first(
        &[
            inc.join("urdfdom_headers"),
            inc.clone(),
            PathBuf::from("/usr/include"),
        ],
        "urdf_model/model.h",
    );
    if urdf_headers.is_none() {
        missing
            .push("urdfdom headers, urdf_model/model.h (pip install cmeel-urdfdom-headers)".into());
    }
    if !missing.is_empty() {
        return Err(format!(
            "Pinocchio is incomplete under {}: missing {}",
            prefix.display(),
            missing.join(", ")
        ));
    }
    let version = std::fs::read_to_string(inc.join("pinocchio/config.hpp"))
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.contains("define PINOCCHIO_VERSION \""))
                .and_then(|l| l.split('"').nth(1).map(str::to_string))
        })
        .unwrap_or_else(|| "unknown".to_string());
    Ok(Pinocchio {
        cxx,
        prefix,
        eigen: eigen.unwrap_or_default(),
        urdf_headers: urdf_headers.unwrap_or_default(),
        version,
    })
}

/// The compiler's flags. `-march=native` enables AVX(-512) in Eigen, which would raise its
/// alignment above the 16 bytes the (SSE2) wheels were built with; the parser library writes
/// into our `Model`, so the layout and the heap allocator must match: cap the alignment at 16
/// and let Eigen use plain `malloc`, as the wheels do.
fn cxx_flags(p: &Pinocchio) -> Vec<String> {
    let lib = p.prefix.join("lib");
    let mut f: Vec<String> = [
        "-O3",
        "-march=native",
        "-DNDEBUG",
        "-std=c++17",
        "-DEIGEN_MAX_ALIGN_BYTES=16",
        "-DEIGEN_MALLOC_ALREADY_ALIGNED=1",
        "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
        "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
        "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
        "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
        "-DPINOCCHIO_WITH_URDFDOM",
        "-DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3",
        "-DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0",
        "-DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0",
    ]
    .map(String::from)
    .to_vec();
    for dir in [&p.prefix.join("include"), &p.eigen, &p.urdf_headers] {
        f.push(format!("-I{}", dir.display()));
    }
    f.push(format!("-L{}", lib.display()));
    f.push(format!("-Wl,-rpath,{}", lib.display()));
    f
}

/// Compiles `pinocchio_timing` into `out` unless the binary is up to date; returns its path.
fn compile_pinocchio(root: &Path, out: &Path, p: &Pinocchio) -> Result<(PathBuf, String), String> {
    let src = root.join("xtask/bench/pinocchio_timing.cpp");
    let bin = out.join("pinocchio_timing");
    let source = std::fs::read(&src).map_err(|e| format!("{}: {e}", src.display()))?;
    let mut args = cxx_flags(p);
    let flags = args
        .iter()
        .filter(|a| !a.starts_with("-I") && !a.starts_with("-L") && !a.starts_with("-Wl"))
        .cloned()
        .collect::<Vec<_>>()
        .join(" ");
    args.extend([
        src.display().to_string(),
        "-o".to_string(),
        bin.display().to_string(),
        "-lpinocchio_parsers".to_string(),
        "-lpinocchio_default".to_string(),
    ]);
    let line = format!("{} {}", p.cxx, args.join(" "));
    let stamp_path = out.join("pinocchio_timing.stamp");
    let stamp = format!("{:016x} {line}\n", modex_sweep::fnv1a64(&source));
    if bin.exists() && std::fs::read_to_string(&stamp_path).is_ok_and(|s| s == stamp) {
        eprintln!("{} is up to date", bin.display());
        return Ok((bin, flags));
    }
    eprintln!(
        "compiling {} (2–3 minutes: Pinocchio is all templates)",
        bin.display()
    );
    eprintln!("  {line}");
    let t0 = Instant::now();
    let result = Command::new(&p.cxx)
        .args(&args)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", p.cxx))?;
    let log = out.join("pinocchio_timing.build.log");
    let mut text = String::from_utf8_lossy(&result.stdout).into_owned();
    text.push_str(&String::from_utf8_lossy(&result.stderr));
    output::write_atomic(&log, text.as_bytes())?;
    if !result.status.success() {
        let tail: Vec<&str> = text.lines().rev().take(30).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        return Err(format!(
            "compiling {} failed ({}); the log is {}:\n{}",
            src.display(),
            result.status,
            log.display(),
            tail.join("\n")
        ));
    }
    output::write_atomic(&stamp_path, stamp.as_bytes())?;
    eprintln!("  done in {:.0} s", t0.elapsed().as_secs_f64());
    Ok((bin, flags))
}

/// One row of the comparison.
struct Row {
    algorithm: &'static str,
    robot: &'static str,
    dof: usize,
    modex_ns: f64,
    pinocchio_ns: Option<f64>,
}

fn compare_with_pinocchio(root: &Path, out: &Path, quick: bool) -> Result<(), String> {
    let timing = Timing::new(quick);
    let pin = match find_pinocchio() {
        Ok(p) => {
            eprintln!(
                "Pinocchio {} under {} (compiler {})",
                p.version,
                p.prefix.display(),
                p.cxx
            );
            Some(p)
        }
        Err(why) => {
            eprintln!(
                "\nSKIPPING the Pinocchio side of the comparison: {why}.\n\
                 Timing modex alone (docs/benchmarks.md says how to install Pinocchio).\n"
            );
            None
        }
    };
    let compiled = match &pin {
        Some(p) => Some(compile_pinocchio(root, out, p)?),
        None => None,
    };
    let mut rows = Vec::new();
    let mut agreement = Vec::new();
    let mut meta = json!(null);
    for robot in ROBOTS {
        let model = robots::model(robot)?;
        let states = States::draw(&model);
        // The same file `cargo xtask export urdf <robot> -o target/bench/<robot>.urdf --force`
        // writes.
        let urdf = out.join(format!("{robot}.urdf"));
        output::write_atomic(&urdf, modex_kinematics::export::to_urdf(&model).as_bytes())?;
        let states_file = out.join(format!("{robot}.states.txt"));
        output::write_atomic(&states_file, states.to_text().as_bytes())?;

        eprintln!("timing modex on {robot} ({} DOF)", model.nq());
        let modex = time_modex(&model, &states, timing)?;
        let pin_result = match &compiled {
            Some((bin, _)) => {
                eprintln!("timing Pinocchio on {robot}");
                let o = Command::new(bin)
                    .arg(&urdf)
                    .arg("--states")
                    .arg(&states_file)
                    .args(["--reps", &timing.reps.to_string()])
                    .args(["--rep-seconds", &timing.rep_seconds.to_string()])
                    .output()
                    .map_err(|e| format!("cannot run {}: {e}", bin.display()))?;
                if !o.status.success() {
                    return Err(format!(
                        "{} failed on {robot} ({}): {}",
                        bin.display(),
                        o.status,
                        String::from_utf8_lossy(&o.stderr).trim()
                    ));
                }
                let v: Value = serde_json::from_slice(&o.stdout)
                    .map_err(|e| format!("{}: output is not JSON: {e}", bin.display()))?;
                Some(v)
            }
            None => None,
        };
        if let Some(v) = &pin_result {
            if meta.is_null() {
                meta = json!({
                    "pinocchio_version": v["pinocchio_version"],
                    "compiler": v["compiler"],
                });
            }
            for (key, ours) in modex_check_values(&model, &states)? {
                let theirs: Vec<f64> = v["check"][key]
                    .as_array()
                    .map(|a| a.iter().filter_map(Value::as_f64).collect())
                    .unwrap_or_default();
                agreement.push((robot, key, relative_difference(&ours, &theirs)));
            }
        }
        for (name, ns) in modex {
            rows.push(Row {
                algorithm: name,
                robot,
                dof: model.nq(),
                modex_ns: ns,
                pinocchio_ns: pin_result
                    .as_ref()
                    .and_then(|v| v["ns_per_call"][name].as_f64()),
            });
        }
    }
    let flags = compiled.as_ref().map(|(_, f)| f.clone());
    scaling_plot(&rows, &out.join("time_vs_dof.svg"))?;
    let (md, js) = comparison_tables(&rows, &agreement, &meta, flags.as_deref(), timing, quick);
    output::write_atomic(&out.join("vs_pinocchio.md"), md.as_bytes())?;
    output::write_json(&out.join("vs_pinocchio.json"), &js)?;
    println!("\n{md}");
    println!("wrote {}", out.join("vs_pinocchio.{md,json}").display());
    Ok(())
}

/// Time per call against the number of joints (log–log) for RNEA, ABA and CRBA, both
/// libraries: RNEA and ABA are O(n), CRBA O(n²).
fn scaling_plot(rows: &[Row], path: &Path) -> Result<(), String> {
    let mut series = Vec::new();
    for algorithm in ["rnea", "aba", "crba"] {
        let pick = |f: &dyn Fn(&Row) -> Option<f64>| -> Vec<(f64, f64)> {
            rows.iter()
                .filter(|r| r.algorithm == algorithm)
                .filter_map(|r| f(r).map(|ns| ((r.dof as f64).log10(), ns.log10())))
                .collect()
        };
        series.push(crate::figures::Series {
            label: format!("modex {algorithm}"),
            points: pick(&|r| Some(r.modex_ns)),
        });
        let pin = pick(&|r| r.pinocchio_ns);
        if !pin.is_empty() {
            series.push(crate::figures::Series {
                label: format!("Pinocchio {algorithm}"),
                points: pin,
            });
        }
    }
    crate::figures::line_plot(
        path,
        "Time per call vs degrees of freedom (log10-log10)",
        "log10(DOF)",
        "log10(time / ns)",
        &series,
    )
}

fn comparison_tables(
    rows: &[Row],
    agreement: &[(&str, &str, f64)],
    meta: &Value,
    flags: Option<&str>,
    timing: Timing,
    quick: bool,
) -> (String, Value) {
    let mut md = String::from("# modex vs Pinocchio\n\n");
    let pin = meta["pinocchio_version"]
        .as_str()
        .unwrap_or("not available");
    let _ = writeln!(
        md,
        "Pinocchio {pin} ({}; {}), modex from this tree (release). Per call: minimum over {} \
         repetitions of ~{} ms of the mean time over {STATES} cycled states{}. Ratio < 1: modex \
         faster.\n",
        meta["compiler"].as_str().unwrap_or("-"),
        flags.unwrap_or("-"),
        timing.reps,
        timing.rep_seconds * 1e3,
        if quick { " (--quick)" } else { "" },
    );
    md.push_str(
        "| algorithm | robot | DOF | modex | Pinocchio | modex/Pinocchio |\n\
         | --- | --- | ---: | ---: | ---: | ---: |\n",
    );
    let mut last = "";
    for r in rows {
        let ratio = r.pinocchio_ns.map(|p| r.modex_ns / p);
        let name = if r.algorithm == last { "" } else { r.algorithm };
        last = r.algorithm;
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {} | {} | {} |",
            r.robot,
            r.dof,
            fmt_ns(r.modex_ns),
            r.pinocchio_ns.map_or("n/a".to_string(), fmt_ns),
            ratio.map_or("n/a".to_string(), |x| format!("{x:.2}")),
        );
    }
    if rows.iter().any(|r| r.pinocchio_ns.is_some()) {
        md.push_str("\nmodex/Pinocchio at a glance:\n\n| algorithm |");
        for robot in ROBOTS {
            let _ = write!(md, " {robot} |");
        }
        md.push_str("\n| --- |");
        md.push_str(&" ---: |".repeat(ROBOTS.len()));
        md.push('\n');
        for (name, _, _) in ALGORITHMS {
            let _ = write!(md, "| {name} |");
            for robot in ROBOTS {
                let cell = rows
                    .iter()
                    .find(|r| r.algorithm == name && r.robot == robot)
                    .and_then(|r| r.pinocchio_ns.map(|p| r.modex_ns / p))
                    .map_or("n/a".to_string(), |x| format!("{x:.2}"));
                let _ = write!(md, " {cell} |");
            }
            md.push('\n');
        }
    }
    md.push_str("\nWhat each row runs (modex | Pinocchio):\n\n");
    for (name, ours, theirs) in ALGORITHMS {
        let _ = writeln!(md, "- `{name}`: `{ours}` | `{theirs}`");
    }
    if !agreement.is_empty() {
        let worst = agreement
            .iter()
            .copied()
            .fold(("", "", 0.0_f64), |w, a| if a.2 > w.2 { a } else { w });
        let _ = writeln!(
            md,
            "\nSame robots, same states: at state 0 the two libraries' tool position, Jacobian \
             column, τ, M row, q̈, g, C row and first rows of ∂τ/∂q, ∂q̈/∂q, M⁻¹ and ∂g/∂q \
             differ by at most {:.1e} (relative; worst: {} on {}).",
            worst.2, worst.1, worst.0
        );
    }
    let js = json!({
        "pinocchio": meta,
        "cxx_flags": flags,
        "quick": quick,
        "states": STATES,
        "reps": timing.reps,
        "rep_seconds": timing.rep_seconds,
        "unit": "ns",
        "rows": rows.iter().map(|r| json!({
            "algorithm": r.algorithm,
            "robot": r.robot,
            "dof": r.dof,
            "modex_ns": r.modex_ns,
            "pinocchio_ns": r.pinocchio_ns,
            "ratio": r.pinocchio_ns.map(|p| r.modex_ns / p),
        })).collect::<Vec<_>>(),
        "agreement": agreement.iter().map(|(robot, key, d)| json!({
            "robot": robot, "value": key, "max_relative_difference": d,
        })).collect::<Vec<_>>(),
        "algorithms": ALGORITHMS.iter().map(|(n, m, p)| json!({
            "name": n, "modex": m, "pinocchio": p,
        })).collect::<Vec<_>>(),
    });
    (md, js)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_difference_scales_by_the_reference() {
        assert_eq!(relative_difference(&[1.0, 2.0], &[1.0, 2.0]), 0.0);
        assert!((relative_difference(&[1.0, 2.2], &[1.0, 2.0]) - 0.1).abs() < 1e-12);
        assert_eq!(relative_difference(&[1.0], &[1.0, 2.0]), f64::INFINITY);
    }

    #[test]
    fn states_file_has_a_header_and_four_blocks() {
        let model = modex_kinematics::dissertation_7dof();
        let s = States::draw(&model);
        let text = s.to_text();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(format!("{STATES} 7").as_str()));
        assert_eq!(lines.count(), 4 * STATES);
        let (lo, hi) = model.position_limits();
        for k in 0..STATES {
            for (i, &q) in s.row(&s.q, k).iter().enumerate() {
                assert!(
                    q >= lo[i].max(-std::f64::consts::PI) && q <= hi[i].min(std::f64::consts::PI)
                );
            }
        }
    }

    #[test]
    fn natural_key_orders_numbers_by_value() {
        let mut v = [
            "rnea/hyper-100",
            "rnea/hyper-5",
            "rnea/7dof",
            "rnea/hyper-10",
            "aba/7dof",
        ];
        v.sort_by_key(|s| natural_key(s));
        assert_eq!(
            v,
            [
                "aba/7dof",
                "rnea/7dof",
                "rnea/hyper-5",
                "rnea/hyper-10",
                "rnea/hyper-100"
            ]
        );
    }

    #[test]
    fn fmt_ns_picks_a_unit() {
        assert_eq!(fmt_ns(12.345), "12.3 ns");
        assert_eq!(fmt_ns(1234.0), "1.23 µs");
        assert_eq!(fmt_ns(2.5e6), "2.50 ms");
        assert_eq!(fmt_ns(f64::NAN), "n/a");
    }
}
