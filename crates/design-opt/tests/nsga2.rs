//! NSGA-II: convergence on ZDT1/ZDT2 against the exact front hypervolume, bit-identical
//! results for 1 and 2 threads, ask/tell through JSON, integer variables, and the building
//! blocks (fast non-dominated sort, crowding, 2-D hypervolume) against their definitions.

use modex_design_opt::nsga2::{self, Candidate, Nsga2, Nsga2Options, Problem, Variable};
use modex_design_opt::pareto::{ParetoWorkspace, Sense, dominates, hypervolume_2d, non_dominated};
use modex_design_opt::zdt::{Zdt, ZdtKind};
use modex_design_opt::{DesignError, Nsga2Report};
use proptest::prelude::*;

/// The reference point of the convergence tests (both objectives minimised). (1.1, 1.1)
/// rather than (1, 1), so the front's extreme points count (SPEC-free choice, stated here).
const REFERENCE: [f64; 2] = [1.1, 1.1];

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool")
        .install(f)
}

fn front_hypervolume(report: &Nsga2Report) -> f64 {
    let mut points: Vec<[f64; 2]> = report
        .pareto_front()
        .iter()
        .map(|i| [i.objectives[0], i.objectives[1]])
        .collect();
    hypervolume_2d(&mut points, REFERENCE).expect("finite points")
}

/// Budget: population 200, 250 generations (50 200 evaluations), Deb's operator settings.
///
/// Why 200 and not 100: N points on the front leave uncovered the staircase gaps between
/// them, ≈ Δ/2 with Δ = 1/(N − 1) (for both fronts, ∫|h'| = 1), so 100 points can reach at
/// best ≈ 99.4 % (ZDT1) and ≈ 99.1 % (ZDT2) of the front's hypervolume at (1.1, 1.1); this
/// implementation reaches 99.2 % and 98.5 % there (seeds 0–3). 200 points move the bound to
/// ≈ 99.5 %, leaving the 1 % criterion to measure convergence rather than the point count.
fn zdt_converges(kind: ZdtKind) {
    let problem = Zdt::new(kind, 30).expect("n = 30 is valid");
    let options = Nsga2Options {
        population: 200,
        generations: 250,
        seed: 0,
        ..Nsga2Options::default()
    };
    let report = nsga2::run(&problem, &options).expect("the run succeeds");
    assert_eq!(report.evaluations, 200 * 251);
    assert_eq!(report.generations, 250);
    let exact = kind
        .front_hypervolume(REFERENCE)
        .expect("a positive reference");
    let hv = front_hypervolume(&report);
    println!(
        "{kind:?}: HV = {hv:.6}, exact front HV = {exact:.6} ({:.3} %), {} points on the front",
        100.0 * hv / exact,
        report.pareto_front().len()
    );
    // No point can dominate the analytic front, so HV ≤ exact up to rounding.
    assert!(hv <= exact + 1e-12, "HV {hv} above the exact {exact}");
    assert!(hv >= 0.99 * exact, "HV {hv} is not within 1 % of {exact}");
}

#[test]
fn zdt1_hypervolume_within_one_percent_of_the_front() {
    zdt_converges(ZdtKind::Zdt1);
}

#[test]
fn zdt2_hypervolume_within_one_percent_of_the_front() {
    zdt_converges(ZdtKind::Zdt2);
}

#[test]
fn exact_front_hypervolumes_match_quadrature() {
    // The closed forms against a composite Simpson rule on the clipped integrand (smooth
    // except at the clipping point, so it converges to ~1e-9 with 2·10⁵ panels).
    for kind in [ZdtKind::Zdt1, ZdtKind::Zdt2] {
        for reference in [[1.0, 1.0], [1.1, 1.1], [0.6, 0.8], [2.0, 0.5]] {
            let exact = kind.front_hypervolume(reference).unwrap();
            let upper = reference[0].min(1.0);
            let f = |x: f64| (reference[1] - kind.front(x)).max(0.0);
            let n = 200_000;
            let h = upper / n as f64;
            let mut s = f(0.0) + f(upper);
            for k in 1..n {
                s += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k as f64 * h);
            }
            let quad = s * h / 3.0 + (reference[0] - 1.0).max(0.0) * reference[1];
            assert!(
                (exact - quad).abs() < 1e-7,
                "{kind:?} {reference:?}: exact {exact} vs quadrature {quad}"
            );
        }
    }
    assert!((ZdtKind::Zdt1.front_hypervolume([1.0, 1.0]).unwrap() - 2.0 / 3.0).abs() < 1e-15);
    assert!((ZdtKind::Zdt2.front_hypervolume([1.0, 1.0]).unwrap() - 1.0 / 3.0).abs() < 1e-15);
    assert!(ZdtKind::Zdt1.front_hypervolume([0.0, 1.0]).is_err());
}

