//! Experiment `manipulability` (SPEC E5, §2.5): the velocity-scaled manipulability ellipsoids
//! and condition numbers at the configuration q* of eqs. 28–30, for the spatial Jacobian (the
//! paper's) and the tip Jacobian, in mm (the paper's unit) and m (the units guard), next to the
//! printed numbers.

use crate::figures::{Panel, Series, panels};
use crate::output::write_atomic;
use crate::reproduce::{Claim, Config, Erratum, Error, Outcome, verdict};
use modex_kinematics::analysis::manipulability::{
    Ellipsoid, LengthUnit, Manipulability, manipulability,
};
use modex_kinematics::{JointKind, jacobian_space, jacobian_tip};
use serde::Serialize;
use std::f64::consts::{FRAC_PI_4, PI};
use std::fmt::Write as _;
use std::path::Path;

/// q* (SPEC §2.5): the vector printed as "[θ₁,max … θ₇,max]", prismatic entries read as mm.
pub const Q_STAR: [f64; 7] = [
    0.39e-3,
    PI / 8.0,
    PI / 6.0,
    0.39e-3,
    PI / 8.0,
    PI / 6.0,
    PI / 8.0,
];
/// R = (π/4) I: rad/s for revolute joints, mm/s (in mm units) for prismatic ones.
pub const QD_MAX: f64 = FRAC_PI_4;
/// Eq. 28 as printed: coefficients of X², Y², Z² (mm⁻² s²).
pub const PAPER_TRANSLATIONAL: [f64; 3] = [8.00e-5, 1.99e-5, 1.0e-3];
/// Eq. 29 as printed: coefficients of θ_X², θ_Y², θ_Z² (rad⁻² s²).
pub const PAPER_ROTATIONAL: [f64; 3] = [1.0822, 0.5564, 0.6506];
/// Eq. 30 as printed (it is 1/κ, SPEC D2.7).
pub const PAPER_INVERSE_CONDITION: f64 = 1.5e-5;

/// E5's result: the ellipsoids and condition numbers of both Jacobians in both units, next
/// to the printed eqs. 28–30.
#[derive(Clone, Debug, Serialize)]
pub struct ManipulabilityStudy {
    /// E5 is deterministic: no seed.
    pub seed: Option<u64>,
    /// The configuration of eqs. 28–30.
    pub q_star: [f64; 7],
    /// The joint-rate limit R = QD_MAX·I.
    pub qd_max: f64,
    /// The printed numbers.
    pub paper: PrintedManipulability,
    /// One entry per Jacobian (spatial, tip) and unit (mm, m).
    pub results: Vec<JacobianManipulability>,
    /// SPEC check 50: κ of the translational block in both units.
    pub units_guard: UnitsGuard,
    /// The errata these numbers show.
    pub errata: Vec<Erratum>,
    /// E5's claims.
    pub claims: Vec<Claim>,
}

/// Eqs. 28–30 as printed.
#[derive(Clone, Debug, Serialize)]
pub struct PrintedManipulability {
    /// Eq. 28's coefficients of X², Y², Z².
    pub translational: [f64; 3],
    /// Eq. 29's coefficients of θ_X², θ_Y², θ_Z².
    pub rotational: [f64; 3],
    /// Eq. 30's value (1/κ).
    pub inverse_condition_number: f64,
}

/// The manipulability of one Jacobian in one unit.
#[derive(Clone, Debug, Serialize)]
pub struct JacobianManipulability {
    /// "spatial" or "tip".
    pub jacobian: &'static str,
    /// The length unit of the scaled Jacobian.
    pub unit: LengthUnit,
    /// Its ellipsoids and condition numbers.
    pub result: Manipulability,
}

/// The translational block's condition number, which must not depend on the unit.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct UnitsGuard {
    /// In mm.
    pub translational_block_condition_mm: f64,
    /// In m.
    pub translational_block_condition_m: f64,
}

