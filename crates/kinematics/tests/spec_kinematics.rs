//! SPEC §4 acceptance checks 1–10 (kinematics of the dissertation's 7-DOF robot).

mod common;

use common::random_states;
use glam::DVec3;
use modex_kinematics::closed_form::{
    corrected_twists, eq13_entries, eq16_entries, fk_7dof, jacobian_space_compact,
};
use modex_kinematics::{
    Model, dissertation_7dof, jacobian_body, jacobian_space, jacobian_tip, tool_pose,
};
use modex_lie::{Mat6, Se3, Twist, so3};

const L: [f64; 7] = [0.09, 0.09, 0.03, 0.08, 0.07, 0.02, 0.02];

fn q7(q: &[f64]) -> [f64; 7] {
    q.try_into().expect("7 joints")
}

fn jjt(cols: &[Twist]) -> Mat6 {
    let mut m = Mat6::ZERO;
    for c in cols {
        let v = c.to_vec6();
        for r in 0..6 {
            for k in 0..6 {
                m.0[r][k] += v[r] * v[k];
            }
        }
    }
    m
}

#[test]
fn spec_check_01_twist_exponential_moves_points_about_the_axis() {
    let model = dissertation_7dof();
    let x = DVec3::new(0.013, -0.021, 0.25);
    for (i, xi) in model.screws_space.iter().enumerate() {
        for &th in &[-0.7, 0.3, 1.9] {
            let e = Se3::exp(&(*xi * th));
            let expect = if xi.w == DVec3::ZERO {
                x + xi.v * th
            } else {
                let q = xi.w.cross(xi.v); // a point on the axis (‖ω‖ = 1)
                q + so3::exp_axis_angle(xi.w, th) * (x - q)
            };
            assert!(
                (e.transform_point(x) - expect).length() <= 1e-12,
                "joint {i}, θ = {th}"
            );
        }
    }
    // The model's twists are the corrected ones of SPEC §1.2.
    for (a, b) in model.screws_space.iter().zip(corrected_twists(&L)) {
        assert!((*a - b).norm() < 1e-15, "{a:?} vs {b:?}");
    }
}

#[test]
fn spec_check_02_home_pose() {
    let model = dissertation_7dof();
    let g = tool_pose(&model, &[0.0; 7]).unwrap();
    assert!(g.max_abs_diff(&Se3::from_translation(DVec3::new(0.0, 0.0, 0.400))) < 1e-15);
    assert!((g.translation.z * 1000.0 - 400.0).abs() < 1e-12);
}

#[test]
fn spec_check_03_poe_equals_closed_form() {
    let model = dissertation_7dof();
    for q in random_states(&model, 0, 200) {
        let poe = tool_pose(&model, &q).unwrap();
        // also the literal product of exponentials with the space twists
        let mut g = Se3::IDENTITY;
        for (xi, &qi) in model.screws_space.iter().zip(&q) {
            g = g * Se3::exp(&(*xi * qi));
        }
        g = g * model.world_from_tool_home;
        let cf = fk_7dof(&L, &q7(&q));
        assert!(poe.max_abs_diff(&cf) <= 1e-12, "q = {q:?}");
        assert!(poe.max_abs_diff(&g) <= 1e-12, "q = {q:?}");
    }
}

#[test]
fn spec_check_04_corrected_entries_and_printed_t34_regression() {
    let model = dissertation_7dof();
    for q in random_states(&model, 1, 200) {
        let g = tool_pose(&model, &q).unwrap().to_homogeneous();
        let entries = eq13_entries(&L, &q7(&q));
        let fk_entry = |name: &str| {
            let r = name.as_bytes()[1] - b'1';
            let c = name.as_bytes()[2] - b'1';
            g[r as usize][c as usize]
        };
        for (name, _printed, corrected) in &entries {
            assert!(
                (fk_entry(name) - corrected).abs() <= 1e-12,
                "{name} at {q:?}"
            );
        }
        let (s3, c5, s6) = (q[2].sin(), q[4].cos(), q[5].sin());
        let t34_printed = entries.iter().find(|e| e.0 == "T34").unwrap().1;
        // The printed T34 is off by exactly −2 l6 s3 c5 s6: do not "restore" it.
        assert!((fk_entry("T34") - t34_printed - (-2.0 * L[5] * s3 * c5 * s6)).abs() <= 1e-12);
    }
}