#[test]
fn results_are_bit_identical_for_one_and_two_threads() {
    let problem = Zdt::new(ZdtKind::Zdt1, 30).unwrap();
    let options = Nsga2Options {
        population: 40,
        generations: 30,
        seed: 11,
        ..Nsga2Options::default()
    };
    let one = in_pool(1, || nsga2::run(&problem, &options).unwrap());
    let two = in_pool(2, || nsga2::run(&problem, &options).unwrap());
    assert_eq!(one, two);
    // …and the seed matters.
    let other = nsga2::run(
        &problem,
        &Nsga2Options {
            seed: 12,
            ..options.clone()
        },
    )
    .unwrap();
    assert_ne!(one.population, other.population);
}

#[test]
fn ask_tell_through_json_equals_run() {
    let problem = Zdt::new(ZdtKind::Zdt2, 10).unwrap();
    let options = Nsga2Options {
        population: 20,
        generations: 8,
        seed: 3,
        ..Nsga2Options::default()
    };
    let direct = nsga2::run(&problem, &options).unwrap();
    let mut state = Nsga2::new(
        problem.variables().to_vec(),
        problem.senses().to_vec(),
        options.clone(),
    )
    .unwrap();
    for _ in 0..=options.generations {
        // Checkpoint between generations, as a sharded pipeline does.
        let json = serde_json::to_string(&state).unwrap();
        state = serde_json::from_str(&json).unwrap();
        let asked = state.ask().to_vec();
        assert_eq!(state.ask(), &asked[..], "ask is idempotent until tell");
        let json = serde_json::to_string(&state).unwrap();
        state = serde_json::from_str(&json).unwrap();
        let objectives = nsga2::evaluate_all(&problem, &asked).unwrap();
        state.tell(objectives).unwrap();
    }
    assert_eq!(state.report(), direct);
}

#[test]
fn tell_rejects_bad_objectives_and_keeps_the_state() {
    let problem = Zdt::new(ZdtKind::Zdt1, 5).unwrap();
    let mut state = Nsga2::new(
        problem.variables().to_vec(),
        problem.senses().to_vec(),
        Nsga2Options {
            population: 4,
            ..Nsga2Options::default()
        },
    )
    .unwrap();
    assert!(matches!(state.tell(vec![]), Err(DesignError::Empty { .. })));
    let asked = state.ask().to_vec();
    let mut objectives = nsga2::evaluate_all(&problem, &asked).unwrap();
    assert!(matches!(
        state.tell(objectives[..3].to_vec()),
        Err(DesignError::DimensionMismatch { .. })
    ));
    objectives[2][1] = f64::NAN;
    assert!(matches!(
        state.tell(objectives.clone()),
        Err(DesignError::NotFinite { index: 1, .. })
    ));
    assert_eq!(state.ask(), &asked[..]);
    objectives[2][1] = 0.5;
    state.tell(objectives).unwrap();
    assert_eq!(state.generation(), 1);
}

#[test]
fn invalid_options_and_variables_are_errors() {
    let v = vec![Variable::continuous("x", 0.0, 1.0)];
    let s = vec![Sense::Minimise];
    for population in [0, 3, 5] {
        let o = Nsga2Options {
            population,
            ..Nsga2Options::default()
        };
        assert!(matches!(
            Nsga2::new(v.clone(), s.clone(), o),
            Err(DesignError::InvalidParameter { field, .. }) if field == "population"
        ));
    }
    let o = Nsga2Options {
        crossover_probability: 1.5,
        ..Nsga2Options::default()
    };
    assert!(Nsga2::new(v.clone(), s.clone(), o).is_err());
    let reversed = vec![Variable::continuous("x", 1.0, 0.0)];
    assert!(matches!(
        Nsga2::new(reversed, s.clone(), Nsga2Options::default()),
        Err(DesignError::InvalidParameter { field, .. }) if field.contains("upper")
    ));
    let nan = vec![Variable::continuous("x", f64::NAN, 1.0)];
    assert!(Nsga2::new(nan, s.clone(), Nsga2Options::default()).is_err());
    let half = vec![Variable {
        integer: true,
        ..Variable::continuous("n", 0.5, 3.0)
    }];
    assert!(Nsga2::new(half, s.clone(), Nsga2Options::default()).is_err());
    assert!(Nsga2::new(vec![], s, Nsga2Options::default()).is_err());
    assert!(Nsga2::new(v, vec![], Nsga2Options::default()).is_err());
}

