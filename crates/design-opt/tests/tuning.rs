//! Controller tuning: known answers (computed torque's error falls as its gains grow; a
//! boundary layer trades error for chattering monotonically), tuned controllers re-run from
//! their written tables bit for bit, thread/shard/resume determinism, and located errors in
//! tuning files. Runs use h = 10⁻⁴ and one 2.5 s cycle to stay short.

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use modex_design_opt::tuning::{self, TuningReport};
use modex_design_opt::{DesignError, TuningConfig, TuningProblem, parse_tuning_str};
use modex_sweep::{Shard, merge_dir, run_all, run_shard};
use std::path::{Path, PathBuf};

fn fresh_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("design-opt-tuning-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A short E8 task: one cycle at h = 10⁻⁴, `extra` appended to [task].
fn task(extra: &str) -> String {
    format!(
        "name = \"test\"\n[task]\nrobot = \"e8\"\nreference = \"e8\"\nduration_s = 2.5\n\
         step_s = 1e-4\n{extra}\n"
    )
}

fn parse(text: &str) -> Result<TuningConfig, DesignError> {
    parse_tuning_str(text, "test.toml", Path::new("."))
}

fn problem(text: &str) -> TuningProblem {
    TuningProblem::new(parse(text).unwrap()).unwrap()
}

/// Boundary-layer SMC on E8 under eq. 78 with one ±10 % draw; only Φ (a factor) searched.
fn boundary_layer_text(population: usize, generations: usize) -> String {
    format!(
        "{}[controller]\nlaw = \"smc\"\nsliding_slope = 5.0\nswitching_gain = [4.0, 2.0, 1.5]\n\
         boundary_layer = [0.05, 0.5, 0.5]\n\
         [[parameter]]\nname = \"boundary_layer\"\nrelative = true\nlower = 0.01\nupper = 10.0\nscale = \"log\"\n\
         [scoring]\nerror_scale = [0.001, 0.01, 0.01]\n\
         [search]\npopulation = {population}\ngenerations = {generations}\nseed = 3\n",
        task("disturbance = \"eq78\"\nuncertainty = 0.1\ndraws = 2\nseed = 5")
    )
}

#[test]
fn computed_torque_error_falls_as_its_gains_grow() {
    // An imperfect model (one ±10 % draw), no disturbance: ë + K_d ė + K_p e = (model error),
    // so the error shrinks as K_p, K_d grow, and the search must find the top of the box.
    let text = format!(
        "{}[controller]\nlaw = \"computed-torque\"\nproportional_gain = 1.0\nderivative_gain = 2.0\n\
         [[parameter]]\nname = \"proportional_gain\"\nlower = 1.0\nupper = 1e4\nscale = \"log\"\n\
         [[parameter]]\nname = \"derivative_gain\"\nlower = 2.0\nupper = 200.0\nscale = \"log\"\n\
         [scoring]\nerror_scale = [0.001, 0.01, 0.01]\ntorque_limit = [40.0, 20.0, 15.0]\n\
         [search]\npopulation = 12\ngenerations = 6\n",
        task("uncertainty = 0.1\ndraws = 1\nseed = 2")
    );
    let p = problem(&text);
    let report = tuning::tune(&p, None, |_, _| {}).unwrap();
    let best = &report.front[0];
    // Computed torque has no robust term: chattering is 0 everywhere, the front is the best
    // error alone.
    assert_eq!(best.assessment.objectives[1], 0.0);
    assert!(
        best.assessment.objectives[0] < 0.01 * report.baseline.objectives[0],
        "tuned {:?} vs base {:?}",
        best.assessment,
        report.baseline
    );
    assert!(
        best.values[0] > 1e3,
        "K_p = {:e} should reach the top decade",
        best.values[0]
    );
    // And the claim itself, directly: ten times the gains, a smaller error.
    let mut stiffer = best.params.clone();
    for j in 0..3 {
        let kp = best.params.parameter("proportional_gain", Some(j)).unwrap();
        stiffer
            .set_parameter("proportional_gain", Some(j), kp / 10.0)
            .unwrap();
    }
    let (_, weaker) = p.evaluate(&stiffer).unwrap();
    assert!(weaker.objectives[0] > best.assessment.objectives[0]);
    assert!(best.assessment.torque_utilisation.unwrap() <= 1.0);
}

#[test]
fn a_boundary_layer_trades_error_for_chattering_monotonically() {
    let p = problem(&boundary_layer_text(8, 3));
    let report = tuning::tune(&p, None, |_, _| {}).unwrap();
    assert!(
        report.front.len() >= 3,
        "{} on the front",
        report.front.len()
    );
    // By increasing error: the layer widens and the chattering falls (the known structure of
    // K sat(s/Φ): a wider layer is a softer switch).
    for w in report.front.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        assert!(a.assessment.objectives[0] <= b.assessment.objectives[0]);
        assert!(a.assessment.objectives[1] >= b.assessment.objectives[1]);
        assert!(
            a.values[0] <= b.values[0],
            "Φ factors {} then {}",
            a.values[0],
            b.values[0]
        );
    }
}

