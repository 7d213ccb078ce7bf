//! SPEC check 41: BELBIC unit updates against hand computation, the one-sided amygdala
//! update, and the clamp ranges of the Law A and Law B integrals.

mod common;

use common::e8_model;
use modex_control::{
    BelbicLearning, BelbicSmcLawA, BelbicSmcLawAParams, BelbicSmcLawB, BelbicSmcLawBParams,
    BelbicSmcState, BelbicUnit, ControlInput, Controller, ControllerState, CueErrorWeight, Law,
    TunableController,
};
use proptest::prelude::*;

const TOL: f64 = 1e-15;

fn close(what: &str, got: f64, want: f64) {
    assert!(
        (got - want).abs() <= TOL,
        "{what}: got {got:?}, want {want:?} (|Δ| = {:e})",
        (got - want).abs()
    );
}

/// A = G_A SI, OC = G_OC SI, MO = A − OC, ΔG_A = α SI max(0, EC − A), ΔG_OC = β SI (MO − EC),
/// worked by hand for G = (0.25, 0.125), SI = 0.5, EC = 0.375, α = 0.125, β = 0.25.
#[test]
fn spec_check_41_unit_step_matches_hand_computation() {
    let unit = BelbicUnit {
        amygdala_gain: 0.25,
        orbitofrontal_gain: 0.125,
    };
    let plain = BelbicLearning {
        amygdala_rate: 0.125,
        orbitofrontal_rate: 0.25,
        normalised: false,
    };
    let u = unit.update(0.5, 0.375, &plain);
    close("A", u.amygdala_output, 0.125);
    close("OC", u.orbitofrontal_output, 0.0625);
    close("MO", u.model_output, 0.0625);
    // 0.125 · 0.5 · (0.375 − 0.125) and 0.25 · 0.5 · (0.0625 − 0.375).
    close("ΔG_A", u.amygdala_increment, 0.015625);
    close("ΔG_OC", u.orbitofrontal_increment, -0.0390625);
    let mut learned = unit;
    let same = learned.learn(0.5, 0.375, &plain);
    assert_eq!(same, u);
    close("G_A(k+1)", learned.amygdala_gain, 0.265625);
    close("G_OC(k+1)", learned.orbitofrontal_gain, 0.0859375);

    // Normalised: both increments divided by 1 + SI² = 1.25.
    let normalised = BelbicLearning {
        normalised: true,
        ..plain
    };
    let n = unit.update(0.5, 0.375, &normalised);
    close("ΔG_A normalised", n.amygdala_increment, 0.0125);
    close("ΔG_OC normalised", n.orbitofrontal_increment, -0.03125);

    // Non-dyadic values: G = (0.3, −0.2), SI = −0.7, EC = 0.45, α = 0.1, β = 0.2.
    let unit = BelbicUnit {
        amygdala_gain: 0.3,
        orbitofrontal_gain: -0.2,
    };
    let learning = BelbicLearning {
        amygdala_rate: 0.1,
        orbitofrontal_rate: 0.2,
        normalised: true,
    };
    let u = unit.update(-0.7, 0.45, &learning);
    close("A", u.amygdala_output, -0.21);
    close("OC", u.orbitofrontal_output, 0.14);
    close("MO", u.model_output, -0.35);
    // 0.1 · (−0.7) · (0.45 + 0.21) / 1.49 and 0.2 · (−0.7) · (−0.35 − 0.45) / 1.49.
    close("ΔG_A", u.amygdala_increment, -0.0462 / 1.49);
    close("ΔG_OC", u.orbitofrontal_increment, 0.112 / 1.49);
}

