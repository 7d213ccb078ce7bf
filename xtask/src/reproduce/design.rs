//! Experiment `design` (SPEC E1, §2.14): the closed forms W(i), T(i) and their physically
//! computed counterparts, the non-domination check (Fig. 6), the utilities (Fig. 7), the
//! aggregate utility and its argmax (Fig. 8), their sensitivity to K₁ and to the utility
//! shapes, and the continuous NSGA-II search over module count and parameters.

use crate::figures::{GridPanel, Panel, Series, bar_chart, grid_panels, line_plot, panels};
use crate::output::write_atomic;
use crate::reproduce::{Claim, Config, Erratum, Error, ExperimentView, Outcome, verdict};
use modex_design_opt::design_problem::OBJECTIVES;
use modex_design_opt::utility::{
    RequirementGrid, RequirementMap, UtilityShape, WeightPoint, requirement_sensitivity,
    torque_utility, weight_sensitivity, workspace_utility,
};
use modex_design_opt::{
    Decision, DesignParameters, DesignProblem, DesignProblemConfig, ModuleDesign, Nsga2Options,
    NumericConfig, Sense, Torque, UtilityConfig, Volume, closed_form_alternatives, decide_default,
    decide_linear, non_dominated, numeric_alternatives,
};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// NSGA-II population of the continuous search.
pub const POPULATION: usize = 40;
/// NSGA-II offspring generations.
pub const GENERATIONS: usize = 15;
/// Seed of the search and of the Monte-Carlo objectives.
pub const SEED: u64 = 0;

/// E1's result: the four alternatives in closed form and computed numerically, the decisions
/// of both utility models, their sensitivity, and the continuous search.
#[derive(Clone, Debug, Serialize)]
pub struct DesignStudy {
    /// The seed of the search and of the Monte-Carlo objectives.
    pub seed: u64,
    /// L₀..L₃, M₁..M₃ and g (SPEC §1.4).
    pub parameters: DesignParameters,
    /// W_req, T_cap, K₁, K₂ of the default utilities.
    pub utilities: UtilityConfig,
    /// The closed forms W(i), T(i) and their decisions.
    pub closed_form: ClosedForms,
    /// W_num(i), T_num(i) and their decisions.
    pub numeric: NumericForms,
    /// argmax AU over K₁ ∈ [0, 1] for both utility shapes.
    pub k1_sensitivity: K1Sensitivity,
    /// argmax AU over the W_req × T_cap grid (default utilities).
    pub requirement_map: RequirementMap,
    /// The continuous NSGA-II search.
    pub search: Search,
    /// The errata, each with the number that shows it.
    pub errata: Vec<Erratum>,
    /// The claims.
    pub claims: Vec<Claim>,
    /// U₁(W) and U₂(T) sampled for Fig. 7 (not in the summary).
    #[serde(skip)]
    pub utility_curves: UtilityCurves,
    /// The grid the requirement map was computed on, for its cell sizes (not in the summary).
    #[serde(skip)]
    pub requirement_grid: RequirementGrid,
    /// The 3-D view of the four alternatives (not in the summary).
    #[serde(skip)]
    pub views: Vec<ExperimentView>,
}

/// W(i), T(i) from the closed forms (Reading P), i = 1..4.
#[derive(Clone, Debug, Serialize)]
pub struct ClosedForms {
    /// W(i) (cm³).
    pub volume_cm3: Vec<f64>,
    /// T(i) (N·m).
    pub torque_nm: Vec<f64>,
    /// Indices (0-based) of the mutually non-dominated alternatives.
    pub non_dominated: Vec<usize>,
    /// AU and argmax with the default (saturating) utilities.
    pub default: Decision,
    /// AU and argmax with linear min–max utilities.
    pub linear: Decision,
}

/// W_num(i), T_num(i): Monte-Carlo volume and swept torque (SPEC §2.14 "recommended extra").
#[derive(Clone, Debug, Serialize)]
pub struct NumericForms {
    /// The sampling and sweep settings.
    pub config: NumericConfig,
    /// W_num(i) (cm³).
    pub volume_cm3: Vec<f64>,
    /// T_num(i) (N·m).
    pub torque_nm: Vec<f64>,
    /// Whether each W_num passed the N → 2N, h → h/2 convergence check.
    pub volume_converged: Vec<bool>,
    /// Indices (0-based) of the mutually non-dominated alternatives.
    pub non_dominated: Vec<usize>,
    /// AU and argmax with the default utilities.
    pub default: Decision,
    /// AU and argmax with linear min–max utilities.
    pub linear: Decision,
}

