//! SPEC E8 closed loop: the single 3-DOF module (plant +10 %, nominal controller), eq. 78
//! disturbances, h = 10⁻⁵ s; SPEC check 40 for SMC, determinism, and save/restore of a run.

use modex_control::{Smc, SmcParams};
use modex_dynamics::perturb::{ParameterFactors, perturbed_model};
use modex_kinematics::{Model, RobotDescription};
use modex_sim::{CosineReference, LoopOptions, Plant, SingleLinkDisturbance, run_closed_loop};

fn e8_description() -> RobotDescription {
    modex_sim::e8::description()
}

/// The E8 module is written twice — `e8::description()` (what the reproduction builds) and
/// `fixtures/robots/single-link-3dof.toml` (what users and the other crates' tests load): the
/// two must be the same robot.
#[test]
fn the_e8_description_is_the_single_link_fixture() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/robots/single-link-3dof.toml");
    let file = modex_kinematics::robot_file::load_robot_file(&path).expect("the fixture loads");
    let (a, b) = (e8_description(), file.description);
    assert_eq!(a.modules, b.modules);
    assert_eq!(
        (a.gravity, a.base_translation, a.base_rpy),
        (b.gravity, b.base_translation, b.base_rpy)
    );
}

#[test]
fn spec_check_40_smc_tracks_the_single_link_reference() {
    let desc = e8_description();
    let nominal = Model::from_description(&desc).expect("valid");
    let truth = perturbed_model(&desc, &ParameterFactors::uniform(3, 0.10)).expect("valid");
    let mut plant = Plant::new(&truth, &[0.0; 3], &[0.0; 3]).expect("valid");
    let mut smc = Smc::new(&nominal, SmcParams::e8()).expect("valid");
    let mut options = LoopOptions::continuous(7.5);
    options.cycle = Some(2.5);
    options.log_every = 0;
    let report = run_closed_loop(
        &mut plant,
        &mut smc,
        &CosineReference::e8(),
        &mut SingleLinkDisturbance,
        &options,
    )
    .expect("valid run");
    assert!(report.completed(), "{:?}", report.status);
    assert_eq!(report.samples, 750_000);
    let max_s = [1e-3, 0.35, 0.03];
    let max_rms = [5e-5, 1.2e-2, 1e-3];
    for (j, m) in report.joints.iter().enumerate() {
        assert_eq!(m.cycle_rms_error.len(), 3);
        println!(
            "joint {}: last-cycle RMS(e) {:.3e}, max|s| {:.3e}, TV {:.3e}/s",
            j + 1,
            m.cycle_rms_error[2],
            m.cycle_max_sliding[2],
            m.robust_tv_rate
        );
        assert!(m.cycle_max_sliding[2] <= max_s[j], "joint {j}: {m:?}");
        assert!(m.cycle_rms_error[2] <= max_rms[j], "joint {j}: {m:?}");
    }
}

#[test]
fn a_run_is_deterministic_and_resumes_bit_identically() {
    let desc = e8_description();
    let nominal = Model::from_description(&desc).expect("valid");
    let truth = perturbed_model(&desc, &ParameterFactors::seeded(3, 0.10, 7)).expect("valid");
    let options = LoopOptions {
        log_every: 1000,
        ..LoopOptions::continuous(0.2)
    };
    let reference = CosineReference::e8();
    let full = |opts: &LoopOptions| {
        let mut plant = Plant::new(&truth, &[0.0; 3], &[0.0; 3]).expect("valid");
        let mut smc = Smc::new(&nominal, SmcParams::e8()).expect("valid");
        let r = run_closed_loop(
            &mut plant,
            &mut smc,
            &reference,
            &mut SingleLinkDisturbance,
            opts,
        )
        .expect("valid run");
        (r, plant.state())
    };
    let (a, sa) = full(&options);
    let (b, sb) = full(&options);
    assert_eq!(a, b);
    assert_eq!(sa, sb);
    // Two halves with a save/restore in between equal the whole run.
    let half = LoopOptions {
        duration: 0.1,
        ..options.clone()
    };
    let mut plant = Plant::new(&truth, &[0.0; 3], &[0.0; 3]).expect("valid");
    let mut smc = Smc::new(&nominal, SmcParams::e8()).expect("valid");
    run_closed_loop(
        &mut plant,
        &mut smc,
        &reference,
        &mut SingleLinkDisturbance,
        &half,
    )
    .expect("valid run");
    let saved_plant = plant.state();
    let saved_controller = modex_control::TunableController::save_state(&smc);
    let mut plant2 = Plant::new(&truth, &[0.0; 3], &[0.0; 3]).expect("valid");
    plant2.restore(&saved_plant).expect("same model");
    let mut smc2 = Smc::new(&nominal, SmcParams::e8()).expect("valid");
    modex_control::TunableController::restore_state(&mut smc2, &saved_controller)
        .expect("same law");
    run_closed_loop(
        &mut plant2,
        &mut smc2,
        &reference,
        &mut SingleLinkDisturbance,
        &half,
    )
    .expect("valid run");
    assert_eq!(plant2.state().q, sa.q);
    assert_eq!(plant2.state().qd, sa.qd);
}

/// SPEC check 44's reference for E8 at h = 1e-5: the total variation of law B's robust input
/// is below 1e-3 × SMC's on every joint (worst-case +10 % plant, the E8 disturbances).
#[test]
fn spec_check_44_law_b_chatters_a_thousand_times_less_than_smc() {
    let desc = e8_description();
    let nominal = Model::from_description(&desc).expect("valid");
    let truth = perturbed_model(&desc, &ParameterFactors::uniform(3, 0.10)).expect("valid");
    let options = modex_sim::e8::options(false, 0);
    let tv = |label: &str| -> Vec<f64> {
        let params = modex_sim::e8::controller_params(label).expect("a known law");
        let report = modex_sim::e8::simulate(&params, &truth, &nominal, &options).expect("runs");
        assert!(report.completed(), "{label}: {:?}", report.status);
        report.joints.iter().map(|m| m.robust_tv_rate).collect()
    };
    let (smc, law_b) = (tv("smc-sign"), tv("belbic-smc-law-b"));
    for j in 0..3 {
        println!(
            "joint {}: TV law B {:.3e}/s, SMC {:.3e}/s",
            j + 1,
            law_b[j],
            smc[j]
        );
        assert!(smc[j] > 0.0, "SMC's switch must vary");
        assert!(
            law_b[j] < 1e-3 * smc[j],
            "joint {}: {} vs {}",
            j + 1,
            law_b[j],
            smc[j]
        );
    }
}
