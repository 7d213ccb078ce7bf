//! Experiment `design` (SPEC E1, §2.14): the closed forms W(i), T(i) and their physically
//! computed counterparts, the non-domination check (Fig. 6), the utilities (Fig. 7), the
//! aggregate utility and its argmax (Fig. 8), their sensitivity to K₁ and to the utility
//! shapes, and the continuous NSGA-II search over module count and parameters.

use crate::figures::{GridPanel, Panel, Series, bar_chart, grid_panels, line_plot, panels};
use crate::output::{write_atomic, write_json};
use crate::reproduce::{Budget, Claim, Experiment, verdict};
use modex_design_opt::design_problem::OBJECTIVES;
use modex_design_opt::utility::{
    RequirementGrid, UtilityShape, requirement_sensitivity, torque_utility, weight_sensitivity,
    workspace_utility,
};
use modex_design_opt::{
    DesignParameters, DesignProblem, DesignProblemConfig, ModuleDesign, Nsga2Options,
    NumericConfig, Sense, Torque, UtilityConfig, Volume, closed_form_alternatives, decide_default,
    decide_linear, non_dominated, numeric_alternatives,
};
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;

/// NSGA-II population of the continuous search.
pub const POPULATION: usize = 40;
/// NSGA-II offspring generations.
pub const GENERATIONS: usize = 15;
/// Seed of the search and of the Monte-Carlo objectives.
pub const SEED: u64 = 0;

fn err(e: modex_design_opt::DesignError) -> String {
    e.to_string()
}

