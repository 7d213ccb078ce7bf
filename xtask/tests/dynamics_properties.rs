//! Cross-algorithm invariants of the dynamics on random modular robots of mixed module types:
//! CRBA vs RNEA columns, ABA vs RNEA, the global matrix form vs the recursive algorithms,
//! the Christoffel C, and the energy balance d(T + U)/dt = q̇ᵀτ.

use modex_dynamics::{
    Data, GlobalForm, aba, coriolis_matrix, crba, generalized_gravity, kinetic_energy,
    nonlinear_effects, potential_energy, rnea, rnea_without_gravity,
};
use modex_kinematics::strategies::model_and_state;
use proptest::prelude::*;

fn scale(x: &[f64]) -> f64 {
    x.iter().fold(1e-300_f64, |m, v| m.max(v.abs()))
}

fn matvec(m: &[f64], x: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|i| (0..n).map(|j| m[i * n + j] * x[j]).sum())
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn crba_columns_are_rnea_of_unit_accelerations((model, q, _v) in model_and_state(30)) {
        let mut data = Data::new(&model);
        let n = model.nq();
        let m = crba(&model, &mut data, &q).unwrap().to_vec();
        let zero = vec![0.0; n];
        let s = scale(&m);
        for j in 0..n {
            let mut e = zero.clone();
            e[j] = 1.0;
            let col = rnea_without_gravity(&model, &mut data, &q, &zero, &e).unwrap();
            for i in 0..n {
                prop_assert!((col[i] - m[i * n + j]).abs() <= 1e-12 * s, "M[{i}][{j}]");
            }
        }
    }

    #[test]
    fn crba_in_body_and_world_frames_agree((model, q, _v) in model_and_state(30)) {
        let mut data = Data::new(&model);
        let body = modex_dynamics::crba_body_frame(&model, &mut data, &q).unwrap().to_vec();
        let world = modex_dynamics::crba_world_frame(&model, &mut data, &q).unwrap().to_vec();
        let s = scale(&world);
        prop_assert!(body.iter().zip(&world).all(|(a, b)| (a - b).abs() <= 1e-12 * s));
    }

    #[test]
    fn aba_inverts_rnea((model, q, v) in model_and_state(30), seed in 0u64..1000) {
        let mut data = Data::new(&model);
        let n = model.nq();
        let qdd: Vec<f64> = (0..n).map(|i| (((i as u64 + seed) * 7919) % 200) as f64 / 50.0 - 2.0).collect();
        let tau = rnea(&model, &mut data, &q, &v, &qdd).unwrap().to_vec();
        let back = aba(&model, &mut data, &q, &v, &tau).unwrap().to_vec();
        // Forward dynamics amplifies by cond(M); check the residual in torque space instead.
        let tau_back = rnea(&model, &mut data, &q, &v, &back).unwrap().to_vec();
        let s = scale(&tau);
        for i in 0..n {
            prop_assert!((tau_back[i] - tau[i]).abs() <= 1e-9 * s, "τ[{i}]: {} vs {}", tau_back[i], tau[i]);
        }
    }

    #[test]
    fn global_form_equals_the_recursive_algorithms((model, q, v) in model_and_state(8)) {
        let mut data = Data::new(&model);
        let n = model.nq();
        let global = GlobalForm::new(&model, &q, &v).unwrap();
        let m = crba(&model, &mut data, &q).unwrap().to_vec();
        let mg = global.mass_matrix();
        let s = scale(&m);
        for i in 0..n {
            for j in 0..n {
                prop_assert!((mg[(i, j)] - m[i * n + j]).abs() <= 1e-12 * s);
            }
        }
        let qdd: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 1.0).collect();
        let tau = rnea(&model, &mut data, &q, &v, &qdd).unwrap().to_vec();
        let tau_g = global.inverse_dynamics(&v, &qdd, &modex_lie::Wrench::ZERO);
        let s = scale(&tau);
        for i in 0..n {
            prop_assert!((tau_g[i] - tau[i]).abs() <= 1e-10 * s, "τ[{i}]");
        }
    }

    #[test]
    fn christoffel_coriolis_reproduces_h_and_makes_mdot_minus_2c_skew((model, q, v) in model_and_state(12)) {
        let mut data = Data::new(&model);
        let n = model.nq();
        let c = coriolis_matrix(&model, &mut data, &q, &v).unwrap().to_vec();
        let h = nonlinear_effects(&model, &mut data, &q, &v).unwrap().to_vec();
        let phi = generalized_gravity(&model, &mut data, &q).unwrap().to_vec();
        let cq = matvec(&c, &v);
        let s = scale(&h).max(scale(&phi));
        for i in 0..n {
            prop_assert!((cq[i] - (h[i] - phi[i])).abs() <= 1e-10 * s, "(C q̇)[{i}]");
        }
        let dt = 1e-6;
        let qp: Vec<f64> = q.iter().zip(&v).map(|(q, v)| q + dt * v).collect();
        let qm: Vec<f64> = q.iter().zip(&v).map(|(q, v)| q - dt * v).collect();
        let mp = crba(&model, &mut data, &qp).unwrap().to_vec();
        let mm = crba(&model, &mut data, &qm).unwrap().to_vec();
        let ms = scale(&mp);
        for i in 0..n {
            for j in 0..n {
                let nij = (mp[i * n + j] - mm[i * n + j]) / (2.0 * dt) - 2.0 * c[i * n + j];
                let nji = (mp[j * n + i] - mm[j * n + i]) / (2.0 * dt) - 2.0 * c[j * n + i];
                prop_assert!((nij + nji).abs() <= 1e-6 * ms.max(scale(&c)), "N + Nᵀ at ({i}, {j}) = {}", nij + nji);
            }
        }
    }

    #[test]
    fn energy_balance((model, q, v) in model_and_state(30), seed in 0u64..1000) {
        // Along a motion with accelerations q̈ driven by τ = RNEA(q, q̇, q̈): d(T + U)/dt = q̇ᵀ τ.
        // (q̈ is chosen moderate so the finite difference stays accurate; ABA is checked above.)
        let mut data = Data::new(&model);
        let n = model.nq();
        let qdd: Vec<f64> = (0..n).map(|i| (((i as u64 + seed) * 104_729) % 100) as f64 / 25.0 - 2.0).collect();
        let tau = rnea(&model, &mut data, &q, &v, &qdd).unwrap().to_vec();
        let h = 1e-6;
        let mut e0 = 0.0;
        let mut energy = |sign: f64| {
            let qs: Vec<f64> = (0..n).map(|i| q[i] + sign * h * v[i] + 0.5 * h * h * qdd[i]).collect();
            let vs: Vec<f64> = (0..n).map(|i| v[i] + sign * h * qdd[i]).collect();
            let e = kinetic_energy(&model, &mut data, &qs, &vs).unwrap() + potential_energy(&model, &mut data, &qs).unwrap();
            e0 = e;
            e
        };
        let de = (energy(1.0) - energy(-1.0)) / (2.0 * h);
        let power: f64 = v.iter().zip(&tau).map(|(a, b)| a * b).sum();
        // Central differences: O(h²) truncation, rounding ≈ ε|E|/h.
        let s = v.iter().zip(&tau).map(|(a, b)| (a * b).abs()).sum::<f64>();
        prop_assert!((de - power).abs() <= 1e-6 * s + 1e-9 * e0.abs() + 1e-12, "dE/dt = {de}, q̇ᵀτ = {power}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// The general-placement (`Se3`) code path equals the axis-specialised one on models where
    /// both apply; modules only produce translation placements, so force the general path.
    #[test]
    fn general_placement_path_agrees((model, q, v) in model_and_state(20)) {
        let mut general = model.clone();
        general.translation_placements = false;
        let n = model.nq();
        let a: Vec<f64> = (0..n).map(|i| 0.2 * i as f64 - 1.0).collect();
        let (mut d1, mut d2) = (Data::new(&model), Data::new(&general));
        let close = |x: &[f64], y: &[f64]| x.iter().zip(y).all(|(p, q)| (p - q).abs() <= 1e-12 * (1.0 + q.abs()));
        prop_assert!(close(rnea(&model, &mut d1, &q, &v, &a).unwrap(), rnea(&general, &mut d2, &q, &v, &a).unwrap()));
        // ABA solves M q̈ = τ − b: on a badly conditioned M (millimetre bodies next to heavy
        // ones), two rounding orders can differ by cond(M)·ε in q̈ while both are exact
        // solutions to rounding. So compare them as solutions: the residual of their
        // difference, M (q̈₁ − q̈₂), against the size of the terms of M q̈.
        let qdd1 = aba(&model, &mut d1, &q, &v, &a).unwrap().to_vec();
        let qdd2 = aba(&general, &mut d2, &q, &v, &a).unwrap().to_vec();
        let m = crba(&model, &mut d1, &q).unwrap().to_vec();
        for i in 0..n {
            let row = &m[i * n..(i + 1) * n];
            let residual: f64 = row.iter().zip(qdd1.iter().zip(&qdd2)).map(|(mij, (x, y))| mij * (x - y)).sum();
            let size: f64 = row.iter().zip(&qdd1).map(|(mij, x)| (mij * x).abs()).sum::<f64>() + a[i].abs();
            prop_assert!(residual.abs() <= 1e-12 * (size + 1e-12), "row {}: residual {:e} of size {:e}; q̈ {} vs {}", i, residual, size, qdd1[i], qdd2[i]);
        }
        prop_assert!(close(crba(&model, &mut d1, &q).unwrap(), crba(&general, &mut d2, &q).unwrap()));
        let g1 = modex_kinematics::tool_pose(&model, &q).unwrap();
        let g2 = modex_kinematics::tool_pose(&general, &q).unwrap();
        prop_assert!(g1.max_abs_diff(&g2) <= 1e-14);
        let mut p1 = vec![glam::DVec3::ZERO; 9];
        let mut p2 = p1.clone();
        let qs: Vec<f64> = (0..9).flat_map(|_| q.iter().copied()).collect();
        modex_kinematics::tool_positions(&model, &qs, &mut p1).unwrap();
        modex_kinematics::tool_positions(&general, &qs, &mut p2).unwrap();
        prop_assert!(p1.iter().zip(&p2).all(|(a, b)| (*a - *b).length() <= 1e-14));
    }
}