impl ManipulabilityStudy {
    /// The result for `jacobian` ("spatial" or "tip") in `unit`.
    #[must_use]
    pub fn find(&self, jacobian: &str, unit: LengthUnit) -> Option<&Manipulability> {
        self.results
            .iter()
            .find(|r| r.jacobian == jacobian && r.unit == unit)
            .map(|r| &r.result)
    }

    fn spatial_and_tip_mm(&self) -> Result<(&Manipulability, &Manipulability), String> {
        match (
            self.find("spatial", LengthUnit::Millimetre),
            self.find("tip", LengthUnit::Millimetre),
        ) {
            (Some(s), Some(t)) => Ok((s, t)),
            _ => Err("E5 result lacks the mm Jacobians".into()),
        }
    }
}

fn diag(el: &Ellipsoid) -> [f64; 3] {
    el.axis_aligned_coefficients.unwrap_or([f64::NAN; 3])
}

/// Boundary of the shadow of {V : Vᵀ A⁻¹ V ≤ 1} on coordinates (a, b), A = Σ σ_k² d_k d_kᵀ:
/// the ellipse of the 2×2 principal block of A.
fn shadow(e: &Ellipsoid, a: usize, b: usize) -> Vec<(f64, f64)> {
    let block = |i: usize, j: usize| -> f64 {
        (0..3)
            .map(|k| e.semi_axes[k].powi(2) * e.directions[k][i] * e.directions[k][j])
            .sum()
    };
    let (p, q, r) = (block(a, a), block(a, b), block(b, b));
    // Boundary points: L·(cos t, sin t) with L Lᵀ = [[p, q], [q, r]] (Cholesky).
    let l11 = p.max(0.0).sqrt();
    let l21 = if l11 > 0.0 { q / l11 } else { 0.0 };
    let l22 = (r - l21 * l21).max(0.0).sqrt();
    (0..=180)
        .map(|k| {
            let t = f64::from(k) * 2.0 * PI / 180.0;
            let (s, c) = t.sin_cos();
            (l11 * c, l21 * c + l22 * s)
        })
        .collect()
}

/// The printed axis-aligned ellipse a X² + b Y² ≤ 1 on the same plane.
fn printed_ellipse(ca: f64, cb: f64) -> Vec<(f64, f64)> {
    (0..=180)
        .map(|k| {
            let t = f64::from(k) * 2.0 * PI / 180.0;
            (t.cos() / ca.sqrt(), t.sin() / cb.sqrt())
        })
        .collect()
}

