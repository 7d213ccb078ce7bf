//! SPEC §4 checks 11 (the singular set) and 12 (Table 2 rows 11 and 12 are not singular).

use modex_kinematics::analysis::singularity::{
    RANK_TOLERANCE, SingularBranch, rank, seven_dof_singular_branch, singular_values,
};
use modex_kinematics::{dissertation_7dof, jacobian_space};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3};

const L: [f64; 7] = [0.09, 0.09, 0.03, 0.08, 0.07, 0.02, 0.02];

fn sigma(q: &[f64; 7]) -> Vec<f64> {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    singular_values(jacobian_space(&model, &mut data, q).expect("valid q"))
        .expect("finite Jacobian")
}

#[test]
fn spec_check_11_the_singular_set() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut smallest = f64::INFINITY;
    for _ in 0..1000 {
        let u: Vec<f64> = (0..7).map(|_| rng.random::<f64>()).collect();
        let mut q: [f64; 7] = model.configuration_from_unit(&u).try_into().unwrap();
        // θ3 = 0 with everything else random: rank 5, on branch S1.
        let mut straight = q;
        straight[2] = 0.0;
        let j = jacobian_space(&model, &mut data, &straight)
            .unwrap()
            .to_vec();
        assert_eq!(rank(&j, RANK_TOLERANCE).unwrap(), 5, "{straight:?}");
        assert_eq!(
            seven_dof_singular_branch(&L, &straight, 1e-12),
            Some(SingularBranch::FirstPitchStraight)
        );
        // |θ3| ≥ 0.05 within the limits: full rank.
        if q[2].abs() < 0.05 {
            q[2] = if q[2] >= 0.0 { 0.05 } else { -0.05 };
        }
        let s = sigma(&q);
        smallest = smallest.min(s[5]);
        assert_eq!(seven_dof_singular_branch(&L, &q, 1e-9), None);
    }
    // SPEC reference: the smallest σ_min over such draws is 0.0068.
    assert!(smallest > 1e-3, "σ_min = {smallest}");
    // σ_min grows linearly in θ3 near 0: σ_min/θ3 ≈ 0.134 at θ5 = 0.4, θ6 = 0.3.
    for t3 in [0.01, 0.025, 0.05, 0.1] {
        let s = sigma(&[0.0, 0.0, t3, 0.0, 0.4, 0.3, 0.0]);
        assert!(
            (s[5] / t3 - 0.134).abs() <= 0.1 * 0.134,
            "θ3 = {t3}: σ_min/θ3 = {}",
            s[5] / t3
        );
    }
    // S2, outside the pitch limits: θ3 = 0.5, θ5 = 0, cos θ6 = −l6/B.
    let b = L[2] + L[3] + L[4];
    let q = [0.0, 0.0, 0.5, 0.0, 0.0, (-L[5] / b).acos(), 0.0];
    let s = sigma(&q);
    assert!(s[5] / s[0] < 1e-12, "σ_min/σ_max = {:e}", s[5] / s[0]);
    assert_eq!(
        seven_dof_singular_branch(&L, &q, 1e-12),
        Some(SingularBranch::WristAligned)
    );
}

#[test]
fn spec_check_12_table2_rows_11_and_12_are_not_singular() {
    // Row 11: θ2 = 0, θ3 = π/2, θ5 = θ6 = π/3; row 12: θ2 = 0, θ3 = −π/2, θ5 = 0, θ6 = π/3.
    let row11 = sigma(&[0.0, 0.0, FRAC_PI_2, 0.0, FRAC_PI_3, FRAC_PI_3, 0.0]);
    let row12 = sigma(&[0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, FRAC_PI_3, 0.0]);
    // SPEC reference: σ_min = 0.115 and 0.076.
    assert!(
        row11[5] > 0.05 && (row11[5] - 0.115).abs() < 0.005,
        "row 11 σ_min = {}",
        row11[5]
    );
    assert!(
        row12[5] > 0.05 && (row12[5] - 0.076).abs() < 0.005,
        "row 12 σ_min = {}",
        row12[5]
    );
}
