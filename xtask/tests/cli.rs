//! The command line: eval prints the documented JSON; bad input is a clear error with a
//! non-zero exit code; export never overwrites without --force.

use std::process::Command;

fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("modex-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    dir.join(name)
}

#[test]
fn eval_prints_poses_and_jacobians() {
    let states = tmp("states.json");
    std::fs::write(&states, r#"[{"q": [0, 0, 0, 0, 0, 0, 0]}, {"q": [0.01, 0.3, 0.2, 0.02, -1.0, 0.5, 0.1], "qd": [0,0,0,0,0,0,0]}]"#).unwrap();
    let out = xtask()
        .args(["eval", "--robot", "dissertation-7dof", "--states"])
        .arg(&states)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let first = &v[0];
    assert_eq!(first["tool_pose"][2][3].as_f64(), Some(0.4));
    assert_eq!(first["link_poses"].as_array().map(Vec::len), Some(7));
    assert_eq!(first["jacobian_space"].as_array().map(Vec::len), Some(6));
    assert_eq!(first["jacobian_space"][0].as_array().map(Vec::len), Some(7));
    assert_eq!(v.as_array().map(Vec::len), Some(2));
    for key in ["mass_matrix", "coriolis_matrix"] {
        assert_eq!(first[key].as_array().map(Vec::len), Some(7), "{key}");
    }
    for key in ["rnea", "aba", "nonlinear_effects", "gravity"] {
        assert_eq!(v[1][key].as_array().map(Vec::len), Some(7), "{key}");
    }
    // At rest with zero torque, ABA is pure gravity: the extension joints fall (q̈ < 0).
    assert!(first["aba"][0].as_f64().unwrap() < 0.0);
}

#[test]
fn eval_rejects_bad_states_with_a_message() {
    for (text, needle) in [
        (r#"[{"q": [0, 0, 0]}]"#, "q has 3 entries, expected 7"),
        (r#"[{"q": [0, 0, 0, 0, 0, 0, "x"]}]"#, "states.json:1:"),
        (
            r#"[{"q": [0, 0, 0, 0, 0, 0, 0], "qdot": []}]"#,
            "unknown field `qdot`",
        ),
        (
            r#"[{"q": [0, 0, 0, 0, 0, 0, 0], "qd": [1]}]"#,
            "qd has 1 entries",
        ),
        (r#"[{"q": [0, 0, 0, 0, 0, 0, 1e999]}]"#, "states.json:1:"),
    ] {
        let states = tmp("bad-states.json");
        std::fs::write(&states, text).unwrap();
        let out = xtask()
            .args(["eval", "--states"])
            .arg(&states)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{text} was accepted");
        assert!(
            err.contains(needle),
            "{text}: stderr does not mention `{needle}`: {err}"
        );
    }
}

#[test]
fn export_does_not_overwrite_without_force() {
    let path = tmp("robot.urdf");
    std::fs::write(&path, "mine").unwrap();
    let out = xtask()
        .args(["export", "urdf", "dissertation-7dof", "-o"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "mine");
    let out = xtask()
        .args(["export", "urdf", "hyper-3", "--force", "-o"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::read_to_string(&path).unwrap().contains("m3_pitch"));
    let out = xtask()
        .args(["export", "mjcf", "no-such-robot"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("neither a file nor a known robot"));
}