/// A problem over one integer n ∈ 1..=8 and one real x: minimise (n − 5.0)² + x², and
/// minimise (n − 2)² + (x − 1)²; records every decoded n it sees.
struct IntegerProblem {
    variables: Vec<Variable>,
}

impl Problem for IntegerProblem {
    fn variables(&self) -> &[Variable] {
        &self.variables
    }
    fn senses(&self) -> &[Sense] {
        &[Sense::Minimise, Sense::Maximise]
    }
    fn evaluate(&self, c: &Candidate, out: &mut [f64]) -> Result<(), DesignError> {
        let (n, x) = (c.variables[0], c.variables[1]);
        out[0] = (n - 5.0).powi(2) + x * x;
        // Maximised: the negation of the second distance.
        out[1] = -((n - 2.0).powi(2) + (x - 1.0).powi(2));
        Ok(())
    }
}

#[test]
fn integer_variables_decode_to_every_integer_in_range() {
    let problem = IntegerProblem {
        variables: vec![
            Variable::integer("n", 1, 8),
            Variable::continuous("x", -2.0, 2.0),
        ],
    };
    let mut state = Nsga2::new(
        problem.variables.clone(),
        problem.senses().to_vec(),
        Nsga2Options {
            population: 200,
            generations: 0,
            ..Nsga2Options::default()
        },
    )
    .unwrap();
    let initial = state.ask().to_vec();
    let mut counts = [0usize; 8];
    for c in &initial {
        let n = c.variables[0];
        assert_eq!(n.fract(), 0.0);
        assert!((1.0..=8.0).contains(&n), "decoded n = {n}");
        assert!((0.5..=8.5).contains(&c.genes[0]), "gene {}", c.genes[0]);
        counts[n as usize - 1] += 1;
    }
    // Equal shares of the gene range: every integer, ends included, is drawn (200 draws,
    // P(an end value never drawn) = (7/8)^200 ≈ 2.5e-12).
    assert!(counts.iter().all(|&c| c > 0), "counts {counts:?}");
    let report = nsga2::run(
        &problem,
        &Nsga2Options {
            population: 40,
            generations: 40,
            ..Nsga2Options::default()
        },
    )
    .unwrap();
    // The Pareto set of the two distances is n ∈ {2..5} along the segment between the optima;
    // every front member's n is an integer in that range.
    for ind in report.pareto_front() {
        let n = ind.candidate.variables[0];
        assert!((2.0..=5.0).contains(&n), "front member with n = {n}");
    }
}

#[test]
fn hypervolume_of_hand_made_sets() {
    let mut two = [[0.5, 0.0], [0.0, 0.5]];
    assert!((hypervolume_2d(&mut two, [1.0, 1.0]).unwrap() - 0.75).abs() < 1e-15);
    // A dominated point and a point outside the reference box add nothing.
    let mut more = [[0.5, 0.0], [0.6, 0.6], [0.0, 0.5], [1.2, -1.0], [0.0, 0.5]];
    assert!((hypervolume_2d(&mut more, [1.0, 1.0]).unwrap() - 0.75).abs() < 1e-15);
    assert_eq!(hypervolume_2d(&mut [], [1.0, 1.0]).unwrap(), 0.0);
    assert!(hypervolume_2d(&mut [[f64::NAN, 0.0]], [1.0, 1.0]).is_err());
}

