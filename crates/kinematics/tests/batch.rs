//! Batch tool positions agree with the scalar FK to rounding, and do not depend on the thread
//! count or on a row's neighbours.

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
            // The backward recursion rounds differently from the forward chain: a few ulps per
            // joint of a position of size |p|.
            let tol = 8.0 * (n + 1) as f64 * f64::EPSILON * (1.0 + g.translation.length());
            prop_assert!((*p - g.translation).length() <= tol, "row {}: {} vs {}", r, p, g.translation);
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
    let all = run(1);
    assert_eq!(all, run(2));
    // A row's result is its own: the same rows at another offset (another lane and a padded
    // last batch) give the same bits.
    let mut shifted = vec![glam::DVec3::ZERO; 13];
    tool_positions(&m, &qs[5 * 7..18 * 7], &mut shifted).unwrap();
    assert_eq!(&shifted[..], &all[5..18]);
    let mut short = vec![glam::DVec3::ZERO; 3];
    assert!(tool_positions(&m, &qs[..20], &mut short).is_err());
}
