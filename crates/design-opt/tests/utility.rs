//! SPEC check 46 (AU and argmax with the default and the linear utilities), the §2.14
//! robustness statements on the E1 grid, the K₁ sweep, check 50 (units guard), and the
//! non-dominated set and argmax rules.

use modex_design_opt::closed_form::{Alternative, DesignParameters, closed_form_alternatives};
use modex_design_opt::utility::{
    RequirementGrid, UtilityConfig, UtilityShape, aggregate_utilities, argmax, decide_default,
    decide_linear, linear_aggregate_utilities, requirement_sensitivity, torque_utility,
    weight_sensitivity, workspace_utility,
};
use modex_design_opt::{DesignError, Sense, Torque, Volume, non_dominated};
use proptest::prelude::*;

fn defaults() -> [Alternative; 4] {
    closed_form_alternatives(&DesignParameters::default()).expect("the defaults are valid")
}

#[test]
fn spec_check_46_default_utilities() {
    let d = decide_default(&defaults(), &UtilityConfig::default()).unwrap();
    println!(
        "check 46: AU = {:?}, argmax {}",
        d.utilities, d.best_modules
    );
    let want = [0.458, 0.755, 0.650, 0.650];
    for (i, (&got, &w)) in d.utilities.iter().zip(&want).enumerate() {
        assert!((got - w).abs() <= 0.002, "AU({}) = {got}, want {w}", i + 1);
    }
    assert_eq!(d.best_modules, 2);
    assert_eq!(d.tied_modules, [2]);
    // AU(3) = AU(4) = K₁ exactly: both saturate U₁ and zero U₂.
    assert_eq!(d.utilities[2], 0.65);
    assert_eq!(d.utilities[3], 0.65);
}

#[test]
fn spec_check_46_linear_utilities_choose_three() {
    let d = decide_linear(&defaults(), 0.65, 0.35).unwrap();
    println!(
        "check 46: linear AU = {:?}, argmax {}",
        d.utilities, d.best_modules
    );
    let want = [0.35, 0.444, 0.808, 0.65];
    for (i, (&got, &w)) in d.utilities.iter().zip(&want).enumerate() {
        assert!(
            (got - w).abs() <= 0.002,
            "linear AU({}) = {got}, want {w}",
            i + 1
        );
    }
    assert_eq!(d.best_modules, 3);
    // The extremes are exact: U₁(1) = 0, U₂(1) = 1, U₁(4) = 1, U₂(4) = 0.
    assert_eq!(d.utilities[0], 0.35);
    assert_eq!(d.utilities[3], 0.65);
}

fn grid_with_w_req(lo: f64, hi: f64, steps: usize) -> RequirementGrid {
    RequirementGrid {
        w_req_min_cm3: lo,
        w_req_max_cm3: hi,
        w_req_steps: steps,
        ..RequirementGrid::default()
    }
}

#[test]
fn robustness_argmax_two_below_w2_for_t_cap_at_least_1_75() {
    // §2.14: argmax = 2 for any W_req ≤ W(2) ≈ 1240 cm³ when T_cap ≥ 1.75 N·m — on the E1
    // range (W_req ≥ 500 cm³; below W(1) one module would saturate U₁ too). Dense in W_req.
    let alternatives = defaults();
    let w2 = alternatives[1].volume.cubic_centimetres();
    let map = requirement_sensitivity(&alternatives, 0.65, 0.35, &grid_with_w_req(500.0, w2, 200))
        .unwrap();
    for (r, w) in map.w_req_cm3.iter().enumerate() {
        for (c, &t) in map.t_cap.iter().enumerate() {
            if t >= 1.75 {
                assert_eq!(map.best_modules[r][c], 2, "W_req {w}, T_cap {t}");
            }
        }
    }
    // …and 1.75 is where it starts on the 0.25 grid at W_req = 500 cm³: 1.5 does not hold.
    let at_500 = map.t_cap_where(0, 2);
    assert_eq!(at_500.first().copied(), Some(1.75), "{at_500:?}");
}

