//! Rigid-body dynamics against Pinocchio: every `fixtures/reference/dynamics-<robot>.json`
//! (written by `fixtures/reference/generate_dynamics.py` from our URDF export) holds seeded
//! random states (q, q̇, q̈, τ) with Pinocchio's mass matrix (CRBA), inverse dynamics (RNEA),
//! forward dynamics (ABA), nonlinear effects, generalized gravity and Coriolis matrix. Ours must
//! agree in every entry to REL = 1e-9 relative to the largest |entry| of the reference quantity
//! in that state, with an absolute floor of 1e-12: |ours − Pinocchio| ≤ max(REL·scale, ABS).

use modex_dynamics::{
    Data, aba, coriolis_matrix, crba, generalized_gravity, nonlinear_effects, rnea,
};
use modex_kinematics::Model;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const REL: f64 = 1e-9;
const ABS: f64 = 1e-12;
/// States a file must have, unless [`REQUIRED`] says otherwise.
const MIN_STATES: usize = 50;
/// The robots that must have a file, with the least number of states each.
const REQUIRED: [(&str, usize); 7] = [
    ("dissertation-7dof", MIN_STATES),
    ("single-link-3dof", MIN_STATES),
    ("jpl-serpentine", MIN_STATES),
    ("rigid-1dof", MIN_STATES),
    ("hyper-10", MIN_STATES),
    ("hyper-33", MIN_STATES),
    ("hyper-100", MIN_STATES),
];
/// The compared quantities, in report order.
const QUANTITIES: [&str; 6] = [
    "mass_matrix",
    "rnea",
    "aba",
    "nonlinear_effects",
    "gravity",
    "coriolis_matrix",
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Reference {
    robot: String,
    generator: Generator,
    gravity: [f64; 3],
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
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
    /// Present on every state of the small robots; on the first few of the long chains
    /// (two n × n matrices per state would make those files tens of megabytes).
    #[serde(default)]
    mass_matrix: Option<Vec<Vec<f64>>>,
    rnea: Vec<f64>,
    aba: Vec<f64>,
    nonlinear_effects: Vec<f64>,
    gravity: Vec<f64>,
    #[serde(default)]
    coriolis_matrix: Option<Vec<Vec<f64>>>,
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
            .strip_prefix("dynamics-")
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

/// An n × n matrix of the file, row-major, checking its shape.
fn flatten(file: &str, state: usize, what: &str, rows: &[Vec<f64>], n: usize) -> Vec<f64> {
    assert!(
        rows.len() == n && rows.iter().all(|r| r.len() == n),
        "{file}: state {state}: {what} is not {n} × {n}"
    );
    rows.concat()
}

/// Largest relative error per quantity, and the entries beyond the tolerance.
struct Comparison {
    robot: String,
    /// max |ours − Pinocchio| / max(scale, ABS / REL) per quantity (≤ REL passes).
    worst: BTreeMap<&'static str, f64>,
    count: usize,
    shown: Vec<String>,
    /// States that carry the two matrices.
    matrix_states: usize,
}

impl Comparison {
    /// Compares one quantity of one state; `cols` is Some(n) for an n × n matrix (row-major).
    fn compare(
        &mut self,
        state: usize,
        quantity: &'static str,
        cols: Option<usize>,
        ours: &[f64],
        pinocchio: &[f64],
    ) {
        assert_eq!(ours.len(), pinocchio.len(), "{quantity}: lengths");
        let scale = pinocchio.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let tol = (REL * scale).max(ABS);
        let worst = self.worst.entry(quantity).or_insert(0.0);
        for (i, (&a, &b)) in ours.iter().zip(pinocchio).enumerate() {
            let diff = (a - b).abs();
            if diff.is_finite() {
                *worst = worst.max(diff / (tol / REL));
            }
            // A NaN difference (one side not finite) counts as a mismatch.
            if diff.is_nan() || diff > tol {
                self.count += 1;
                if self.shown.len() < 20 {
                    let index = match cols {
                        Some(n) => format!("[{}][{}]", i / n, i % n),
                        None => format!("[{i}]"),
                    };
                    self.shown.push(format!(
                        "{} state {state} {quantity}{index}: ours {a:e}, Pinocchio {b:e} \
                         (|diff| = {diff:e} > {tol:e} = max({REL:e} · {scale:e}, {ABS:e}))",
                        self.robot
                    ));
                }
            }
        }
    }
}

fn check_robot(robot: &str, path: &Path, reference: &Reference) -> Comparison {
    let model = model(robot);
    let n = model.nq();
    let file = path.display().to_string();
    assert_eq!(
        model.gravity.to_array(),
        reference.gravity,
        "{file}: Pinocchio's gravity differs from our model's"
    );
    let mut data = Data::new(&model);
    let mut c = Comparison {
        robot: robot.to_string(),
        worst: BTreeMap::new(),
        count: 0,
        shown: Vec::new(),
        matrix_states: 0,
    };
    for (k, s) in reference.states.iter().enumerate() {
        for (what, v) in [("q", &s.q), ("qd", &s.qd), ("qdd", &s.qdd), ("tau", &s.tau)] {
            assert_eq!(
                v.len(),
                n,
                "{file}: state {k}: {what} has {} entries, {robot} has {n} joints",
                v.len()
            );
        }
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
        assert_eq!(
            s.mass_matrix.is_some(),
            s.coriolis_matrix.is_some(),
            "{file}: state {k}: M and C come together"
        );
        if let (Some(mm), Some(cc)) = (&s.mass_matrix, &s.coriolis_matrix) {
            c.matrix_states += 1;
            let m_ref = flatten(&file, k, "mass_matrix", mm, n);
            let c_ref = flatten(&file, k, "coriolis_matrix", cc, n);
            let m = crba(&model, &mut data, &s.q).expect("crba");
            c.compare(k, "mass_matrix", Some(n), m, &m_ref);
            let cor = coriolis_matrix(&model, &mut data, &s.q, &s.qd).expect("Coriolis matrix");
            c.compare(k, "coriolis_matrix", Some(n), cor, &c_ref);
        }
        let tau = rnea(&model, &mut data, &s.q, &s.qd, &s.qdd).expect("rnea");
        c.compare(k, "rnea", None, tau, &s.rnea);
        let qdd = aba(&model, &mut data, &s.q, &s.qd, &s.tau).expect("aba");
        c.compare(k, "aba", None, qdd, &s.aba);
        let h = nonlinear_effects(&model, &mut data, &s.q, &s.qd).expect("nonlinear effects");
        c.compare(k, "nonlinear_effects", None, h, &s.nonlinear_effects);
        let g = generalized_gravity(&model, &mut data, &s.q).expect("generalized gravity");
        c.compare(k, "gravity", None, g, &s.gravity);
    }
    assert!(
        c.matrix_states >= 2,
        "{file}: only {} states carry M and C (need >= 2)",
        c.matrix_states
    );
    if c.count > c.shown.len() {
        c.shown
            .push(format!("{robot}: … {} mismatching entries in all", c.count));
    }
    c
}

#[test]
fn dynamics_match_pinocchio() {
    let refs = references();
    for (robot, _) in REQUIRED {
        assert!(
            refs.contains_key(robot),
            "fixtures/reference/dynamics-{robot}.json is missing (run fixtures/reference/generate_dynamics.py)"
        );
    }
    let mut failures = Vec::new();
    let mut overall: BTreeMap<&str, f64> = BTreeMap::new();
    for (robot, (path, reference)) in &refs {
        let min = REQUIRED
            .iter()
            .find(|(r, _)| r == robot)
            .map_or(MIN_STATES, |&(_, m)| m);
        assert!(
            reference.states.len() >= min,
            "{}: {} states, at least {min} expected",
            path.display(),
            reference.states.len()
        );
        let c = check_robot(robot, path, reference);
        let worst: Vec<String> = QUANTITIES
            .iter()
            .map(|q| {
                let w = c.worst.get(q).copied().unwrap_or(0.0);
                let o = overall.entry(q).or_insert(0.0);
                *o = o.max(w);
                format!("{q} {w:.1e}")
            })
            .collect();
        println!(
            "{robot}: {} states vs Pinocchio {}, max relative error: {}",
            reference.states.len(),
            reference.generator.pinocchio_version,
            worst.join(", ")
        );
        failures.extend(c.shown);
    }
    let overall: Vec<String> = QUANTITIES
        .iter()
        .map(|q| format!("{q} {:.1e}", overall[q]))
        .collect();
    println!("all robots: max relative error: {}", overall.join(", "));
    assert!(
        failures.is_empty(),
        "dynamics differ from Pinocchio by more than max({REL:e} relative, {ABS:e}):\n{}",
        failures.join("\n")
    );
}
