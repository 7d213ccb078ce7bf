//! The physically computed W_num(i), T_num(i): T_num against a hand-derived static torque,
//! orderings, reproducibility, and the same AU pipeline fed with them.

use modex_design_opt::closed_form::DesignParameters;
use modex_design_opt::numeric::{NumericConfig, design_robot, numeric_alternatives, sweep_angles};
use modex_design_opt::utility::{UtilityConfig, decide_default, decide_linear};
use modex_design_opt::{DesignError, Sense, non_dominated};
use modex_kinematics::Model;
use modex_kinematics::analysis::workspace::{sample_tool_positions, voxel_volume};
use modex_kinematics::module::defaults;

/// Few samples: these tests check the plumbing and the physics, not the volume's convergence.
fn quick() -> NumericConfig {
    NumericConfig {
        samples: 100_000,
        ..NumericConfig::default()
    }
}

#[test]
fn t_num_of_one_module_equals_the_hand_derived_torque() {
    // One module + end effector, every revolute joint at a: the pitch body (M₃, CoM L₃/2 along
    // the link) and the tool (m = 0.10 kg, CoM 10 mm past joint 7, which turns it by a about
    // the link's x axis) hang off the pitch axis. Only their extent along the pitched link
    // axis z″ gives a moment about the pitch axis: τ₃ = g sin a [M₃L₃/2 + m_ee(L₃ + 0.01 cos a)].
    let p = DesignParameters::default();
    let out = numeric_alternatives(&p, &[1], &quick()).unwrap();
    let a = 30f64.to_radians();
    let m_ee = 0.10;
    let want = p.g * a.sin() * (p.m3 * p.l3 / 2.0 + m_ee * (p.l3 + 0.01 * a.cos()));
    let got = out[0].torque.newton_metres();
    println!("T_num(1) = {got:.6} N·m (hand-derived {want:.6})");
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    // The tool is the SPEC §1.5 end effector this formula assumes.
    let ee = match defaults::end_effector() {
        modex_kinematics::Module::EndEffector(e) => e,
        _ => unreachable!(),
    };
    assert_eq!((ee.joint.mass, ee.joint.length), (m_ee, 0.02));
}

#[test]
fn numeric_objectives_increase_with_the_module_count() {
    let p = DesignParameters::default();
    let out = numeric_alternatives(&p, &[1, 2, 3, 4], &quick()).unwrap();
    for a in &out {
        println!(
            "i = {}: W_num = {:.1} cm³ (2N: {:.1}, h/2: {:.1}), T_num = {:.4} N·m",
            a.modules,
            a.volume.volume * 1e6,
            a.volume.volume_double_samples * 1e6,
            a.volume.volume_half_voxel * 1e6,
            a.torque.newton_metres()
        );
        assert_eq!(a.volume.samples, 100_000);
        assert_eq!(a.volume.voxel, 0.005);
        assert_eq!(a.seed, 0);
        assert_eq!(a.sweep_angles.len(), 31);
    }
    for w in out.windows(2) {
        assert!(w[1].volume.volume > w[0].volume.volume);
        assert!(w[1].torque > w[0].torque);
    }
    // With both strictly increasing, the numeric alternatives are mutually non-dominated too.
    let points: Vec<[f64; 2]> = out
        .iter()
        .map(|a| [a.volume.volume, a.torque.newton_metres()])
        .collect();
    let set = non_dominated(&points, &[Sense::Maximise, Sense::Minimise]).unwrap();
    assert_eq!(set, [0, 1, 2, 3]);
    // Feed them to the same utilities (reported, not asserted against the paper).
    let alternatives: Vec<_> = out.iter().map(|a| a.alternative()).collect();
    let d = decide_default(&alternatives, &UtilityConfig::default()).unwrap();
    let l = decide_linear(&alternatives, 0.65, 0.35).unwrap();
    println!(
        "numeric AU = {:?} → {}; linear {:?} → {}",
        d.utilities, d.best_modules, l.utilities, l.best_modules
    );
    assert!(d.utilities.iter().all(|u| (0.0..=1.0).contains(u)));
}

#[test]
fn w_num_is_the_voxel_count_of_the_seeded_samples() {
    let p = DesignParameters::default();
    let cfg = NumericConfig {
        samples: 50_000,
        seed: 9,
        ..NumericConfig::default()
    };
    let out = numeric_alternatives(&p, &[2], &cfg).unwrap();
    let model = Model::from_description(&design_robot(&p, 2).unwrap()).unwrap();
    let points = sample_tool_positions(&model, 50_000, 9).unwrap();
    assert_eq!(out[0].volume.volume, voxel_volume(&points, 0.005).unwrap());
    assert_eq!(out[0], numeric_alternatives(&p, &[2], &cfg).unwrap()[0]);
    let other = NumericConfig { seed: 10, ..cfg };
    assert_ne!(
        out[0].volume.volume,
        numeric_alternatives(&p, &[2], &other).unwrap()[0]
            .volume
            .volume
    );
}

#[test]
fn the_design_robot_is_the_hyper_chain_at_the_defaults() {
    let p = DesignParameters::default();
    for n in [1, 3] {
        let mine = design_robot(&p, n).unwrap();
        let hyper = defaults::hyper_chain(n);
        assert_eq!(mine.modules, hyper.modules);
        assert_eq!(mine.gravity, hyper.gravity);
    }
    assert!(matches!(
        design_robot(&p, 0),
        Err(DesignError::ModuleCountOutOfRange { .. })
    ));
}

#[test]
fn sweep_angles_are_checked() {
    let a = sweep_angles(30.0, 31).unwrap();
    assert_eq!(a[0], 0.0);
    assert!((a[30] - 30f64.to_radians()).abs() < 1e-15);
    assert!((a[1] - 1f64.to_radians()).abs() < 1e-15);
    assert!(sweep_angles(0.0, 31).is_err());
    assert!(sweep_angles(30.0, 1).is_err());
    assert!(sweep_angles(f64::NAN, 31).is_err());
}
