//! Experiment E3 (SPEC §3): the kinematic tables of eqs. 10–16 — closed form vs PoE, the
//! Ad-based Jacobian vs the compact and explicit columns and finite differences, and the
//! printed entries and twists that are wrong.

use crate::output::write_atomic;
use crate::reproduce::{Claim, Config, Erratum, Error, Outcome, verdict};
use modex_kinematics::closed_form::{
    corrected_twists, eq11_printed_twists, eq13_entries, eq16_entries, fk_7dof,
    jacobian_space_compact,
};
use modex_kinematics::{Model, jacobian_space, tool_pose};
use modex_lie::{Twist, vee};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Samples and seed of E3.
pub const SAMPLES: usize = 1000;
/// The seed of E3's random configurations.
pub const SEED: u64 = 0;

/// E3's result: the largest disagreements between the kinematic forms, and each printed entry
/// and twist checked.
#[derive(Clone, Debug, Serialize)]
pub struct KinematicTables {
    /// The spec's experiment ("E3").
    pub spec: &'static str,
    /// The robot's name.
    pub robot: String,
    /// The seed of the random configurations.
    pub seed: u64,
    /// How many random in-limit configurations.
    pub samples: usize,
    /// max |PoE FK − closed form eq. 13 corrected| over the samples.
    pub max_abs_poe_minus_closed_form: f64,
    /// max ‖Ad-based J_s column − compact column‖.
    pub max_abs_adjoint_minus_compact_jacobian: f64,
    /// max relative ‖J_s column − central difference‖.
    pub max_rel_jacobian_minus_central_fd: f64,
    /// The central differences' step.
    pub fd_step: f64,
    /// Each printed entry of eqs. 13 and 16: max |printed − computed|.
    pub printed_entry_max_abs_error: BTreeMap<String, f64>,
    /// The printed entries that are wrong (error above 1e-12).
    pub printed_entries_wrong: Vec<String>,
    /// The printed entries that hold.
    pub printed_entries_correct: Vec<String>,
    /// max |FK T34 − printed T34 − (−2 l₆ s₃ c₅ s₆)|: the printed T34's missing term.
    pub t34_residual_of_minus_2_l6_s3_c5_s6: f64,
    /// The eq. 11 twists that differ from the ones reproducing the closed form.
    pub twists: Vec<TwistCheck>,
    /// The errata these numbers show.
    pub errata: Vec<Erratum>,
    /// E3's claims.
    pub claims: Vec<Claim>,
}

/// One printed eq. 11 twist against the corrected one.
#[derive(Clone, Debug, Serialize)]
pub struct TwistCheck {
    /// Its name (ξ₃, ξ₆, ξ₇).
    pub twist: String,
    /// As printed, (v, ω).
    pub printed: [f64; 6],
    /// The twist that reproduces the closed form, (v, ω).
    pub corrected: [f64; 6],
    /// The printed axis' point nearest the origin, ω × v (m).
    pub printed_axis_point_m: [f64; 3],
    /// The corrected axis' point nearest the origin (m).
    pub corrected_axis_point_m: [f64; 3],
    /// Whether the robot model's screw is the corrected twist.
    pub model_twist_equals_corrected: bool,
}

fn lengths(model: &Model) -> Result<[f64; 7], Error> {
    let l: Vec<f64> = model.joints.iter().map(|j| j.length).collect();
    l.try_into().map_err(|_| {
        Error::Input(format!(
            "E3 needs a 7-joint robot; `{}` has {}",
            model.name,
            model.nq()
        ))
    })
}

