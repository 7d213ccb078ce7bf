//! SPEC §4 acceptance checks 22–32 (dynamics of the dissertation's 7-DOF robot).

use modex_dynamics::{
    Data, GlobalForm, aba, coriolis_matrix, crba, generalized_gravity, kinetic_energy,
    mass_matrix_cholesky, nonlinear_effects, potential_energy, rnea, rnea_without_gravity,
    solve_mass_matrix, static_torque_sweep,
};
use modex_kinematics::module::defaults;
use modex_kinematics::{Model, dissertation_7dof, jacobian_body};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn states(model: &Model, seed: u64, count: usize) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let u: Vec<f64> = (0..model.nq()).map(|_| rng.random::<f64>()).collect();
            let q = model.configuration_from_unit(&u);
            let qd = (0..model.nq())
                .map(|_| rng.random_range(-1.5..1.5))
                .collect();
            let qdd = (0..model.nq())
                .map(|_| rng.random_range(-3.0..3.0))
                .collect();
            (q, qd, qdd)
        })
        .collect()
}

fn matvec(m: &[f64], x: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|i| (0..n).map(|j| m[i * n + j] * x[j]).sum())
        .collect()
}

fn faer_vec(m: &faer::Mat<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| m[(i, j)])
        .collect()
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1e-300_f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn spec_check_22_mass_matrix_is_symmetric_positive_definite() {
    let model = dissertation_7dof();
    let mut data = Data::new(&model);
    let mut min_eig = f64::INFINITY;
    for (q, _, _) in states(&model, 22, 200) {
        let m = crba(&model, &mut data, &q).unwrap().to_vec();
        let n = model.nq();
        let fm = faer::Mat::<f64>::from_fn(n, n, |i, j| m[i * n + j]);
        let asym = (0..n * n)
            .map(|k| (m[k] - m[(k % n) * n + k / n]).abs())
            .fold(0.0, f64::max);
        assert!(asym <= 1e-12);
        let ev = fm.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
        min_eig = min_eig.min(ev[0]);
        assert!(ev[0] > 0.0);
        mass_matrix_cholesky(&model, &mut data).unwrap();
    }
    // SPEC reference: λ_min ≈ 2e-5 kg m² (the roll axes).
    assert!(min_eig > 5e-6 && min_eig < 1e-4, "λ_min = {min_eig:e}");
}

#[test]
fn spec_check_23_rnea_equals_the_global_form() {
    let model = dissertation_7dof();
    let mut data = Data::new(&model);
    for (q, qd, qdd) in states(&model, 23, 200) {
        let tau = rnea(&model, &mut data, &q, &qd, &qdd).unwrap().to_vec();
        let global = GlobalForm::new(&model, &q, &qd).unwrap();
        let tau_global = global.inverse_dynamics(&qd, &qdd, &modex_lie::Wrench::ZERO);
        assert!(
            max_rel(&tau_global, &tau) <= 1e-10,
            "{tau_global:?} vs {tau:?}"
        );
        // and the recursive pieces: M q̈ + C q̇ + φ with CRBA and the Christoffel C
        let m = crba(&model, &mut data, &q).unwrap().to_vec();
        let c = coriolis_matrix(&model, &mut data, &q, &qd)
            .unwrap()
            .to_vec();
        let phi = generalized_gravity(&model, &mut data, &q).unwrap().to_vec();
        let mq = matvec(&m, &qdd);
        let cq = matvec(&c, &qd);
        let sum: Vec<f64> = (0..7).map(|i| mq[i] + cq[i] + phi[i]).collect();
        assert!(max_rel(&sum, &tau) <= 1e-10);
        assert!(max_rel(&faer_vec(&global.mass_matrix()), &m) <= 1e-12);
        assert!(max_rel(&faer_vec(&global.gravity()), &phi) <= 1e-12);
    }
}

#[test]
fn spec_check_24_inverse_forward_round_trip() {
    let model = dissertation_7dof();
    let mut data = Data::new(&model);
    for (q, qd, tau) in states(&model, 24, 200) {
        let h = nonlinear_effects(&model, &mut data, &q, &qd)
            .unwrap()
            .to_vec();
        crba(&model, &mut data, &q).unwrap();
        mass_matrix_cholesky(&model, &mut data).unwrap();
        let mut qdd: Vec<f64> = tau.iter().zip(&h).map(|(t, h)| t - h).collect();
        solve_mass_matrix(&model, &data, &mut qdd).unwrap();
        let back = rnea(&model, &mut data, &q, &qd, &qdd).unwrap().to_vec();
        assert!(
            back.iter().zip(&tau).all(|(a, b)| (a - b).abs() <= 1e-9),
            "{back:?} vs {tau:?}"
        );
        let qdd_aba = aba(&model, &mut data, &q, &qd, &tau).unwrap().to_vec();
        assert!(max_rel(&qdd_aba, &qdd) <= 1e-9, "{qdd_aba:?} vs {qdd:?}");
    }
}