#[test]
fn spec_check_05_twist_geometry() {
    let model = dissertation_7dof();
    let expect = [(2, 0.180), (5, 0.360), (6, 0.380)];
    for (i, h) in expect {
        let xi = model.screws_space[i];
        let point = xi.w.cross(xi.v);
        assert!(
            (point - DVec3::new(0.0, 0.0, h)).length() < 1e-15,
            "joint {}: {point:?}",
            i + 1
        );
    }
}

fn perturbed(q: &[f64], i: usize, h: f64) -> Vec<f64> {
    let mut q = q.to_vec();
    q[i] += h;
    q
}

#[test]
fn spec_check_06_spatial_jacobian_equals_finite_differences() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    let h = 1e-6;
    for q in random_states(&model, 2, 200) {
        let j = jacobian_space(&model, &mut data, &q).unwrap().to_vec();
        for i in 0..7 {
            let gp = tool_pose(&model, &perturbed(&q, i, h)).unwrap();
            let gm = tool_pose(&model, &perturbed(&q, i, -h)).unwrap();
            let g = tool_pose(&model, &q).unwrap();
            // (∂g/∂q_i) g⁻¹ by central differences, then vee.
            let dr = (gp.rotation - gm.rotation) * (0.5 / h);
            let dp = (gp.translation - gm.translation) * (0.5 / h);
            let w_hat = dr * g.rotation.transpose();
            let w = modex_lie::vee(w_hat);
            let v = dp - w_hat * g.translation;
            let fd = Twist::new(v, w);
            let err = (fd - j[i]).norm();
            assert!(
                err <= 1e-6 * j[i].norm().max(1.0),
                "column {i}: {err:e} at {q:?}"
            );
        }
    }
}

#[test]
fn spec_check_07_tip_jacobian_equals_finite_differences() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    let h = 1e-6;
    for q in random_states(&model, 3, 200) {
        let j = jacobian_tip(&model, &mut data, &q).unwrap().to_vec();
        let g = tool_pose(&model, &q).unwrap();
        for i in 0..7 {
            let gp = tool_pose(&model, &perturbed(&q, i, h)).unwrap();
            let gm = tool_pose(&model, &perturbed(&q, i, -h)).unwrap();
            let v = (gp.translation - gm.translation) / (2.0 * h);
            let w = (so3::log(gp.rotation * g.rotation.transpose())
                - so3::log(gm.rotation * g.rotation.transpose()))
                / (2.0 * h);
            assert!((v - j[i].v).length() <= 1e-6, "linear column {i}");
            assert!((w - j[i].w).length() <= 1e-6, "angular column {i}");
        }
    }
}

#[test]
fn spec_check_08_compact_and_explicit_columns_equal_adjoint_columns() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    for q in random_states(&model, 4, 200) {
        let j = jacobian_space(&model, &mut data, &q).unwrap().to_vec();
        for (i, c) in jacobian_space_compact(&L, &q7(&q)).iter().enumerate() {
            assert!(
                (*c - j[i]).norm() <= 1e-12,
                "column {}: {c:?} vs {:?}",
                i + 1,
                j[i]
            );
        }
        for (name, _printed, corrected) in eq16_entries(&L, &q7(&q)) {
            let r = (name.as_bytes()[1] - b'1') as usize;
            let c = (name.as_bytes()[2] - b'1') as usize;
            assert!(
                (j[c].to_vec6()[r] - corrected).abs() <= 1e-12,
                "{name} at {q:?}"
            );
        }
    }
}

#[test]
fn spec_check_09_column_causality() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    for q in random_states(&model, 5, 200) {
        let j = jacobian_space(&model, &mut data, &q).unwrap().to_vec();
        for i in 0..7 {
            for jj in i..7 {
                let jp = jacobian_space(&model, &mut data, &perturbed(&q, jj, 0.37)).unwrap()[i];
                assert_eq!(jp, j[i], "column {i} moved with joint {jj}");
            }
        }
    }
}

