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

/// G = J̃J̃ᵀ of a 6 × 7 scaled Jacobian, by the definition.
fn gram(j: &[Vec<f64>]) -> [[f64; 6]; 6] {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..7).map(|k| j[r][k] * j[c][k]).sum()))
}

/// The lower Cholesky factor of a symmetric positive-definite 6 × 6 matrix (written here, so
/// the test does not reuse the eigen-decomposition or the SVD it checks).
fn cholesky6(g: &[[f64; 6]; 6]) -> [[f64; 6]; 6] {
    let mut l = [[0.0; 6]; 6];
    for i in 0..6 {
        for k in 0..=i {
            let dot: f64 = (0..k).map(|m| l[i][m] * l[k][m]).sum();
            l[i][k] = if i == k {
                (g[i][i] - dot).sqrt()
            } else {
                (g[i][k] - dot) / l[k][k]
            };
        }
    }
    l
}

/// vᵀ G⁻¹ v = |L⁻¹ v|² by forward substitution.
fn quadratic_form_of_inverse(l: &[[f64; 6]; 6], v: &[f64; 6]) -> f64 {
    let mut y = [0.0; 6];
    for i in 0..6 {
        y[i] = (v[i] - (0..i).map(|m| l[i][m] * y[m]).sum::<f64>()) / l[i][i];
    }
    y.iter().map(|x| x * x).sum()
}

#[test]
fn spec_check_13_ellipsoid_geometry() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for _ in 0..200 {
        let u: Vec<f64> = (0..7).map(|_| rng.random::<f64>()).collect();
        let mut q = model.configuration_from_unit(&u);
        q[2] = q[2].abs().max(0.1); // away from the θ3 = 0 singularity
        let jt = jacobian_tip(&model, &mut data, &q).unwrap().to_vec();
        let qd_max: Vec<f64> = model.joints.iter().map(|j| j.limits.velocity).collect();
        let m = manipulability(&model, &jt, &qd_max, LengthUnit::Metre).unwrap();
        let j = &m.scaled_jacobian;
        // J̃ = J R with R = diag(q̇_max) (eq. 24), in metres.
        for (c, col) in jt.iter().enumerate() {
            for (r, x) in col.to_vec6().0.iter().enumerate() {
                assert_eq!(j[r][c], x * qd_max[c], "J̃[{r}][{c}]");
            }
        }

        // The 6-D ellipsoid {J̃ν : |ν| ≤ 1} = {V : Vᵀ(J̃J̃ᵀ)⁻¹V ≤ 1}, with G = J̃J̃ᵀ formed and
        // factored here.
        let g = gram(j);
        let l = cholesky6(&g);
        let image = |nu: &[f64]| -> [f64; 6] {
            std::array::from_fn(|r| (0..7).map(|c| j[r][c] * nu[c]).sum())
        };
        for _ in 0..50 {
            let mut nu: Vec<f64> = (0..7).map(|_| rng.random_range(-1.0..1.0)).collect();
            let norm = nu.iter().map(|x| x * x).sum::<f64>().sqrt();
            nu.iter_mut().for_each(|x| *x /= norm);
            let quad = quadratic_form_of_inverse(&l, &image(&nu));
            assert!(quad <= 1.0 + 1e-9, "outside the 6-D ellipsoid: {quad}");
        }
        // The top right-singular vector (power iteration on J̃ᵀJ̃, here) maps onto the boundary,
        // and |J̃v| is the largest reported singular value.
        let mut v = vec![1.0; 7];
        for _ in 0..2000 {
            let w = image(&v);
            let mut next: Vec<f64> = (0..7)
                .map(|c| (0..6).map(|r| j[r][c] * w[r]).sum())
                .collect();
            let norm = next.iter().map(|x| x * x).sum::<f64>().sqrt();
            next.iter_mut().for_each(|x| *x /= norm);
            v = next;
        }
        let top = image(&v);
        let sigma_1 = top.iter().map(|x| x * x).sum::<f64>().sqrt();
        let quad = quadratic_form_of_inverse(&l, &top);
        assert!((quad - 1.0).abs() <= 1e-9, "top singular image: {quad}");
        // The 6-D semi-axes are the reported singular values: the largest is σ₁, their squares
        // sum to tr G and multiply to det G = Π L_ii².
        let sv = &m.singular_values;
        assert!(sv.windows(2).all(|w| w[0] >= w[1]));
        assert!(
            (sv[0] - sigma_1).abs() <= 1e-9 * sigma_1,
            "σ₁ {} vs {sigma_1}",
            sv[0]
        );
        let trace: f64 = (0..6).map(|i| g[i][i]).sum();
        let sum_sq: f64 = sv.iter().map(|s| s * s).sum();
        assert!(
            (sum_sq - trace).abs() <= 1e-12 * trace,
            "Σσ² {sum_sq} vs tr {trace}"
        );
        let det: f64 = (0..6).map(|i| l[i][i] * l[i][i]).product();
        let prod_sq: f64 = sv.iter().take(6).map(|s| s * s).product();
        assert!(
            (prod_sq - det).abs() <= 1e-9 * det,
            "Πσ² {prod_sq:e} vs det {det:e}"
        );

        // Each 3-D block: B = J̃_b J̃_bᵀ formed and inverted here (glam's cofactor inverse).
        for (e, first) in [(&m.translational, 0), (&m.rotational, 3)] {
            let b = glam::DMat3::from_cols_array_2d(&std::array::from_fn(|r| {
                std::array::from_fn(|c| (0..7).map(|k| j[first + r][k] * j[first + c][k]).sum())
            }));
            let b_inv = b.inverse();
            let scale = e.semi_axes[0] * e.semi_axes[0];
            for (k, d) in e.directions.iter().enumerate() {
                // The semi-axis is an eigenpair of B: B d = s² d, d a unit vector.
                let d = glam::DVec3::from_array(*d);
                let s2 = e.semi_axes[k] * e.semi_axes[k];
                assert!((d.length() - 1.0).abs() <= 1e-12, "direction {k}");
                assert!(
                    (b * d - d * s2).length() <= 1e-10 * scale,
                    "block {first} axis {k}"
                );
                // Its end lies on the boundary of {v : vᵀB⁻¹v ≤ 1}.
                let x = d * e.semi_axes[k];
                let quad = x.dot(b_inv * x);
                assert!((quad - 1.0).abs() <= 1e-9, "semi-axis {k}: {quad}");
            }
            // The reported matrix is B⁻¹, and block images lie inside.
            let a = glam::DMat3::from_cols_array_2d(&e.matrix.unwrap()).transpose();
            assert!(
                a.abs_diff_eq(
                    b_inv,
                    1e-9 * b_inv
                        .to_cols_array()
                        .iter()
                        .fold(0.0_f64, |m, x| m.max(x.abs()))
                )
            );
            for _ in 0..50 {
                let mut nu: Vec<f64> = (0..7).map(|_| rng.random_range(-1.0..1.0)).collect();
                let norm = nu.iter().map(|x| x * x).sum::<f64>().sqrt();
                nu.iter_mut().for_each(|x| *x /= norm);
                let v = glam::DVec3::from_array(std::array::from_fn(|r| {
                    (0..7).map(|c| j[first + r][c] * nu[c]).sum()
                }));
                let quad = v.dot(b_inv * v);
                assert!(quad <= 1.0 + 1e-9, "outside its block ellipsoid: {quad}");
            }
        }
        // Yoshikawa's w = √det(J̃J̃ᵀ).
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
        assert!(
            (w * w - det).abs() <= 1e-9 * det,
            "w² {:e} vs det {det:e}",
            w * w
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