#[test]
fn a_tuned_controller_rerun_from_its_table_scores_the_same_bits() {
    let text = boundary_layer_text(8, 1);
    let p = problem(&text);
    let report = tuning::tune(&p, None, |_, _| {}).unwrap();
    let knee = tuning::knee(&report.front).unwrap();
    let table = modex_sim::controller_table("tuned", &knee.params);
    // The same task with the written table as its base controller.
    let cut = text.find("[controller]").unwrap();
    let rest = &text[text.find("[[parameter]]").unwrap()..];
    let reread = format!(
        "{}{}{rest}",
        &text[..cut],
        table.replace("[[controller]]", "[controller]")
    );
    let q = problem(&reread);
    assert_eq!(q.config().controller, knee.params);
    let (_, again) = q.evaluate(&q.config().controller).unwrap();
    assert_eq!(again, knee.assessment);
}

fn tune_quietly(p: &TuningProblem, checkpoint: Option<&Path>) -> TuningReport {
    tuning::tune(p, checkpoint, |_, _| {}).unwrap()
}

#[test]
fn threads_shards_and_a_resumed_run_give_the_same_front() {
    let p = problem(&boundary_layer_text(8, 2));
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| tune_quietly(&p, None));
    let two = pool(2).install(|| tune_quietly(&p, None));
    assert_eq!(one, two);

    // A generation as 4 shards, merged, scores as the whole sweep in one process.
    // Generation 0's evaluations, as every shard of a cluster run builds them.
    let sweep = tuning::TuningRun::open(&p, None)
        .unwrap()
        .pending()
        .unwrap();
    let dir = fresh_dir("shards");
    for i in 0..4 {
        run_shard(&sweep, Shard::new(i, 4).unwrap(), &dir).unwrap();
    }
    let merged = merge_dir(&dir, None).unwrap();
    assert_eq!(merged.results, run_all(&sweep).unwrap());
    assert_eq!(
        sweep.assess(&merged.results).unwrap(),
        sweep.assess(&run_all(&sweep).unwrap()).unwrap()
    );

    // Interrupted after generation 0 (its checkpoint kept), then resumed: the same report.
    let dir = fresh_dir("resume");
    let (full, partial) = (dir.join("full.json"), dir.join("partial.json"));
    let report = tuning::tune(&p, Some(&full), |g, _| {
        if g == 0 {
            std::fs::copy(&full, &partial).unwrap();
        }
    })
    .unwrap();
    assert_eq!(report, one);
    assert_eq!(tune_quietly(&p, Some(&partial)), one);

    // A checkpoint of another config is refused, not overwritten.
    let other = problem(&boundary_layer_text(8, 3));
    let before = std::fs::read(&full).unwrap();
    let e = tuning::tune(&other, Some(&full), |_, _| {}).unwrap_err();
    assert!(matches!(e, DesignError::Checkpoint { .. }), "{e}");
    assert_eq!(std::fs::read(&full).unwrap(), before);
}

#[test]
fn a_run_the_guard_stops_is_infeasible_and_says_why() {
    // A guard of |q| ≤ 0.01 (m or rad) on a reference that swings to 2a = 0.03 m and π/2 rad:
    // every draw "diverges" part-way, so every candidate is infeasible.
    let text =
        boundary_layer_text(4, 0).replace("step_s = 1e-4", "step_s = 1e-4\nmax_position = 0.01");
    let p = problem(&text);
    let (draws, a) = p.evaluate(&p.config().controller).unwrap();
    assert_eq!(a.diverged_draws, 2);
    assert!(!a.feasible());
    // Each diverged draw adds 1 + the share of the run it did not reach.
    assert!(a.violation > 2.0 && a.violation < 4.0, "{}", a.violation);
    assert!(a.objectives.iter().all(|x| x.is_finite()));
    assert!(draws.iter().all(|d| d.time < 2.5));
    let report = tuning::tune(&p, None, |_, _| {}).unwrap();
    assert!(report.front.is_empty(), "no feasible controller, no front");
    assert!(report.population.iter().all(|t| !t.assessment.feasible()));
}