proptest! {
    /// The amygdala learns only toward a cue above its output: EC ≤ A gives ΔG_A = 0 exactly.
    #[test]
    fn spec_check_41_amygdala_does_not_learn_below_its_output(
        ga in -10.0..10.0f64,
        goc in -10.0..10.0f64,
        si in -10.0..10.0f64,
        below in 0.0..5.0f64,
        normalised: bool,
    ) {
        let unit = BelbicUnit { amygdala_gain: ga, orbitofrontal_gain: goc };
        let learning = BelbicLearning { amygdala_rate: 0.7, orbitofrontal_rate: 0.3, normalised };
        let ec = ga * si - below;
        let u = unit.update(si, ec, &learning);
        prop_assert_eq!(u.amygdala_increment, 0.0);
        // …while the OFC still learns whenever MO ≠ EC.
        if si != 0.0 && (u.model_output - ec).abs() > 1e-9 {
            prop_assert!(u.orbitofrontal_increment != 0.0);
        }
    }
}

/// Hand-worked input of one E8 sample: e = 0.25, ė = 0.125, Λ = 4, so s = 1.125 on every
/// joint (all values dyadic, so the arithmetic is exact).
/// (q, q̇, q_d, q̇_d, q̈_d).
type Sample3 = ([f64; 3], [f64; 3], [f64; 3], [f64; 3], [f64; 3]);

fn hand_input() -> Sample3 {
    (
        [0.25; 3],  // q
        [0.0; 3],   // q̇
        [0.5; 3],   // q_d
        [0.125; 3], // q̇_d
        [0.0; 3],   // q̈_d
    )
}

fn hand_state() -> BelbicSmcState {
    let mut s = BelbicSmcState::new(3);
    s.samples = 7;
    s.units = vec![
        BelbicUnit {
            amygdala_gain: 0.25,
            orbitofrontal_gain: 0.125,
        };
        3
    ];
    s.integral = vec![0.5, 0.5, 0.96875];
    s.previous_sliding = vec![0.625; 3];
    s.previous_emotional = vec![0.5; 3];
    s.previous_q = vec![0.25 + 0.375, 0.25, 0.25];
    s.previous_qd = vec![0.0, 0.5, 0.0];
    s
}

fn belbic_hand() -> modex_control::BelbicParams {
    modex_control::BelbicParams {
        sensory_weight: vec![2.0; 3],
        cue_control_weight: vec![0.5; 3],
        learning: BelbicLearning {
            amygdala_rate: 0.5,
            orbitofrontal_rate: 0.25,
            normalised: true,
        },
    }
}

/// Law A, one sample from a hand-made state: SI = μ(s − s_prev) = 2(1.125 − 0.625) = 1,
/// EC = |e| SI + δ u_p(k−1) = 0.25 + 0.25 = 0.5, A = 0.25, OC = 0.125, MO = 0.125,
/// ΔG_A = 0.5 · 1 · 0.25 / 2, ΔG_OC = 0.25 · 1 · (0.125 − 0.5) / 2,
/// I = clamp(0.5 + T_s SI MO) = 0.5625 with T_s = 0.5 (joint 3: 1.03125 → 1), u_p = K_m I.
#[test]
fn spec_check_41_law_a_sample_matches_hand_computation() {
    let params = BelbicSmcLawAParams {
        sliding_slope: vec![4.0; 3],
        emotional_gain: vec![2.0; 3],
        belbic: belbic_hand(),
        cue_error_weight: CueErrorWeight::AbsoluteError,
    };
    let mut c = BelbicSmcLawA::new(&e8_model(), params.clone()).unwrap();
    c.restore_state(&ControllerState::BelbicSmcLawA(hand_state()))
        .unwrap();
    let (q, qd, q_d, qd_d, qdd_d) = hand_input();
    let input = ControlInput {
        q: &q,
        qd: &qd,
        q_desired: &q_d,
        qd_desired: &qd_d,
        qdd_desired: &qdd_d,
        sample_time: 0.5,
    };
    let out = c.step(&input).unwrap().clone();
    let sig = c.signals();
    let st = c.state();
    for i in 0..3 {
        close("s", out.sliding[i], 1.125);
        close("SI", sig.sensory_input[i], 1.0);
        close("EC", sig.emotional_cue[i], 0.5);
        close("A", sig.amygdala_output[i], 0.25);
        close("OC", sig.orbitofrontal_output[i], 0.125);
        close("MO", sig.model_output[i], 0.125);
        close("G_A", st.units[i].amygdala_gain, 0.25 + 0.0625);
        close("G_OC", st.units[i].orbitofrontal_gain, 0.125 - 0.046875);
        let integral = if i == 2 { 1.0 } else { 0.5625 };
        close("I", st.integral[i], integral);
        close("u_p", out.emotional[i], 2.0 * integral);
        close("τ − u_n", out.tau[i] - out.equivalent[i], 2.0 * integral);
        assert_eq!(out.robust[i], 0.0);
        close("u_p memory", st.previous_emotional[i], 2.0 * integral);
        close("s memory", st.previous_sliding[i], 1.125);
    }
    assert_eq!(st.samples, 8);

    // γ as the state-increment norm ‖(0.375, 0, 0, 0, 0.5, 0)‖ = 0.625: EC = 0.625 + 0.25.
    let mut c = BelbicSmcLawA::new(
        &e8_model(),
        BelbicSmcLawAParams {
            cue_error_weight: CueErrorWeight::StateIncrement,
            ..params
        },
    )
    .unwrap();
    c.restore_state(&ControllerState::BelbicSmcLawA(hand_state()))
        .unwrap();
    c.step(&input).unwrap();
    for i in 0..3 {
        close("EC (state increment)", c.signals().emotional_cue[i], 0.875);
    }
}

