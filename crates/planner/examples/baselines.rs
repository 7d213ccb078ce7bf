//! The baseline table: tangential APF, plain APF and RRT-Connect on each local-minima scene
//! (`fixtures/scenarios/local-minima/*.toml`): success, path length, minimum clearance,
//! iterations and evaluations, and the planning time measured here, by the caller.
//!
//! `cargo run --release -p modex-planner --example baselines [-- trials]` (RRT trials per scene,
//! streams 0..trials of seed 0; default 20).

// An example may abort on a setup error and prints its table.
#![allow(clippy::unwrap_used, clippy::print_stdout)]

use modex_planner::metrics::{point_clearance, polyline_length};
use modex_planner::rrt::{CapsuleChecker, tip_positions};
use modex_planner::{PlanStatus, PlannerOptions, RrtOptions, load_scenario, plan, rrt_connect};
use std::path::PathBuf;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let trials: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20);
    let dir =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenarios/local-minima");
    println!(
        "| scene | planner | success | path length (tool, mm) | min clearance (mm) | iterations | evaluations | time (ms) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for name in ["sphere-on-line", "u-trap", "narrow-gap", "rubble"] {
        let s = load_scenario(&dir.join(format!("{name}.toml"))).unwrap();
        let point: Vec<_> = s.world.point_obstacles().collect();
        for (label, options) in [
            ("APF + tangential", PlannerOptions::dissertation()),
            ("plain APF", PlannerOptions::without_tangential()),
        ] {
            let field = s.potential_field(&options).unwrap();
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..21 {
                let t = Instant::now();
                let p = plan(&field, &s.start.pose, &s.goal.pose).unwrap();
                times.push(t.elapsed().as_secs_f64() * 1e3);
                last = Some(p);
            }
            let p = last.unwrap();
            let positions: Vec<_> = p.path.iter().map(|x| x.position).collect();
            println!(
                "| {name} | {label} | {} ({:?}, d_g = {:.1} mm) | {:.1} | {:.2} (tool point) | {} | {} distance queries | {:.3} |",
                u8::from(p.report.status == PlanStatus::Converged),
                p.report.status,
                p.report.final_goal_distance * 1e3,
                p.report.path_length * 1e3,
                point_clearance(&positions, point.iter().copied()) * 1e3,
                p.report.iterations,
                p.report.distance_queries,
                median(times),
            );
        }
        let obstacles = s.world.capsule_scene();
        let (q0, q1) = (s.start.q.clone().unwrap(), s.goal.q.clone().unwrap());
        let (mut ok, mut length, mut capsule, mut tip, mut iterations, mut checks, mut times) = (
            0,
            Vec::new(),
            f64::INFINITY,
            f64::INFINITY,
            Vec::new(),
            Vec::new(),
            Vec::new(),
        );
        for stream in 0..trials {
            let options = RrtOptions {
                stream,
                ..RrtOptions::default()
            };
            let t = Instant::now();
            let r = rrt_connect(&s.model, &obstacles, &q0, &q1, &options).unwrap();
            times.push(t.elapsed().as_secs_f64() * 1e3);
            iterations.push(r.iterations as f64);
            checks.push(r.collision_checks as f64);
            if r.status == PlanStatus::Converged {
                ok += 1;
                let tips = tip_positions(&s.model, &r.path, 50).unwrap();
                length.push(polyline_length(&tips) * 1e3);
                tip = tip.min(point_clearance(&tips, point.iter().copied()));
                let mut checker =
                    CapsuleChecker::new(&s.model, &obstacles, options.min_clearance).unwrap();
                capsule = capsule.min(checker.path_clearance(&r.path).unwrap().unwrap_or(f64::NAN));
            }
        }
        println!(
            "| {name} | RRT-Connect ({trials} seeds) | {ok}/{trials} | {:.1} (median) | {:.2} (capsules), {:.2} (tool point) | {:.0} (median) | {:.0} collision checks (median) | {:.3} (median) |",
            median(length),
            capsule * 1e3,
            tip * 1e3,
            median(iterations),
            median(checks),
            median(times),
        );
    }
}