fn minors(q: &[f64]) -> [f64; 7] {
    let (s3, c3) = q[2].sin_cos();
    let (s5, c5) = q[4].sin_cos();
    let c6 = q[5].cos();
    let s6 = q[5].sin();
    let b = L[2] + L[3] + L[4] + q[3];
    let l6 = L[5];
    [
        b * (b * c6 + l6) * s3,
        -l6 * s3 * s5 * c5,
        (b * c6 + l6 * c5 * c5) * s3 * s3,
        b * (b * c6 + l6) * s3 * c3,
        -(b * s3 * s6 + l6 * c3 * c5) * s3 * s5,
        (b * c6 + l6) * s3 * s3 * c5,
        -b * s3 * s3 * s5,
    ]
}

#[test]
fn spec_check_10_manipulability_is_frame_invariant_and_equals_the_minors() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    for q in random_states(&model, 6, 200) {
        let ds = jjt(jacobian_space(&model, &mut data, &q).unwrap()).determinant();
        let db = jjt(jacobian_body(&model, &mut data, &q).unwrap()).determinant();
        let dt = jjt(jacobian_tip(&model, &mut data, &q).unwrap()).determinant();
        let sum: f64 = minors(&q).iter().map(|m| m * m).sum();
        for (name, d) in [("J_b", db), ("J_t", dt), ("Σ M_k²", sum)] {
            assert!(
                (d - ds).abs() <= 1e-9 * ds.abs().max(1e-300),
                "{name}: {d:e} vs {ds:e}"
            );
        }
        for (i, delta) in [(0, 0.011), (1, 1.3), (6, -0.4)] {
            let d2 = jjt(jacobian_space(&model, &mut data, &perturbed(&q, i, delta)).unwrap())
                .determinant();
            assert!(
                (d2 - ds).abs() <= 1e-9 * ds.abs(),
                "det(JJᵀ) moved with joint {}",
                i + 1
            );
        }
    }
    // The minors themselves (θ₂ = 0): each 6×6 minor of J_s with column k deleted.
    for mut q in random_states(&model, 7, 200) {
        q[1] = 0.0;
        let j = jacobian_space(&model, &mut data, &q).unwrap().to_vec();
        for (k, mk) in minors(&q).iter().enumerate() {
            let mut m = Mat6::ZERO;
            for (c, col) in j
                .iter()
                .enumerate()
                .filter(|(c, _)| *c != k)
                .map(|(_, col)| col)
                .enumerate()
            {
                for r in 0..6 {
                    m.0[r][c] = col.to_vec6()[r];
                }
            }
            let det = m.determinant();
            assert!(
                (det.abs() - mk.abs()).abs() <= 1e-12,
                "minor {}: {det:e} vs {mk:e}",
                k + 1
            );
        }
    }
}

#[test]
fn robot_file_fixture_matches_the_code_defaults() {
    let loaded = modex_kinematics::load_robot_file(
        &common::fixtures().join("robots/dissertation-7dof.toml"),
    )
    .unwrap();
    assert_eq!(
        loaded.description,
        modex_kinematics::module::defaults::dissertation_7dof()
    );
    assert!(loaded.warnings.is_empty());
    let m = Model::from_description(&loaded.description).unwrap();
    assert_eq!(m, dissertation_7dof());
}

#[test]
fn printed_twists_are_wrong_as_documented() {
    use modex_kinematics::closed_form::eq11_printed_twists;
    let printed = eq11_printed_twists(&L);
    let corrected = corrected_twists(&L);
    // As printed, ξ3's axis passes below the base, at (0, 0, −h3).
    let xi3 = printed[0].1;
    assert!((xi3.w.cross(xi3.v) - DVec3::new(0.0, 0.0, -0.18)).length() < 1e-15);
    assert!((printed[0].1 - corrected[2]).norm() > 0.1);
}
