//! SPEC §4 control checks 38, 39, 40, 42 and 43, with closed loops integrated in the test
//! (the simulator crate is not a dependency of this one).

mod common;

use common::*;
use modex_control::{
    BelbicSmcLawA, BelbicSmcLawAParams, ControlInput, Controller, MonitorParams, ReachingMonitor,
    ReachingSample, Smc, SmcParams, SwitchingFunction,
};
use modex_dynamics::crba;
use modex_kinematics::Model;
use modex_kinematics::module::{Axis, InertiaTensor, JointBody, Module, Rigid1, RobotDescription};

const H: f64 = 1e-5;

fn equivalent_control_only() -> SmcParams {
    SmcParams {
        switching_gain: vec![0.0; 3],
        ..SmcParams::e8()
    }
}

/// Check 38, as the closed loop really behaves with semi-implicit Euler and the analytic E8
/// reference: with an exact model M₀ṡ = D − u_r = 0, so every bit of s comes from the
/// integrator. Summing its local errors gives s(t_k) = (h/2)[q̈_d(t_k) − q̈_d(0) − Λ(q̇_d(t_k)
/// − q̇_d(0))] + O(h²): up to 8e-5 on the roll joint, far above the SPEC's 1e-6, and the same
/// for any controller. We assert that identity to 1e-9 (the O(h²) remainder; measured 2e-10):
/// a model error in u_n would add a term growing like t, not like h.
#[test]
fn spec_check_38_equivalent_control_drift_is_the_integrators() {
    let model = e8_model();
    let alpha = 5.0;
    let mut smc = Smc::new(&model, equivalent_control_only()).unwrap();
    let mut state = PlantState {
        q: vec![0.0; 3],
        qd: vec![0.0; 3],
        k: 0,
    };
    let (_, v0, a0) = e8_reference(0.0);
    let mut worst: f64 = 0.0;
    let mut largest_s: f64 = 0.0;
    let mut reference = e8_reference_fn(H);
    run_loop(
        &mut smc,
        &model,
        H,
        100_000,
        &mut state,
        &mut reference,
        None,
        |s| {
            let (_, v, a) = e8_reference(s.t);
            for i in 0..3 {
                let predicted = H / 2.0 * ((a[i] - a0[i]) - alpha * (v[i] - v0[i]));
                worst = worst.max((s.output.sliding[i] - predicted).abs());
                largest_s = largest_s.max(s.output.sliding[i].abs());
            }
        },
    )
    .unwrap();
    println!("check 38 (analytic reference): max|s| = {largest_s:e}, |s − drift| ≤ {worst:e}");
    assert!(
        worst <= 1e-9,
        "s departs from the integrator drift by {worst:e}"
    );
    // The drift is there and is O(h): the SPEC's 1e-6 cannot hold with this integrator.
    assert!(largest_s > 1e-5, "max|s| = {largest_s:e}");

    // The same identity must fail when the model is not exact (1 % heavier plant).
    let plant = modex_dynamics::perturbed_model(
        &e8_description(),
        &modex_dynamics::ParameterFactors::uniform(3, 0.01),
    )
    .unwrap();
    let mut smc = Smc::new(&model, equivalent_control_only()).unwrap();
    let mut state = PlantState {
        q: vec![0.0; 3],
        qd: vec![0.0; 3],
        k: 0,
    };
    let mut off: f64 = 0.0;
    let mut reference = e8_reference_fn(H);
    run_loop(
        &mut smc,
        &plant,
        H,
        20_000,
        &mut state,
        &mut reference,
        None,
        |s| {
            let (_, v, a) = e8_reference(s.t);
            for i in 0..3 {
                let predicted = H / 2.0 * ((a[i] - a0[i]) - alpha * (v[i] - v0[i]));
                off = off.max((s.output.sliding[i] - predicted).abs());
            }
        },
    )
    .unwrap();
    println!("check 38 with a 1 % model error: |s − drift| reaches {off:e}");
    assert!(off > 1e-4, "a 1 % model error went unnoticed: {off:e}");
}

