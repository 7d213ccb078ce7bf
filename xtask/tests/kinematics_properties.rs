//! Cross-algorithm invariants of the kinematics on random modular robots (1–30 modules of
//! mixed types): FK two ways, Jacobians against finite differences of FK.

use glam::DVec3;
use modex_kinematics::strategies::model_and_state;
use modex_kinematics::{
    forward_kinematics, jacobian_body, jacobian_point, jacobian_space, jacobian_tip, tool_pose,
};
use modex_lie::{Se3, Twist, vee};
use proptest::prelude::*;

fn shifted(q: &[f64], i: usize, h: f64) -> Vec<f64> {
    let mut q = q.to_vec();
    q[i] += h;
    q
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn recursive_fk_equals_the_product_of_exponentials((model, q, _v) in model_and_state(30)) {
        let mut data = model.create_data();
        let tool = *forward_kinematics(&model, &mut data, &q).unwrap();
        let mut g = Se3::IDENTITY;
        for (i, (xi, &qi)) in model.screws_space.iter().zip(&q).enumerate() {
            g = g * Se3::exp(&(*xi * qi));
            let link = g * model.world_from_joint_home[i];
            prop_assert!(link.max_abs_diff(&data.world_from_joint[i]) < 1e-12, "link {i}");
        }
        prop_assert!((g * model.world_from_tool_home).max_abs_diff(&tool) < 1e-12);
    }

    #[test]
    fn jacobians_equal_finite_differences((model, q, _v) in model_and_state(30)) {
        let mut data = model.create_data();
        let h = 1e-6;
        let js = jacobian_space(&model, &mut data, &q).unwrap().to_vec();
        let g = tool_pose(&model, &q).unwrap();
        let jt = jacobian_tip(&model, &mut data, &q).unwrap().to_vec();
        let jb = jacobian_body(&model, &mut data, &q).unwrap().to_vec();
        for i in 0..model.nq() {
            let gp = tool_pose(&model, &shifted(&q, i, h)).unwrap();
            let gm = tool_pose(&model, &shifted(&q, i, -h)).unwrap();
            let w_hat = (gp.rotation - gm.rotation) * (0.5 / h) * g.rotation.transpose();
            let dp = (gp.translation - gm.translation) * (0.5 / h);
            let fd = Twist::new(dp - w_hat * g.translation, vee(w_hat));
            let scale = js[i].norm().max(1.0);
            prop_assert!((fd - js[i]).norm() <= 1e-6 * scale, "J_s column {i}: {fd:?} vs {:?}", js[i]);
            prop_assert!((dp - jt[i].v).length() <= 1e-6 * scale, "J_t column {i}");
            prop_assert!((g.adjoint_act(&jb[i]) - js[i]).norm() <= 1e-12 * scale, "J_b column {i}");
        }
    }

    #[test]
    fn point_jacobian_equals_finite_differences_of_a_material_point((model, q, _v) in model_and_state(30), pick in 0.0..1.0_f64, local in (-0.05..0.05_f64, -0.05..0.05_f64, 0.0..0.2_f64)) {
        let body = ((model.nq() as f64 * pick) as usize).min(model.nq() - 1);
        let local = DVec3::new(local.0, local.1, local.2);
        let mut data = model.create_data();
        forward_kinematics(&model, &mut data, &q).unwrap();
        let x = data.world_from_joint[body].transform_point(local);
        let jp = jacobian_point(&model, &mut data, body, x).unwrap().to_vec();
        let h = 1e-6;
        for i in 0..model.nq() {
            forward_kinematics(&model, &mut data, &shifted(&q, i, h)).unwrap();
            let xp = data.world_from_joint[body].transform_point(local);
            forward_kinematics(&model, &mut data, &shifted(&q, i, -h)).unwrap();
            let xm = data.world_from_joint[body].transform_point(local);
            let fd = (xp - xm) / (2.0 * h);
            prop_assert!((fd - jp[i]).length() <= 1e-6 * jp[i].length().max(1.0), "column {i} of body {body}");
        }
    }
}
