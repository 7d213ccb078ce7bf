//! Rigid-body dynamics against Pinocchio: every `fixtures/reference/dynamics-<robot>.json`
//! (written by `fixtures/reference/generate_dynamics.py` from our URDF export) holds seeded
//! random states (q, q̇, q̈, τ) with Pinocchio's mass matrix (CRBA), inverse dynamics (RNEA),
//! forward dynamics (ABA), nonlinear effects, generalized gravity and Coriolis matrix. Ours must
//! agree in every entry to REL = 2e-11 relative to the largest |entry| of the reference quantity
//! in that state, with an absolute floor of 1e-12: |ours − Pinocchio| ≤ max(REL·scale, ABS).
//!
//! Every `derivatives-<robot>.json` (from `generate_derivatives.py`) holds Pinocchio's
//! `computeRNEADerivatives`, `computeABADerivatives`, `computeMinverse` and
//! `computeGeneralizedGravityDerivatives` for seeded states of the fixture robots, hyper-10,
//! hyper-33 and three random robots (their robot files stored in the JSON); ours must agree in
//! the same sense to [`REL_INVERSE_DERIVATIVES`] (∂τ/∂q, ∂τ/∂q̇, ∂g/∂q) and to
//! [`FORWARD_DERIVATIVES_PER_COND`]·ε·cond(M) (∂q̈/∂q, ∂q̈/∂q̇, M⁻¹).

use modex_dynamics::{
    Data, aba, aba_derivatives, coriolis_matrix, crba, generalized_gravity, gravity_derivative,
    minverse, nonlinear_effects, rnea, rnea_derivatives,
};
use modex_kinematics::Model;
use serde::Deserialize;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// 100 × the worst relative difference measured over every robot and state (2.2e-13, ABA on
/// hyper-100; every other quantity ≤ 8.1e-15).
const REL: f64 = 2e-11;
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

