//! `cargo xtask eval`: FK, Jacobians, dynamics terms and their derivatives for given states, as
//! JSON. Missing `qd`, `qdd` and `tau` are taken as zero.

use modex_kinematics::jacobian::to_rows;
use modex_kinematics::{Model, forward_kinematics, jacobian_space};
use serde::Deserialize;
use serde_json::{Value, json};

/// One state of the input file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct State {
    /// Joint positions.
    pub q: Vec<f64>,
    /// Joint velocities (optional).
    pub qd: Option<Vec<f64>>,
    /// Joint accelerations (optional).
    pub qdd: Option<Vec<f64>>,
    /// Joint torques (optional).
    pub tau: Option<Vec<f64>>,
}

/// Parses the states file (`[{"q": [...], ...}, ...]`), naming the position of any error.
pub fn parse_states(text: &str, file: &str) -> Result<Vec<State>, String> {
    serde_json::from_str(text).map_err(|e| format!("{file}:{}:{}: {e}", e.line(), e.column()))
}

fn check(model: &Model, i: usize, what: &'static str, x: &Option<Vec<f64>>) -> Result<(), String> {
    if let Some(x) = x {
        model
            .check_joint_vector(what, x)
            .map_err(|e| format!("state {i}: {e}"))?;
    }
    Ok(())
}

/// Evaluates every state.
pub fn eval(model: &Model, states: &[State]) -> Result<Value, String> {
    let mut data = model.create_data();
    let mut dyn_data = modex_dynamics::Data::new(model);
    let mut out = Vec::with_capacity(states.len());
    for (i, s) in states.iter().enumerate() {
        model
            .check_joint_vector("q", &s.q)
            .map_err(|e| format!("state {i}: {e}"))?;
        check(model, i, "qd", &s.qd)?;
        check(model, i, "qdd", &s.qdd)?;
        check(model, i, "tau", &s.tau)?;
        let tool = *forward_kinematics(model, &mut data, &s.q).map_err(|e| e.to_string())?;
        let links: Vec<_> = data
            .world_from_joint
            .iter()
            .map(|g| g.to_homogeneous())
            .collect();
        let j = jacobian_space(model, &mut data, &s.q).map_err(|e| e.to_string())?;
        let j = to_rows(j);
        let n = model.nq();
        let zeros = vec![0.0; n];
        let qd = s.qd.as_deref().unwrap_or(&zeros);
        let qdd = s.qdd.as_deref().unwrap_or(&zeros);
        let tau = s.tau.as_deref().unwrap_or(&zeros);
        let d = &mut dyn_data;
        let err = |e: modex_dynamics::DynamicsError| format!("state {i}: {e}");
        let square = |m: &[f64]| m.chunks(n.max(1)).map(<[f64]>::to_vec).collect::<Vec<_>>();
        let mass = square(modex_dynamics::crba(model, d, &s.q).map_err(err)?);
        let rnea = modex_dynamics::rnea(model, d, &s.q, qd, qdd)
            .map_err(err)?
            .to_vec();
        let aba = modex_dynamics::aba(model, d, &s.q, qd, tau)
            .map_err(err)?
            .to_vec();
        let h = modex_dynamics::nonlinear_effects(model, d, &s.q, qd)
            .map_err(err)?
            .to_vec();
        let g = modex_dynamics::generalized_gravity(model, d, &s.q)
            .map_err(err)?
            .to_vec();
        let c = square(modex_dynamics::coriolis_matrix(model, d, &s.q, qd).map_err(err)?);
        let (rnea_dq, rnea_dqd) = modex_dynamics::rnea_derivatives(model, d, &s.q, qd, qdd)
            .map_err(err)
            .map(|(dq, dqd)| (square(dq), square(dqd)))?;
        let gravity_dq = square(modex_dynamics::gravity_derivative(model, d, &s.q).map_err(err)?);
        let (aba_dq, aba_dqd, minverse) = modex_dynamics::aba_derivatives(model, d, &s.q, qd, tau)
            .map_err(err)
            .map(|(dq, dqd, minv)| (square(dq), square(dqd), square(minv)))?;
        // A result that overflowed is an error naming it and the state, never a `null`
        // printed as if it were an answer.
        let tool_pose = tool.to_homogeneous();
        let flat = |m: &[Vec<f64>]| m.concat();
        let links_flat: Vec<f64> = links.iter().flatten().flatten().copied().collect();
        for (name, values) in [
            ("tool_pose", tool_pose.iter().flatten().copied().collect()),
            ("link_poses", links_flat),
            ("jacobian_space", flat(&j)),
            ("mass_matrix", flat(&mass)),
            ("rnea", rnea.clone()),
            ("aba", aba.clone()),
            ("nonlinear_effects", h.clone()),
            ("gravity", g.clone()),
            ("coriolis_matrix", flat(&c)),
            ("rnea_dq", flat(&rnea_dq)),
            ("rnea_dqd", flat(&rnea_dqd)),
            ("gravity_dq", flat(&gravity_dq)),
            ("aba_dq", flat(&aba_dq)),
            ("aba_dqd", flat(&aba_dqd)),
            ("minverse", flat(&minverse)),
        ] {
            if let Some((k, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(format!(
                    "state {i}: `{name}`[{k}] = {v} is not finite: the state overflows f64 in this algorithm (q = {:?}, qd = {:?}, qdd = {:?}, tau = {:?})",
                    s.q, qd, qdd, tau
                ));
            }
        }
        out.push(json!({
            "tool_pose": tool_pose,
            "link_poses": links,
            "jacobian_space": j,
            "mass_matrix": mass,
            "rnea": rnea,
            "aba": aba,
            "nonlinear_effects": h,
            "gravity": g,
            "coriolis_matrix": c,
            "rnea_dq": rnea_dq,
            "rnea_dqd": rnea_dqd,
            "gravity_dq": gravity_dq,
            "aba_dq": aba_dq,
            "aba_dqd": aba_dqd,
            "minverse": minverse,
        }));
    }
    Ok(Value::Array(out))
}