/// Law B, one sample: SI = μ s = 2.25, EC = |e| SI + δ u_p(k−1) = 0.5625 + 0.25 = 0.8125,
/// A = 0.5625, OC = 0.28125, MO = 0.28125, ΔG_A = 0.5 · 2.25 · 0.25 / (1 + 2.25²),
/// ΔG_OC = 0.25 · 2.25 · (0.28125 − 0.8125) / (1 + 2.25²), I = clamp(0.5 + 0.5 |SI MO|, 0, 1)
/// = 0.81640625 (joint 3: 1.28515625 → 1), u_p = K_m I tanh(s/Φ) with Φ = 1.
#[test]
fn spec_check_41_law_b_sample_matches_hand_computation() {
    let params = BelbicSmcLawBParams {
        sliding_slope: vec![4.0; 3],
        emotional_gain: vec![2.0; 3],
        belbic: belbic_hand(),
        boundary_layer: vec![1.0; 3],
    };
    let mut c = BelbicSmcLawB::new(&e8_model(), params).unwrap();
    c.restore_state(&ControllerState::BelbicSmcLawB(hand_state()))
        .unwrap();
    let (q, qd, q_d, qd_d, qdd_d) = hand_input();
    let out = c
        .step(&ControlInput {
            q: &q,
            qd: &qd,
            q_desired: &q_d,
            qd_desired: &qd_d,
            qdd_desired: &qdd_d,
            sample_time: 0.5,
        })
        .unwrap()
        .clone();
    let (sig, st) = (c.signals(), c.state());
    let norm = 1.0 + 2.25 * 2.25;
    for i in 0..3 {
        close("SI", sig.sensory_input[i], 2.25);
        close("EC", sig.emotional_cue[i], 0.8125);
        close("A", sig.amygdala_output[i], 0.5625);
        close("OC", sig.orbitofrontal_output[i], 0.28125);
        close("MO", sig.model_output[i], 0.28125);
        close("G_A", st.units[i].amygdala_gain, 0.25 + 0.28125 / norm);
        close(
            "G_OC",
            st.units[i].orbitofrontal_gain,
            0.125 - 0.298828125 / norm,
        );
        let integral = if i == 2 { 1.0 } else { 0.81640625 };
        close("I", st.integral[i], integral);
        close("u_p", out.emotional[i], 2.0 * integral * 1.125f64.tanh());
    }
}

/// Law A with learning rates high enough to swing MO through both signs.
fn law_a_aggressive() -> BelbicSmcLawAParams {
    let mut p = BelbicSmcLawAParams::e8();
    p.belbic.sensory_weight = vec![100.0; 3];
    p.belbic.learning.amygdala_rate = 10.0;
    p.belbic.learning.orbitofrontal_rate = 5.0;
    p.belbic.learning.normalised = false;
    p
}