/// Runs E1 and the continuous search.
pub fn run(dir: &Path, budget: Budget) -> Result<Experiment, String> {
    let population = budget.pick(POPULATION, 8);
    let generations = budget.pick(GENERATIONS, 1);
    let params = DesignParameters::default();
    let closed = closed_form_alternatives(&params).map_err(err)?;
    let utilities = UtilityConfig::default();
    let points = |alts: &[modex_design_opt::Alternative]| -> Vec<[f64; 2]> {
        alts.iter()
            .map(|a| [a.volume.cubic_metres(), a.torque.newton_metres()])
            .collect()
    };
    let senses = [Sense::Maximise, Sense::Minimise];
    let front = non_dominated(&points(&closed), &senses).map_err(err)?;
    let default = decide_default(&closed, &utilities).map_err(err)?;
    // Eq. 3 as printed, Arg max[α1 W + α2 T], on W and T scaled to [0, 1] with α1 = α2 = ½.
    let (w_top, t_top) = closed.iter().fold((0.0_f64, 0.0_f64), |(w, t), a| {
        (
            w.max(a.volume.cubic_metres()),
            t.max(a.torque.newton_metres()),
        )
    });
    let printed_eq3_best = closed
        .iter()
        .map(|a| {
            let score =
                0.5 * a.volume.cubic_metres() / w_top + 0.5 * a.torque.newton_metres() / t_top;
            (score, a.modules)
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map_or(0, |(_, m)| m);
    let linear = decide_linear(&closed, utilities.k1, utilities.k2).map_err(err)?;
    // The physically computed counterparts (SPEC §2.14 "recommended extra").
    let numeric_config = NumericConfig {
        seed: SEED,
        samples: budget.pick(NumericConfig::default().samples, 20_000),
        ..NumericConfig::default()
    };
    let numeric = numeric_alternatives(&params, &[1, 2, 3, 4], &numeric_config).map_err(err)?;
    let numeric_alts: Vec<_> = numeric.iter().map(|n| n.alternative()).collect();
    let numeric_front = non_dominated(&points(&numeric_alts), &senses).map_err(err)?;
    let numeric_default = decide_default(&numeric_alts, &utilities).map_err(err)?;
    let numeric_linear = decide_linear(&numeric_alts, utilities.k1, utilities.k2).map_err(err)?;
    // Sensitivity: K₁ ∈ [0, 1] for both utility shapes, and the W_req × T_cap map.
    let k_sweep = |shape| weight_sensitivity(&closed, &utilities, shape, 101).map_err(err);
    let (k_sat, k_lin) = (
        k_sweep(UtilityShape::Saturating)?,
        k_sweep(UtilityShape::Linear)?,
    );
    let grid = RequirementGrid::default();
    let map = requirement_sensitivity(&closed, utilities.k1, utilities.k2, &grid).map_err(err)?;

    // Fig. 6: the objective space, closed forms and numeric.
    let cm3 = |v: Volume| v.cubic_centimetres();
    let scatter = |alts: &[modex_design_opt::Alternative]| -> Vec<(f64, f64)> {
        alts.iter()
            .map(|a| (cm3(a.volume), a.torque.newton_metres()))
            .collect()
    };
    panels(
        &dir.join("fig6_objective_space.svg"),
        "Fig. 6: workspace volume vs joint-3 static torque, i = 1..4 modules",
        &[
            Panel {
                title: "closed forms W(i), T(i) (Reading P)".into(),
                x_label: "W (cm³)".into(),
                y_label: "T (N·m)".into(),
                series: vec![Series {
                    label: "i = 1..4".into(),
                    points: scatter(&closed),
                }],
                equal_axes: false,
                lines: false,
            },
            Panel {
                title: format!("Monte Carlo W_num (N = {}), T_num", numeric_config.samples),
                x_label: "W (cm³)".into(),
                y_label: "T (N·m)".into(),
                series: vec![Series {
                    label: "i = 1..4".into(),
                    points: scatter(&numeric_alts),
                }],
                equal_axes: false,
                lines: false,
            },
        ],
        2,
    )?;
    // Fig. 7: the utilities.
    let w_max = 1.1 * cm3(closed[3].volume);
    let u1: Vec<(f64, f64)> = (0..=200)
        .map(|k| {
            let w = w_max * f64::from(k) / 200.0;
            (
                w,
                workspace_utility(Volume::from_cubic_centimetres(w), utilities.w_req),
            )
        })
        .collect();
    let t_max = 1.1 * closed[3].torque.newton_metres();
    let u2: Vec<(f64, f64)> = (0..=200)
        .map(|k| {
            let t = t_max * f64::from(k) / 200.0;
            (
                t,
                torque_utility(Torque::from_newton_metres(t), utilities.t_cap),
            )
        })
        .collect();
    panels(
        &dir.join("fig7_utilities.svg"),
        "Fig. 7 (assumed, SPEC §2.14): U1 saturates at W_req, U2 reaches 0 at T_cap",
        &[
            Panel {
                title: format!("U1(W), W_req = {:.0} cm³", cm3(utilities.w_req)),
                x_label: "W (cm³)".into(),
                y_label: "U1".into(),
                series: vec![Series {
                    label: "U1".into(),
                    points: u1,
                }],
                equal_axes: false,
                lines: true,
            },
            Panel {
                title: format!("U2(T), T_cap = {} N·m", utilities.t_cap.newton_metres()),
                x_label: "T (N·m)".into(),
                y_label: "U2".into(),
                series: vec![Series {
                    label: "U2".into(),
                    points: u2,
                }],
                equal_axes: false,
                lines: true,
            },
        ],
        2,
    )?;
    // Fig. 8: AU per design.
    bar_chart(
        &dir.join("fig8_aggregate_utility.svg"),
        "Fig. 8: aggregate utility AU(i) = 0.65 U1 + 0.35 U2",
        "AU",
        &(1..=4).map(|i| format!("{i} modules")).collect::<Vec<_>>(),
        &[
            (
                "closed forms, default utilities".into(),
                default.utilities.to_vec(),
            ),
            (
                "closed forms, linear utilities".into(),
                linear.utilities.to_vec(),
            ),
            (
                "numeric, default utilities".into(),
                numeric_default.utilities.to_vec(),
            ),
        ],
    )?;
    // Sensitivity figures.
    line_plot(
        &dir.join("fig_sensitivity_k1.svg"),
        "argmax AU over K1 (K2 = 1 - K1)",
        "K1",
        "best number of modules",
        &[
            Series {
                label: "default utilities".into(),
                points: k_sat
                    .iter()
                    .map(|p| (p.k1, p.decision.best_modules as f64))
                    .collect(),
            },
            Series {
                label: "linear utilities".into(),
                points: k_lin
                    .iter()
                    .map(|p| (p.k1, p.decision.best_modules as f64))
                    .collect(),
            },
        ],
    )?;
    let (rows, cols) = (map.w_req_cm3.len(), map.t_cap.len());
    // The map as an image: columns along T_cap, rows along W_req; cells coloured by argmax.
    let cell_w = (grid.t_cap_max - grid.t_cap_min) / (cols - 1) as f64;
    let cell_h = (grid.w_req_max_cm3 - grid.w_req_min_cm3) / (rows - 1) as f64;
    grid_panels(
        &dir.join("fig_sensitivity_requirements.svg"),
        "argmax AU over W_req x T_cap (default utilities, K1 = 0.65)",
        &[GridPanel {
            title: "best number of modules".into(),
            x_label: "T_cap (N·m)".into(),
            y_label: "W_req (cm³)".into(),
            origin: (
                grid.t_cap_min - 0.5 * cell_w,
                grid.w_req_min_cm3 - 0.5 * cell_h,
            ),
            cell: (cell_w, cell_h),
            equal_axes: false,
            width: cols,
            cells: map
                .best_modules
                .iter()
                .flat_map(|row| row.iter().map(|b| Some(b - 1)))
                .collect(),
            legend: (1..=4).map(|i| format!("{i} modules")).collect(),
        }],
        1,
    )?;

    // The continuous search (beyond the dissertation).
    let problem_config = DesignProblemConfig {
        seed: SEED,
        workspace_samples: budget.pick(DesignProblemConfig::default().workspace_samples, 5_000),
        ..DesignProblemConfig::default()
    };
    let problem = DesignProblem::new(problem_config).map_err(err)?;
    let options = Nsga2Options {
        population,
        generations,
        seed: SEED,
        ..Nsga2Options::default()
    };
    let report = modex_design_opt::nsga2::run(&problem, &options).map_err(err)?;
    let pareto = report.pareto_front();
    let mut csv = String::from(
        "modules,stroke_m,l_prismatic_m,l_roll_m,l_pitch_m,m_prismatic_kg,m_roll_kg,m_pitch_kg,volume_cm3,max_static_torque_nm,total_mass_kg,mean_manipulability,rank\n",
    );
    for ind in &report.population {
        let d = ModuleDesign::from_variables(&ind.candidate.variables).map_err(err)?;
        let o = &ind.objectives;
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{:.3},{:.6},{:.4},{:.6e},{}",
            d.modules,
            d.stroke,
            d.lengths[0],
            d.lengths[1],
            d.lengths[2],
            d.masses[0],
            d.masses[1],
            d.masses[2],
            o[0] * 1e6,
            o[1],
            o[2],
            o[3],
            ind.rank
        );
    }
    write_atomic(&dir.join("pareto_population.csv"), csv.as_bytes())?;
    let by_modules = |x: usize, y: usize, sx: f64| -> Vec<Series> {
        (1..=8)
            .filter_map(|m| {
                let pts: Vec<(f64, f64)> = pareto
                    .iter()
                    .filter(|i| i.candidate.variables[0].round() as usize == m)
                    .map(|i| (i.objectives[x] * sx, i.objectives[y]))
                    .collect();
                (!pts.is_empty()).then(|| Series {
                    label: format!("{m} modules"),
                    points: pts,
                })
            })
            .collect()
    };
    panels(
        &dir.join("fig_pareto_front.svg"),
        &format!(
            "NSGA-II non-dominated designs (population {population}, {generations} generations, seed {SEED})"
        ),
        &[
            Panel {
                title: "volume vs max static torque".into(),
                x_label: "volume (cm³)".into(),
                y_label: "torque (N·m)".into(),
                series: by_modules(0, 1, 1e6),
                equal_axes: false,
                lines: false,
            },
            Panel {
                title: "volume vs total mass".into(),
                x_label: "volume (cm³)".into(),
                y_label: "mass (kg)".into(),
                series: by_modules(0, 2, 1e6),
                equal_axes: false,
                lines: false,
            },
            Panel {
                title: "volume vs mean manipulability".into(),
                x_label: "volume (cm³)".into(),
                y_label: "mean w".into(),
                series: by_modules(0, 3, 1e6),
                equal_axes: false,
                lines: false,
            },
        ],
        3,
    )?;

    let fmt4 = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let ws: Vec<f64> = closed.iter().map(|a| cm3(a.volume)).collect();
    let ts: Vec<f64> = closed.iter().map(|a| a.torque.newton_metres()).collect();
    let wn: Vec<f64> = numeric_alts.iter().map(|a| cm3(a.volume)).collect();
    let tn: Vec<f64> = numeric_alts
        .iter()
        .map(|a| a.torque.newton_metres())
        .collect();
    let k1_range = |pts: &[modex_design_opt::utility::WeightPoint], m: usize| {
        let ks: Vec<f64> = pts
            .iter()
            .filter(|p| p.decision.best_modules == m)
            .map(|p| p.k1)
            .collect();
        match (ks.first(), ks.last()) {
            (Some(a), Some(b)) => format!("[{a:.2}, {b:.2}]"),
            _ => "never".into(),
        }
    };
    let claims = vec![
        Claim::new(
            "E1-nondominated",
            "the four alternatives are mutually non-dominated (Fig. 6)",
            verdict::under_assumptions_if(front.len() == 4),
            format!(
                "Reading P with the SPEC §1.4 defaults (L0/L3 = {:.2} > 8(2-√2) = 4.686): non-dominated {:?}; W = ({}) cm³, T = ({}) N·m; numerically W_num = ({}) cm³, T_num = ({}) N·m, non-dominated {:?}",
                params.length_ratio(),
                front.iter().map(|i| i + 1).collect::<Vec<_>>(),
                fmt4(&ws),
                fmt4(&ts),
                fmt4(&wn),
                fmt4(&tn),
                numeric_front.iter().map(|i| i + 1).collect::<Vec<_>>()
            ),
        ),
        Claim::new(
            "E1-argmax",
            "AU is maximal for 2 modules plus the end effector (Fig. 8), the adopted design",
            verdict::under_assumptions_if(default.best_modules == 2),
            format!(
                "default (assumed) utilities, W_req = 1500 cm³, T_cap = 4 N·m: AU = ({}), argmax {}; linear min-max utilities: AU = ({}), argmax {}; numeric W/T: argmax {} (default), {} (linear); argmax 2 for K1 in {} (default utilities), {} (linear). The conclusion rests on the unpublished Fig. 7",
                fmt4(&default.utilities),
                default.best_modules,
                fmt4(&linear.utilities),
                linear.best_modules,
                numeric_default.best_modules,
                numeric_linear.best_modules,
                k1_range(&k_sat, 2),
                k1_range(&k_lin, 2)
            ),
        ),
        Claim::new(
            "E1-eq3",
            "the design maximises α1 W + α2 T (eq. 3)",
            // The printed objective holds if it picks the design the utilities pick.
            verdict::reproduced_if(printed_eq3_best == default.best_modules),
            format!(
                "as printed eq. 3 rewards torque (D2.32): with α1 = α2 = ½ on W and T scaled by their largest values it picks {printed_eq3_best} modules, the utilities (eqs. 4-5, U2 decreasing) {}; the intended objective maximises W and minimises T",
                default.best_modules
            ),
        ),
    ];
    let errata = vec![
        json!({"id": "D2.32", "equation": "eq. 3", "printed": "Arg max[α1 W + α2 T]", "corrected": "maximise W, minimise T: AU = K1 U1(W) + K2 U2(T), U2 decreasing", "evidence": "with α2 > 0 the printed objective prefers larger torque"}),
        json!({"id": "D2.31", "equation": "W(i), i ≥ 2 (geometric reading)", "printed": "W(3) = 9.5πL3²L0 − 3.5πL3³(2−√2)", "corrected": "Reading P (parametric); the geometric reading goes negative", "evidence": format!("with L0 = 30 mm, L3 = 180 mm W(3) = {:.0} cm³ < 0", (9.5 * std::f64::consts::PI * 0.18f64.powi(2) * 0.03 - 3.5 * std::f64::consts::PI * 0.18f64.powi(3) * (2.0 - 2f64.sqrt())) * 1e6)}),
    ];
    let summary = json!({
        "experiment": "design",
        "seed": SEED,
        "parameters": params,
        "utilities": utilities,
        "closed_form": {"volume_cm3": ws, "torque_nm": ts, "non_dominated": front, "default": default, "linear": linear},
        "numeric": {"config": numeric_config, "volume_cm3": wn, "torque_nm": tn, "volume_converged": numeric.iter().map(|n| n.volume.converged).collect::<Vec<_>>(), "non_dominated": numeric_front, "default": numeric_default, "linear": numeric_linear},
        "k1_sensitivity": {"default": k_sat, "linear": k_lin},
        "requirement_map": map,
        "search": {"objectives": OBJECTIVES, "population": population, "generations": report.generations, "evaluations": report.evaluations, "problem": problem_config, "pareto_size": pareto.len()},
        "errata": errata,
        "claims": claims,
    });
    write_json(&dir.join("summary.json"), &summary)?;
    let mut md = String::from(
        "# E1 — design optimisation of the number of modules (eqs. 2–5)\n\n| i | W(i) (cm³) | T(i) (N·m) | AU default | AU linear | W_num (cm³) | T_num (N·m) | AU numeric |\n|---|---|---|---|---|---|---|---|\n",
    );
    for i in 0..4 {
        let _ = writeln!(
            md,
            "| {} | {:.1} | {:.3} | {:.3} | {:.3} | {:.0} | {:.3} | {:.3} |",
            i + 1,
            ws[i],
            ts[i],
            default.utilities[i],
            linear.utilities[i],
            wn[i],
            tn[i],
            numeric_default.utilities[i]
        );
    }
    let _ = writeln!(
        md,
        "\nContinuous search: {} evaluations, {} non-dominated designs (`pareto_population.csv`, `fig_pareto_front.svg`).",
        report.evaluations,
        pareto.len()
    );
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    Ok(Experiment {
        name: "design".into(),
        claims,
        summary,
    })
}
