//! Batch tool positions equal the scalar FK bit for bit, for any thread count.

use modex_kinematics::strategies::model;
use modex_kinematics::{tool_pose, tool_positions};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn batch_equals_scalar(m in model(20), rows in 1usize..40, seed in 0u64..1000) {
        let n = m.nq();
        let qs: Vec<f64> = (0..rows * n).map(|i| (((i as u64 + seed) * 2_654_435_761) % 1000) as f64 / 1000.0 - 0.5).collect();
        let mut out = vec![glam::DVec3::ZERO; rows];
        tool_positions(&m, &qs, &mut out).unwrap();
        for (r, p) in out.iter().enumerate() {
            let g = tool_pose(&m, &qs[r * n..(r + 1) * n]).unwrap();
            prop_assert_eq!(*p, g.translation, "row {}", r);
        }
    }
}

#[test]
fn batch_is_independent_of_the_thread_count() {
    let m = modex_kinematics::dissertation_7dof();
    let rows = 20_001;
    let qs: Vec<f64> = (0..rows * 7)
        .map(|i| ((i * 7919) % 6283) as f64 / 1000.0 - 3.1)
        .collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut out = vec![glam::DVec3::ZERO; rows];
        pool.install(|| tool_positions(&m, &qs, &mut out).unwrap());
        out
    };
    assert_eq!(run(1), run(2));
    let mut short = vec![glam::DVec3::ZERO; 3];
    assert!(tool_positions(&m, &qs[..20], &mut short).is_err());
}
