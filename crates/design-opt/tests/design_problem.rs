//! The design search: each objective against an independent computation, invalid designs as
//! errors, and evaluations (and a short NSGA-II run) independent of the thread count.

use modex_design_opt::DesignError;
use modex_design_opt::closed_form::DesignParameters;
use modex_design_opt::design_problem::{
    DesignProblem, DesignProblemConfig, ManipulabilityWorkspace, ModuleDesign, SENSES,
    evaluate_design, mean_manipulability,
};
use modex_design_opt::nsga2::{self, Nsga2Options, Problem};
use modex_design_opt::numeric::{NumericConfig, numeric_alternatives};
use modex_kinematics::analysis::manipulability::{LengthUnit, manipulability};
use modex_kinematics::analysis::workspace::{sample_tool_positions, voxel_volume};
use modex_kinematics::{Model, jacobian_tip};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool")
        .install(f)
}

fn small_config() -> DesignProblemConfig {
    DesignProblemConfig {
        workspace_samples: 20_000,
        manipulability_samples: 100,
        ..DesignProblemConfig::default()
    }
}

#[test]
fn objectives_match_independent_computations() {
    let config = DesignProblemConfig::default();
    let design = ModuleDesign::spec_default(2);
    let item = 77;
    let e = evaluate_design(&config, &design, item).unwrap();
    println!(
        "2 default modules: V = {:.1} cm³, τ_max = {:.4} N·m at joint {}, m = {:.2} kg, w̄ = {:.3e}",
        e.workspace_volume.cubic_centimetres(),
        e.max_static_torque.newton_metres(),
        e.most_loaded_joint + 1,
        e.total_mass,
        e.mean_manipulability
    );
    // The most loaded revolute joint is joint 3 (E2), and its torque is T_num(2).
    assert_eq!(e.most_loaded_joint, 2);
    let t_num = numeric_alternatives(
        &DesignParameters::default(),
        &[2],
        &NumericConfig {
            samples: 10,
            ..NumericConfig::default()
        },
    )
    .unwrap()[0]
        .torque;
    assert_eq!(e.max_static_torque, t_num);
    // Mass: two default modules (0.75 kg each) and the 0.10 kg tool.
    assert!((e.total_mass - 1.6).abs() < 1e-12, "{}", e.total_mass);
    // Volume: the voxel count of the recorded seed's samples.
    let model =
        Model::from_description(&design.robot(config.cross_section, config.gravity)).unwrap();
    let points = sample_tool_positions(&model, config.workspace_samples, e.workspace_seed).unwrap();
    assert_eq!(
        e.workspace_volume.cubic_metres(),
        voxel_volume(&points, 0.005).unwrap()
    );
    // The workspace seed is the first draw of the item's stream.
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    rng.set_stream(item);
    assert_eq!(e.workspace_seed, rng.random::<u64>());
    assert_eq!(e.objectives().len(), SENSES.len());
}

#[test]
fn manipulability_is_kinematics_yoshikawa_of_the_scaled_tip_jacobian() {
    // mean_manipulability over k draws against analysis::manipulability (faer SVD of
    // J̃ = J_t diag(q̇_max)) at the same configurations.
    let model = Model::from_description(&ModuleDesign::spec_default(3).robot(0.04, 9.81)).unwrap();
    let mut ws = ManipulabilityWorkspace::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut replay = rng.clone();
    let k = 20;
    let mean = mean_manipulability(&model, &mut ws, &mut rng, k).unwrap();
    let mut data = model.create_data();
    let qd_max: Vec<f64> = model.joints.iter().map(|j| j.limits.velocity).collect();
    let mut sum = 0.0;
    for _ in 0..k {
        let u: Vec<f64> = (0..model.nq()).map(|_| replay.random::<f64>()).collect();
        let q = model.configuration_from_unit(&u);
        let jt = jacobian_tip(&model, &mut data, &q).unwrap().to_vec();
        sum += manipulability(&model, &jt, &qd_max, LengthUnit::Metre)
            .unwrap()
            .yoshikawa;
    }
    let want = sum / k as f64;
    println!("mean w = {mean:.6e}, via SVD {want:.6e}");
    assert!(mean > 0.0);
    assert!(((mean - want) / want).abs() < 1e-9, "{mean} vs {want}");
    // One module has 4 joints: no 6-D manipulability.
    let one = Model::from_description(&ModuleDesign::spec_default(1).robot(0.04, 9.81)).unwrap();
    let mut ws1 = ManipulabilityWorkspace::new(&one);
    assert_eq!(
        mean_manipulability(&one, &mut ws1, &mut rng, 5).unwrap(),
        0.0
    );
    assert!(mean_manipulability(&one, &mut ws1, &mut rng, 0).is_err());
    assert!(mean_manipulability(&model, &mut ws1, &mut rng, 5).is_err());
}