/// The K₁ sweep (K₂ = 1 − K₁), 101 points per utility shape.
#[derive(Clone, Debug, Serialize)]
pub struct K1Sensitivity {
    /// With the default (saturating) utilities.
    pub default: Vec<WeightPoint>,
    /// With linear min–max utilities.
    pub linear: Vec<WeightPoint>,
}

/// The continuous search over module count and module parameters (beyond the dissertation).
#[derive(Clone, Debug, Serialize)]
pub struct Search {
    /// The objectives' names.
    pub objectives: [&'static str; 4],
    /// NSGA-II population.
    pub population: usize,
    /// Offspring generations run.
    pub generations: usize,
    /// Objective evaluations.
    pub evaluations: usize,
    /// The problem's settings.
    pub problem: DesignProblemConfig,
    /// Non-dominated members of the final population.
    pub pareto_size: usize,
    /// The final population, decoded (for `pareto_population.csv` and the figure; not in the
    /// summary).
    #[serde(skip)]
    pub final_population: Vec<SearchedDesign>,
}

/// One member of the search's final population.
#[derive(Clone, Debug)]
pub struct SearchedDesign {
    /// The decoded design.
    pub design: ModuleDesign,
    /// Its objectives: volume (m³), max static torque (N·m), total mass (kg), mean w.
    pub objectives: Vec<f64>,
    /// Its front (0 = non-dominated).
    pub rank: usize,
}

/// Fig. 7's curves, (x, U(x)).
#[derive(Clone, Debug, Default)]
pub struct UtilityCurves {
    /// U₁ over W ∈ [0, 1.1 W(4)] (cm³).
    pub u1: Vec<(f64, f64)>,
    /// U₂ over T ∈ [0, 1.1 T(4)] (N·m).
    pub u2: Vec<(f64, f64)>,
}

/// Runs E1 and the continuous search.
pub fn run(config: &Config) -> Result<DesignStudy, Error> {
    let budget = config.budget;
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
    let printed_eq3_scores: Vec<f64> = closed
        .iter()
        .map(|a| 0.5 * a.volume.cubic_metres() / w_top + 0.5 * a.torque.newton_metres() / t_top)
        .collect();
    let printed_eq3_best = printed_eq3_scores
        .iter()
        .zip(&closed)
        .map(|(score, a)| (*score, a.modules))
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

    let cm3 = |v: Volume| v.cubic_centimetres();
    // Fig. 7: the utilities, sampled up to 10 % beyond the largest alternative.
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
    let final_population = report
        .population
        .iter()
        .map(|ind| {
            Ok(SearchedDesign {
                design: ModuleDesign::from_variables(&ind.candidate.variables).map_err(err)?,
                objectives: ind.objectives.clone(),
                rank: ind.rank,
            })
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let pareto_size = report.pareto_front().len();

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
    let k1_range = |pts: &[WeightPoint], m: usize| {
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
    // T of the design the printed eq. 3 picks, against the smallest T: the torque it rewards.
    let printed_eq3_torque = closed
        .iter()
        .find(|a| a.modules == printed_eq3_best)
        .map_or(f64::NAN, |a| a.torque.newton_metres());
    let errata = vec![
        Erratum {
            id: "D2.32".into(),
            equation: "eq. 3".into(),
            printed: "Arg max[α1 W + α2 T]".into(),
            corrected: "maximise W, minimise T: AU = K1 U1(W) + K2 U2(T), U2 decreasing".into(),
            evidence: format!(
                "with α2 > 0 the printed objective prefers larger torque: with α1 = α2 = ½ on scaled W and T it scores ({}) for i = 1..4 and picks {printed_eq3_best} modules, T = {printed_eq3_torque:.3} N·m (the largest is {:.3} N·m)",
                fmt4(&printed_eq3_scores),
                t_top
            ),
        },
        Erratum {
            id: "D2.31".into(),
            equation: "W(i), i ≥ 2 (geometric reading)".into(),
            printed: "W(3) = 9.5πL3²L0 − 3.5πL3³(2−√2)".into(),
            corrected: "Reading P (parametric); the geometric reading goes negative".into(),
            evidence: format!(
                "with L0 = 30 mm, L3 = 180 mm W(3) = {:.0} cm³ < 0",
                (9.5 * std::f64::consts::PI * 0.18f64.powi(2) * 0.03
                    - 3.5 * std::f64::consts::PI * 0.18f64.powi(3) * (2.0 - 2f64.sqrt()))
                    * 1e6
            ),
        },
    ];
    Ok(DesignStudy {
        seed: SEED,
        parameters: params,
        utilities,
        closed_form: ClosedForms {
            volume_cm3: ws,
            torque_nm: ts,
            non_dominated: front,
            default,
            linear,
        },
        numeric: NumericForms {
            config: numeric_config,
            volume_cm3: wn,
            torque_nm: tn,
            volume_converged: numeric.iter().map(|n| n.volume.converged).collect(),
            non_dominated: numeric_front,
            default: numeric_default,
            linear: numeric_linear,
        },
        k1_sensitivity: K1Sensitivity {
            default: k_sat,
            linear: k_lin,
        },
        requirement_map: map,
        search: Search {
            objectives: OBJECTIVES,
            population,
            generations: report.generations,
            evaluations: report.evaluations,
            problem: problem_config,
            pareto_size,
            final_population,
        },
        errata,
        claims,
        utility_curves: UtilityCurves { u1, u2 },
        requirement_grid: grid,
        views: vec![alternatives_view(&params)?],
    })
}

/// The four design alternatives (i = 1..4 modules and the end effector) side by side, each at
/// home and bent at every pitch joint by 30° (the pose of Fig. 4's static torques).
fn alternatives_view(params: &DesignParameters) -> Result<ExperimentView, Error> {
    let mut view = crate::view::View::new("E1: the four design alternatives, i = 1..4 modules");
    let mut x = 0.0;
    for i in 1..=4 {
        let description = modex_design_opt::numeric::design_robot(params, i).map_err(err)?;
        let model = crate::view::placed(&description, glam::DVec3::new(x, 0.0, 0.0))?;
        let q: Vec<f64> = model
            .joints
            .iter()
            .map(|j| {
                if j.role == "pitch" {
                    30f64.to_radians()
                } else {
                    0.0
                }
            })
            .collect();
        view.add_track(crate::view::still_track(
            &format!("i = {i}: {} joints", model.nq()),
            "the four alternatives",
            &model,
            &q,
        )?)?;
        x += 0.8 * model.reach_bound() + 0.05;
    }
    view.note("every pitch joint at 30°, the other joints at zero");
    Ok(ExperimentView {
        name: "alternatives",
        caption: "the four alternatives of E1 (i = 1..4 modules and the end effector) side by side, every pitch joint at 30°".into(),
        view,
    })
}

fn err(e: modex_design_opt::DesignError) -> Error {
    Error::Computation(e.to_string())
}

impl Outcome for DesignStudy {
    const NAME: &'static str = "design";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn views(&self) -> &[ExperimentView] {
        &self.views
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        self.objective_space_figure(dir)?;
        self.utility_figures(dir)?;
        self.sensitivity_figures(dir)?;
        write_atomic(
            &dir.join("pareto_population.csv"),
            self.pareto_csv().as_bytes(),
        )?;
        self.pareto_figure(dir)?;
        write_atomic(&dir.join("report.md"), self.report().as_bytes())
    }
}

impl DesignStudy {
    /// Fig. 6: the objective space, closed forms and numeric.
    fn objective_space_figure(&self, dir: &Path) -> Result<(), String> {
        let scatter = |w: &[f64], t: &[f64]| -> Vec<(f64, f64)> {
            w.iter().copied().zip(t.iter().copied()).collect()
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
                        points: scatter(&self.closed_form.volume_cm3, &self.closed_form.torque_nm),
                    }],
                    equal_axes: false,
                    lines: false,
                },
                Panel {
                    title: format!(
                        "Monte Carlo W_num (N = {}), T_num",
                        self.numeric.config.samples
                    ),
                    x_label: "W (cm³)".into(),
                    y_label: "T (N·m)".into(),
                    series: vec![Series {
                        label: "i = 1..4".into(),
                        points: scatter(&self.numeric.volume_cm3, &self.numeric.torque_nm),
                    }],
                    equal_axes: false,
                    lines: false,
                },
            ],
            2,
        )
    }

    /// Fig. 7 (the utilities) and Fig. 8 (AU per design).
    fn utility_figures(&self, dir: &Path) -> Result<(), String> {
        panels(
            &dir.join("fig7_utilities.svg"),
            "Fig. 7 (assumed, SPEC §2.14): U1 saturates at W_req, U2 reaches 0 at T_cap",
            &[
                Panel {
                    title: format!(
                        "U1(W), W_req = {:.0} cm³",
                        self.utilities.w_req.cubic_centimetres()
                    ),
                    x_label: "W (cm³)".into(),
                    y_label: "U1".into(),
                    series: vec![Series {
                        label: "U1".into(),
                        points: self.utility_curves.u1.clone(),
                    }],
                    equal_axes: false,
                    lines: true,
                },
                Panel {
                    title: format!(
                        "U2(T), T_cap = {} N·m",
                        self.utilities.t_cap.newton_metres()
                    ),
                    x_label: "T (N·m)".into(),
                    y_label: "U2".into(),
                    series: vec![Series {
                        label: "U2".into(),
                        points: self.utility_curves.u2.clone(),
                    }],
                    equal_axes: false,
                    lines: true,
                },
            ],
            2,
        )?;
        bar_chart(
            &dir.join("fig8_aggregate_utility.svg"),
            "Fig. 8: aggregate utility AU(i) = 0.65 U1 + 0.35 U2",
            "AU",
            &(1..=4).map(|i| format!("{i} modules")).collect::<Vec<_>>(),
            &[
                (
                    "closed forms, default utilities".into(),
                    self.closed_form.default.utilities.clone(),
                ),
                (
                    "closed forms, linear utilities".into(),
                    self.closed_form.linear.utilities.clone(),
                ),
                (
                    "numeric, default utilities".into(),
                    self.numeric.default.utilities.clone(),
                ),
            ],
        )
    }

    /// The argmax over K₁ and over the W_req × T_cap map.
    fn sensitivity_figures(&self, dir: &Path) -> Result<(), String> {
        let best = |pts: &[WeightPoint]| -> Vec<(f64, f64)> {
            pts.iter()
                .map(|p| (p.k1, p.decision.best_modules as f64))
                .collect()
        };
        line_plot(
            &dir.join("fig_sensitivity_k1.svg"),
            "argmax AU over K1 (K2 = 1 - K1)",
            "K1",
            "best number of modules",
            &[
                Series {
                    label: "default utilities".into(),
                    points: best(&self.k1_sensitivity.default),
                },
                Series {
                    label: "linear utilities".into(),
                    points: best(&self.k1_sensitivity.linear),
                },
            ],
        )?;
        let (map, grid) = (&self.requirement_map, &self.requirement_grid);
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
        )
    }

    /// `pareto_population.csv`: the search's final population, one design per row.
    fn pareto_csv(&self) -> String {
        let mut csv = String::from(
            "modules,stroke_m,l_prismatic_m,l_roll_m,l_pitch_m,m_prismatic_kg,m_roll_kg,m_pitch_kg,volume_cm3,max_static_torque_nm,total_mass_kg,mean_manipulability,rank\n",
        );
        for s in &self.search.final_population {
            let (d, o) = (&s.design, &s.objectives);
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
                s.rank
            );
        }
        csv
    }

    /// The non-dominated designs of the search, by module count.
    fn pareto_figure(&self, dir: &Path) -> Result<(), String> {
        let pareto: Vec<&SearchedDesign> = self
            .search
            .final_population
            .iter()
            .filter(|s| s.rank == 0)
            .collect();
        let by_modules = |x: usize, y: usize, sx: f64| -> Vec<Series> {
            (1..=8)
                .filter_map(|m| {
                    let pts: Vec<(f64, f64)> = pareto
                        .iter()
                        .filter(|s| s.design.modules == m)
                        .map(|s| (s.objectives[x] * sx, s.objectives[y]))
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
                "NSGA-II non-dominated designs (population {}, {} generations, seed {})",
                self.search.population, self.search.generations, self.seed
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
        )
    }

    /// `report.md`.
    fn report(&self) -> String {
        let (c, n) = (&self.closed_form, &self.numeric);
        let mut md = String::from(
            "# E1 — design optimisation of the number of modules (eqs. 2–5)\n\n| i | W(i) (cm³) | T(i) (N·m) | AU default | AU linear | W_num (cm³) | T_num (N·m) | AU numeric |\n|---|---|---|---|---|---|---|---|\n",
        );
        for i in 0..c.volume_cm3.len() {
            let _ = writeln!(
                md,
                "| {} | {:.1} | {:.3} | {:.3} | {:.3} | {:.0} | {:.3} | {:.3} |",
                i + 1,
                c.volume_cm3[i],
                c.torque_nm[i],
                c.default.utilities[i],
                c.linear.utilities[i],
                n.volume_cm3[i],
                n.torque_nm[i],
                n.default.utilities[i]
            );
        }
        let _ = writeln!(
            md,
            "\nContinuous search: {} evaluations, {} non-dominated designs (`pareto_population.csv`, `fig_pareto_front.svg`).",
            self.search.evaluations, self.search.pareto_size
        );
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{Budget, Verdict};

    /// E1 on the quick budget against SPEC §4 checks 45 and 46: the closed forms W(i), T(i)
    /// within 0.1 % of the references, the four alternatives non-dominated, AU with the default
    /// utilities within 0.002 of (0.458, 0.755, 0.650, 0.650) with argmax 2, argmax 3 with
    /// linear utilities; each verdict follows the number it is computed from.
    #[test]
    fn e1_closed_forms_and_argmax_match_the_spec() {
        let r = run(&Config::new(Budget::Quick).unwrap()).unwrap();
        let c = &r.closed_form;
        // ±0.1 % of each reference, or half a unit of its last printed digit where that is
        // wider: T(1) = 0.02514 is printed as 0.025, two significant digits.
        let close = |got: &[f64], want: [f64; 4], half_unit: f64| {
            assert_eq!(got.len(), 4);
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g - w).abs() <= (1e-3 * w).max(half_unit),
                    "{got:?} vs {want:?}"
                );
            }
        };
        close(&c.volume_cm3, [254.5, 1239.6, 4661.0, 4883.9], 0.05);
        close(&c.torque_nm, [0.025, 1.508, 5.380, 11.665], 5e-4);
        assert!(c.torque_nm.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(c.non_dominated, [0, 1, 2, 3]);
        for (au, want) in c.default.utilities.iter().zip([0.458, 0.755, 0.650, 0.650]) {
            assert!((au - want).abs() <= 0.002, "{:?}", c.default.utilities);
        }
        assert_eq!(c.default.best_modules, 2);
        assert_eq!(c.linear.best_modules, 3);
        let claim = |id: &str| r.claims.iter().find(|c| c.id == id).unwrap().verdict;
        assert_eq!(claim("E1-nondominated"), Verdict::UnderAssumptions);
        assert_eq!(claim("E1-argmax"), Verdict::UnderAssumptions);
        // Eq. 3 as printed, recomputed from the fields: ½ W/max W + ½ T/max T rewards torque
        // and picks 4 modules, so the claim that it gives the adopted design fails.
        let (w_top, t_top) = (c.volume_cm3[3], c.torque_nm[3]);
        let printed_best = (0..4)
            .max_by(|&a, &b| {
                let s = |i: usize| 0.5 * c.volume_cm3[i] / w_top + 0.5 * c.torque_nm[i] / t_top;
                s(a).total_cmp(&s(b))
            })
            .map(|i| i + 1);
        assert_eq!(printed_best, Some(4));
        assert_eq!(
            claim("E1-eq3"),
            verdict::reproduced_if(printed_best == Some(c.default.best_modules))
        );
        assert_eq!(claim("E1-eq3"), Verdict::NotReproduced);
        // The numeric counterparts and the search ran at the quick sizes.
        assert_eq!(r.numeric.volume_cm3.len(), 4);
        assert!(r.numeric.torque_nm.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(r.search.final_population.len(), 8);
        assert_eq!(
            r.search.pareto_size,
            r.search
                .final_population
                .iter()
                .filter(|s| s.rank == 0)
                .count()
        );
    }
}
