//! `cargo xtask eval` on the Pinocchio reference states gives Pinocchio's FK, link poses and
//! spatial Jacobian at 1e-12, and its dynamics terms and their derivatives at 1e-9 (relative) —
//! through the command line, as a user would call it.

use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

fn reference(name: &str) -> Value {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../fixtures/reference")
        .join(name);
    serde_json::from_str(&std::fs::read_to_string(&path).expect("reference file"))
        .expect("reference JSON")
}

fn eval(robot: &str, states: &Value) -> Value {
    let dir = std::env::temp_dir().join(format!("modex-eval-ref-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join(format!("{robot}.json"));
    std::fs::write(&file, serde_json::to_string(states).expect("states")).expect("write states");
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["eval", "--robot", robot, "--states"])
        .arg(&file)
        .output()
        .expect("run xtask");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("eval JSON")
}

fn flat(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().flat_map(flat).collect(),
        Value::Number(n) => vec![n.as_f64().expect("number")],
        other => panic!("unexpected {other}"),
    }
}

#[test]
fn eval_matches_pinocchio_for_every_fixture_robot() {
    for robot in [
        "dissertation-7dof",
        "single-link-3dof",
        "jpl-serpentine",
        "rigid-1dof",
    ] {
        let kin = reference(&format!("kinematics-{robot}.json"));
        let states: Vec<Value> = kin["states"]
            .as_array()
            .expect("states")
            .iter()
            .map(|s| serde_json::json!({"q": s["q"]}))
            .collect();
        let ours = eval(robot, &Value::Array(states));
        for (k, (s, o)) in kin["states"]
            .as_array()
            .unwrap()
            .iter()
            .zip(ours.as_array().unwrap())
            .enumerate()
        {
            for key in ["tool_pose", "link_poses", "jacobian_space"] {
                let (a, b) = (flat(&o[key]), flat(&s[key]));
                assert_eq!(a.len(), b.len(), "{robot} state {k} {key}");
                for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                    assert!(
                        (x - y).abs() <= 1e-12,
                        "{robot} state {k} {key}[{i}]: {x} vs {y}"
                    );
                }
            }
        }
        let dynamics = reference(&format!("dynamics-{robot}.json"));
        let states: Vec<Value> = dynamics["states"].as_array().unwrap().iter().map(|s| serde_json::json!({"q": s["q"], "qd": s["qd"], "qdd": s["qdd"], "tau": s["tau"]})).collect();
        let ours = eval(robot, &Value::Array(states));
        for (k, (s, o)) in dynamics["states"]
            .as_array()
            .unwrap()
            .iter()
            .zip(ours.as_array().unwrap())
            .enumerate()
        {
            for key in [
                "mass_matrix",
                "rnea",
                "aba",
                "nonlinear_effects",
                "gravity",
                "coriolis_matrix",
            ] {
                close(robot, k, key, &o[key], &s[key]);
            }
        }
        // The derivatives (Pinocchio's computeRNEADerivatives, computeABADerivatives,
        // computeMinverse; the fixture robots' cond(M) ≤ 1e5 keeps forward dynamics within
        // 1e-9, measured 3e-13).
        let derivatives = reference(&format!("derivatives-{robot}.json"));
        let states: Vec<Value> = derivatives["states"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| serde_json::json!({"q": s["q"], "qd": s["qd"], "qdd": s["qdd"], "tau": s["tau"]}))
            .collect();
        let ours = eval(robot, &Value::Array(states));
        for (k, (s, o)) in derivatives["states"]
            .as_array()
            .unwrap()
            .iter()
            .zip(ours.as_array().unwrap())
            .enumerate()
        {
            for key in [
                "rnea_dq",
                "rnea_dqd",
                "gravity_dq",
                "aba_dq",
                "aba_dqd",
                "minverse",
            ] {
                close(robot, k, key, &o[key], &s[key]);
            }
        }
    }
}

/// Every entry within 1e-9 of the largest |entry| of Pinocchio's value (at least 1e-3).
fn close(robot: &str, k: usize, key: &str, ours: &Value, pinocchio: &Value) {
    let (a, b) = (flat(ours), flat(pinocchio));
    assert_eq!(a.len(), b.len(), "{robot} state {k} {key}");
    let scale = b.iter().fold(1e-3_f64, |m, x| m.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-9 * scale,
            "{robot} state {k} {key}[{i}]: {x} vs {y}"
        );
    }
}