#[test]
fn spec_check_25_gravity_is_the_gradient_of_the_potential() {
    let model = dissertation_7dof();
    let mut data = Data::new(&model);
    let zero = [0.0; 7];
    for (q, _, _) in states(&model, 25, 200) {
        let phi = generalized_gravity(&model, &mut data, &q).unwrap().to_vec();
        let via_rnea = rnea(&model, &mut data, &q, &zero, &zero).unwrap().to_vec();
        assert_eq!(phi, via_rnea);
        let h = 1e-6;
        for i in 0..7 {
            let mut qp = q.clone();
            qp[i] += h;
            let mut qm = q.clone();
            qm[i] -= h;
            let du = (potential_energy(&model, &mut data, &qp).unwrap()
                - potential_energy(&model, &mut data, &qm).unwrap())
                / (2.0 * h);
            assert!(
                (du - phi[i]).abs() <= 1e-6,
                "joint {i}: ∂U/∂q = {du} vs φ = {}",
                phi[i]
            );
        }
        // D2.15 regression: with V̇₀ = 0 the gravity term vanishes identically.
        let no_g = rnea_without_gravity(&model, &mut data, &q, &zero, &zero).unwrap();
        assert!(no_g.iter().all(|x| *x == 0.0));
    }
}

#[test]
fn spec_check_26_mass_matrix_columns_from_rnea() {
    let model = dissertation_7dof();
    let mut data = Data::new(&model);
    let zero = [0.0; 7];
    for (q, _, _) in states(&model, 26, 200) {
        let m = crba(&model, &mut data, &q).unwrap().to_vec();
        for j in 0..7 {
            let mut e = [0.0; 7];
            e[j] = 1.0;
            let col = rnea_without_gravity(&model, &mut data, &q, &zero, &e)
                .unwrap()
                .to_vec();
            for i in 0..7 {
                assert!((col[i] - m[i * 7 + j]).abs() <= 1e-14, "M[{i}][{j}]");
            }
        }
    }
}

#[test]
fn spec_check_27_kinetic_energy_two_ways() {
    let model = dissertation_7dof();
    let mut data = Data::new(&model);
    for (q, qd, _) in states(&model, 27, 200) {
        let t = kinetic_energy(&model, &mut data, &q, &qd).unwrap();
        let m = crba(&model, &mut data, &q).unwrap().to_vec();
        let quad = 0.5
            * qd.iter()
                .zip(matvec(&m, &qd))
                .map(|(a, b)| a * b)
                .sum::<f64>();
        assert!((t - quad).abs() <= 1e-12, "{t} vs {quad}");
    }
}