#[test]
fn bad_tuning_files_are_located_errors() {
    let base = boundary_layer_text(8, 1);
    let cases: Vec<(String, &str)> = vec![
        (
            base.replace("name = \"boundary_layer\"", "name = \"boundary_layers\""),
            "boundary_layers",
        ),
        (
            base.replace("lower = 0.01", "lower = 0.0"),
            "parameter[0].lower",
        ),
        (
            base.replace("relative = true", "relative = true\njoint = 7"),
            "parameter[0].joint",
        ),
        (
            base.replace("step_s = 1e-4", "step_s = -1e-4"),
            "task.step_s",
        ),
        (
            base.replace("step_s = 1e-4", "step_size = 1e-4"),
            "step_size",
        ),
        (
            base.replace("disturbance = \"eq78\"", "disturbance = \"eq79\""),
            "eq. 78 is for 3 joints",
        ),
        (
            base.replace("uncertainty = 0.1", "uncertainty = 1.5"),
            "task.uncertainty",
        ),
        (
            base.replace("population = 8", "population = 7"),
            "search.population",
        ),
        (
            base.replace("reference = \"e8\"", "reference = \"sine\""),
            "task.reference",
        ),
        (
            base.replace(
                "reference = \"e8\"",
                "reference = \"e8\"\namplitude = [0.1, 0.1, 0.1]",
            ),
            "task.amplitude",
        ),
        (
            base.replace(
                "error_scale = [0.001, 0.01, 0.01]",
                "error_scale = [0.001, 0.01]",
            ),
            "scoring.error_scale",
        ),
    ];
    for (text, needle) in cases {
        let e = parse(&text)
            .and_then(TuningProblem::new)
            .map(|_| ())
            .unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(needle), "`{needle}` not in: {msg}");
        if needle != "eq. 78 is for 3 joints" {
            assert!(msg.starts_with("test.toml:"), "located: {msg}");
        }
    }
}

#[test]
fn the_example_configs_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/tuning");
    for (name, joints) in [
        ("e8-smc.toml", 3),
        ("e8-law-b.toml", 3),
        ("case-study-smc.toml", 7),
    ] {
        let c = modex_design_opt::load_tuning_file(&dir.join(name)).unwrap();
        let p = TuningProblem::new(c).unwrap();
        assert_eq!(p.nominal().nq(), joints, "{name}");
        assert_eq!(p.config().task.options.step, 1e-5, "{name}");
        let lower: Vec<f64> = p.variables().iter().map(|v| v.lower).collect();
        p.params_of(&lower).unwrap();
    }
}

#[test]
fn fronts_compare_at_equal_chattering_over_their_overlap() {
    use modex_design_opt::nsga2::CandidateId;
    use modex_design_opt::tuning::{Assessment, TunedController, at_equal_chattering};
    let front = |points: &[(f64, f64)]| -> Vec<TunedController> {
        points
            .iter()
            .enumerate()
            .map(|(k, &(error, chattering))| TunedController {
                id: CandidateId {
                    generation: 0,
                    index: k as u32,
                },
                values: vec![],
                params: modex_control::ControllerParams::Smc(modex_control::SmcParams::e8()),
                assessment: Assessment {
                    objectives: [error, chattering],
                    violation: 0.0,
                    diverged_draws: 0,
                    torque_utilisation: None,
                    gain_ratio: None,
                },
            })
            .collect()
    };
    // a spans chattering 1..10, b 2..20: levels in [2, 10].
    let a = front(&[(5.0, 1.0), (2.0, 4.0), (1.0, 10.0)]);
    let b = front(&[(4.0, 2.0), (3.0, 5.0), (0.5, 20.0)]);
    let c = at_equal_chattering(&a, &b);
    assert_eq!(c.levels, [2.0, 4.0, 5.0, 10.0]);
    assert_eq!(c.first_error, [5.0, 2.0, 2.0, 1.0]);
    assert_eq!(c.second_error, [4.0, 4.0, 3.0, 3.0]);
    assert_eq!(c.first_better(), 3);
    assert!(at_equal_chattering(&a, &[]).levels.is_empty());
}