#[test]
fn robustness_t_cap_intervals_at_1500_and_1800() {
    let map =
        requirement_sensitivity(&defaults(), 0.65, 0.35, &RequirementGrid::default()).unwrap();
    let row = |w: f64| map.w_req_cm3.iter().position(|&x| x == w).unwrap();
    let interval = |w: f64| {
        let t = map.t_cap_where(row(w), 2);
        // Contiguous on the 0.25 N·m grid.
        assert!(
            t.windows(2).all(|p| (p[1] - p[0] - 0.25).abs() < 1e-12),
            "{t:?}"
        );
        (t[0], t[t.len() - 1])
    };
    assert_eq!(interval(1500.0), (2.25, 12.0));
    assert_eq!(interval(1800.0), (3.75, 6.5));
    // It fails for W_req ≥ 2500 cm³.
    for (r, &w) in map.w_req_cm3.iter().enumerate() {
        if w >= 2500.0 {
            assert!(map.t_cap_where(r, 2).is_empty(), "W_req {w}");
        }
    }
    assert_eq!(map.best_modules.len(), 51);
    assert_eq!(map.best_modules[0].len(), 119);
}

#[test]
fn weight_sweep_ends_and_default() {
    let a = defaults();
    let cfg = UtilityConfig::default();
    let sweep = weight_sensitivity(&a, &cfg, UtilityShape::Saturating, 101).unwrap();
    assert_eq!(sweep.len(), 101);
    // K₁ = 0: torque only, one module (the smallest T). K₁ = 1: workspace only, U₁ saturates
    // for 3 and 4 modules, the tie goes to the fewer modules.
    assert_eq!(sweep[0].decision.best_modules, 1);
    assert_eq!(sweep[100].decision.best_modules, 3);
    assert_eq!(sweep[100].decision.tied_modules, [3, 4]);
    assert_eq!(sweep[65].decision.best_modules, 2);
    assert!((sweep[65].k1 - 0.65).abs() < 1e-15 && (sweep[65].k2 - 0.35).abs() < 1e-15);
    let linear = weight_sensitivity(&a, &cfg, UtilityShape::Linear, 101).unwrap();
    assert_eq!(linear[0].decision.best_modules, 1);
    assert_eq!(linear[100].decision.best_modules, 4);
    assert_eq!(linear[65].decision.best_modules, 3);
    assert!(weight_sensitivity(&a, &cfg, UtilityShape::Linear, 1).is_err());
}