fn law_b_aggressive() -> BelbicSmcLawBParams {
    let mut p = BelbicSmcLawBParams::e8();
    p.belbic.sensory_weight = vec![100.0; 3];
    p.belbic.learning.normalised = false;
    p
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Whatever the inputs, the integral stays in [−1, 1] (Law A) or [0, 1] (Law B), and so
    /// |u_p,i| ≤ K_m,i; a sample whose weights overflow fails and leaves the state as it was.
    #[test]
    fn spec_check_41_integrals_stay_in_their_clamp_ranges(
        samples in proptest::collection::vec(
            (proptest::array::uniform3(-3.0..3.0f64), proptest::array::uniform3(-30.0..30.0f64),
             proptest::array::uniform3(-3.0..3.0f64), 1e-5..0.2f64),
            1..60),
    ) {
        let model = e8_model();
        let mut a = BelbicSmcLawA::new(&model, law_a_aggressive()).unwrap();
        let mut b = BelbicSmcLawB::new(&model, law_b_aggressive()).unwrap();
        let zero = [0.0; 3];
        for (q, qd, q_d, ts) in &samples {
            let input = ControlInput {
                q, qd, q_desired: q_d, qd_desired: &zero, qdd_desired: &zero, sample_time: *ts,
            };
            for c in [&mut a as &mut dyn TunableController, &mut b] {
                let before = c.save_state();
                match c.step(&input) {
                    Ok(out) => {
                        let km = [4.0, 2.0, 1.5];
                        for i in 0..3 {
                            prop_assert!(out.emotional[i].abs() <= km[i]);
                        }
                    }
                    Err(_) => prop_assert_eq!(c.save_state(), before),
                }
            }
            for x in &a.state().integral {
                prop_assert!((-1.0..=1.0).contains(x), "Law A integral {}", x);
            }
            for x in &b.state().integral {
                prop_assert!((0.0..=1.0).contains(x), "Law B integral {}", x);
            }
        }
    }
}

/// Law A's lower clamp: with G_OC > G_A, SI·MO = (G_A − G_OC)SI² < 0 drives I down:
/// SI = 2(1.125 − 0.625) = 1, MO = −1, I = clamp(−0.75 + 0.5·(−1), −1, 1) = −1. Law B
/// (SI = μs = 2.25, MO = −2.25) integrates |SI·MO|: clamp(0.75 + 0.5·5.0625, 0, 1) = 1.
#[test]
fn spec_check_41_integrals_saturate_at_their_bounds() {
    let mut state = hand_state();
    state.units = vec![
        BelbicUnit {
            amygdala_gain: 0.0,
            orbitofrontal_gain: 1.0,
        };
        3
    ];
    let (q, qd, q_d, qd_d, qdd_d) = hand_input();
    let input = ControlInput {
        q: &q,
        qd: &qd,
        q_desired: &q_d,
        qd_desired: &qd_d,
        qdd_desired: &qdd_d,
        sample_time: 0.5,
    };
    let mut a = BelbicSmcLawA::new(
        &e8_model(),
        BelbicSmcLawAParams {
            sliding_slope: vec![4.0; 3],
            belbic: belbic_hand(),
            ..BelbicSmcLawAParams::e8()
        },
    )
    .unwrap();
    state.integral = vec![-0.75; 3];
    a.restore_state(&ControllerState::BelbicSmcLawA(state.clone()))
        .unwrap();
    a.step(&input).unwrap();
    assert_eq!(a.signals().model_output, vec![-1.0; 3]);
    assert_eq!(a.state().integral, vec![-1.0; 3]);
    assert_eq!(a.output().emotional, vec![-4.0, -2.0, -1.5]);

    let mut b = BelbicSmcLawB::new(
        &e8_model(),
        BelbicSmcLawBParams {
            sliding_slope: vec![4.0; 3],
            belbic: belbic_hand(),
            ..BelbicSmcLawBParams::e8()
        },
    )
    .unwrap();
    state.integral = vec![0.75; 3];
    b.restore_state(&ControllerState::BelbicSmcLawB(state))
        .unwrap();
    b.step(&input).unwrap();
    assert_eq!(b.state().integral, vec![1.0; 3]);
}
