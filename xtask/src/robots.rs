//! Robots by name: the embedded fixtures, `hyper-N` chains, or a path to a robot file.

use modex_kinematics::{LoadedRobot, Model, RobotDescription, parse_robot_str};

/// The fixture robots embedded in the binary, so `cargo xtask reproduce` needs no files.
pub const EMBEDDED: [(&str, &str); 4] = [
    (
        "dissertation-7dof",
        include_str!("../../fixtures/robots/dissertation-7dof.toml"),
    ),
    (
        "single-link-3dof",
        include_str!("../../fixtures/robots/single-link-3dof.toml"),
    ),
    (
        "jpl-serpentine",
        include_str!("../../fixtures/robots/jpl-serpentine.toml"),
    ),
    (
        "rigid-1dof",
        include_str!("../../fixtures/robots/rigid-1dof.toml"),
    ),
];

/// Resolves a robot argument: an embedded fixture name, `hyper-N` (N Extendable3 modules and
/// the end effector), or the path of a robot file. Warnings go to stderr.
pub fn resolve(arg: &str) -> Result<RobotDescription, String> {
    if let Some((name, text)) = EMBEDDED.iter().find(|(n, _)| *n == arg) {
        return parse(text, &format!("<embedded {name}>"));
    }
    if arg.starts_with("hyper-") {
        return modex_kinematics::named_robot(arg, std::path::Path::new(""))
            .map_err(|e| format!("`{arg}`: {e}"));
    }
    let path = std::path::Path::new(arg);
    if !path.exists() {
        let names: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
        return Err(format!(
            "robot `{arg}` is neither a file nor a known robot ({}, hyper-N)",
            names.join(", ")
        ));
    }
    let text = std::fs::read_to_string(path).map_err(|e| format!("{arg}: cannot read: {e}"))?;
    parse(&text, arg)
}

fn parse(text: &str, file: &str) -> Result<RobotDescription, String> {
    let LoadedRobot {
        description,
        warnings,
    } = parse_robot_str(text, file).map_err(|e| e.to_string())?;
    for w in warnings {
        eprintln!("{w}");
    }
    Ok(description)
}

/// Resolves and builds a robot.
pub fn model(arg: &str) -> Result<Model, String> {
    Model::from_description(&resolve(arg)?).map_err(|e| format!("{arg}: {e}"))
}
