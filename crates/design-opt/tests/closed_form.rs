//! SPEC check 45 (closed forms W(i), T(i) and their orderings), the exact §2.14 thresholds as
//! properties, and parameter validation.

use modex_design_opt::closed_form::{
    DesignParameters, K, closed_form_alternatives, max_static_torque_joint3,
    reachable_workspace_volume, workspace_increase_threshold, workspace_increasing_threshold,
    workspace_positive_threshold,
};
use modex_design_opt::{DesignError, Sense, non_dominated};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn within(got: f64, want: f64, rel: f64) -> bool {
    ((got - want) / want).abs() <= rel
}

#[test]
fn spec_check_45_default_values() {
    let p = DesignParameters::default();
    let w = [254.5, 1239.6, 4661.0, 4883.9];
    let t = [0.025, 1.508, 5.380, 11.665];
    for i in 1..=4 {
        let wi = reachable_workspace_volume(&p, i)
            .unwrap()
            .cubic_centimetres();
        let ti = max_static_torque_joint3(&p, i).unwrap().newton_metres();
        println!("check 45: W({i}) = {wi:.2} cm³, T({i}) = {ti:.4} N·m");
        assert!(within(wi, w[i - 1], 1e-3), "W({i}) = {wi}");
        // T(1) = 0.02514 is printed to 2 significant digits; ±0.1 % of 0.025 is narrower
        // than its rounding, so it is checked at the printed precision (±0.0005).
        if i == 1 {
            assert!((ti - t[0]).abs() <= 5e-4, "T(1) = {ti}");
        } else {
            assert!(within(ti, t[i - 1], 1e-3), "T({i}) = {ti}");
        }
    }
    // T(1) from its formula by hand: 0.125 · L₃M₃ · g(π + √2).
    let t1 = 0.125 * 0.03 * 0.15 * 9.81 * (std::f64::consts::PI + 2f64.sqrt());
    let got = max_static_torque_joint3(&p, 1).unwrap().newton_metres();
    assert!((got - t1).abs() < 1e-15, "{got} vs {t1}");
}

/// Log-uniform positive parameters over four decades.
fn random_parameters(rng: &mut ChaCha8Rng) -> DesignParameters {
    let mut draw = || 10f64.powf(rng.random::<f64>() * 4.0 - 3.0);
    DesignParameters::new(
        [draw(), draw(), draw(), draw()],
        [draw(), draw(), draw()],
        draw() * 10.0,
    )
    .expect("positive parameters")
}

#[test]
fn spec_check_45_torque_increases_for_random_parameters() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    for k in 0..1000 {
        let p = random_parameters(&mut rng);
        let t: Vec<f64> = (1..=4)
            .map(|i| max_static_torque_joint3(&p, i).unwrap().newton_metres())
            .collect();
        assert!(
            t.windows(2).all(|w| w[1] > w[0]),
            "set {k}: {p:?} gives T = {t:?}"
        );
    }
}

fn workspace_strictly_increasing(ratio: f64) -> bool {
    let p = DesignParameters {
        l0: ratio * 0.03,
        l3: 0.03,
        ..DesignParameters::default()
    };
    let w: Vec<f64> = (1..=4)
        .map(|i| {
            reachable_workspace_volume(&p, i)
                .expect("valid parameters")
                .cubic_metres()
        })
        .collect();
    w.windows(2).all(|w| w[1] > w[0])
}

#[test]
fn spec_check_45_workspace_increases_iff_ratio_above_8k() {
    let threshold = 8.0 * (2.0 - 2f64.sqrt());
    assert!((workspace_increasing_threshold() - threshold).abs() < 1e-15);
    assert!((threshold - 4.686).abs() < 1e-3);
    assert!(workspace_strictly_increasing(4.8));
    assert!(!workspace_strictly_increasing(4.6));
    // Either side of the threshold, by a relative 1e-9.
    assert!(workspace_strictly_increasing(threshold * (1.0 + 1e-9)));
    assert!(!workspace_strictly_increasing(threshold * (1.0 - 1e-9)));
}

#[test]
fn the_paper_non_domination_claim_holds_iff_w_increases() {
    let senses = [Sense::Maximise, Sense::Minimise];
    let points = |ratio: f64| -> Vec<[f64; 2]> {
        let p = DesignParameters {
            l0: ratio * 0.03,
            l3: 0.03,
            ..DesignParameters::default()
        };
        closed_form_alternatives(&p)
            .unwrap()
            .iter()
            .map(|a| [a.volume.cubic_metres(), a.torque.newton_metres()])
            .collect()
    };
    // Defaults (ratio 6): Fig. 6's claim, all four mutually non-dominated.
    assert_eq!(non_dominated(&points(6.0), &senses).unwrap(), [0, 1, 2, 3]);
    // At 4.6, W(4) < W(3) while T(4) > T(3): four modules are dominated by three.
    assert_eq!(non_dominated(&points(4.6), &senses).unwrap(), [0, 1, 2]);
}