/// Check 38 with the integration error taken out: the reference is itself produced by the
/// plant's semi-implicit Euler from q̈_d (q̇_d += hq̈_d, q_d += hq̇_d), so with an exact model
/// and s(0) = 0 the discrete error obeys ė⁺ = (1 − hΛ)ė, e⁺ = e + hė⁺ from zero: s ≡ 0 up to
/// rounding. SPEC bound ‖s‖ ≤ 1e-6 over 1 s at h = 1e-5; we find it at rounding level and
/// assert 1e-12.
#[test]
fn spec_check_38_equivalent_control_keeps_s_at_zero() {
    let model = e8_model();
    let mut smc = Smc::new(&model, equivalent_control_only()).unwrap();
    let mut state = PlantState {
        q: vec![0.0; 3],
        qd: vec![0.0; 3],
        k: 0,
    };
    let (mut qr, mut vr) = ([0.0f64; 3], [0.0f64; 3]);
    let mut reference = move |k: usize, _t: f64| {
        // The reference sample k is the Euler state after k steps of the analytic q̈_d.
        let (_, _, a) = e8_reference(k as f64 * H);
        let out = (qr.to_vec(), vr.to_vec(), a.to_vec());
        for i in 0..3 {
            vr[i] += H * a[i];
            qr[i] += H * vr[i];
        }
        out
    };
    let mut largest: f64 = 0.0;
    let mut moved: f64 = 0.0;
    run_loop(
        &mut smc,
        &model,
        H,
        100_000,
        &mut state,
        &mut reference,
        None,
        |s| {
            for i in 0..3 {
                largest = largest.max(s.output.sliding[i].abs());
                moved = moved.max(s.q[i].abs());
            }
        },
    )
    .unwrap();
    println!("check 38 (Euler-consistent reference): max|s| = {largest:e}");
    assert!(largest <= 1e-12, "max|s| = {largest:e}");
    assert!(
        moved > 0.5,
        "the arm should follow the reference, moved {moved}"
    );
}