#[test]
fn invalid_designs_are_errors_naming_the_item() {
    // Zero masses pass the decision-vector check but the robot builder rejects them.
    let config = small_config();
    let design = ModuleDesign {
        masses: [0.3, 0.0, 0.15],
        ..ModuleDesign::spec_default(2)
    };
    let err = evaluate_design(&config, &design, 42).unwrap_err();
    assert!(
        matches!(err, DesignError::InvalidDesign { item: 42, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("mass"), "{err}");
    // A decision vector of the wrong shape or with a fractional module count.
    assert!(ModuleDesign::from_variables(&[2.0; 7]).is_err());
    assert!(ModuleDesign::from_variables(&[2.5, 0.08, 0.07, 0.03, 0.03, 0.3, 0.3, 0.15]).is_err());
    assert!(ModuleDesign::from_variables(&[0.0, 0.08, 0.07, 0.03, 0.03, 0.3, 0.3, 0.15]).is_err());
    let ok = ModuleDesign::from_variables(&[2.0, 0.08, 0.07, 0.03, 0.03, 0.3, 0.3, 0.15]).unwrap();
    assert_eq!(ok, ModuleDesign::spec_default(2));
}

#[test]
fn invalid_configs_name_the_field() {
    let mut c = DesignProblemConfig::default();
    c.space.stroke.upper = 0.001;
    let err = c.validate().unwrap_err();
    assert!(err.to_string().contains("space.stroke.upper"), "{err}");
    let mut c = DesignProblemConfig::default();
    c.space.modules_max = 0;
    assert!(matches!(
        c.validate(),
        Err(DesignError::ModuleCountOutOfRange { .. })
    ));
    let c = DesignProblemConfig {
        voxel: 0.0,
        ..DesignProblemConfig::default()
    };
    assert!(c.validate().unwrap_err().to_string().contains("voxel"));
    let c = DesignProblemConfig {
        workspace_samples: 0,
        ..DesignProblemConfig::default()
    };
    assert!(DesignProblem::new(c).is_err());
    // The config round-trips through JSON and rejects unknown keys.
    let json = serde_json::to_string(&DesignProblemConfig::default()).unwrap();
    let back: DesignProblemConfig = serde_json::from_str(&json).unwrap();
    assert_eq!(back, DesignProblemConfig::default());
    let extra = json.replacen('{', "{\"samples\":5,", 1);
    assert!(serde_json::from_str::<DesignProblemConfig>(&extra).is_err());
}

#[test]
fn evaluation_and_search_do_not_depend_on_thread_count() {
    let problem = DesignProblem::new(small_config()).unwrap();
    assert_eq!(problem.variables().len(), 8);
    let options = Nsga2Options {
        population: 8,
        generations: 2,
        seed: 4,
        ..Nsga2Options::default()
    };
    let one = in_pool(1, || nsga2::run(&problem, &options).unwrap());
    let two = in_pool(2, || nsga2::run(&problem, &options).unwrap());
    assert_eq!(one, two);
    for ind in &one.population {
        let n = ind.candidate.variables[0];
        assert!((1.0..=8.0).contains(&n) && n.fract() == 0.0);
        // Re-evaluating a member reproduces its objectives exactly (seeded by its item id).
        let e = problem.evaluate_candidate(&ind.candidate).unwrap();
        assert_eq!(e.objectives().to_vec(), ind.objectives);
    }
    // Different items draw different samples: the same design, two item ids.
    let d = ModuleDesign::spec_default(2);
    let a = evaluate_design(problem.config(), &d, 0).unwrap();
    let b = evaluate_design(problem.config(), &d, 1).unwrap();
    assert_ne!(a.workspace_seed, b.workspace_seed);
    assert_ne!(a.workspace_volume, b.workspace_volume);
    assert_eq!(a.max_static_torque, b.max_static_torque);
}