#[test]
fn thresholds_match_the_spec_rounding() {
    assert!((workspace_increase_threshold(1).unwrap() - 0.33 * K).abs() < 1e-15);
    assert!((workspace_increase_threshold(2).unwrap() / K - 0.406).abs() < 5e-4);
    assert!((workspace_increase_threshold(3).unwrap() - 8.0 * K).abs() < 1e-15);
    assert_eq!(workspace_positive_threshold(1).unwrap(), 0.0);
    // SPEC: W(4) > 0 iff L₀/L₃ > 19.5k/11.5 ≈ 0.993; Reading G's "W(2) < 0 below 0.155".
    assert!((workspace_positive_threshold(4).unwrap() - 0.993).abs() < 1e-3);
    assert!((workspace_positive_threshold(2).unwrap() - 0.155).abs() < 1e-3);
    assert!(workspace_increase_threshold(0).is_err());
    assert!(workspace_increase_threshold(4).is_err());
    assert!(workspace_positive_threshold(5).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// §2.14's pairwise conditions, exactly: W(i+1) > W(i) iff L₀/L₃ > threshold(i), and
    /// W(i) > 0 iff L₀/L₃ > positive_threshold(i), for any L₃ and any ratio not within a
    /// relative 1e-9 of the threshold (where rounding decides).
    #[test]
    fn pairwise_workspace_thresholds(
        l3 in 1e-3f64..1.0,
        log_ratio in -3.0f64..3.0,
        i in 1usize..4,
    ) {
        let ratio = 10f64.powf(log_ratio);
        let p = DesignParameters { l0: ratio * l3, l3, ..DesignParameters::default() };
        let w = |i| reachable_workspace_volume(&p, i).unwrap().cubic_metres();
        let t = workspace_increase_threshold(i).unwrap();
        prop_assume!(((ratio - t) / t).abs() > 1e-9);
        prop_assert_eq!(w(i + 1) > w(i), ratio > t, "i = {}, ratio {}, threshold {}", i, ratio, t);
        let z = workspace_positive_threshold(i + 1).unwrap();
        prop_assume!(((ratio - z) / z).abs() > 1e-9);
        prop_assert_eq!(w(i + 1) > 0.0, ratio > z);
    }
}

#[test]
fn module_counts_outside_one_to_four_are_errors() {
    let p = DesignParameters::default();
    for i in [0, 5, 100] {
        assert!(matches!(
            reachable_workspace_volume(&p, i),
            Err(DesignError::ModuleCountOutOfRange { value, min: 1, max: 4, .. }) if value == i
        ));
        assert!(max_static_torque_joint3(&p, i).is_err());
    }
}

#[test]
fn invalid_parameters_name_the_field_and_value() {
    let d = DesignParameters::default();
    let cases: [(&str, DesignParameters); 4] = [
        ("l0", DesignParameters { l0: 0.0, ..d }),
        ("l3", DesignParameters { l3: -0.03, ..d }),
        ("m2", DesignParameters { m2: f64::NAN, ..d }),
        (
            "g",
            DesignParameters {
                g: f64::INFINITY,
                ..d
            },
        ),
    ];
    for (name, p) in cases {
        let err = p.validate().unwrap_err();
        assert!(
            matches!(&err, DesignError::InvalidParameter { field, .. } if field == name),
            "{name}: {err}"
        );
        assert!(err.to_string().contains(name), "{err}");
        // Every computation refuses them too.
        assert!(reachable_workspace_volume(&p, 2).is_err());
        assert!(max_static_torque_joint3(&p, 2).is_err());
    }
    assert!(DesignParameters::new([0.18, 0.08, 0.07, 0.03], [0.3, 0.3, 0.15], 9.81).is_ok());
    let err = DesignParameters::new([0.18, 0.08, 0.07, 0.03], [0.3, -1.0, 0.15], 9.81).unwrap_err();
    assert!(
        err.to_string().contains("m2") && err.to_string().contains("-1.0"),
        "{err}"
    );
}

#[test]
fn deserialising_validates() {
    let ok = r#"{"l0":0.18,"l1":0.08,"l2":0.07,"l3":0.03,"m1":0.3,"m2":0.3,"m3":0.15,"g":9.81}"#;
    let p: DesignParameters = serde_json::from_str(ok).unwrap();
    assert_eq!(p, DesignParameters::default());
    let negative = ok.replace("\"l1\":0.08", "\"l1\":-0.08");
    let err = serde_json::from_str::<DesignParameters>(&negative).unwrap_err();
    assert!(err.to_string().contains("l1"), "{err}");
    let unknown = ok.replace("\"g\":9.81", "\"g\":9.81,\"l4\":1");
    assert!(serde_json::from_str::<DesignParameters>(&unknown).is_err());
}
