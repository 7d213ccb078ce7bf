//! The perturbed "true plant" (SPEC §2.9): scaled lengths and masses, recomputed inertias.

use modex_dynamics::{DynamicsError, ParameterFactors, perturbed_description, perturbed_model};
use modex_kinematics::module::defaults;
use modex_kinematics::{Model, tool_pose};

#[test]
fn unit_factors_reproduce_the_nominal_model() {
    let desc = defaults::dissertation_7dof();
    let nominal = Model::from_description(&desc).unwrap();
    let same = perturbed_model(&desc, &ParameterFactors::uniform(7, 0.0)).unwrap();
    assert_eq!(same.joints, nominal.joints);
}

#[test]
fn worst_case_scales_every_length_and_mass_and_recomputes_inertias() {
    let desc = defaults::dissertation_7dof();
    let nominal = Model::from_description(&desc).unwrap();
    let plant = perturbed_model(&desc, &ParameterFactors::uniform(7, 0.10)).unwrap();
    for (a, b) in plant.joints.iter().zip(&nominal.joints) {
        assert!((a.length - 1.1 * b.length).abs() < 1e-15);
        assert!((a.inertia.mass - 1.1 * b.inertia.mass).abs() < 1e-15);
        assert!((a.inertia.com - b.inertia.com * 1.1).length() < 1e-15);
        // Uniform cuboid of the unchanged 40 mm section: I_xx = m (l² + w²) / 12.
        let (m, l, w) = (a.inertia.mass, a.length, a.cross_section);
        assert!((a.inertia.inertia.x_axis.x - m * (l * l + w * w) / 12.0).abs() < 1e-15);
        assert!((a.inertia.inertia.z_axis.z - m * w * w / 6.0).abs() < 1e-15);
    }
    let tip = tool_pose(&plant, &[0.0; 7]).unwrap().translation.z;
    assert!(
        (tip - 0.44).abs() < 1e-15,
        "home tip of the +10 % plant at {tip}"
    );
    assert!((plant.total_mass() - 1.1 * nominal.total_mass()).abs() < 1e-14);
}

#[test]
fn seeded_factors_are_reproducible_and_within_range() {
    let a = ParameterFactors::seeded(7, 0.05, 0);
    let b = ParameterFactors::seeded(7, 0.05, 0);
    let c = ParameterFactors::seeded(7, 0.05, 1);
    assert_eq!(a, b);
    assert_ne!(a, c);
    for f in a.length.iter().chain(&a.mass) {
        assert!((0.95..=1.05).contains(f), "{f}");
    }
    // Not all equal: they are draws, not a constant.
    assert!(a.length.iter().any(|f| (f - a.length[0]).abs() > 1e-6));
}

#[test]
fn bad_factors_are_errors_naming_the_entry() {
    let desc = defaults::dissertation_7dof();
    let mut f = ParameterFactors::uniform(7, 0.0);
    f.mass[3] = -1.0;
    match perturbed_description(&desc, &f) {
        Err(DynamicsError::InvalidPerturbation {
            what: "mass",
            index: 3,
            ..
        }) => {}
        other => panic!("expected an InvalidPerturbation error, got {other:?}"),
    }
    let short = ParameterFactors::uniform(6, 0.0);
    assert!(perturbed_description(&desc, &short).is_err());
    let mut nan = ParameterFactors::uniform(7, 0.0);
    nan.length[0] = f64::NAN;
    assert!(perturbed_description(&desc, &nan).is_err());
}