/// A 1-DOF plant with M₀ = 1 and f₀ = 0: a roll joint about its own axis, unit inertia, no
/// gravity.
fn unit_double_integrator() -> Model {
    let desc = RobotDescription {
        name: "unit-double-integrator".into(),
        base_translation: [0.0; 3],
        base_rpy: [0.0; 3],
        gravity: [0.0; 3],
        modules: vec![Module::Rigid1(Rigid1 {
            cross_section: 0.04,
            axis: Axis::Z,
            joint: JointBody {
                length: 0.1,
                mass: 1.0,
                // The dynamics do not enforce limits; the benchmark stays within ±1 rad.
                lower: Some(-std::f64::consts::TAU),
                upper: Some(std::f64::consts::TAU),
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
    Model::from_description(&desc).expect("the unit double integrator is valid")
}

/// The disturbance of the scalar benchmark, |d| ≤ 1.
#[derive(Clone, Copy, Debug)]
enum Disturbance {
    /// d(t) = 0.7 sin 7t + 0.3 cos 2t.
    Sinusoid,
    /// d = sign(s): always pushes s away from the surface; the reaching-time bound is tight.
    Adversarial,
}

struct ScalarRun {
    /// |s(0)|.
    s0: f64,
    /// First time with |s| ≤ 2Kh.
    reached: Option<f64>,
    /// max|s| after reaching.
    after: f64,
    /// s at the end.
    last: f64,
}

/// ẍ = u − d(t) under SMC with x_d = 0.5 sin 2t, x(0) = 0.3, ẋ(0) = 0, integrated by a few
/// lines of explicit Euler at h = 1e-5 for `secs`.
fn scalar_run(k: f64, switching: SwitchingFunction, d: Disturbance, secs: f64) -> ScalarRun {
    let model = unit_double_integrator();
    let mut m = modex_dynamics::Data::new(&model);
    let mass = crba(&model, &mut m, &[0.0]).expect("CRBA of a valid model")[0];
    assert_eq!(mass, 1.0, "the benchmark needs M₀ = 1");
    let params = SmcParams {
        sliding_slope: vec![5.0],
        switching_gain: vec![k],
        switching,
    };
    let mut smc = Smc::new(&model, params).expect("valid SMC parameters");
    let (mut x, mut v) = (0.3, 0.0);
    let band = 2.0 * k * H;
    let mut run = ScalarRun {
        s0: 0.0,
        reached: None,
        after: 0.0,
        last: 0.0,
    };
    let steps = (secs / H).round() as usize;
    for step in 0..steps {
        let t = step as f64 * H;
        let (xd, vd, ad) = (
            0.5 * (2.0 * t).sin(),
            (2.0 * t).cos(),
            -2.0 * (2.0 * t).sin(),
        );
        let out = smc
            .step(&ControlInput {
                q: &[x],
                qd: &[v],
                q_desired: &[xd],
                qd_desired: &[vd],
                qdd_desired: &[ad],
                sample_time: H,
            })
            .expect("finite benchmark inputs");
        let s = out.sliding[0];
        if step == 0 {
            run.s0 = s.abs();
        }
        if run.reached.is_some() {
            run.after = run.after.max(s.abs());
        } else if s.abs() <= band {
            run.reached = Some(t);
        }
        run.last = s;
        let dist = match d {
            Disturbance::Sinusoid => 0.7 * (7.0 * t).sin() + 0.3 * (2.0 * t).cos(),
            Disturbance::Adversarial => modex_control::sign(s),
        };
        let a = out.tau[0] - dist;
        x += H * v;
        v += H * a;
    }
    run
}

/// Check 39: with K = 1.5 > max|d| = 1, s·ṡ ≤ −(K − 1)|s|, so s reaches |s| ≤ 2Kh within
/// |s(0)|/(K − 1) + 0.01 s and stays there (each step moves s by h(d − K sign s), at most
/// h(K + 1) < 2Kh past zero). The adversarial d = sign(s) makes the time bound tight.
#[test]
fn spec_check_39_sliding_reaching_on_a_scalar_benchmark() {
    let k = 1.5;
    for d in [Disturbance::Sinusoid, Disturbance::Adversarial] {
        let run = scalar_run(k, SwitchingFunction::Sign, d, 3.0);
        let bound = run.s0 / (k - 1.0) + 0.01;
        let t_r = run
            .reached
            .unwrap_or_else(|| panic!("{d:?}: never reached the band"));
        println!(
            "check 39 {d:?}: |s(0)| = {}, t_r = {t_r} (bound {bound}), max|s| after = {:e} (band {:e})",
            run.s0,
            run.after,
            2.0 * k * H
        );
        assert!(
            run.s0 > 0.4,
            "the start must be off the surface: |s(0)| = {}",
            run.s0
        );
        assert!(t_r <= bound, "{d:?}: t_r = {t_r} > {bound}");
        assert!(
            run.after <= 2.0 * k * H,
            "{d:?}: left the band: max|s| = {:e} > {:e}",
            run.after,
            2.0 * k * H
        );
    }
    // With K = 0.9 < max|d| the adversary wins: no reaching at all.
    let weak = scalar_run(0.9, SwitchingFunction::Sign, Disturbance::Adversarial, 3.0);
    assert!(weak.reached.is_none() && weak.last.abs() > weak.s0);
}

/// The boundary-layer switch: inside |s| ≤ Φ, ṡ = −(K/Φ)s + d, so s settles where Ks/Φ = d.
/// Against d = sign(s) that is s* = Φ/K exactly, up to the integrator's O(h) shift
/// (h/2)|q⃛_d − Λq̈_d| ≤ 7e-5 relative; we allow 1e-4 relative. Against the sinusoid
/// |s| ≤ Φ/K·max|d| once settled.
#[test]
fn boundary_layer_settles_where_the_layer_balances_the_disturbance() {
    let (k, phi) = (1.5, 0.05);
    let layer = SwitchingFunction::Saturation {
        boundary_layer: vec![phi],
    };
    let adversarial = scalar_run(k, layer.clone(), Disturbance::Adversarial, 3.0);
    let settled = phi / k;
    assert!(
        (adversarial.last.abs() - settled).abs() <= 1e-4 * settled,
        "s(3 s) = {} against Φ/K = {settled}",
        adversarial.last
    );
    let sinusoid = scalar_run(k, layer, Disturbance::Sinusoid, 3.0);
    println!(
        "boundary layer: s(3 s) = {} (adversarial), {} (sinusoid); Φ/K = {settled}",
        adversarial.last, sinusoid.last
    );
    assert!(
        sinusoid.last.abs() <= settled,
        "{} > {settled}",
        sinusoid.last
    );
}

/// Check 40: SMC on E8 at h = 1e-5 (worst-case +10 % plant, eq. 78 disturbances, 7.5 s):
/// over t ∈ [5, 7.5] s max|s| ≤ (1e-3, 0.35, 0.03) and RMS(e) ≤ (5e-5 m, 1.2e-2, 1e-3 rad),
/// about twice the SPEC reference (3e-4, 0.17, 0.015) and (1.0e-5, 5.5e-3, 4.4e-4).
#[test]
fn spec_check_40_smc_tracks_e8() {
    let model = e8_model();
    let plant = e8_plant();
    let mut smc = Smc::new(&model, SmcParams::e8()).unwrap();
    let mut state = PlantState {
        q: vec![0.0; 3],
        qd: vec![0.0; 3],
        k: 0,
    };
    let (mut max_s, mut sum_e2, mut count) = ([0.0f64; 3], [0.0f64; 3], 0usize);
    let mut reference = e8_reference_fn(H);
    run_loop(
        &mut smc,
        &plant,
        H,
        750_000,
        &mut state,
        &mut reference,
        Some(e8_disturbance),
        |s| {
            if s.t >= 5.0 {
                for i in 0..3 {
                    max_s[i] = max_s[i].max(s.output.sliding[i].abs());
                    sum_e2[i] += s.output.error[i] * s.output.error[i];
                }
                count += 1;
            }
        },
    )
    .unwrap();
    let rms = sum_e2.map(|x| (x / count as f64).sqrt());
    println!("check 40 over [5, 7.5] s: max|s| = {max_s:?}, RMS(e) = {rms:?}");
    for (i, (limit_s, limit_e)) in [(1e-3, 5e-5), (0.35, 1.2e-2), (0.03, 1e-3)]
        .into_iter()
        .enumerate()
    {
        assert!(
            max_s[i] <= limit_s,
            "joint {i}: max|s| = {} > {limit_s}",
            max_s[i]
        );
        assert!(
            rms[i] <= limit_e,
            "joint {i}: RMS(e) = {} > {limit_e}",
            rms[i]
        );
    }
}

/// A Law A run on E8 (+10 % plant, eq. 78): every τ and u_p bit of the first 1000 samples,
/// the final state and the divergence flag (|q| > 50 or NaN, or a controller error).
fn law_a_run(timing: Timing) -> (Vec<u64>, String, Option<f64>) {
    let mut c =
        BelbicSmcLawA::new(&e8_model(), BelbicSmcLawAParams::e8()).expect("valid Law A parameters");
    let mut state = PlantState {
        q: vec![0.0; 3],
        qd: vec![0.0; 3],
        k: 0,
    };
    let mut bits = Vec::new();
    let mut diverged = None;
    let mut reference = e8_reference_fn(timing.h);
    let result = run_sampled(
        &mut c,
        &e8_plant(),
        timing,
        1000,
        &mut state,
        &mut reference,
        Some(e8_disturbance),
        |s| {
            bits.extend(s.output.tau.iter().map(|x| x.to_bits()));
            bits.extend(s.output.emotional.iter().map(|x| x.to_bits()));
            if diverged.is_none() && s.q.iter().any(|x| !x.is_finite() || x.abs() > 50.0) {
                diverged = Some(s.t);
            }
        },
    );
    if result.is_err() && diverged.is_none() {
        diverged = Some(state.k as f64 * timing.h);
    }
    (
        bits,
        serde_json::to_string(c.current_state()).expect("the state serialises"),
        diverged,
    )
}

/// FNV-1a over the little-endian bytes of the bits: the digest of a whole run.
fn digest(bits: &[u64]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in bits.iter().flat_map(|b| b.to_le_bytes()) {
        h = (h ^ u64::from(byte)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// One timing's record in the regression file: the digest of all 6 000 words, the rows of
/// samples 0, 100, …, 900 in hex (to say where a change starts), the final state and the
/// divergence flag.
fn law_a_record(timing: Timing) -> serde_json::Value {
    let (bits, state, diverged) = law_a_run(timing);
    assert_eq!(bits.len(), 1000 * 6);
    let active = bits
        .chunks(6)
        .any(|c| c[3..].iter().any(|&b| f64::from_bits(b) != 0.0));
    assert!(
        active,
        "{timing:?}: u_p stayed zero, nothing would be compared"
    );
    println!("Law A {timing:?}: divergence flag {diverged:?}");
    let rows: Vec<Vec<String>> = bits
        .chunks(6)
        .step_by(100)
        .map(|c| c.iter().map(|b| format!("{b:016x}")).collect())
        .collect();
    serde_json::json!({
        "h": timing.h,
        "substeps": timing.substeps,
        "digest_fnv1a64": digest(&bits),
        "rows_every_100_samples_tau_then_u_p": rows,
        "final_state": state,
        "diverged_at": diverged,
    })
}

/// Check 42: Law A is bit-reproducible over its first 1000 samples, against a regression stored
/// in `fixtures/regression/law-a-e8.json`, in the "continuous" setting (h = T_s = 1e-5) and the
/// realistic one (T_s = 1 ms, plant at 1e-4), where the emotional integral saturates and the
/// loop diverges. No stability assertion: the flag is recorded (and printed), and the run must
/// have exercised the BELBIC path. `MODEX_BLESS=1 cargo test -p modex-control --test
/// spec_control spec_check_42` rewrites the file, after a change that is meant to move the bits.
#[test]
fn spec_check_42_law_a_is_bit_reproducible() {
    let records: Vec<serde_json::Value> = [
        Timing::continuous(H),
        Timing {
            h: 1e-4,
            substeps: 10,
        },
    ]
    .into_iter()
    .map(law_a_record)
    .collect();
    let got = serde_json::json!({
        "what": "SPEC check 42: BELBIC-SMC Law A on E8 (+10 % plant, eq. 78), seedless; tau and u_p of the first 1000 samples",
        "runs": records,
    });
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/regression/law-a-e8.json");
    if std::env::var_os("MODEX_BLESS").is_some() {
        let text = serde_json::to_string_pretty(&got).expect("serialises") + "\n";
        std::fs::write(&path, text).expect("the regression file is writable");
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run with MODEX_BLESS=1 to create it",
            path.display()
        )
    });
    let stored: serde_json::Value =
        serde_json::from_str(&text).expect("the regression file is JSON");
    for (k, (g, s)) in got["runs"]
        .as_array()
        .unwrap()
        .iter()
        .zip(stored["runs"].as_array().expect("runs"))
        .enumerate()
    {
        assert_eq!(g, s, "run {k} differs from the stored regression");
    }
    assert_eq!(got, stored);
}

/// Check 43: in a logged E8 SMC run started off the surface, every sample where
/// k_i ≥ Ψ_i + |u_n,i| (true D_i) and |s_i| > (k_i/m_ii)T_s is followed by s_i·Δs_i < 0.
#[test]
fn spec_check_43_reaching_monitor_holds_in_smc_runs() {
    let model = e8_model();
    let gains = SmcParams::e8().switching_gain;
    let mut smc = Smc::new(&model, SmcParams::e8()).unwrap();
    let mut monitor = ReachingMonitor::new(
        &model,
        MonitorParams {
            reaching_rate: vec![0.0; 3],
            max_recorded: 16,
        },
    )
    .unwrap();
    let mut state = PlantState {
        q: vec![0.005, -0.2, 0.1],
        qd: vec![0.0; 3],
        k: 0,
    };
    let mut reference = e8_reference_fn(H);
    run_loop(
        &mut smc,
        &e8_plant(),
        H,
        50_000,
        &mut state,
        &mut reference,
        Some(e8_disturbance),
        |s| {
            monitor
                .observe(&ReachingSample {
                    q: s.q,
                    qd: s.qd,
                    qdd: s.qdd,
                    output: s.output,
                    switching_gain: &gains,
                    sample_time: H,
                })
                .unwrap();
        },
    )
    .unwrap();
    let report = monitor.report();
    println!(
        "check 43: checked {:?}, violations {:?}",
        report.checked, report.violations
    );
    assert!(report.holds(), "{report:?}");
    // The roll joint reaches from s(0) = −1 rad/s: the check must actually have applied.
    assert!(report.checked[1] > 100, "{report:?}");
}
