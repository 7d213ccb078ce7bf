//! The corrected Lyapunov gain condition (SPEC §2.13) against a hand derivation, its
//! sufficiency on the row-i dynamics of eq. 72, and the reaching monitor's bookkeeping.

use modex_control::{
    ControlOutput, GainConditionTerms, MonitorParams, ReachingMonitor, ReachingSample,
    diagonal_switching_gain, minimal_switching_gains, switching_gain_bound,
};
use proptest::prelude::*;

fn example() -> GainConditionTerms {
    GainConditionTerms {
        inertia: 2.0,
        reference_acceleration: 3.0,
        nominal_bias: 1.5,
        lumped_uncertainty: 0.5,
        coupling: 0.25,
        reaching_rate: 0.1,
        equivalent_control: 4.0,
    }
}

/// By hand: Ψ = m_ii|q̈_d + αė| + |f₀| + |D| + Σ|m_ij||q̈_j| + m_iiη
/// = 2·3 + 1.5 + 0.5 + 0.25 + 2·0.1 = 8.45. With u_n = −4: case 1 (s > 0) k ≥ Ψ − u_n = 12.45,
/// case 2 (s < 0) k ≥ Ψ + u_n = 4.45, both: Ψ + |u_n| = 12.45.
#[test]
fn gain_condition_matches_the_hand_derivation() {
    let b = example();
    assert!((b.psi() - 8.45).abs() < 1e-14, "{}", b.psi());
    assert!((b.minimal_switching_gain() - 12.45).abs() < 1e-14);
    let g = switching_gain_bound(b.psi(), -4.0);
    assert!((g.positive_sliding - 12.45).abs() < 1e-14);
    assert!((g.negative_sliding - 4.45).abs() < 1e-14);
    assert!((g.sufficient - 12.45).abs() < 1e-14);
    let g = switching_gain_bound(b.psi(), 4.0);
    assert!((g.positive_sliding - 4.45).abs() < 1e-14);
    assert!((g.negative_sliding - 12.45).abs() < 1e-14);
    // The tight diagonal-M₀ gain |D| + m_iiη = 0.5 + 0.2.
    assert!((diagonal_switching_gain(-0.5, 2.0, 0.1) - 0.7).abs() < 1e-15);
    // E8 disturbance bounds (2.2, 1.1, 0.6) with η = 0 give the diagonal gains themselves;
    // the SPEC's K_r = (4, 2, 1.5) exceed them.
    for (d, k) in [(2.2, 4.0), (1.1, 2.0), (0.6, 1.5)] {
        assert!(diagonal_switching_gain(d, 1.0, 0.0) < k);
    }
    let gains = minimal_switching_gains(&[
        example(),
        GainConditionTerms {
            equivalent_control: 0.0,
            ..example()
        },
    ])
    .unwrap();
    assert_eq!(gains.len(), 2);
    assert!((gains[1] - 8.45).abs() < 1e-14);
    let bad = GainConditionTerms {
        coupling: -1.0,
        ..example()
    };
    let err = minimal_switching_gains(&[example(), bad]).unwrap_err();
    assert!(
        err.to_string().contains("bounds[1].coupling` = -1"),
        "{err}"
    );
}

/// ṡ_i from the row-i form of M₀q̈ = u − f₀ − D (eq. 72):
/// ṡ_i = a_i − (u_i − f₀,i − D_i − c_i)/m_ii, with a_i = q̈_d,i + α_iė_i, c_i = Σ_{j≠i} m_ij q̈_j.
fn sdot(m: f64, a: f64, u: f64, f0: f64, d: f64, c: f64) -> f64 {
    a - (u - f0 - d - c) / m
}

proptest! {
    /// For any terms within the bounds, k_i = Ψ_i + |u_n,i| gives s_iṡ_i ≤ −η_i|s_i| for both
    /// signs of s_i (up to rounding: 1e-12 relative and absolute).
    #[test]
    fn corrected_gain_is_sufficient(
        m in 0.01..5.0f64,
        a_max in 0.0..10.0f64, f_max in 0.0..10.0f64, d_max in 0.0..10.0f64,
        c_max in 0.0..10.0f64, u_max in 0.0..20.0f64, eta in 0.0..2.0f64,
        fr in proptest::array::uniform5(-1.0..1.0f64),
        s in prop_oneof![-5.0..-1e-3f64, 1e-3..5.0f64],
    ) {
        let b = GainConditionTerms {
            inertia: m, reference_acceleration: a_max, nominal_bias: f_max,
            lumped_uncertainty: d_max, coupling: c_max, reaching_rate: eta,
            equivalent_control: u_max,
        };
        let k = b.minimal_switching_gain();
        let (a, f0, d, c, un) = (fr[0] * a_max, fr[1] * f_max, fr[2] * d_max, fr[3] * c_max, fr[4] * u_max);
        let u = un + k * s.signum();
        let v = s * sdot(m, a, u, f0, d, c);
        prop_assert!(v <= -eta * s.abs() * (1.0 - 1e-12) + 1e-12, "s ṡ = {v}");
    }
}