/// The largest |E(t) − E(0)| over `steps` RK4 steps of free motion, divided by the initial
/// kinetic energy T(0) (the potential's offset is arbitrary, so a drift relative to E would
/// shrink with it).
fn rk4_energy_drift(model: &Model, q0: &[f64], qd0: &[f64], h: f64, steps: usize) -> f64 {
    let mut data = Data::new(model);
    let n = model.nq();
    let zero = vec![0.0; n];
    let mut accel = |q: &[f64], qd: &[f64]| {
        aba(model, &mut data, q, qd, &zero)
            .expect("valid state")
            .to_vec()
    };
    let (mut q, mut qd) = (q0.to_vec(), qd0.to_vec());
    let mut data_e = Data::new(model);
    let t0 = kinetic_energy(model, &mut data_e, &q, &qd).expect("valid state");
    let mut energy = |q: &[f64], qd: &[f64]| {
        kinetic_energy(model, &mut data_e, q, qd).expect("valid state")
            + potential_energy(model, &mut data_e, q).expect("valid state")
    };
    let e0 = energy(&q, &qd);
    let mut worst = 0.0_f64;
    let axpy = |x: &[f64], a: f64, y: &[f64]| -> Vec<f64> {
        x.iter().zip(y).map(|(x, y)| x + a * y).collect()
    };
    for _ in 0..steps {
        let k1q = qd.clone();
        let k1v = accel(&q, &qd);
        let k2q = axpy(&qd, 0.5 * h, &k1v);
        let k2v = accel(&axpy(&q, 0.5 * h, &k1q), &k2q);
        let k3q = axpy(&qd, 0.5 * h, &k2v);
        let k3v = accel(&axpy(&q, 0.5 * h, &k2q), &k3q);
        let k4q = axpy(&qd, h, &k3v);
        let k4v = accel(&axpy(&q, h, &k3q), &k4q);
        for i in 0..n {
            q[i] += h / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
            qd[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
        }
        worst = worst.max(((energy(&q, &qd) - e0) / t0).abs());
    }
    worst
}

#[test]
fn spec_check_28_energy_is_conserved_in_free_motion() {
    let model = dissertation_7dof();
    let mut rng = ChaCha8Rng::seed_from_u64(28);
    let mut worst = 0.0_f64;
    for (q, _, _) in states(&model, 28, 16) {
        // At full speed: every joint starts at its velocity limit, with a random sign.
        let qd: Vec<f64> = model
            .joints
            .iter()
            .map(|j| j.limits.velocity * if rng.random::<bool>() { 1.0 } else { -1.0 })
            .collect();
        let drift = rk4_energy_drift(&model, &q, &qd, 1e-4, 10_000);
        assert!(
            drift <= 1e-8,
            "energy drift {drift:e} of T(0) over 1 s from {q:?}, {qd:?}"
        );
        worst = worst.max(drift);
    }
    println!("check 28: worst |ΔE|/T(0) over 1 s from 16 states at the velocity limits: {worst:e}");
}

#[test]
fn spec_check_29_power_identity_and_documented_non_skewness() {
    let model = dissertation_7dof();
    let mut data = Data::new(&model);
    let mut largest_asymmetry = 0.0_f64;
    for (q, qd, _) in states(&model, 29, 200) {
        let h = 1e-6;
        let qp: Vec<f64> = q.iter().zip(&qd).map(|(q, v)| q + h * v).collect();
        let qm: Vec<f64> = q.iter().zip(&qd).map(|(q, v)| q - h * v).collect();
        let mp = crba(&model, &mut data, &qp).unwrap().to_vec();
        let mm = crba(&model, &mut data, &qm).unwrap().to_vec();
        let mdot: Vec<f64> = mp
            .iter()
            .zip(&mm)
            .map(|(a, b)| (a - b) / (2.0 * h))
            .collect();
        let c_global = faer_vec(&GlobalForm::new(&model, &q, &qd).unwrap().coriolis_matrix());
        let c_christoffel = coriolis_matrix(&model, &mut data, &q, &qd)
            .unwrap()
            .to_vec();
        for (name, c) in [("global", &c_global), ("christoffel", &c_christoffel)] {
            let nmat: Vec<f64> = mdot
                .iter()
                .zip(c.iter())
                .map(|(m, c)| m - 2.0 * c)
                .collect();
            let power: f64 = qd.iter().zip(matvec(&nmat, &qd)).map(|(a, b)| a * b).sum();
            assert!(power.abs() <= 1e-8, "{name}: q̇ᵀ(Ṁ − 2C)q̇ = {power:e}");
            let sym = (0..49)
                .map(|k| (nmat[k] + nmat[(k % 7) * 7 + k / 7]).abs())
                .fold(0.0, f64::max);
            if name == "global" {
                largest_asymmetry = largest_asymmetry.max(sym);
            } else {
                assert!(
                    sym <= 1e-7,
                    "Christoffel C: Ṁ − 2C must be skew, |N + Nᵀ| = {sym:e}"
                );
            }
        }
    }
    // The eq. 39 C does not make Ṁ − 2C skew-symmetric: nobody may rely on it.
    assert!(largest_asymmetry > 1e-6, "|N + Nᵀ| = {largest_asymmetry:e}");
}

#[test]
fn spec_check_30_tool_jacobian_of_the_global_form_is_the_body_jacobian() {
    let model = dissertation_7dof();
    let mut kin = model.create_data();
    for (q, qd, _) in states(&model, 30, 200) {
        let jt = GlobalForm::new(&model, &q, &qd).unwrap().tool_jacobian();
        let jb = jacobian_body(&model, &mut kin, &q).unwrap();
        for (c, col) in jb.iter().enumerate() {
            let v = col.to_vec6();
            for r in 0..6 {
                assert!((jt[(r, c)] - v[r]).abs() <= 1e-12, "J_t[{r}][{c}]");
            }
        }
    }
}

#[test]
fn spec_check_31_single_module_closed_form() {
    let model = Model::from_description(&modex_kinematics::RobotDescription {
        name: "single".into(),
        base_translation: [0.0; 3],
        base_rpy: [0.0; 3],
        gravity: [0.0, 0.0, -9.81],
        modules: vec![defaults::extendable3(
            [0.09, 0.09, 0.10],
            [0.35, 0.30, 0.30],
        )],
    })
    .unwrap();
    let (m1, m2, m3, l3, w, g) = (0.35, 0.30, 0.30, 0.10, 0.04, 9.81);
    let (ix3, iy3, iz3) = (
        m3 * (l3 * l3 + w * w) / 12.0,
        m3 * (l3 * l3 + w * w) / 12.0,
        m3 * w * w / 6.0,
    );
    let iz2 = m2 * w * w / 6.0;
    let kappa = ix3 - iz3 + m3 * l3 * l3 / 4.0;
    let mut data = Data::new(&model);
    for (q, qd, _) in states(&model, 31, 200) {
        let (s, c) = q[2].sin_cos();
        let (x4, x6) = (qd[1], qd[2]);
        let m_cf = [
            [m1 + m2 + m3, 0.0, -0.5 * m3 * l3 * s],
            [
                0.0,
                iz2 + iz3 * c * c + (ix3 + 0.25 * m3 * l3 * l3) * s * s,
                0.0,
            ],
            [-0.5 * m3 * l3 * s, 0.0, iy3 + 0.25 * m3 * l3 * l3],
        ];
        let h_cf = [
            g * (m1 + m2 + m3) - 0.5 * m3 * l3 * c * x6 * x6,
            2.0 * kappa * s * c * x4 * x6,
            -kappa * s * c * x4 * x4 - 0.5 * g * m3 * l3 * s,
        ];
        let m = crba(&model, &mut data, &q).unwrap().to_vec();
        for i in 0..3 {
            for j in 0..3 {
                assert!((m[i * 3 + j] - m_cf[i][j]).abs() <= 1e-12, "M[{i}][{j}]");
            }
        }
        let h = nonlinear_effects(&model, &mut data, &q, &qd).unwrap();
        for i in 0..3 {
            assert!(
                (h[i] - h_cf[i]).abs() <= 1e-12,
                "h[{i}]: {} vs {}",
                h[i],
                h_cf[i]
            );
        }
    }
}

#[test]
fn spec_check_32_static_torque_regression() {
    let model = dissertation_7dof();
    let angles: Vec<f64> = (1..=30).map(|d| f64::from(d).to_radians()).collect();
    let sweep = static_torque_sweep(&model, &angles, 0.0).unwrap();
    let at30 = sweep.last().unwrap();
    assert!(
        (at30[2] - -0.537).abs() <= 0.01 * 0.537,
        "τ3(30°) = {}",
        at30[2]
    );
    // SPEC E2 reference: (15.70 N, 0.000, −0.537, 6.80 N, 0.003, −0.031, −0.005)
    let reference = [15.70, 0.000, -0.537, 6.80, 0.003, -0.031, -0.005];
    for (i, (a, b)) in at30.iter().zip(reference).enumerate() {
        assert!(
            (a - b).abs() <= 0.006 + 0.01 * b.abs(),
            "τ{}(30°) = {a} vs {b}",
            i + 1
        );
    }
    for (k, tau) in sweep.iter().enumerate() {
        for j in [1usize, 4, 5, 6] {
            assert!(
                tau[2].abs() > tau[j].abs(),
                "a = {}°: |τ3| = {} ≤ |τ{}| = {}",
                k + 1,
                tau[2].abs(),
                j + 1,
                tau[j].abs()
            );
        }
    }
}

#[test]
fn tool_wrench_enters_as_the_transposed_body_jacobian() {
    // τ(F_t) − τ(0) = J_bᵀ F_t with the tool-frame body Jacobian (eq. 39's J_tᵀ F_t term).
    let model = dissertation_7dof();
    let mut data = Data::new(&model);
    let mut kin = model.create_data();
    let f = modex_lie::Wrench::new(
        glam::DVec3::new(0.3, -1.2, 2.0),
        glam::DVec3::new(0.05, 0.02, -0.1),
    );
    for (q, qd, qdd) in states(&model, 39, 200) {
        let base = rnea(&model, &mut data, &q, &qd, &qdd).unwrap().to_vec();
        let loaded = modex_dynamics::rnea_with_tool_wrench(&model, &mut data, &q, &qd, &qdd, &f)
            .unwrap()
            .to_vec();
        let jb = jacobian_body(&model, &mut kin, &q).unwrap().to_vec();
        for i in 0..7 {
            assert!(
                (loaded[i] - base[i] - f.dot(&jb[i])).abs() <= 1e-12,
                "joint {i}"
            );
        }
        let global = GlobalForm::new(&model, &q, &qd)
            .unwrap()
            .inverse_dynamics(&qd, &qdd, &f);
        assert!(max_rel(&global, &loaded) <= 1e-10);
    }
    let bad = modex_lie::Wrench::new(glam::DVec3::new(0.0, f64::NAN, 0.0), glam::DVec3::ZERO);
    let e = modex_dynamics::rnea_with_tool_wrench(
        &model, &mut data, &[0.0; 7], &[0.0; 7], &[0.0; 7], &bad,
    )
    .unwrap_err();
    assert!(e.to_string().contains("tool_wrench[1]"), "{e}");
}