fn grid_hypervolume(points: &[[f64; 2]], reference: [f64; 2], cells: usize) -> f64 {
    // Cell-centre count over [0, 1]²: exact for points on the 1/cells grid.
    let h = 1.0 / cells as f64;
    let mut covered = 0;
    for i in 0..cells {
        for j in 0..cells {
            let (x, y) = ((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
            if x < reference[0] && y < reference[1] && points.iter().any(|p| p[0] <= x && p[1] <= y)
            {
                covered += 1;
            }
        }
    }
    covered as f64 * h * h
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn hypervolume_equals_the_covered_area(
        raw in prop::collection::vec((0u32..40, 0u32..40), 0..12)
    ) {
        // Points on a 1/40 grid make the cell count exact.
        let points: Vec<[f64; 2]> =
            raw.iter().map(|&(a, b)| [a as f64 / 40.0, b as f64 / 40.0]).collect();
        let mut sorted = points.clone();
        let hv = hypervolume_2d(&mut sorted, [1.0, 1.0]).unwrap();
        let area = grid_hypervolume(&points, [1.0, 1.0], 40);
        prop_assert!((hv - area).abs() < 1e-12, "hv {} area {}", hv, area);
    }

    #[test]
    fn fast_sort_ranks_match_the_definition(
        raw in prop::collection::vec(prop::collection::vec(0u8..6, 3), 1..40)
    ) {
        // Small integer objectives: many ties and duplicates.
        let points: Vec<Vec<f64>> =
            raw.iter().map(|p| p.iter().map(|&v| f64::from(v)).collect()).collect();
        let senses = [Sense::Minimise; 3];
        let flat: Vec<f64> = points.iter().flatten().copied().collect();
        let mut ws = ParetoWorkspace::default();
        ws.sort(&flat, 3);
        let first = non_dominated(&points, &senses).unwrap();
        prop_assert_eq!(ws.front(0), &first[..]);
        for (i, p) in points.iter().enumerate() {
            let r = ws.rank[i];
            // Dominated by a member of the previous front, by nothing in its own or later ones.
            if r > 0 {
                prop_assert!(ws.front(r - 1).iter().any(|&q| dominates(&points[q], p, &senses)));
            }
            for (q, other) in points.iter().enumerate() {
                if ws.rank[q] >= r {
                    prop_assert!(!dominates(other, p, &senses));
                }
            }
            prop_assert!(ws.crowding[i] >= 0.0);
        }
        let total: usize = (0..ws.fronts()).map(|f| ws.front(f).len()).sum();
        prop_assert_eq!(total, points.len());
    }
}

#[test]
fn crowding_distance_of_a_line() {
    // Five points on f₂ = 1 − f₁ at f₁ = 0, 0.1, 0.4, 0.8, 1 (given out of order): one front;
    // extremes ∞, interior (f₁[k+1] − f₁[k−1]) + (f₂[k−1] − f₂[k+1]) over unit spreads.
    let f1 = [0.4, 0.0, 1.0, 0.1, 0.8];
    let flat: Vec<f64> = f1.iter().flat_map(|&x| [x, 1.0 - x]).collect();
    let mut ws = ParetoWorkspace::default();
    ws.sort(&flat, 2);
    assert_eq!(ws.fronts(), 1);
    assert_eq!(ws.front(0), &[0, 1, 2, 3, 4]);
    assert_eq!(ws.crowding[1], f64::INFINITY);
    assert_eq!(ws.crowding[2], f64::INFINITY);
    let expect = |lo: f64, hi: f64| 2.0 * (hi - lo);
    assert!((ws.crowding[3] - expect(0.0, 0.4)).abs() < 1e-15);
    assert!((ws.crowding[0] - expect(0.1, 0.8)).abs() < 1e-15);
    assert!((ws.crowding[4] - expect(0.4, 1.0)).abs() < 1e-15);
}

/// Constrained domination: with x ∈ [0, 1], objectives (x, 1 − x) and the constraint
/// x ≥ 0.6 (violation max(0, 0.6 − x)), every survivor of a few generations is feasible and
/// the front lies on [0.6, 1]; an infeasible member never outranks a feasible one.
#[test]
fn constrained_domination_keeps_the_feasible_side() {
    use modex_design_opt::nsga2::{Nsga2, Nsga2Options, Variable};
    use modex_design_opt::pareto::Sense;
    let mut nsga = Nsga2::new(
        vec![Variable::continuous("x", 0.0, 1.0)],
        vec![Sense::Minimise, Sense::Minimise],
        Nsga2Options {
            population: 20,
            generations: 10,
            seed: 7,
            ..Nsga2Options::default()
        },
    )
    .unwrap();
    for _ in 0..10 {
        let xs: Vec<f64> = nsga.ask().iter().map(|c| c.variables[0]).collect();
        let objectives = xs.iter().map(|&x| vec![x, 1.0 - x]).collect();
        let violations = xs.iter().map(|&x| (0.6 - x).max(0.0)).collect();
        nsga.tell_constrained(objectives, violations).unwrap();
        let pop = nsga.population();
        let worst_feasible = pop
            .iter()
            .filter(|i| i.violation == 0.0)
            .map(|i| i.rank)
            .max();
        let best_infeasible = pop
            .iter()
            .filter(|i| i.violation > 0.0)
            .map(|i| i.rank)
            .min();
        if let (Some(f), Some(i)) = (worst_feasible, best_infeasible) {
            assert!(f < i, "feasible rank {f} vs infeasible {i}");
        }
    }
    assert!(nsga.population().iter().all(|i| i.violation == 0.0));
    let front = nsga.pareto_front();
    assert!(!front.is_empty());
    assert!(front.iter().all(|i| i.candidate.variables[0] >= 0.6));
    // A violation that is not a number is refused, naming the candidate.
    let n = nsga.ask().len();
    let e = nsga
        .tell_constrained(vec![vec![0.0, 0.0]; n], vec![f64::NAN; n])
        .unwrap_err();
    assert!(
        e.to_string().contains("constraint violation of candidate"),
        "{e}"
    );
}