/// The printed case 2, k ≥ −m_ii[αė + q̈_d] − [|f₀| + |D| + Σ…] − u_n, can be met by a gain
/// that drives s away from the surface.
#[test]
fn printed_case_2_admits_a_diverging_gain() {
    let (m, a, f0, d, c, un) = (1.0, 2.0, 1.0, 1.0, 0.0, 0.5);
    let printed = -m * a - (f0 + d + c) - un; // −4.5: any k ≥ 0 "satisfies" it
    let k = 0.0f64.max(printed);
    let s = -1.0;
    // With the worst-case signs (f₀ and D pushing s down), s ṡ > 0: s grows.
    let v = s * sdot(m, a, un - k, -f0, -d, c);
    assert!(v > 0.0, "s ṡ = {v}");
    // The corrected case 2 asks k ≥ Ψ + u_n = 2 + 1 + 1 + 0.5 = 4.5 and restores s ṡ < 0.
    let k = switching_gain_bound(m * a + f0 + d + c, un).negative_sliding;
    assert!((k - 4.5).abs() < 1e-15);
    assert!(s * sdot(m, a, un - k, -f0, -d, c) <= 0.0);
}

/// A unit-inertia, gravity-free joint: M₀ = 1, f₀ = 0, so D = q̈ − u.
fn unit_model() -> modex_kinematics::Model {
    use modex_kinematics::module::{
        Axis, InertiaTensor, JointBody, Module, Rigid1, RobotDescription,
    };
    let desc = RobotDescription {
        name: "unit".into(),
        base_translation: [0.0; 3],
        base_rpy: [0.0; 3],
        gravity: [0.0; 3],
        modules: vec![Module::Rigid1(Rigid1 {
            cross_section: 0.04,
            axis: Axis::Z,
            joint: JointBody {
                length: 0.1,
                mass: 1.0,
                lower: Some(-3.0),
                upper: Some(3.0),
                velocity: 10.0,
                effort: None,
                inertia: Some(InertiaTensor {
                    ixx: 1.0,
                    iyy: 1.0,
                    izz: 1.0,
                    ixy: 0.0,
                    ixz: 0.0,
                    iyz: 0.0,
                }),
                com: None,
            },
        })],
    };
    modex_kinematics::Model::from_description(&desc).expect("the unit joint is valid")
}

fn output(s: f64, u_n: f64, u_r: f64) -> ControlOutput {
    let mut o = ControlOutput::new(1);
    o.sliding[0] = s;
    o.equivalent[0] = u_n;
    o.robust[0] = u_r;
    o.tau[0] = u_n + u_r;
    o
}

/// The monitor arms a check when k ≥ Ψ + |u_n| and |s| > (k/m)T_s, and records a violation
/// when the next s has not moved toward the surface; below the band or with too small a
/// gain it does not check at all.
#[test]
fn monitor_arms_checks_and_records_violations() {
    let model = unit_model();
    let mut mon = ReachingMonitor::new(
        &model,
        MonitorParams {
            reaching_rate: vec![0.1],
            max_recorded: 1,
        },
    )
    .unwrap();
    let (ts, k) = (1e-3, [5.0]);
    let (q, qd) = ([0.0], [0.0]);
    // q̈ = u: D = 0, Ψ = mη = 0.1 ≤ k = 5, band (k/m)T_s = 5e-3 < |s| = 1: armed.
    let mut observe = |s: f64, qdd: f64| {
        let out = output(s, 0.0, -5.0 * s.signum());
        mon.observe(&ReachingSample {
            q: &q,
            qd: &qd,
            qdd: &[qdd],
            output: &out,
            switching_gain: &k,
            sample_time: ts,
        })
        .unwrap();
        (
            mon.report().clone(),
            mon.psi()[0],
            mon.lumped_uncertainty()[0],
        )
    };
    let (r, psi, d) = observe(1.0, -5.0);
    assert_eq!((r.checked[0], r.violations[0]), (0, 0));
    assert!(
        (psi - 0.1).abs() < 1e-15 && d.abs() < 1e-15,
        "Ψ = {psi}, D = {d}"
    );
    let (r, _, _) = observe(0.995, -5.0); // moved toward 0: fine
    assert_eq!((r.checked[0], r.violations[0]), (1, 0));
    let (r, _, _) = observe(1.2, -5.0); // moved away: violation
    assert_eq!((r.checked[0], r.violations[0]), (2, 1));
    assert_eq!(r.recorded.len(), 1);
    assert_eq!(r.recorded[0].sample, 1);
    assert!((r.recorded[0].sliding_increment - 0.205).abs() < 1e-12);
    // 1.2 → 0.004 passes; inside the band (|s| ≤ 5e-3) nothing is armed, so the next
    // sample adds no check (and itself arms one, |s| = 0.01 > 5e-3).
    let (r, _, _) = observe(0.004, -5.0);
    assert_eq!((r.checked[0], r.violations[0]), (3, 1));
    let (r, _, _) = observe(0.01, -5.0);
    assert_eq!((r.checked[0], r.violations[0]), (3, 1));
    // 0.01 → 1.0 moves away: a second violation, counted but not detailed (max_recorded = 1).
    // With q̈ = 10 against u = −5, D = 15 and Ψ = 15.1 > k: this sample arms nothing.
    let (r, psi, d) = observe(1.0, 10.0);
    assert_eq!((r.checked[0], r.violations[0]), (4, 2));
    assert_eq!(r.recorded.len(), 1);
    assert!(
        (d - 15.0).abs() < 1e-12 && (psi - 15.1).abs() < 1e-12,
        "Ψ = {psi}, D = {d}"
    );
    let (r, _, _) = observe(2.0, 10.0);
    assert_eq!(r.checked[0], 4);
    assert!(!r.holds());
}
