//! The Lyapunov gain condition as a tuning constraint (SPEC §2.13): on the exact model the
//! lumped uncertainty is the disturbance alone, the conservative form bounds the diagonal
//! one, the violation is the gains' shortfall, and the file's mistakes are located errors.

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use modex_design_opt::tuning::GAIN_CHECK_POINTS;
use modex_design_opt::{DesignError, TuningConfig, TuningProblem, parse_tuning_str};
use modex_sim::{Disturbance, SingleLinkDisturbance};
use std::path::Path;

fn parse(text: &str) -> Result<TuningConfig, DesignError> {
    parse_tuning_str(text, "test.toml", Path::new("."))
}

/// E8 for one 2.5 s cycle at h = 10⁻⁴ under eq. 78, `uncertainty`, a law and a scoring tail.
fn text(uncertainty: f64, controller: &str, scoring: &str) -> String {
    format!(
        "name = \"gain\"\n[task]\nrobot = \"e8\"\nreference = \"e8\"\nduration_s = 2.5\n\
         step_s = 1e-4\ndisturbance = \"eq78\"\nuncertainty = {uncertainty}\ndraws = 1\nseed = 4\n\
         {controller}\
         [[parameter]]\nname = \"sliding_slope\"\nlower = 1.0\nupper = 20.0\n\
         [scoring]\nerror_scale = [0.001, 0.01, 0.01]\n{scoring}\n"
    )
}

const SMC: &str = "[controller]\nlaw = \"smc\"\nsliding_slope = 5.0\n\
                   switching_gain = [4.0, 2.0, 1.5]\nboundary_layer = [0.05, 0.5, 0.5]\n";
const LAW_B: &str = "[controller]\nlaw = \"belbic-smc-b\"\nsliding_slope = 5.0\n\
                     emotional_gain = [4.0, 2.0, 1.5]\nboundary_layer = [0.05, 0.5, 0.5]\n";

fn problem(text: &str) -> TuningProblem {
    TuningProblem::new(parse(text).unwrap()).unwrap()
}

#[test]
fn on_the_exact_model_the_uncertainty_is_the_disturbance() {
    let rates = [1.0, 2.0, 3.0];
    let p = problem(&text(
        0.0,
        SMC,
        "gain_condition = \"diagonal\"\nreaching_rate = [1.0, 2.0, 3.0]",
    ));
    let e = p.evaluator();
    let (truth, seed) = e.plant_of(0).unwrap();
    let required = e
        .required_gain(&p.config().controller, &truth, seed)
        .unwrap();
    // Independently: with D = τ_d exactly, the bound is max_t |τ_d,i(t)| + m_ii(q_d(t)) η_i on
    // the same samples.
    let options = &p.config().task.options;
    let ts = options.control_period();
    let samples = (options.duration / ts).round() as u64;
    let stride = samples.div_ceil(GAIN_CHECK_POINTS).max(1);
    let reference = p.config().task.reference.as_reference();
    let nominal = e.nominal();
    let mut data = modex_dynamics::Data::new(nominal);
    let mut disturbance = SingleLinkDisturbance;
    let (mut q, mut qd, mut qdd, mut tau_d) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
    let mut expected = [0.0_f64; 3];
    let mut k = 0;
    while k <= samples {
        let t = k as f64 * ts;
        reference.sample(t, &mut q, &mut qd, &mut qdd);
        disturbance.torque(t, &mut tau_d);
        let m = modex_dynamics::crba(nominal, &mut data, &q).unwrap();
        for i in 0..3 {
            expected[i] = expected[i].max(tau_d[i].abs() + m[i * 3 + i] * rates[i]);
        }
        k += stride;
    }
    for i in 0..3 {
        // u_n and τ_plant are two RNEA passes of the same model: they cancel to rounding.
        assert!(
            (required[i] - expected[i]).abs() <= 1e-9 * expected[i],
            "joint {i}: {} vs {}",
            required[i],
            expected[i]
        );
    }
    // Law B's equivalent control is SMC's: the same uncertainty to bound.
    let b = problem(&text(
        0.0,
        LAW_B,
        "gain_condition = \"diagonal\"\nreaching_rate = [1.0, 2.0, 3.0]",
    ));
    let required_b = b
        .evaluator()
        .required_gain(&b.config().controller, &truth, seed)
        .unwrap();
    assert_eq!(required, required_b);
}

#[test]
fn the_sufficient_form_bounds_the_diagonal_one() {
    let diagonal = problem(&text(0.1, SMC, "gain_condition = \"diagonal\""));
    let sufficient = problem(&text(0.1, SMC, "gain_condition = \"sufficient\""));
    let (truth, seed) = diagonal.evaluator().plant_of(0).unwrap();
    let params = &diagonal.config().controller;
    let d = diagonal
        .evaluator()
        .required_gain(params, &truth, seed)
        .unwrap();
    let s = sufficient
        .evaluator()
        .required_gain(params, &truth, seed)
        .unwrap();
    for i in 0..3 {
        assert!(d[i] > 0.0, "joint {i}: a ±10 % plant has some uncertainty");
        // Ψ + |u_n| holds |D| among its terms, and more (the bias, the reference
        // acceleration, the coupling, the equivalent control).
        assert!(
            s[i] > d[i],
            "joint {i}: sufficient {} ≤ diagonal {}",
            s[i],
            d[i]
        );
    }
}