/// Runs E3 on the configuration's 7-DOF robot.
pub fn run(config: &Config) -> Result<KinematicTables, Error> {
    let model = &config.robot;
    let samples = config.budget.pick(SAMPLES, 100);
    let l = lengths(model)?;
    let mut data = model.create_data();
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let mut max_closed_form = 0.0_f64;
    let mut max_compact = 0.0_f64;
    let mut max_fd = 0.0_f64;
    let mut entry_err: BTreeMap<&str, f64> = BTreeMap::new();
    let mut t34_residual = 0.0_f64;
    let h = 1e-6;
    for _ in 0..samples {
        let u: Vec<f64> = (0..7).map(|_| rng.random::<f64>()).collect();
        let q = model.configuration_from_unit(&u);
        let q7: [f64; 7] = q.clone().try_into().map_err(|_| "7 joints")?;
        let g = tool_pose(model, &q)?;
        max_closed_form = max_closed_form.max(g.max_abs_diff(&fk_7dof(&l, &q7)));
        let j = jacobian_space(model, &mut data, &q)?.to_vec();
        for (a, b) in j.iter().zip(jacobian_space_compact(&l, &q7)) {
            max_compact = max_compact.max((*a - b).norm());
        }
        for (i, col) in j.iter().enumerate() {
            let mut qp = q.clone();
            qp[i] += h;
            let mut qm = q.clone();
            qm[i] -= h;
            let (gp, gm) = (tool_pose(model, &qp)?, tool_pose(model, &qm)?);
            let w_hat = (gp.rotation - gm.rotation) * (0.5 / h) * g.rotation.transpose();
            let v = (gp.translation - gm.translation) * (0.5 / h) - w_hat * g.translation;
            let fd = Twist::new(v, vee(w_hat));
            max_fd = max_fd.max((fd - *col).norm() / col.norm().max(1.0));
        }
        let hom = g.to_homogeneous();
        for (name, printed, _) in eq13_entries(&l, &q7) {
            let (r, c) = (
                (name.as_bytes()[1] - b'1') as usize,
                (name.as_bytes()[2] - b'1') as usize,
            );
            let e = entry_err.entry(name).or_insert(0.0);
            *e = e.max((printed - hom[r][c]).abs());
            if name == "T34" {
                let expected = -2.0 * l[5] * q[2].sin() * q[4].cos() * q[5].sin();
                t34_residual = t34_residual.max((hom[r][c] - printed - expected).abs());
            }
        }
        for (name, printed, _) in eq16_entries(&l, &q7) {
            let (r, c) = (
                (name.as_bytes()[1] - b'1') as usize,
                (name.as_bytes()[2] - b'1') as usize,
            );
            let e = entry_err.entry(name).or_insert(0.0);
            *e = e.max((printed - j[c].to_vec6()[r]).abs());
        }
    }
    let tol = 1e-12;
    let wrong: Vec<&str> = entry_err
        .iter()
        .filter(|(_, e)| **e > tol)
        .map(|(n, _)| *n)
        .collect();
    let right: Vec<&str> = entry_err
        .iter()
        .filter(|(_, e)| **e <= tol)
        .map(|(n, _)| *n)
        .collect();
    let corrected = corrected_twists(&l);
    let twists: Vec<TwistCheck> = eq11_printed_twists(&l)
        .iter()
        .zip([2usize, 5, 6])
        .map(|((name, p), i)| {
            let c = corrected[i];
            TwistCheck {
                twist: (*name).to_string(),
                printed: p.to_vec6().0,
                corrected: c.to_vec6().0,
                printed_axis_point_m: p.w.cross(p.v).to_array(),
                corrected_axis_point_m: c.w.cross(c.v).to_array(),
                model_twist_equals_corrected: (model.screws_space[i] - c).norm() < 1e-15,
            }
        })
        .collect();
    // The printed twists hold if each equals the one that reproduces the closed form.
    let printed_twists_hold = eq11_printed_twists(&l)
        .iter()
        .zip([2usize, 5, 6])
        .all(|((_, p), i)| (*p - corrected[i]).norm() < 1e-12);
    let claims = vec![
        Claim::new(
            "E3-eq13",
            "eq. 13 (closed-form FK) as printed",
            verdict::reproduced_if(!wrong.iter().any(|n| n.starts_with('T'))),
            format!(
                "entries T32 and T34 differ from the PoE FK (max |printed - FK| = {:.3e}, {:.3e}); FK - printed T34 = -2 l6 s3 c5 s6 to {:.1e}",
                entry_err.get("T32").copied().unwrap_or(0.0),
                entry_err.get("T34").copied().unwrap_or(0.0),
                t34_residual
            ),
        ),
        Claim::new(
            "E3-eq16",
            "eq. 16 (spatial Jacobian) as printed",
            verdict::reproduced_if(!wrong.iter().any(|n| n.starts_with('J'))),
            format!(
                "wrong entries: {}",
                wrong
                    .iter()
                    .filter(|n| n.starts_with('J'))
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ),
        Claim::new(
            "E3-eq11",
            "eq. 11 twists as printed",
            verdict::reproduced_if(printed_twists_hold),
            twists
                .iter()
                .filter(|t| t.printed != t.corrected)
                .map(|t| {
                    format!(
                        "{} printed (v, w) = {:?}, the one reproducing eq. 13 = {:?}",
                        t.twist, t.printed, t.corrected
                    )
                })
                .collect::<Vec<_>>()
                .join("; "),
        ),
    ];
    // The errata (SPEC Appendix B), each with the number that shows it.
    let mut errata: Vec<Erratum> = wrong
        .iter()
        .map(|n| Erratum {
            id: if n.starts_with('T') { "D2.2" } else { "D2.4" }.to_string(),
            equation: format!("eq. {} entry {n}", if n.starts_with('T') { 13 } else { 16 }),
            printed: "as printed".to_string(),
            corrected: "the PoE / Ad-based value (SPEC §2.2, §2.3)".to_string(),
            evidence: format!(
                "max |printed − computed| = {:.3e} over {samples} random states",
                entry_err.get(n).copied().unwrap_or(0.0)
            ),
        })
        .collect();
    for t in &twists {
        if t.printed != t.corrected {
            errata.push(Erratum {
                id: "D2.1".to_string(),
                equation: format!("eq. 11 twist {}", t.twist),
                printed: format!("{:?}", t.printed),
                corrected: format!("{:?}", t.corrected),
                evidence: format!(
                    "printed axis point {:?} m, corrected {:?} m (on the z axis at h_i)",
                    t.printed_axis_point_m, t.corrected_axis_point_m
                ),
            });
        }
    }
    Ok(KinematicTables {
        spec: "E3",
        robot: model.name.clone(),
        seed: SEED,
        samples,
        max_abs_poe_minus_closed_form: max_closed_form,
        max_abs_adjoint_minus_compact_jacobian: max_compact,
        max_rel_jacobian_minus_central_fd: max_fd,
        fd_step: h,
        printed_entry_max_abs_error: entry_err
            .iter()
            .map(|(n, e)| ((*n).to_string(), *e))
            .collect(),
        printed_entries_wrong: wrong.iter().map(|n| (*n).to_string()).collect(),
        printed_entries_correct: right.iter().map(|n| (*n).to_string()).collect(),
        t34_residual_of_minus_2_l6_s3_c5_s6: t34_residual,
        twists,
        errata,
        claims,
    })
}

impl Outcome for KinematicTables {
    const NAME: &'static str = "kinematics";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        write_atomic(&dir.join("report.md"), self.report().as_bytes())
    }
}

