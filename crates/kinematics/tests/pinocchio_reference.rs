//! Forward kinematics and the spatial Jacobian against Pinocchio: every
//! `fixtures/reference/kinematics-<robot>.json` (written by
//! `fixtures/reference/generate_kinematics.py` from our URDF export) holds seeded random
//! in-limit states with Pinocchio's tool pose, joint placements `oMi` and WORLD-frame tool
//! Jacobian; ours must agree to 1e-12 (absolute) in every entry.

use modex_kinematics::{Model, forward_kinematics, jacobian_space};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const TOL: f64 = 1e-12;
const MIN_STATES: usize = 50;
const REQUIRED: [&str; 6] = [
    "dissertation-7dof",
    "single-link-3dof",
    "jpl-serpentine",
    "rigid-1dof",
    "hyper-10",
    "hyper-33",
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Reference {
    robot: String,
    generator: Generator,
    states: Vec<State>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)] // read for the format check; printed only in messages
struct Generator {
    script: String,
    pinocchio_version: String,
    numpy_version: String,
    seed: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct State {
    q: Vec<f64>,
    tool_pose: [[f64; 4]; 4],
    link_poses: Vec<[[f64; 4]; 4]>,
    jacobian_space: Vec<Vec<f64>>,
}

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// Our model of a reference robot: a fixture robot file or `hyper-N`.
fn model(robot: &str) -> Model {
    let description = modex_kinematics::named_robot(robot, &fixtures().join("robots"))
        .unwrap_or_else(|e| panic!("{robot}: {e}"));
    Model::from_description(&description).unwrap_or_else(|e| panic!("{robot}: {e}"))
}

/// The reference files, by robot name.
fn references() -> BTreeMap<String, (PathBuf, Reference)> {
    let dir = fixtures().join("reference");
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("directory entry").path();
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let Some(robot) = name
            .strip_prefix("kinematics-")
            .and_then(|n| n.strip_suffix(".json"))
        else {
            continue;
        };
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let reference: Reference =
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(reference.robot, robot, "{name}: robot field");
        out.insert(robot.to_string(), (path, reference));
    }
    out
}

/// Collects the entries that differ by more than TOL (or in finiteness).
struct Mismatches {
    robot: String,
    worst: f64,
    count: usize,
    shown: Vec<String>,
}

impl Mismatches {
    fn compare(&mut self, state: usize, entry: &str, ours: f64, pinocchio: f64) {
        let diff = (ours - pinocchio).abs();
        if diff.is_finite() {
            self.worst = self.worst.max(diff);
        }
        // A NaN difference (one side not finite) counts as a mismatch.
        if diff.is_nan() || diff > TOL {
            self.count += 1;
            if self.shown.len() < 20 {
                self.shown.push(format!(
                    "{} state {state} {entry}: ours {ours:e}, Pinocchio {pinocchio:e} (|diff| = {diff:e} > {TOL:e})",
                    self.robot
                ));
            }
        }
    }

    fn compare_pose(
        &mut self,
        state: usize,
        what: &str,
        ours: &[[f64; 4]; 4],
        pin: &[[f64; 4]; 4],
    ) {
        for r in 0..4 {
            for c in 0..4 {
                self.compare(state, &format!("{what}[{r}][{c}]"), ours[r][c], pin[r][c]);
            }
        }
    }
}

fn check_robot(robot: &str, path: &Path, reference: &Reference) -> (f64, Vec<String>) {
    let model = model(robot);
    let n = model.nq();
    let file = path.display();
    let mut data = model.create_data();
    let mut m = Mismatches {
        robot: robot.to_string(),
        worst: 0.0,
        count: 0,
        shown: Vec::new(),
    };
    for (k, s) in reference.states.iter().enumerate() {
        assert_eq!(
            s.q.len(),
            n,
            "{file}: state {k}: q has {} entries, {robot} has {n} joints",
            s.q.len()
        );
        for (j, (&q, joint)) in s.q.iter().zip(&model.joints).enumerate() {
            let inside = if joint.limits.is_continuous() {
                (-std::f64::consts::PI..std::f64::consts::PI).contains(&q)
            } else {
                joint.limits.contains(q)
            };
            assert!(
                inside,
                "{file}: state {k}: q[{j}] = {q} is outside the limits of {}",
                joint.name
            );
        }
        assert_eq!(s.link_poses.len(), n, "{file}: state {k}: link_poses");
        assert!(
            s.jacobian_space.len() == 6 && s.jacobian_space.iter().all(|r| r.len() == n),
            "{file}: state {k}: jacobian_space is not 6 × {n}"
        );
        let tool = *forward_kinematics(&model, &mut data, &s.q).expect("forward kinematics");
        m.compare_pose(k, "tool_pose", &tool.to_homogeneous(), &s.tool_pose);
        for (i, (g, pin)) in data.world_from_joint.iter().zip(&s.link_poses).enumerate() {
            let what = format!("link_poses[{i}] ({})", model.joints[i].name);
            m.compare_pose(k, &what, &g.to_homogeneous(), pin);
        }
        let jac = jacobian_space(&model, &mut data, &s.q).expect("spatial Jacobian");
        for (c, col) in jac.iter().enumerate() {
            let v = col.to_vec6().0;
            for (r, &ours) in v.iter().enumerate() {
                let what = format!("jacobian_space[{r}][{c}]");
                m.compare(k, &what, ours, s.jacobian_space[r][c]);
            }
        }
    }
    if m.count > m.shown.len() {
        m.shown
            .push(format!("{robot}: … {} mismatching entries in all", m.count));
    }
    (m.worst, m.shown)
}

#[test]
fn fk_and_spatial_jacobian_match_pinocchio() {
    let refs = references();
    for robot in REQUIRED {
        assert!(
            refs.contains_key(robot),
            "fixtures/reference/kinematics-{robot}.json is missing (run fixtures/reference/generate_kinematics.py)"
        );
    }
    let mut failures = Vec::new();
    for (robot, (path, reference)) in &refs {
        assert!(
            reference.states.len() >= MIN_STATES,
            "{}: {} states, at least {MIN_STATES} expected",
            path.display(),
            reference.states.len()
        );
        let (worst, mismatches) = check_robot(robot, path, reference);
        println!(
            "{robot}: {} states, max |ours − Pinocchio {}| = {worst:e}",
            reference.states.len(),
            reference.generator.pinocchio_version
        );
        failures.extend(mismatches);
    }
    assert!(
        failures.is_empty(),
        "FK / J_s differ from Pinocchio by more than {TOL:e}:\n{}",
        failures.join("\n")
    );
}