#[test]
fn a_file_reference_is_the_trajectory_it_holds() {
    // E8's cosine written at 1 ms as a user's CSV (positions only; the rates are differenced).
    let dir = fresh_dir("file-reference");
    let cosine = modex_sim::CosineReference::e8();
    let mut csv = String::from("t_s,q_0,q_1,q_2\n");
    let (mut q, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    for k in 0..=2500 {
        let t = k as f64 * 1e-3;
        modex_sim::JointReference::sample(&cosine, t, &mut q, &mut qd, &mut qdd);
        csv.push_str(&format!("{t},{},{},{}\n", q[0], q[1], q[2]));
    }
    std::fs::write(dir.join("e8.csv"), csv).unwrap();
    let text = boundary_layer_text(8, 1).replace(
        "reference = \"e8\"",
        "reference = \"file\"\ntrajectory = \"e8.csv\"",
    );
    let path = dir.join("file.toml");
    std::fs::write(&path, &text).unwrap();
    let p = TuningProblem::new(modex_design_opt::load_tuning_file(&path).unwrap()).unwrap();
    let modex_design_opt::tuning::TrackingReference::Sampled(r) = &p.config().task.reference else {
        panic!("a file reference is sampled");
    };
    assert_eq!(r.q.len(), 2501);
    assert_eq!(p.config().task.options.duration, 2.5);
    for k in [1, 700, 1900, 2499] {
        modex_sim::JointReference::sample(&cosine, k as f64 * 1e-3, &mut q, &mut qd, &mut qdd);
        for j in 0..3 {
            assert_eq!(r.q[k][j], q[j]);
            // Central differences: O(h²) = ω²/6 · h² of the rate's amplitude.
            assert!((r.qd[k][j] - qd[j]).abs() < 1e-5, "row {k} joint {j}");
        }
    }
    // It runs as any reference does, and scores near the analytic cosine's.
    let (_, on_file) = p.evaluate(&p.config().controller).unwrap();
    let analytic = problem(&boundary_layer_text(8, 1));
    let (_, on_cosine) = analytic.evaluate(&analytic.config().controller).unwrap();
    assert!(on_file.feasible() && on_cosine.feasible());
    let rel = (on_file.objectives[0] / on_cosine.objectives[0] - 1.0).abs();
    assert!(rel < 0.05, "{on_file:?} vs {on_cosine:?}");
    // A bad file is an error at the key, carrying the CSV's own location.
    std::fs::write(dir.join("e8.csv"), "t_s,q_0,q_1\n0,0,0\n").unwrap();
    let msg = modex_design_opt::load_tuning_file(&path)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("task.trajectory"), "{msg}");
    assert!(msg.contains("no column for joint 2"), "{msg}");
    let missing = boundary_layer_text(8, 1).replace("reference = \"e8\"", "reference = \"file\"");
    let msg = parse(&missing).unwrap_err().to_string();
    assert!(msg.contains("needs trajectory"), "{msg}");
}

#[test]
fn a_generation_with_a_failed_controller_shards_and_merges() {
    // Law B's learning rates far above the E8 file's box blow its orbitofrontal gains up to
    // ∞: the controller output fails, and that draw's Divergence has no value (NaN), which
    // the shard file must carry through to the merge (it once came back as null).
    let text = format!(
        "{}[controller]\nlaw = \"belbic-smc-b\"\nsliding_slope = 5.0\nemotional_gain = [4.0, 2.0, 1.5]\n\
         boundary_layer = [0.05, 0.5, 0.5]\nsensory_weight = 100.0\namygdala_rate = 1000.0\n\
         orbitofrontal_rate = 1000.0\n\
         [[parameter]]\nname = \"orbitofrontal_rate\"\nlower = 500.0\nupper = 1000.0\n\
         [scoring]\nerror_scale = [0.001, 0.01, 0.01]\n[search]\npopulation = 4\ngenerations = 0\n",
        task("disturbance = \"eq78\"\nuncertainty = 0.1\ndraws = 2\nseed = 5")
    );
    let p = problem(&text);
    // Generation 0's evaluations, as every shard of a cluster run builds them.
    let sweep = tuning::TuningRun::open(&p, None)
        .unwrap()
        .pending()
        .unwrap();
    let all = run_all(&sweep).unwrap();
    assert!(
        all.iter().any(|o| matches!(
            &o.outcome.status,
            modex_sim::RunStatus::Diverged(d) if d.value.is_nan()
        )),
        "the case this test is about: a draw whose controller failed"
    );
    let dir = fresh_dir("failed-controller");
    for i in 0..2 {
        run_shard(&sweep, Shard::new(i, 2).unwrap(), &dir).unwrap();
    }
    let merged: modex_sweep::Merged<tuning::TuningTaskOutput> = merge_dir(&dir, None).unwrap();
    // NaN ≠ NaN: compare as written.
    assert_eq!(
        serde_json::to_string(&merged.results).unwrap(),
        serde_json::to_string(&all).unwrap()
    );
    let scores = |r: &[tuning::TuningTaskOutput]| -> Vec<tuning::Assessment> {
        sweep
            .assess(r)
            .unwrap()
            .into_iter()
            .map(|(_, a)| a)
            .collect()
    };
    assert_eq!(scores(&merged.results), scores(&all));
}