impl KinematicTables {
    /// `report.md`.
    fn report(&self) -> String {
        let (samples, h) = (self.samples, self.fd_step);
        let mut md = String::new();
        let _ = writeln!(md, "# E3 — kinematic tables (eqs. 10–16)\n");
        let _ = writeln!(
            md,
            "Robot `{}`, {samples} random in-limit configurations, seed {}.\n",
            self.robot, self.seed
        );
        let _ = writeln!(md, "| check | max error |\n|---|---|");
        let _ = writeln!(
            md,
            "| PoE vs closed form (§2.2) | {:.3e} |",
            self.max_abs_poe_minus_closed_form
        );
        let _ = writeln!(
            md,
            "| Ad-based J_s vs compact columns (§2.3) | {:.3e} |",
            self.max_abs_adjoint_minus_compact_jacobian
        );
        let _ = writeln!(
            md,
            "| J_s vs central differences (h = {h:e}, relative) | {:.3e} |",
            self.max_rel_jacobian_minus_central_fd
        );
        let _ = writeln!(
            md,
            "\n## Printed entries\n\n| entry | max abs(printed − computed) | verdict |\n|---|---|---|"
        );
        for (n, e) in &self.printed_entry_max_abs_error {
            let wrong = self.printed_entries_wrong.contains(n);
            let _ = writeln!(
                md,
                "| {n} | {e:.3e} | {} |",
                if wrong { "**wrong**" } else { "correct" }
            );
        }
        let _ = writeln!(
            md,
            "\nFK − printed T34 = −2 l₆ s₃ c₅ s₆ holds to {:.1e}.\n",
            self.t34_residual_of_minus_2_l6_s3_c5_s6
        );
        let _ = writeln!(
            md,
            "## Claims\n\n| claim | verdict | evidence |\n|---|---|---|"
        );
        for c in &self.claims {
            let _ = writeln!(md, "| {} | {} | {} |", c.statement, c.verdict, c.evidence);
        }
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{Budget, Verdict};

    /// E3's numbers: the PoE, closed-form and Ad-based forms agree to rounding, the Jacobian
    /// matches central differences, and exactly the SPEC's errata are found.
    #[test]
    fn e3_finds_the_errata_and_the_forms_agree() {
        let r = run(&Config::new(Budget::Quick).unwrap()).unwrap();
        assert!(
            r.max_abs_poe_minus_closed_form < 1e-12,
            "{}",
            r.max_abs_poe_minus_closed_form
        );
        assert!(r.max_abs_adjoint_minus_compact_jacobian < 1e-12);
        assert!(r.max_rel_jacobian_minus_central_fd < 1e-6);
        for entry in ["T32", "T34"] {
            assert!(
                r.printed_entries_wrong.iter().any(|e| e == entry),
                "{entry}"
            );
        }
        assert!(r.t34_residual_of_minus_2_l6_s3_c5_s6 < 1e-12);
        assert!(r.twists.iter().all(|t| t.model_twist_equals_corrected));
        assert!(r.claims.iter().all(|c| c.verdict == Verdict::NotReproduced));
        assert_eq!(
            r.errata.len(),
            r.printed_entries_wrong.len()
                + r.twists.iter().filter(|t| t.printed != t.corrected).count()
        );
    }
}
