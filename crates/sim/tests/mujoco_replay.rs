//! Cross-check with an engine nobody here wrote: the torques of a case-study run, replayed
//! open loop through MuJoCo (RK4, contacts and limits off, via our MJCF export) by
//! `fixtures/reference/generate_mujoco_replay.py`, and through modex's plant with the same RK4
//! step: the joint trajectories agree over the first second.

use modex_sim::{Integrator, Plant};
use serde_json::Value;

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("an array of rows")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("a row")
                .iter()
                .map(|x| x.as_f64().expect("a number"))
                .collect()
        })
        .collect()
}

#[test]
fn the_plant_matches_mujoco_on_a_replayed_case_study_torque_history() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/reference/mujoco-replay-7dof.json");
    let replay: Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("the reference file"))
            .expect("JSON");
    assert_eq!(replay["robot"], "dissertation-7dof");
    let model = modex_kinematics::dissertation_7dof();
    let q0: Vec<f64> = rows(&Value::Array(vec![replay["q0"].clone()])).remove(0);
    let qd0: Vec<f64> = rows(&Value::Array(vec![replay["qd0"].clone()])).remove(0);
    let tau = rows(&replay["tau"]);
    let reference = rows(&replay["mujoco_q"]);
    assert_eq!(reference.len(), tau.len() + 1);
    let hold = replay["hold_s"].as_f64().expect("hold");
    let step = replay["step_s"].as_f64().expect("step");
    let substeps = (hold / step).round() as usize;
    let mut plant = Plant::new(&model, &q0, &qd0).expect("valid start");
    let mut worst: f64 = 0.0;
    let mut worst_at = 0;
    let mut excursion: f64 = 0.0;
    for (k, t) in tau.iter().enumerate() {
        for _ in 0..substeps {
            plant.step(Integrator::Rk4, step, t).expect("a valid step");
        }
        for (j, (a, b)) in plant.q().iter().zip(&reference[k + 1]).enumerate() {
            excursion = excursion.max((b - q0[j]).abs());
            let d = (a - b).abs();
            if d > worst {
                worst = d;
                worst_at = k + 1;
            }
        }
    }
    println!(
        "MuJoCo {} replay: {} holds, joint excursion up to {excursion:.3}; worst |q_modex - q_mujoco| = {worst:.3e} at hold {worst_at}",
        replay["mujoco_version"],
        tau.len()
    );
    // The arm moves by radians and decimetres; the engines agree to 1e-9, ~100 × the measured
    // 1.16e-11.
    assert!(excursion > 0.1, "the replay barely moves the arm");
    assert!(
        worst < 1e-9,
        "worst difference {worst:e} at hold {worst_at}"
    );
}