/// Check 50: the same alternatives stated in cm³/N·m, in m³/N·m and in mm³/N·mm give the
/// same AU (to 1e-12: each unit conversion rounds) and the same argmax, for both utility shapes.
#[test]
fn spec_check_50_units_guard() {
    let a = defaults();
    let w_cm3: Vec<f64> = a.iter().map(|x| x.volume.cubic_centimetres()).collect();
    let t_nm: Vec<f64> = a.iter().map(|x| x.torque.newton_metres()).collect();
    let build =
        |v: &dyn Fn(f64) -> Volume, t: &dyn Fn(f64) -> Torque, scale_w: f64, scale_t: f64| {
            (0..4)
                .map(|i| Alternative {
                    modules: i + 1,
                    volume: v(w_cm3[i] * scale_w),
                    torque: t(t_nm[i] * scale_t),
                })
                .collect::<Vec<_>>()
        };
    let in_cm3 = build(
        &Volume::from_cubic_centimetres,
        &Torque::from_newton_metres,
        1.0,
        1.0,
    );
    let in_m3 = build(
        &Volume::from_cubic_metres,
        &Torque::from_newton_metres,
        1e-6,
        1.0,
    );
    let in_mm = build(
        &Volume::from_cubic_millimetres,
        &Torque::from_newton_millimetres,
        1e3,
        1e3,
    );
    let cfg_cm3 = UtilityConfig::default();
    let cfg_m3 = UtilityConfig {
        w_req: Volume::from_cubic_metres(1.5e-3),
        ..cfg_cm3
    };
    let cfg_mm = UtilityConfig {
        w_req: Volume::from_cubic_millimetres(1.5e6),
        t_cap: Torque::from_newton_millimetres(4000.0),
        ..cfg_cm3
    };
    let reference = decide_default(&in_cm3, &cfg_cm3).unwrap();
    for (alts, cfg) in [(&in_m3, &cfg_m3), (&in_mm, &cfg_mm), (&in_cm3, &cfg_m3)] {
        let d = decide_default(alts, cfg).unwrap();
        assert_eq!(d.best_modules, reference.best_modules);
        for (x, y) in d.utilities.iter().zip(&reference.utilities) {
            assert!(
                (x - y).abs() < 1e-12,
                "{:?} vs {:?}",
                d.utilities,
                reference.utilities
            );
        }
        let l = decide_linear(alts, 0.65, 0.35).unwrap();
        let l0 = decide_linear(&in_cm3, 0.65, 0.35).unwrap();
        assert_eq!(l.best_modules, l0.best_modules);
        for (x, y) in l.utilities.iter().zip(&l0.utilities) {
            assert!((x - y).abs() < 1e-12);
        }
    }
    // A whole closed-form pipeline in other length units: every length scaled by s (a change
    // of unit) scales W by s³ and T by s; with W_req, T_cap scaled alike, AU is unchanged.
    let p = DesignParameters::default();
    for s in [1e-3, 1e3, 7.0] {
        let q = DesignParameters {
            l0: p.l0 * s,
            l1: p.l1 * s,
            l2: p.l2 * s,
            l3: p.l3 * s,
            ..p
        };
        let cfg = UtilityConfig {
            w_req: Volume::from_cubic_metres(cfg_cm3.w_req.cubic_metres() * s * s * s),
            t_cap: Torque::from_newton_metres(cfg_cm3.t_cap.newton_metres() * s),
            ..cfg_cm3
        };
        let d = decide_default(&closed_form_alternatives(&q).unwrap(), &cfg).unwrap();
        assert_eq!(d.best_modules, 2);
        for (x, y) in d.utilities.iter().zip(&reference.utilities) {
            assert!((x - y).abs() < 1e-12, "s = {s}: {:?}", d.utilities);
        }
    }
}

