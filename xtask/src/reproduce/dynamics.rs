//! Experiment `dynamics` (SPEC E2 and §2.7): static torques over the 0 → 30° motion
//! (Figs. 4–5), agreement of the recursive algorithms with the global matrix form of
//! eqs. 38–39, and the errata of Chapter IV and of the Appendix equations.

use crate::figures::{Series, line_plot};
use crate::output::write_atomic;
use crate::reproduce::{Claim, Config, Erratum, Error, Outcome, verdict};
use modex_dynamics::{
    Data, GlobalForm, crba, generalized_gravity, rnea, rnea_without_gravity, static_torque_sweep,
};
use modex_kinematics::{JointKind, jacobian_body};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// Seed of the random states of the agreement check.
pub const SEED: u64 = 0;
/// Number of random states.
pub const STATES: usize = 200;

/// The figures the experiment draws (listed in its summary).
const FIGURES: [&str; 2] = [
    "fig4_static_torques_revolute.svg",
    "fig4_static_forces_prismatic.svg",
];

/// The dynamics experiment's result: the E2 static torques, the recursive algorithms against
/// the global matrix form, and the errata these numbers show.
#[derive(Clone, Debug, Serialize)]
pub struct StaticTorques {
    /// The spec's experiment and section ("E2", "2.7").
    pub spec: [&'static str; 2],
    /// The robot's name.
    pub robot: String,
    /// The seed of the random states.
    pub seed: u64,
    /// How many random states the agreement check uses.
    pub states: usize,
    /// τ at a = 30° per joint (N for prismatic joints, N·m for revolute ones).
    pub static_torque_at_30_deg: Vec<f64>,
    /// Whether |τ₃| exceeds every other revolute |τ_j| at every a > 0.
    pub joint3_largest_revolute_for_all_a: bool,
    /// The largest differences between the recursive algorithms and the global form.
    pub global_vs_recursive: GlobalVsRecursive,
    /// The eq. 39 C against Ṁ: the power identity and the (missing) skew-symmetry.
    pub eq39_coriolis: Eq39Coriolis,
    /// The errata, each with the number that shows it.
    pub errata: Vec<Erratum>,
    /// The figures drawn.
    pub figures: [&'static str; 2],
    /// The claims.
    pub claims: Vec<Claim>,
    /// The sweep behind Fig. 4 and `static_torques.csv` (not in the summary).
    #[serde(skip)]
    pub sweep: TorqueSweep,
}

/// max differences, recursive vs global form, over the random states.
#[derive(Clone, Debug, Serialize)]
pub struct GlobalVsRecursive {
    /// τ, relative to max |τ|.
    pub tau_rel: f64,
    /// M, relative to max |M_ij|.
    pub mass_matrix_rel: f64,
    /// φ, relative to max |φ|.
    pub gravity_rel: f64,
    /// J_t against the kinematic body Jacobian, absolute.
    pub tool_jacobian_abs: f64,
}

/// The eq. 39 C with N = Ṁ − 2C (Ṁ by central differences along q̇).
#[derive(Clone, Debug, Serialize)]
pub struct Eq39Coriolis {
    /// max |q̇ᵀ N q̇|: zero when the power identity holds.
    pub max_power_identity_residual: f64,
    /// max |N + Nᵀ|: zero only if N is skew-symmetric.
    pub max_abs_n_plus_nt: f64,
}

/// The quasi-static sweep: every revolute joint at a, prismatic joints at 0.
#[derive(Clone, Debug, Default)]
pub struct TorqueSweep {
    /// The angles a (deg).
    pub degrees: Vec<f64>,
    /// τ(a) per angle, one entry per joint.
    pub torques: Vec<Vec<f64>>,
    /// The robot's joints, in order.
    pub joints: Vec<SweepJoint>,
}

/// One joint's column of the sweep.
#[derive(Clone, Debug)]
pub struct SweepJoint {
    /// Its name in the robot description.
    pub name: String,
    /// Prismatic (a force in N) or revolute (a torque in N·m).
    pub kind: JointKind,
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn scale(a: &[f64]) -> f64 {
    a.iter().fold(1e-300_f64, |m, x| m.max(x.abs()))
}

/// Runs the experiment on the configuration's 7-DOF robot.
pub fn run(config: &Config) -> Result<StaticTorques, Error> {
    let model = &config.robot;
    let states = config.budget.pick(STATES, 20);
    let n = model.nq();
    // E2: all revolute joints at the same angle a, prismatic joints at 0.
    let degrees: Vec<f64> = (0..=30).map(f64::from).collect();
    let angles: Vec<f64> = degrees.iter().map(|d| d.to_radians()).collect();
    let sweep = static_torque_sweep(model, &angles, 0.0)?;
    let revolute: Vec<usize> = (0..n)
        .filter(|&i| model.joints[i].motion.kind() == JointKind::Revolute)
        .collect();
    let prismatic: Vec<usize> = (0..n)
        .filter(|&i| model.joints[i].motion.kind() == JointKind::Prismatic)
        .collect();
    let at30 = sweep.last().cloned().unwrap_or_default();
    // The angles a > 0 at which |τ₃| beats every other revolute joint: the claim needs all.
    let joint3_largest_at = sweep
        .iter()
        .skip(1)
        .filter(|t| {
            revolute
                .iter()
                .filter(|&&j| j != 2)
                .all(|&j| t[2].abs() > t[j].abs())
        })
        .count();
    let joint3_largest = joint3_largest_at == sweep.len().saturating_sub(1);

    // Recursive algorithms vs the global matrix form.
    let mut data = Data::new(model);
    let mut kin = model.create_data();
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let (mut d_tau, mut d_m, mut d_phi, mut d_jt, mut power, mut asym) =
        (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    for _ in 0..states {
        let u: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        let q = model.configuration_from_unit(&u);
        let qd: Vec<f64> = (0..n).map(|_| rng.random_range(-1.5..1.5)).collect();
        let qdd: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
        let g = GlobalForm::new(model, &q, &qd)?;
        let tau = rnea(model, &mut data, &q, &qd, &qdd)?.to_vec();
        d_tau = d_tau.max(
            max_abs_diff(
                &g.inverse_dynamics(&qd, &qdd, &modex_lie::Wrench::ZERO),
                &tau,
            ) / scale(&tau),
        );
        let m = crba(model, &mut data, &q)?.to_vec();
        let mg = g.mass_matrix();
        let mg: Vec<f64> = (0..n * n).map(|k| mg[(k / n, k % n)]).collect();
        d_m = d_m.max(max_abs_diff(&mg, &m) / scale(&m));
        let phi = generalized_gravity(model, &mut data, &q)?.to_vec();
        let pg = g.gravity();
        d_phi = d_phi
            .max(max_abs_diff(&(0..n).map(|i| pg[(i, 0)]).collect::<Vec<_>>(), &phi) / scale(&phi));
        let jt = g.tool_jacobian();
        let jb = jacobian_body(model, &mut kin, &q)?;
        for (c, col) in jb.iter().enumerate() {
            for (r, v) in col.to_vec6().0.iter().enumerate() {
                d_jt = d_jt.max((jt[(r, c)] - v).abs());
            }
        }
        // Power identity and non-skewness of the eq. 39 C (Ṁ by central differences).
        let h = 1e-6;
        let qp: Vec<f64> = q.iter().zip(&qd).map(|(q, v)| q + h * v).collect();
        let qm: Vec<f64> = q.iter().zip(&qd).map(|(q, v)| q - h * v).collect();
        let mp = crba(model, &mut data, &qp)?.to_vec();
        let mm = crba(model, &mut data, &qm)?.to_vec();
        let cg = g.coriolis_matrix();
        let nmat: Vec<f64> = (0..n * n)
            .map(|k| (mp[k] - mm[k]) / (2.0 * h) - 2.0 * cg[(k / n, k % n)])
            .collect();
        let p: f64 = (0..n)
            .map(|i| qd[i] * (0..n).map(|j| nmat[i * n + j] * qd[j]).sum::<f64>())
            .sum();
        power = power.max(p.abs());
        asym = asym.max(
            (0..n * n)
                .map(|k| (nmat[k] + nmat[(k % n) * n + k / n]).abs())
                .fold(0.0, f64::max),
        );
    }

    // Errata, shown numerically at a reference configuration.
    let q_ref: Vec<f64> = model
        .joints
        .iter()
        .map(|j| {
            if j.motion.kind() == JointKind::Revolute {
                0.5
            } else {
                0.01
            }
        })
        .collect();
    let zero = vec![0.0; n];
    let phi_ref = generalized_gravity(model, &mut data, &q_ref)?.to_vec();
    let phi_without = rnea_without_gravity(model, &mut data, &q_ref, &zero, &zero)?.to_vec();
    let m_ref = crba(model, &mut data, &q_ref)?.to_vec();
    let appendix_g: Vec<f64> = (0..n).map(|i| 9.81 * m_ref[i * n + i]).collect();
    // D2.13: a prismatic joint's screw has no angular part, so the printed (w_i, 0) is zero.
    let prismatic_w = prismatic
        .iter()
        .map(|&i| model.screws_space[i].w.length())
        .fold(0.0_f64, f64::max);
    let prismatic_v = prismatic
        .iter()
        .map(|&i| model.screws_space[i].v.length())
        .fold(f64::INFINITY, f64::min);
    let round4 = |v: &[f64]| {
        v.iter()
            .map(|x| (x * 1e4).round() / 1e4)
            .collect::<Vec<_>>()
    };
    let errata = vec![
        Erratum::new(
            "D2.15",
            "eqs. 35-37 initialisation",
            "V0 = 0, dV0 = 0",
            "dV0 = (0, -g)",
            format!(
                "with dV0 = 0 the gravity term vanishes (max |phi| = {:.1e}) while the true phi has max |phi| = {:.4} at q_ref",
                phi_without.iter().fold(0.0_f64, |m, x| m.max(x.abs())),
                scale(&phi_ref)
            ),
        ),
        Erratum::new(
            "D2.13",
            "joint screws S_i",
            "S_i = (w_i, 0) for every joint",
            "prismatic S_i = (0, v_i)",
            format!(
                "the model's prismatic joints {} have screws with max |w_i| = {prismatic_w:.1e} and min |v_i| = {prismatic_v:.3}: the printed (w_i, 0) would be zero for them, they need a linear screw; the model uses (v, 0) in (v, w) order and the reference comparison with Pinocchio holds",
                prismatic
                    .iter()
                    .map(|i| (i + 1).to_string())
                    .collect::<Vec<_>>()
                    .join(" and ")
            ),
        ),
        Erratum::new(
            "D2.16",
            "eq. 37",
            "Ad*_{f^-1_{i+1,i}}, tau_i = S_i^T F",
            "Ad*_{f^-1_{i,i+1}} F_{i+1}, tau_i = S_i^T F_i",
            format!(
                "recursive tau equals the global form to {d_tau:.1e} (relative) over {states} states"
            ),
        ),
        Erratum::new(
            "D2.17",
            "eq. 38",
            "dV = G S dV + ...",
            "dV = G S qdd + G ad_{S qd} Gamma V + G P0 dV0",
            format!(
                "global M equals CRBA to {d_m:.1e}, global phi equals RNEA(q,0,0) to {d_phi:.1e}"
            ),
        ),
        Erratum::new(
            "D2.18",
            "eq. 39 J_t",
            "J_t = P_t G S",
            "J_t = P_t^T G S, the tool's body Jacobian",
            format!("equals the kinematic body Jacobian to {d_jt:.1e}"),
        ),
        Erratum::new(
            "Appendix G(q)",
            "Appendix",
            "G(q) = [g m11 ... g m77]^T",
            "phi(q) = RNEA(q, 0, 0)",
            format!(
                "at q_ref the printed vector is {:?}, the gravity torques are {:?}",
                round4(&appendix_g),
                round4(&phi_ref)
            ),
        ),
        Erratum::new(
            "eq. 39 C",
            "C(q, qd) of eq. 39",
            "(used as the Coriolis matrix)",
            "power identity holds, skew-symmetry does not",
            format!(
                "max |qd^T (Mdot - 2C) qd| = {power:.1e}, but max |N + N^T| = {asym:.3}; use the Christoffel C for passivity"
            ),
        ),
    ];
    let claims = vec![
        Claim::new(
            "E2-joint3",
            "joint 3 supports the largest static torque of all joints (Fig. 4)",
            verdict::under_assumptions_if(joint3_largest),
            format!(
                "upright arm, SPEC 1.4 masses, all revolute joints 0 -> 30 deg: |tau3| is the largest revolute torque at {joint3_largest_at}/{} angles a > 0 (tau3(30 deg) = {:.4} N m); prismatic forces ({:.2} N, {:.2} N) are not comparable",
                sweep.len().saturating_sub(1),
                at30.get(2).copied().unwrap_or(f64::NAN),
                at30.first().copied().unwrap_or(f64::NAN),
                at30.get(3).copied().unwrap_or(f64::NAN)
            ),
        ),
        Claim::new(
            "eq38-39",
            "the global matrix form (eqs. 38-39) gives the equations of motion",
            // With the corrections D2.15-D2.18 (the stated assumptions) it must agree with the
            // recursive algorithms to rounding.
            verdict::under_assumptions_if(d_tau.max(d_m).max(d_phi).max(d_jt) <= 1e-9),
            format!(
                "after the corrections D2.15-D2.18: agreement with the recursive algorithms to {:.1e} (tau), {d_m:.1e} (M), {d_phi:.1e} (phi), {d_jt:.1e} (J_t)",
                d_tau
            ),
        ),
    ];
    Ok(StaticTorques {
        spec: ["E2", "2.7"],
        robot: model.name.clone(),
        seed: SEED,
        states,
        static_torque_at_30_deg: at30,
        joint3_largest_revolute_for_all_a: joint3_largest,
        global_vs_recursive: GlobalVsRecursive {
            tau_rel: d_tau,
            mass_matrix_rel: d_m,
            gravity_rel: d_phi,
            tool_jacobian_abs: d_jt,
        },
        eq39_coriolis: Eq39Coriolis {
            max_power_identity_residual: power,
            max_abs_n_plus_nt: asym,
        },
        errata,
        figures: FIGURES,
        claims,
        sweep: TorqueSweep {
            degrees,
            torques: sweep,
            joints: model
                .joints
                .iter()
                .map(|j| SweepJoint {
                    name: j.name.clone(),
                    kind: j.motion.kind(),
                })
                .collect(),
        },
    })
}

impl Outcome for StaticTorques {
    const NAME: &'static str = "dynamics";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        write_atomic(&dir.join("static_torques.csv"), self.csv().as_bytes())?;
        let series = |kind: JointKind| -> Vec<Series> {
            let s = &self.sweep;
            s.joints
                .iter()
                .enumerate()
                .filter(|(_, j)| j.kind == kind)
                .map(|(i, j)| Series {
                    label: format!("joint {} ({})", i + 1, j.name),
                    points: s
                        .degrees
                        .iter()
                        .zip(&s.torques)
                        .map(|(d, t)| (*d, t[i]))
                        .collect(),
                })
                .collect()
        };
        line_plot(
            &dir.join(FIGURES[0]),
            "Fig. 4: static torques, all revolute joints 0 -> 30 deg",
            "joint angle a (deg)",
            "torque (N m)",
            &series(JointKind::Revolute),
        )?;
        line_plot(
            &dir.join(FIGURES[1]),
            "Fig. 4 (prismatic joints): static forces",
            "joint angle a (deg)",
            "force (N)",
            &series(JointKind::Prismatic),
        )?;
        write_atomic(&dir.join("report.md"), self.report().as_bytes())
    }
}

impl StaticTorques {
    /// `static_torques.csv`: τ(a) of every joint at every angle, to full precision.
    fn csv(&self) -> String {
        let mut csv = String::from("angle_deg");
        for j in &self.sweep.joints {
            let unit = if j.kind == JointKind::Prismatic {
                "N"
            } else {
                "Nm"
            };
            let _ = write!(csv, ",tau_{}_{unit}", j.name);
        }
        csv.push('\n');
        for (d, tau) in self.sweep.degrees.iter().zip(&self.sweep.torques) {
            let _ = write!(csv, "{d}");
            for t in tau {
                let _ = write!(csv, ",{t:.17e}");
            }
            csv.push('\n');
        }
        csv
    }

    /// `report.md`.
    fn report(&self) -> String {
        let GlobalVsRecursive {
            tau_rel: d_tau,
            mass_matrix_rel: d_m,
            gravity_rel: d_phi,
            tool_jacobian_abs: d_jt,
        } = self.global_vs_recursive;
        let (power, asym) = (
            self.eq39_coriolis.max_power_identity_residual,
            self.eq39_coriolis.max_abs_n_plus_nt,
        );
        let mut md = String::new();
        let _ = writeln!(
            md,
            "# Dynamics — static torques (E2) and the global matrix form (eqs. 38–39)\n"
        );
        let _ = writeln!(
            md,
            "## E2: all revolute joints 0 → 30°\n\n| joint | τ at 30° |\n|---|---|"
        );
        for (j, t) in self.sweep.joints.iter().zip(&self.static_torque_at_30_deg) {
            let unit = if j.kind == JointKind::Prismatic {
                "N"
            } else {
                "N·m"
            };
            let _ = writeln!(md, "| {} | {t:.4} {unit} |", j.name);
        }
        let _ = writeln!(
            md,
            "\n![revolute](fig4_static_torques_revolute.svg)\n\n## Recursive vs global form ({} states, seed {})\n",
            self.states, self.seed
        );
        let _ = writeln!(
            md,
            "| quantity | max difference |\n|---|---|\n| τ (relative) | {d_tau:.2e} |\n| M (relative) | {d_m:.2e} |\n| φ (relative) | {d_phi:.2e} |\n| J_t (absolute) | {d_jt:.2e} |"
        );
        let _ = writeln!(
            md,
            "\nEq. 39's C: max |q̇ᵀ(Ṁ − 2C)q̇| = {power:.2e}, max |N + Nᵀ| = {asym:.3} (not skew).\n\n## Errata\n"
        );
        for x in &self.errata {
            let _ = writeln!(
                md,
                "- **{}** ({}): printed `{}`, corrected `{}` — {}",
                x.id, x.equation, x.printed, x.corrected, x.evidence
            );
        }
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{Budget, Verdict};

    /// E2 and §2.7 on the quick budget: the SPEC §4 check 32 regression (τ₃(30°) = −0.537 N m
    /// ±1 %, |τ₃| the largest revolute torque at every a > 0), checks 23, 29 and 30 (the global
    /// form agrees with RNEA, CRBA and the body Jacobian; the power identity holds while Ṁ − 2C
    /// is not skew), and verdicts that follow those numbers.
    #[test]
    fn e2_joint3_carries_the_largest_revolute_torque_and_the_global_form_agrees() {
        let r = run(&Config::new(Budget::Quick).unwrap()).unwrap();
        let tau3 = r.static_torque_at_30_deg[2];
        assert!((tau3 / -0.537 - 1.0).abs() <= 0.01, "tau3(30 deg) = {tau3}");
        // SPEC E2 reference: 15.70 N and 6.80 N on the prismatic joints.
        assert!((r.static_torque_at_30_deg[0] - 15.70).abs() < 0.005);
        assert!((r.static_torque_at_30_deg[3] - 6.80).abs() < 0.005);
        assert!(r.joint3_largest_revolute_for_all_a);
        for (d, t) in r.sweep.degrees.iter().zip(&r.sweep.torques).skip(1) {
            for j in [1, 4, 5, 6] {
                assert!(t[2].abs() > t[j].abs(), "a = {d} deg, joint {}", j + 1);
            }
        }
        let g = &r.global_vs_recursive;
        assert!(g.tau_rel <= 1e-10, "{}", g.tau_rel);
        assert!(g.mass_matrix_rel <= 1e-10 && g.gravity_rel <= 1e-10);
        assert!(g.tool_jacobian_abs <= 1e-12, "{}", g.tool_jacobian_abs);
        assert!(r.eq39_coriolis.max_power_identity_residual <= 1e-8);
        assert!(r.eq39_coriolis.max_abs_n_plus_nt > 1e-6);
        let claim = |id: &str| r.claims.iter().find(|c| c.id == id).unwrap().verdict;
        assert_eq!(
            claim("E2-joint3"),
            verdict::under_assumptions_if(r.joint3_largest_revolute_for_all_a)
        );
        assert_eq!(claim("E2-joint3"), Verdict::UnderAssumptions);
        // Agreement to rounding (≤ 1e-9, the claim's threshold) is what the verdict needs.
        assert_eq!(claim("eq38-39"), Verdict::UnderAssumptions);
        // D2.13's evidence names the prismatic joints it found in the model.
        let d213 = r.errata.iter().find(|e| e.id == "D2.13").unwrap();
        assert!(
            d213.evidence.contains("joints 1 and 4"),
            "{}",
            d213.evidence
        );
    }
}