/// Runs E5 on the configuration's 7-DOF robot.
pub fn run(config: &Config) -> Result<ManipulabilityStudy, Error> {
    let model = &config.robot;
    if model.nq() != Q_STAR.len() {
        return Err(Error::Input(format!(
            "E5 needs a 7-joint robot; `{}` has {}",
            model.name,
            model.nq()
        )));
    }
    let mut data = model.create_data();
    let js = jacobian_space(model, &mut data, &Q_STAR)?.to_vec();
    let jt = jacobian_tip(model, &mut data, &Q_STAR)?.to_vec();
    // The same physical limits in both units: π/4 mm/s is π/4·10⁻³ m/s for a prismatic joint.
    let qd_in = |unit: LengthUnit| -> Vec<f64> {
        model
            .joints
            .iter()
            .map(|j| match j.motion.kind() {
                JointKind::Prismatic => QD_MAX * unit.per_metre() / 1000.0,
                JointKind::Revolute => QD_MAX,
            })
            .collect()
    };
    let mut results = Vec::new();
    for (name, jac) in [("spatial", &js), ("tip", &jt)] {
        for unit in [LengthUnit::Millimetre, LengthUnit::Metre] {
            results.push((name, unit, manipulability(model, jac, &qd_in(unit), unit)?));
        }
    }
    let find = |name: &str, unit: LengthUnit| {
        results
            .iter()
            .find(|r| r.0 == name && r.1 == unit)
            .map(|r| &r.2)
            .ok_or_else(|| format!("missing {name} result"))
    };
    let s_mm = find("spatial", LengthUnit::Millimetre)?;
    let t_mm = find("tip", LengthUnit::Millimetre)?;
    let s_m = find("spatial", LengthUnit::Metre)?;
    let (st, sr) = (diag(&s_mm.translational), diag(&s_mm.rotational));
    let ratio =
        |a: [f64; 3], b: [f64; 3]| -> Vec<f64> { a.iter().zip(&b).map(|(x, y)| x / y).collect() };
    // Units guard (SPEC check 50): the translational block's 1/κ does not depend on the unit;
    // the full 6×7 one does (mm and rad mixed).
    let block_kappa_mm = s_mm.translational.condition_number;
    let block_kappa_m = s_m.translational.condition_number;

    // A printed number counts as reproduced within 10 %; none is (SPEC E5).
    let close = |ours: &[f64], paper: &[f64]| {
        ours.iter()
            .zip(paper)
            .all(|(a, b)| ((a - b) / b).abs() <= 0.10)
    };
    let eq28 = close(&st, &PAPER_TRANSLATIONAL);
    let eq29 = close(&sr, &PAPER_ROTATIONAL);
    let eq30 = close(&[s_mm.inverse_condition_number], &[PAPER_INVERSE_CONDITION]);
    let claims = vec![
        Claim::new(
            "E5-eq28",
            "translational ellipsoid 8.00e-5 X² + 1.99e-5 Y² + 0.001 Z² ≤ 1 (eq. 28)",
            verdict::reproduced_if(eq28),
            format!(
                "ours (J_s, mm, q*): diagonal {:.3e}, {:.3e}, {:.3e} (ratio to printed {:.2?}); same order of magnitude only, and the matrix is not diagonal; with the tip Jacobian {:.3e}, {:.3e}, {:.3e}",
                st[0],
                st[1],
                st[2],
                ratio(st, PAPER_TRANSLATIONAL),
                diag(&t_mm.translational)[0],
                diag(&t_mm.translational)[1],
                diag(&t_mm.translational)[2]
            ),
        ),
        Claim::new(
            "E5-eq29",
            "rotational ellipsoid 1.0822 θX² + 0.5564 θY² + 0.6506 θZ² ≤ 1 (eq. 29)",
            verdict::reproduced_if(eq29),
            format!(
                "ours: diagonal {:.3}, {:.3}, {:.3}, off-diagonal xy {:.3}; these depend on the joint angles only, so the printed configuration (or Jacobian) is not the one used",
                sr[0],
                sr[1],
                sr[2],
                s_mm.rotational.matrix.map_or(f64::NAN, |m| m[0][1])
            ),
        ),
        Claim::new(
            "E5-eq30",
            "condition number C̃ = σ̃₁/σ̃₆ = 1.5e-5 (eq. 30; the value is 1/κ, SPEC D2.7)",
            verdict::reproduced_if(eq30),
            format!(
                "ours 1/κ(J̃_s, mm) = {:.2e}, 1/κ(J̃_t, mm) = {:.2e}: order of magnitude only; κ of the translational block is unit-free: {:.6} (mm) vs {:.6} (m)",
                s_mm.inverse_condition_number,
                t_mm.inverse_condition_number,
                block_kappa_mm,
                block_kappa_m
            ),
        ),
    ];
    let errata = vec![
        Erratum::new(
            "D2.7",
            "eq. 30",
            "C̃ = σ̃₁/σ̃₆ = 1.5·10⁻⁵",
            "σ̃₁/σ̃₆ ≥ 1; the printed value is 1/κ",
            format!(
                "κ(J̃_s) = {:.3e}, 1/κ = {:.3e}",
                s_mm.condition_number, s_mm.inverse_condition_number
            ),
        ),
        Erratum::new(
            "D2.8",
            "eq. 24",
            "R = diag[θ̇₁,max … θ̇₁,max]; ν ≤ R⁻¹θ̇",
            "R = diag(θ̇ᵢ,max); ν = R⁻¹θ̇ (the ellipsoid is the image of ‖ν‖₂ ≤ 1)",
            "the box |νᵢ| ≤ 1 maps to a zonotope, not an ellipsoid".to_string(),
        ),
        Erratum::new(
            "D2.8",
            "eqs. 28–29",
            "axis-aligned aX² + bY² + cZ² ≤ 1",
            "full 3×3 matrices (J̃J̃ᵀ)⁻¹ blocks",
            format!(
                "rotational off-diagonal xy = {:.3} at q*",
                s_mm.rotational.matrix.map_or(f64::NAN, |m| m[0][1])
            ),
        ),
    ];
    Ok(ManipulabilityStudy {
        seed: None,
        q_star: Q_STAR,
        qd_max: QD_MAX,
        paper: PrintedManipulability {
            translational: PAPER_TRANSLATIONAL,
            rotational: PAPER_ROTATIONAL,
            inverse_condition_number: PAPER_INVERSE_CONDITION,
        },
        results: results
            .into_iter()
            .map(|(jacobian, unit, result)| JacobianManipulability {
                jacobian,
                unit,
                result,
            })
            .collect(),
        units_guard: UnitsGuard {
            translational_block_condition_mm: block_kappa_mm,
            translational_block_condition_m: block_kappa_m,
        },
        errata,
        claims,
    })
}