#[test]
fn config_files_state_w_req_in_cm3() {
    let json = serde_json::to_string(&UtilityConfig::default()).unwrap();
    assert!(json.contains("\"w_req_cm3\":1500"), "{json}");
    let cfg: UtilityConfig =
        serde_json::from_str(r#"{"w_req_cm3": 1800, "t_cap": 6.5, "k1": 0.65, "k2": 0.35}"#)
            .unwrap();
    assert!((cfg.w_req.cubic_metres() - 1.8e-3).abs() < 1e-18);
    assert!(
        serde_json::from_str::<UtilityConfig>(
            r#"{"w_req": 1800, "t_cap": 6.5, "k1": 0.65, "k2": 0.35}"#
        )
        .is_err()
    );
    let bad = UtilityConfig {
        t_cap: Torque::from_newton_metres(0.0),
        ..UtilityConfig::default()
    };
    assert!(matches!(
        aggregate_utilities(&defaults(), &bad),
        Err(DesignError::InvalidParameter { field, .. }) if field == "t_cap"
    ));
    let negative_weight = UtilityConfig {
        k1: -0.1,
        ..UtilityConfig::default()
    };
    assert!(aggregate_utilities(&defaults(), &negative_weight).is_err());
    assert!(linear_aggregate_utilities(&[], 0.5, 0.5).is_err());
}

#[test]
fn utilities_are_monotone_and_bounded() {
    let w_req = Volume::from_cubic_centimetres(1500.0);
    let t_cap = Torque::from_newton_metres(4.0);
    let mut last = (-1.0, 2.0);
    for k in 0..=100 {
        let u1 = workspace_utility(Volume::from_cubic_centimetres(30.0 * k as f64), w_req);
        let u2 = torque_utility(Torque::from_newton_metres(0.08 * k as f64), t_cap);
        assert!((0.0..=1.0).contains(&u1) && (0.0..=1.0).contains(&u2));
        assert!(u1 >= last.0 && u2 <= last.1);
        last = (u1, u2);
    }
    assert_eq!(workspace_utility(w_req, w_req), 1.0);
    assert_eq!(torque_utility(t_cap, t_cap), 0.0);
}

#[test]
fn argmax_reports_ties_and_picks_the_smallest_index() {
    let a = argmax(&[0.1, 0.7, 0.3, 0.7]).unwrap();
    assert_eq!((a.best, a.tied.as_slice(), a.value), (1, &[1, 3][..], 0.7));
    // Within TIE_TOLERANCE = 1e-12 is a tie; beyond it is not.
    assert_eq!(argmax(&[0.5, 0.5 + 1e-13]).unwrap().tied, [0, 1]);
    assert_eq!(argmax(&[0.5, 0.5 + 1e-9]).unwrap().tied, [1]);
    assert!(matches!(argmax(&[]), Err(DesignError::Empty { .. })));
    assert!(matches!(
        argmax(&[0.1, f64::NAN]),
        Err(DesignError::NotFinite { index: 1, .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// The non-dominated set for random points with random senses: no member is dominated,
    /// every non-member is dominated by a member, and flipping a sense is negating a column.
    #[test]
    fn non_dominated_set_is_the_pareto_set(
        raw in prop::collection::vec(prop::collection::vec(0u8..5, 3), 1..30),
        maximise in prop::collection::vec(any::<bool>(), 3),
    ) {
        let senses: Vec<Sense> = maximise
            .iter()
            .map(|&m| if m { Sense::Maximise } else { Sense::Minimise })
            .collect();
        let points: Vec<Vec<f64>> =
            raw.iter().map(|p| p.iter().map(|&v| f64::from(v)).collect()).collect();
        let set = non_dominated(&points, &senses).unwrap();
        prop_assert!(!set.is_empty());
        let dominates = |a: &[f64], b: &[f64]| {
            let mut strictly = false;
            for k in 0..3 {
                let (x, y) = if maximise[k] { (-a[k], -b[k]) } else { (a[k], b[k]) };
                if x > y { return false; }
                strictly |= x < y;
            }
            strictly
        };
        for i in 0..points.len() {
            let dominated = points.iter().any(|q| dominates(q, &points[i]));
            prop_assert_eq!(set.contains(&i), !dominated);
            if dominated {
                prop_assert!(set.iter().any(|&m| dominates(&points[m], &points[i])));
            }
        }
        let negated: Vec<Vec<f64>> = points
            .iter()
            .map(|p| p.iter().zip(&maximise).map(|(&v, &m)| if m { -v } else { v }).collect())
            .collect();
        prop_assert_eq!(non_dominated(&negated, &[Sense::Minimise; 3]).unwrap(), set);
    }
}

#[test]
fn non_dominated_rejects_ragged_or_nan_points() {
    let senses = [Sense::Minimise, Sense::Maximise];
    assert!(matches!(
        non_dominated(&[vec![1.0, 2.0], vec![1.0]], &senses),
        Err(DesignError::DimensionMismatch {
            expected: 2,
            got: 1,
            ..
        })
    ));
    assert!(non_dominated(&[[1.0, f64::NAN]], &senses).is_err());
    // Duplicates do not dominate each other.
    assert_eq!(
        non_dominated(&[[1.0, 1.0], [1.0, 1.0], [2.0, 0.0]], &senses).unwrap(),
        [0, 1]
    );
}