#[test]
fn the_violation_is_the_gains_shortfall() {
    let p = problem(&text(0.1, SMC, "gain_condition = \"diagonal\""));
    let e = p.evaluator();
    let (truth, seed) = e.plant_of(0).unwrap();
    let base = p.config().controller.clone();
    // The required gain depends on the model and the reference, not on K: scale K to it.
    let required = e.required_gain(&base, &truth, seed).unwrap();
    for (factor, shortfall) in [(0.5, 3.0), (2.0, 0.0)] {
        let mut params = base.clone();
        for (j, r) in required.iter().enumerate() {
            params
                .set_parameter("switching_gain", Some(j), factor * r)
                .unwrap();
        }
        let (draws, a) = p.evaluate(&params).unwrap();
        let ratio = 1.0 / factor;
        for r in &draws[0].gain_ratio {
            assert!((r - ratio).abs() < 1e-12, "{r} vs {ratio}");
        }
        assert!((a.gain_ratio.unwrap() - ratio).abs() < 1e-12);
        if a.diverged_draws == 0 {
            // The only constraint left is the gain condition: 3 joints × (2 − 1), or none.
            assert!((a.violation - shortfall).abs() < 1e-9, "{a:?}");
        } else {
            assert!(a.violation >= shortfall, "{a:?}");
        }
    }
    // Without the condition nothing is computed and nothing is added.
    let off = problem(&text(0.1, SMC, ""));
    let (draws, a) = off.evaluate(&base).unwrap();
    assert!(draws[0].required_gain.is_empty() && a.gain_ratio.is_none());
}

#[test]
fn gain_condition_mistakes_are_errors_that_say_where() {
    let ct = "[controller]\nlaw = \"computed-torque\"\nproportional_gain = 100.0\n\
              derivative_gain = 20.0\n";
    let ct_text = text(0.1, ct, "gain_condition = \"diagonal\"")
        .replace("name = \"sliding_slope\"", "name = \"proportional_gain\"");
    let cases = [
        (ct_text, "no switching gain"),
        (
            text(0.1, SMC, "gain_condition = \"strict\""),
            "scoring.gain_condition",
        ),
        (
            text(0.1, SMC, "reaching_rate = 1.0"),
            "scoring.reaching_rate",
        ),
        (
            text(
                0.1,
                SMC,
                "gain_condition = \"diagonal\"\nreaching_rate = [1.0, -1.0, 0.0]",
            ),
            "scoring.reaching_rate[1]",
        ),
        (
            text(
                0.1,
                SMC,
                "gain_condition = \"sufficient\"\nreaching_rate = [1.0, 1.0]",
            ),
            "scoring.reaching_rate",
        ),
    ];
    for (t, needle) in cases {
        let msg = parse(&t)
            .and_then(TuningProblem::new)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(msg.contains(needle), "`{needle}` not in: {msg}");
        assert!(!msg.contains("NaN"), "{msg}");
    }
}

/// SMC on a double integrator (the rigid 1-DOF link without gravity: I q̈ = u, I ±10 %): the
/// switching, and so the chattering, grows with K, and below the gain condition's
/// K* = max|D| + Iη a candidate is infeasible, so the smoothest feasible controller is K*
/// itself — a known optimum the constrained search must find from a box two decades wide.
#[test]
fn tuning_finds_the_least_gain_the_condition_allows_on_a_double_integrator() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("design-opt-double-integrator");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let robot = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots/rigid-1dof.toml"),
    )
    .unwrap()
    .replace("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, 0.0]");
    std::fs::write(dir.join("integrator.toml"), robot).unwrap();
    let text = |lower: f64, upper: f64| {
        format!(
            "name = \"double-integrator\"\n[task]\nrobot = \"integrator.toml\"\nreference = \"cosine\"\n\
             amplitude = [0.5]\nperiod_s = 2.5\nduration_s = 2.5\nstep_s = 1e-4\nuncertainty = 0.1\n\
             draws = 1\nseed = 9\n\
             [controller]\nlaw = \"smc\"\nsliding_slope = [5.0]\nswitching_gain = [1.0]\n\
             [[parameter]]\nname = \"switching_gain\"\nlower = {lower:?}\nupper = {upper:?}\nscale = \"log\"\n\
             [scoring]\nerror_scale = 0.01\ngain_condition = \"diagonal\"\nreaching_rate = 0.5\n\
             [search]\npopulation = 8\ngenerations = 6\nseed = 1\n"
        )
    };
    let p =
        TuningProblem::new(parse_tuning_str(&text(1e-3, 1.0), "di.toml", &dir).unwrap()).unwrap();
    let e = p.evaluator();
    let (truth, seed) = e.plant_of(0).unwrap();
    let k_star = e
        .required_gain(&p.config().controller, &truth, seed)
        .unwrap()[0];
    // The premise: above K* the chattering grows with K; just below K* is infeasible.
    let with_gain = |k: f64| {
        let mut params = p.config().controller.clone();
        params.set_parameter("switching_gain", Some(0), k).unwrap();
        p.evaluate(&params).unwrap().1
    };
    let (near, far, below) = (
        with_gain(1.02 * k_star),
        with_gain(3.0 * k_star),
        with_gain(0.98 * k_star),
    );
    assert!(near.feasible() && far.feasible() && !below.feasible());
    assert!(near.objectives[1] < far.objectives[1]);
    // The search, on a box around K* two decades wide.
    let p = TuningProblem::new(
        parse_tuning_str(&text(0.1 * k_star, 10.0 * k_star), "di.toml", &dir).unwrap(),
    )
    .unwrap();
    let report = modex_design_opt::tune(&p, None, |_, _| {}).unwrap();
    // The front is by increasing error: its last point chatters least.
    let best = report.front.last().unwrap();
    assert!(
        best.values[0] >= k_star && best.values[0] <= 1.1 * k_star,
        "K = {:e} vs K* = {k_star:e}",
        best.values[0]
    );
    assert!(best.assessment.gain_ratio.unwrap() <= 1.0);
}
