//! SPEC §4 checks 13 (ellipsoid geometry) and 14 (manipulability regression at q*), with the
//! units guard of check 50 for the dimensionless results.

use modex_kinematics::analysis::manipulability::{LengthUnit, manipulability, yoshikawa};
use modex_kinematics::{dissertation_7dof, jacobian_space, jacobian_tip};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::FRAC_PI_4;

/// q* of SPEC §2.5: prismatic entries 0.39 mm, revolute π/8, π/6, π/8, π/8, π/6, π/8.
fn q_star() -> [f64; 7] {
    [
        0.39e-3,
        std::f64::consts::PI / 8.0,
        std::f64::consts::PI / 6.0,
        0.39e-3,
        std::f64::consts::PI / 8.0,
        std::f64::consts::PI / 6.0,
        std::f64::consts::PI / 8.0,
    ]
}

#[test]
fn spec_check_14_manipulability_regression_at_q_star() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    let js = jacobian_space(&model, &mut data, &q_star())
        .unwrap()
        .to_vec();
    // R = (π/4) I, prismatic entries read as mm/s in mm units.
    let m = manipulability(&model, &js, &[FRAC_PI_4; 7], LengthUnit::Millimetre).unwrap();
    let t = m.translational.axis_aligned_coefficients.unwrap();
    for (got, want) in t.iter().zip([4.62e-5, 2.32e-5, 8.81e-4]) {
        assert!(
            (got - want).abs() <= 0.01 * want,
            "translational diagonal {t:?}"
        );
    }
    let r = m.rotational.axis_aligned_coefficients.unwrap();
    for (got, want) in r.iter().zip([2.50, 1.33, 0.655]) {
        assert!(
            (got - want).abs() <= 0.01 * want,
            "rotational diagonal {r:?}"
        );
    }
    assert!(
        (m.inverse_condition_number - 3.8e-5).abs() <= 0.05 * 3.8e-5,
        "1/κ = {:e}",
        m.inverse_condition_number
    );
    assert!(m.condition_number >= 1.0);
    // The off-diagonal xy term of the rotational matrix is not small (SPEC: 0.93): the
    // dissertation's axis-aligned form drops it.
    let xy = m.rotational.matrix.unwrap()[0][1];
    assert!((xy.abs() - 0.93).abs() < 0.02, "rotational xy = {xy}");
}

#[test]
fn spec_check_13_ellipsoid_geometry() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for _ in 0..100 {
        let u: Vec<f64> = (0..7).map(|_| rng.random::<f64>()).collect();
        let mut q = model.configuration_from_unit(&u);
        q[2] = q[2].abs().max(0.1); // away from the θ3 = 0 singularity
        let jt = jacobian_tip(&model, &mut data, &q).unwrap().to_vec();
        let qd_max: Vec<f64> = model.joints.iter().map(|j| j.limits.velocity).collect();
        let m = manipulability(&model, &jt, &qd_max, LengthUnit::Metre).unwrap();
        let j = &m.scaled_jacobian;
        // The 6-D ellipsoid: images of unit ν satisfy Vᵀ (J̃J̃ᵀ)⁻¹ V ≤ 1. Checked on each 3-D block
        // with its own matrix (the block ellipsoids are exact projections).
        for (e, first) in [(&m.translational, 0), (&m.rotational, 3)] {
            let a = e.matrix.unwrap();
            for _ in 0..50 {
                let mut nu: Vec<f64> = (0..7).map(|_| rng.random_range(-1.0..1.0)).collect();
                let norm = nu.iter().map(|x| x * x).sum::<f64>().sqrt();
                nu.iter_mut().for_each(|x| *x /= norm);
                let v: [f64; 3] =
                    std::array::from_fn(|r| (0..7).map(|c| j[first + r][c] * nu[c]).sum());
                let quad: f64 = (0..3)
                    .map(|r| (0..3).map(|c| v[r] * a[r][c] * v[c]).sum::<f64>())
                    .sum();
                assert!(quad <= 1.0 + 1e-9, "outside its ellipsoid: {quad}");
            }
            // Each semi-axis end lies on the boundary.
            for (k, d) in e.directions.iter().enumerate() {
                let x = d.map(|c| c * e.semi_axes[k]);
                let quad: f64 = (0..3)
                    .map(|r| (0..3).map(|c| x[r] * a[r][c] * x[c]).sum::<f64>())
                    .sum();
                assert!((quad - 1.0).abs() <= 1e-9, "semi-axis {k}: {quad}");
            }
        }
        // The 6-D semi-axes are the singular values; their product is √det(J̃J̃ᵀ).
        assert!(m.singular_values.windows(2).all(|w| w[0] >= w[1]));
        let scaled_cols: Vec<modex_lie::Twist> = (0..7)
            .map(|c| {
                modex_lie::Twist::from_vec6(&modex_lie::Vec6(std::array::from_fn(|r| j[r][c])))
            })
            .collect();
        let w = yoshikawa(&scaled_cols);
        assert!(
            (w - m.yoshikawa).abs() <= 1e-9 * w.max(1e-300),
            "{w} vs {}",
            m.yoshikawa
        );
    }
}

#[test]
fn spec_check_50_dimensionless_results_do_not_depend_on_the_length_unit() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    let q = [0.01, 0.3, 0.4, 0.02, -0.6, 0.5, 0.2];
    let js = jacobian_space(&model, &mut data, &q).unwrap().to_vec();
    // Velocity limits given physically: 30 mm/s is 0.03 m/s (in m) or 30 (in mm).
    let si = [0.03, 1.5, 1.5, 0.03, 1.5, 1.5, 1.5];
    let mm = [30.0, 1.5, 1.5, 30.0, 1.5, 1.5, 1.5];
    let a = manipulability(&model, &js, &si, LengthUnit::Metre).unwrap();
    let b = manipulability(&model, &js, &mm, LengthUnit::Millimetre).unwrap();
    for (x, y) in [
        (
            a.translational.condition_number,
            b.translational.condition_number,
        ),
        (a.rotational.condition_number, b.rotational.condition_number),
    ] {
        assert!((x - y).abs() <= 1e-9 * x, "{x} vs {y}");
    }
    for (x, y) in a
        .translational
        .semi_axes
        .iter()
        .zip(&b.translational.semi_axes)
    {
        assert!((x * 1000.0 - y).abs() <= 1e-9 * y);
    }
}