impl Outcome for ManipulabilityStudy {
    const NAME: &'static str = "manipulability";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        self.figure(dir)?;
        write_atomic(&dir.join("report.md"), self.report()?.as_bytes())
    }
}

impl ManipulabilityStudy {
    /// The shadows of the spatial translational ellipsoid vs the printed eq. 28.
    fn figure(&self, dir: &Path) -> Result<(), String> {
        let (s_mm, t_mm) = self.spatial_and_tip_mm()?;
        let planes = [("x-y", 0, 1), ("x-z", 0, 2), ("y-z", 1, 2)];
        let figure: Vec<Panel> = planes
            .iter()
            .map(|&(label, a, b)| Panel {
                title: format!("translational, {label} (mm/s)"),
                x_label: format!("v_{}", ["x", "y", "z"][a]),
                y_label: format!("v_{}", ["x", "y", "z"][b]),
                series: vec![
                    Series {
                        label: "J_s (ours)".into(),
                        points: shadow(&s_mm.translational, a, b),
                    },
                    Series {
                        label: "J_t (ours)".into(),
                        points: shadow(&t_mm.translational, a, b),
                    },
                    Series {
                        label: "eq. 28 as printed".into(),
                        points: printed_ellipse(PAPER_TRANSLATIONAL[a], PAPER_TRANSLATIONAL[b]),
                    },
                ],
                equal_axes: true,
                lines: true,
            })
            .chain(planes.iter().map(|&(label, a, b)| Panel {
                title: format!("rotational, {label} (rad/s)"),
                x_label: format!("ω_{}", ["x", "y", "z"][a]),
                y_label: format!("ω_{}", ["x", "y", "z"][b]),
                series: vec![
                    Series {
                        label: "ours (J_s = J_t rotation)".into(),
                        points: shadow(&s_mm.rotational, a, b),
                    },
                    Series {
                        label: "eq. 29 as printed".into(),
                        points: printed_ellipse(PAPER_ROTATIONAL[a], PAPER_ROTATIONAL[b]),
                    },
                ],
                equal_axes: true,
                lines: true,
            }))
            .collect();
        panels(
            &dir.join("fig_manipulability_ellipsoids.svg"),
            "Eqs. 28-29: shadows of the velocity ellipsoids at q* (R = π/4 I, mm)",
            &figure,
            3,
        )
    }