/// Tolerance of ∂τ/∂q, ∂τ/∂q̇ and ∂g/∂q, relative as REL: 100 × the worst relative error
/// measured against Pinocchio 4.1.0 on the reference states, 5.1e-15 (∂τ/∂q̇, 7-DOF).
const REL_INVERSE_DERIVATIVES: f64 = 5e-13;
/// Forward dynamics (∂q̈/∂q, ∂q̈/∂q̇, M⁻¹) solve with M, so two exact-to-rounding
/// implementations differ by up to ε·cond(M) (cond(M) reaches 6e7 on hyper-33, whose ∂q̈/∂q
/// differ by 2.9e-10 relative while its ∂τ/∂q agree to 3e-15). Their tolerance is this factor
/// times ε·cond(M) of the state (with the ABS floor): 100 × the worst measured ratio, 0.21
/// (∂q̈/∂q, jpl-serpentine: 2.9e-13 relative; hyper-33 0.03, the 7-DOF 0.01).
const FORWARD_DERIVATIVES_PER_COND: f64 = 21.0;
/// The robots that must have a derivatives file, with the least number of states each.
const REQUIRED_DERIVATIVES: [(&str, usize); 9] = [
    ("dissertation-7dof", 10),
    ("single-link-3dof", 10),
    ("jpl-serpentine", 10),
    ("rigid-1dof", 10),
    ("hyper-10", 5),
    ("hyper-33", 2),
    ("random-1", 5),
    ("random-2", 5),
    ("random-3", 5),
];
/// The compared derivatives, in report order.
const DERIVATIVES: [&str; 6] = [
    "rnea_dq",
    "rnea_dqd",
    "gravity_dq",
    "aba_dq",
    "aba_dqd",
    "minverse",
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DerivativeReference {
    robot: String,
    generator: Generator,
    gravity: [f64; 3],
    /// The robot file of a random robot (`random-<k>`), drawn by the script from the ranges of
    /// the property strategies; absent for fixture robots and hyper chains.
    #[serde(default)]
    robot_file: Option<String>,
    states: Vec<DerivativeState>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DerivativeState {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
    rnea_dq: Vec<Vec<f64>>,
    rnea_dqd: Vec<Vec<f64>>,
    gravity_dq: Vec<Vec<f64>>,
    aba_dq: Vec<Vec<f64>>,
    aba_dqd: Vec<Vec<f64>>,
    minverse: Vec<Vec<f64>>,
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

/// The reference files `<prefix><robot>.json`, by robot name; `robot` reads the file's own
/// robot field, which must match its name.
fn reference_files<T: DeserializeOwned>(
    prefix: &str,
    robot: impl Fn(&T) -> &str,
) -> BTreeMap<String, (PathBuf, T)> {
    let dir = fixtures().join("reference");
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("directory entry").path();
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let Some(name_robot) = name
            .strip_prefix(prefix)
            .and_then(|n| n.strip_suffix(".json"))
        else {
            continue;
        };
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let reference: T = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(robot(&reference), name_robot, "{name}: robot field");
        out.insert(name_robot.to_string(), (path, reference));
    }
    out
}

/// The dynamics reference files, by robot name.
fn references() -> BTreeMap<String, (PathBuf, Reference)> {
    reference_files("dynamics-", |r: &Reference| &r.robot)
}

/// The state's vectors have one entry per joint and q lies inside our joint limits.
fn check_state(file: &str, k: usize, model: &Model, vectors: [(&str, &[f64]); 4]) {
    let n = model.nq();
    for (what, v) in vectors {
        assert_eq!(
            v.len(),
            n,
            "{file}: state {k}: {what} has {} entries, {} has {n} joints",
            v.len(),
            model.name
        );
    }
    for (j, (&q, joint)) in vectors[0].1.iter().zip(&model.joints).enumerate() {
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
    /// The relative tolerance of the next comparisons.
    rel: f64,
    /// max |ours − Pinocchio| / tolerance per quantity (≤ 1 passes).
    fraction: BTreeMap<&'static str, f64>,
    /// max |ours − Pinocchio| / max(scale, ABS / rel) per quantity (≤ rel passes).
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
        let rel = self.rel;
        let scale = pinocchio.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let tol = (rel * scale).max(ABS);
        let worst = self.worst.entry(quantity).or_insert(0.0);
        let fraction = self.fraction.entry(quantity).or_insert(0.0);
        for (i, (&a, &b)) in ours.iter().zip(pinocchio).enumerate() {
            let diff = (a - b).abs();
            if diff.is_finite() {
                *worst = worst.max(diff / (tol / rel));
                *fraction = fraction.max(diff / tol);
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
                         (|diff| = {diff:e} > {tol:e} = max({rel:e} · {scale:e}, {ABS:e}))",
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
        rel: REL,
        fraction: BTreeMap::new(),
        worst: BTreeMap::new(),
        count: 0,
        shown: Vec::new(),
        matrix_states: 0,
    };
    for (k, s) in reference.states.iter().enumerate() {
        let vectors = [
            ("q", &s.q[..]),
            ("qd", &s.qd),
            ("qdd", &s.qdd),
            ("tau", &s.tau),
        ];
        check_state(&file, k, &model, vectors);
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

fn check_derivatives(robot: &str, path: &Path, reference: &DerivativeReference) -> Comparison {
    let model = match &reference.robot_file {
        Some(text) => {
            let loaded = modex_kinematics::parse_robot_str(text, robot)
                .unwrap_or_else(|e| panic!("{}: robot_file: {e}", path.display()));
            Model::from_description(&loaded.description)
                .unwrap_or_else(|e| panic!("{}: robot_file: {e}", path.display()))
        }
        None => model(robot),
    };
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
        rel: REL_INVERSE_DERIVATIVES,
        fraction: BTreeMap::new(),
        worst: BTreeMap::new(),
        count: 0,
        shown: Vec::new(),
        matrix_states: reference.states.len(),
    };
    for (k, s) in reference.states.iter().enumerate() {
        let vectors = [
            ("q", &s.q[..]),
            ("qd", &s.qd),
            ("qdd", &s.qdd),
            ("tau", &s.tau),
        ];
        check_state(&file, k, &model, vectors);
        let pin = |what, rows| flatten(&file, k, what, rows, n);
        c.rel = REL_INVERSE_DERIVATIVES;
        let (dq, dqd) = rnea_derivatives(&model, &mut data, &s.q, &s.qd, &s.qdd).expect("rnea");
        c.compare(k, "rnea_dq", Some(n), dq, &pin("rnea_dq", &s.rnea_dq));
        c.compare(k, "rnea_dqd", Some(n), dqd, &pin("rnea_dqd", &s.rnea_dqd));
        let g = gravity_derivative(&model, &mut data, &s.q).expect("gravity derivative");
        c.compare(
            k,
            "gravity_dq",
            Some(n),
            g,
            &pin("gravity_dq", &s.gravity_dq),
        );
        let m = crba(&model, &mut data, &s.q).expect("crba");
        let eigenvalues = faer::MatRef::from_row_major_slice(m, n, n)
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .expect("eigenvalues of M");
        c.rel = FORWARD_DERIVATIVES_PER_COND * f64::EPSILON * eigenvalues[n - 1] / eigenvalues[0];
        let m = minverse(&model, &mut data, &s.q).expect("minverse");
        c.compare(k, "minverse", Some(n), m, &pin("minverse", &s.minverse));
        let (dq, dqd, m) =
            aba_derivatives(&model, &mut data, &s.q, &s.qd, &s.tau).expect("aba derivatives");
        c.compare(k, "aba_dq", Some(n), dq, &pin("aba_dq", &s.aba_dq));
        c.compare(k, "aba_dqd", Some(n), dqd, &pin("aba_dqd", &s.aba_dqd));
        c.compare(k, "minverse", Some(n), m, &pin("minverse", &s.minverse));
    }
    if c.count > c.shown.len() {
        c.shown
            .push(format!("{robot}: … {} mismatching entries in all", c.count));
    }
    c
}

#[test]
fn derivatives_match_pinocchio() {
    let refs = reference_files("derivatives-", |r: &DerivativeReference| &r.robot);
    for (robot, _) in REQUIRED_DERIVATIVES {
        assert!(
            refs.contains_key(robot),
            "fixtures/reference/derivatives-{robot}.json is missing (run fixtures/reference/generate_derivatives.py)"
        );
    }
    let mut failures = Vec::new();
    let mut overall: BTreeMap<&str, f64> = BTreeMap::new();
    for (robot, (path, reference)) in &refs {
        let min = REQUIRED_DERIVATIVES
            .iter()
            .find(|(r, _)| r == robot)
            .map_or(1, |&(_, m)| m);
        assert!(
            reference.states.len() >= min,
            "{}: {} states, at least {min} expected",
            path.display(),
            reference.states.len()
        );
        let c = check_derivatives(robot, path, reference);
        let worst: Vec<String> = DERIVATIVES
            .iter()
            .map(|q| {
                let w = c.worst.get(q).copied().unwrap_or(0.0);
                let f = c.fraction.get(q).copied().unwrap_or(0.0);
                let o = overall.entry(q).or_insert(0.0);
                *o = o.max(w);
                format!("{q} {w:.1e} ({:.0} % of tol.)", 100.0 * f)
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
    let all: Vec<String> = DERIVATIVES
        .iter()
        .map(|q| format!("{q} {:.1e}", overall[q]))
        .collect();
    println!("all robots: max relative error: {}", all.join(", "));
    assert!(
        failures.is_empty(),
        "derivatives differ from Pinocchio by more than their tolerance:\n{}",
        failures.join("\n")
    );
}
