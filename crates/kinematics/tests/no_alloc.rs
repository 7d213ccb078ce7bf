//! FK and the Jacobians allocate nothing once `Data` exists (a counting global allocator,
//! in its own test binary so no other test's allocations interfere).

use modex_kinematics::module::defaults;
use modex_kinematics::scene::{Obstacle, Scene, link_obstacle_distances};
use modex_kinematics::{
    Model, forward_kinematics, jacobian_body, jacobian_point, jacobian_space, jacobian_tip,
    tool_pose,
};
use modex_lie::testing::{CountingAllocator, count_allocations as count};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn kinematics_hot_paths_do_not_allocate() {
    // The counter works: a Vec allocates.
    assert!(count(|| drop(std::hint::black_box(vec![1u8; 16]))) > 0);
    for desc in [defaults::dissertation_7dof(), defaults::hyper_chain(33)] {
        let model = Model::from_description(&desc).unwrap();
        let mut data = model.create_data();
        let q: Vec<f64> = (0..model.nq()).map(|i| 0.01 * i as f64).collect();
        let scene = Scene {
            obstacles: vec![Obstacle::ball("o", glam::DVec3::new(0.05, 0.0, 0.3), 0.01).unwrap()],
        };
        let mut distances = Vec::with_capacity(model.capsules.len());
        let n = count(|| {
            for _ in 0..10 {
                forward_kinematics(&model, &mut data, &q).unwrap();
                std::hint::black_box(tool_pose(&model, &q).unwrap());
                jacobian_space(&model, &mut data, &q).unwrap();
                jacobian_body(&model, &mut data, &q).unwrap();
                jacobian_tip(&model, &mut data, &q).unwrap();
                jacobian_point(&model, &mut data, 3, glam::DVec3::new(0.0, 0.01, 0.2)).unwrap();
                link_obstacle_distances(&model, &data, &scene, &mut distances).unwrap();
            }
        });
        assert_eq!(n, 0, "{}: {n} allocations in the hot path", model.name);
    }
}