    /// `report.md`.
    fn report(&self) -> Result<String, String> {
        let (s_mm, t_mm) = self.spatial_and_tip_mm()?;
        let (st, sr) = (diag(&s_mm.translational), diag(&s_mm.rotational));
        let mut report = String::from(
            "# E5 — manipulability ellipsoids and condition number (eqs. 24–30)\n\nAt q* = (0.39 mm, π/8, π/6, 0.39 mm, π/8, π/6, π/8), R = (π/4)I, mm units (SPEC §2.5).\n\n| quantity | J_s (ours) | J_t (ours) | paper |\n|---|---|---|---|\n",
        );
        let fmt3 = |v: [f64; 3]| format!("{:.3e}, {:.3e}, {:.3e}", v[0], v[1], v[2]);
        let _ = writeln!(
            report,
            "| translational diagonal (mm⁻²s²) | {} | {} | {} |",
            fmt3(st),
            fmt3(diag(&t_mm.translational)),
            fmt3(PAPER_TRANSLATIONAL)
        );
        let _ = writeln!(
            report,
            "| translational semi-axes (mm/s) | {} | {} | {} |",
            fmt3(s_mm.translational.semi_axes),
            fmt3(t_mm.translational.semi_axes),
            fmt3(PAPER_TRANSLATIONAL.map(|c| 1.0 / c.sqrt()))
        );
        let _ = writeln!(
            report,
            "| rotational diagonal (rad⁻²s²) | {} | {} | {} |",
            fmt3(sr),
            fmt3(diag(&t_mm.rotational)),
            fmt3(PAPER_ROTATIONAL)
        );
        let _ = writeln!(
            report,
            "| 1/κ full 6×7 | {:.2e} | {:.2e} | {:.1e} |",
            s_mm.inverse_condition_number, t_mm.inverse_condition_number, PAPER_INVERSE_CONDITION
        );
        let _ = writeln!(
            report,
            "| κ translational / rotational block | {:.3} / {:.3} | {:.3} / {:.3} | — |",
            s_mm.translational.condition_number,
            s_mm.rotational.condition_number,
            t_mm.translational.condition_number,
            t_mm.rotational.condition_number
        );
        let _ = writeln!(
            report,
            "\nThe printed numbers are not reproducible as stated (SPEC E5); no lengths were tuned. Full matrices, directions and singular values: `summary.json`. Figure: `fig_manipulability_ellipsoids.svg`."
        );
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{Budget, Verdict};

    /// E5: the printed eqs. 28–30 are not reproduced (each verdict follows its 10 % test), the
    /// printed eq. 30 is 1/κ (κ ≥ 1), and the translational block's κ is unit-free (check 50).
    #[test]
    fn e5_verdicts_follow_the_numbers_and_the_units_guard_holds() {
        let r = run(&Config::new(Budget::Quick).unwrap()).unwrap();
        assert_eq!(r.results.len(), 4);
        let s_mm = r.find("spatial", LengthUnit::Millimetre).unwrap();
        assert!(s_mm.condition_number >= 1.0);
        assert!((s_mm.condition_number * s_mm.inverse_condition_number - 1.0).abs() < 1e-12);
        let g = r.units_guard;
        assert!(
            (g.translational_block_condition_mm / g.translational_block_condition_m - 1.0).abs()
                < 1e-9,
            "{g:?}"
        );
        let within_10_percent = |ours: [f64; 3], paper: [f64; 3]| {
            ours.iter()
                .zip(paper)
                .all(|(a, b)| ((a - b) / b).abs() <= 0.10)
        };
        let eq28 = within_10_percent(diag(&s_mm.translational), PAPER_TRANSLATIONAL);
        assert_eq!(r.claims[0].verdict == Verdict::Reproduced, eq28);
        assert!(r.claims.iter().all(|c| c.verdict == Verdict::NotReproduced));
        // Eq. 29 depends on joint angles only: the rotational block is the same in both units.
        let s_m = r.find("spatial", LengthUnit::Metre).unwrap();
        assert_eq!(s_mm.rotational.semi_axes, s_m.rotational.semi_axes);
    }
}
