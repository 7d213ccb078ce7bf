//! Monte-Carlo workspace: the determinism contract, reach, SPEC checks 47 (module volume) and
//! 48 (axisymmetry), and voxel/pixel counting on hand-made point sets.

use glam::DVec3;
use modex_kinematics::analysis::workspace::{
    CHUNK, Plane, projection, rotated_iou, sample_tool_positions, volume_with_convergence,
    voxel_volume,
};
use modex_kinematics::module::defaults;
use modex_kinematics::{Model, RobotDescription, dissertation_7dof, tool_pose};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_4, PI};

/// One Extendable3 module whose tip is r = 40 mm from the pitch axis (SPEC E6).
fn single_module() -> Model {
    Model::from_description(&RobotDescription {
        name: "single-module".into(),
        base_translation: [0.0; 3],
        base_rpy: [0.0; 3],
        gravity: [0.0, 0.0, -9.81],
        modules: vec![defaults::extendable3(
            [0.09, 0.09, 0.04],
            [0.35, 0.30, 0.10],
        )],
    })
    .expect("the single module is valid")
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool")
        .install(f)
}

#[test]
fn sampling_is_deterministic_and_independent_of_threads() {
    let m = dissertation_7dof();
    // Three chunks, the last one partial, so stream boundaries are exercised.
    let n = 2 * CHUNK + 1234;
    let a = sample_tool_positions(&m, n, 7).unwrap();
    assert_eq!(a.len(), n);
    assert_eq!(a, sample_tool_positions(&m, n, 7).unwrap());
    assert_eq!(
        in_pool(1, || sample_tool_positions(&m, n, 7).unwrap()),
        in_pool(2, || sample_tool_positions(&m, n, 7).unwrap())
    );
    assert_eq!(in_pool(1, || sample_tool_positions(&m, n, 7).unwrap()), a);
    // …and so are the volumes built on them, bit for bit.
    let volume = |threads| {
        in_pool(threads, || {
            let v = volume_with_convergence(&m, n, 0.005, 7).unwrap();
            [v.volume, v.volume_double_samples, v.volume_half_voxel].map(f64::to_bits)
        })
    };
    assert_eq!(volume(1), volume(2));
    let double = sample_tool_positions(&m, 2 * n, 7).unwrap();
    assert_eq!(&double[..n], &a[..]);
    assert_ne!(sample_tool_positions(&m, n, 8).unwrap(), a);
    assert!(sample_tool_positions(&m, 0, 7).unwrap().is_empty());
}

#[test]
fn samples_follow_the_documented_stream_layout() {
    // An independent re-implementation of the contract: chunk c ↦ stream c, one 32-bit word per
    // joint in sample then joint order, u = w·2⁻³², mapped by Model::configuration_from_unit,
    // evaluated by tool_pose.
    let m = dissertation_7dof();
    let n = CHUNK + 300;
    let seed = 42;
    let got = sample_tool_positions(&m, n, seed).unwrap();
    for c in 0..2 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(c as u64);
        let rows = (n - c * CHUNK).min(CHUNK);
        for r in 0..rows {
            let u: Vec<f64> = (0..m.nq())
                .map(|_| f64::from(rng.next_u32()) / 4_294_967_296.0)
                .collect();
            let q = m.configuration_from_unit(&u);
            let i = c * CHUNK + r;
            // Every row of the short chunk, a sample of the full one.
            if c == 1 || r % 97 == 0 || r + 1 == rows {
                let expected = tool_pose(&m, &q).unwrap().translation;
                // Batch FK rounds differently from the forward chain (tests/batch.rs).
                assert!((got[i] - expected).length() <= 1e-14, "sample {i}");
            }
        }
    }
}

#[test]
fn sampled_positions_stay_within_the_straight_reach() {
    let m = dissertation_7dof();
    // Body lengths 0.09+0.09+0.03 + 0.08+0.07+0.02 + the 0.02 tool, plus two 30 mm strokes.
    let reach = 0.09 + 0.09 + 0.03 + 0.08 + 0.07 + 0.02 + 0.02 + 2.0 * defaults::STROKE;
    // The bound is attained when straight at full stroke, so it is the tight one.
    let straight = [defaults::STROKE, 0.0, 0.0, defaults::STROKE, 0.0, 0.0, 0.0];
    let tip = tool_pose(&m, &straight).unwrap().translation;
    assert!((tip.length() - reach).abs() < 1e-12, "straight tip {tip}");
    let points = sample_tool_positions(&m, 200_000, 0).unwrap();
    let farthest = points.iter().map(|p| p.length()).fold(0.0, f64::max);
    assert!(
        farthest <= reach + 1e-12,
        "farthest {farthest} > reach {reach}"
    );
    // …and the samples explore the reach rather than a small part of it.
    assert!(farthest > 0.9 * reach, "farthest {farthest}");
}

#[test]
fn spec_check_47_single_module_volume() {
    let m = single_module();
    let r: f64 = 0.040;
    let analytic = 0.5 * PI * r * r * defaults::STROKE;
    let est = volume_with_convergence(&m, 400_000, 0.001, 0).unwrap();
    let err = (est.volume - analytic) / analytic;
    println!(
        "check 47: V(N=4e5, 1 mm) = {:.2} cm³ (analytic {:.2}, {:+.2} %); V(8e5, 1 mm) = {:.2}, \
         V(4e5, 0.5 mm) = {:.2}; changes {:.3} / {:.3}, converged {}",
        est.volume * 1e6,
        analytic * 1e6,
        100.0 * err,
        est.volume_double_samples * 1e6,
        est.volume_half_voxel * 1e6,
        est.relative_change_samples,
        est.relative_change_voxel,
        est.converged
    );
    assert!(err.abs() < 0.05, "relative error {err}");
    assert_eq!(est.samples, 400_000);
    // The three estimates are the plain voxel counts of a 2N run and of its N-prefix.
    let double = sample_tool_positions(&m, 800_000, 0).unwrap();
    let first = &double[..400_000];
    assert_eq!(est.volume, voxel_volume(first, 0.001).unwrap());
    assert_eq!(
        est.volume_double_samples,
        voxel_volume(&double, 0.001).unwrap()
    );
    assert_eq!(est.volume_half_voxel, voxel_volume(first, 0.0005).unwrap());
    let rel = |v: f64| (v - est.volume).abs() / est.volume;
    assert_eq!(est.relative_change_samples, rel(est.volume_double_samples));
    assert_eq!(est.relative_change_voxel, rel(est.volume_half_voxel));
    // At 0.5 mm, 4·10⁵ samples leave most voxels of the solid empty: not converged.
    assert!(est.relative_change_voxel > 0.05 && !est.converged);
    assert!(volume_with_convergence(&m, 10, 0.0, 0).is_err());
    assert!(volume_with_convergence(&m, 0, 0.001, 0).is_err());
}

#[test]
fn spec_check_48_axisymmetry_iou() {
    let m = dissertation_7dof();
    let points = sample_tool_positions(&m, 1_000_000, 0).unwrap();
    let iou = rotated_iou(&points, 0.005, FRAC_PI_4).unwrap();
    println!("check 48: IoU(45°, 5 mm pixels, N = 1e6) = {iou:.4}");
    assert!(iou >= 0.97, "IoU {iou}");
    assert!(iou <= 1.0);
}

#[test]
fn spec_check_48_roll_two_rotates_the_tool_about_z() {
    let m = dissertation_7dof();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..2000 {
        let u: Vec<f64> = (0..m.nq())
            .map(|_| f64::from(rng.next_u32()) / 4_294_967_296.0)
            .collect();
        let q = m.configuration_from_unit(&u);
        let phi = -PI + 2.0 * PI * rng.random::<f64>();
        let p = tool_pose(&m, &q).unwrap().translation;
        let mut q2 = q.clone();
        q2[1] += phi;
        let got = tool_pose(&m, &q2).unwrap().translation;
        let want = glam::DQuat::from_rotation_z(phi) * p;
        assert!(
            (got - want).length() < 1e-12,
            "q = {q:?}, φ = {phi}: {got} vs {want}"
        );
    }
}

#[test]
fn rotated_iou_detects_asymmetry() {
    // A line along +x against itself rotated 90° (onto the −x side of the y axis): disjoint.
    let line: Vec<DVec3> = (0..100)
        .map(|i| DVec3::new(0.01 * i as f64 + 0.005, 0.0005, 0.0))
        .collect();
    let iou = rotated_iou(&line, 0.01, std::f64::consts::FRAC_PI_2).unwrap();
    assert!(iou < 0.02, "IoU {iou}");
    assert_eq!(rotated_iou(&line, 0.01, 0.0).unwrap(), 1.0);
    assert_eq!(rotated_iou(&[], 0.01, 1.0).unwrap(), 1.0);
}

#[test]
fn voxel_volume_counts_distinct_voxels() {
    let h = 0.01;
    let points = [
        DVec3::new(0.001, 0.002, 0.003),
        DVec3::new(0.009, 0.009, 0.009),  // same voxel as the first
        DVec3::new(0.011, 0.002, 0.003),  // next voxel along x
        DVec3::new(-0.001, 0.002, 0.003), // negative side: floor, not truncation
        DVec3::new(-0.009, 0.005, 0.001), // same as the previous
    ];
    let v = voxel_volume(&points, h).unwrap();
    assert!((v - 3.0 * h * h * h).abs() < 1e-18, "{v}");
    assert_eq!(voxel_volume(&[], h).unwrap(), 0.0);
    assert!(voxel_volume(&points, 0.0).is_err());
    assert!(voxel_volume(&points, -1.0).is_err());
    // Far-apart points take the sparse (sorting) path and must count the same way.
    let far = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1e4, 0.0, 0.0),
        DVec3::new(0.0, 1e4, 1e4),
        DVec3::new(1e4 + 1e-4, 0.0, 0.0),
    ];
    let v = voxel_volume(&far, 1e-3).unwrap();
    assert!((v - 3.0e-9).abs() < 1e-20, "{v}");
}

#[test]
fn projection_and_area_on_a_hand_made_set() {
    let px = 0.01;
    let points = [
        DVec3::new(0.005, 0.005, 0.505),
        DVec3::new(0.006, 0.004, -0.505), // same x–y pixel
        DVec3::new(0.025, 0.015, 0.0),    // pixel (2, 1)
        DVec3::new(-0.005, 0.015, 0.0),   // pixel (−1, 1)
    ];
    let xy = projection(&points, Plane::Xy, px).unwrap();
    assert_eq!((xy.origin, xy.width, xy.height), ([-1, 0], 4, 2));
    let occupied: Vec<(usize, usize)> = (0..xy.height)
        .flat_map(|r| (0..xy.width).map(move |c| (c, r)))
        .filter(|&(c, r)| xy.cells[r * xy.width + c])
        .collect();
    assert_eq!(occupied, vec![(1, 0), (0, 1), (3, 1)]);
    assert!((xy.area() - 3.0 * px * px).abs() < 1e-18);
    // x–z separates the first two points (z = ±0.505): four pixels, rows −51..=50.
    let xz = projection(&points, Plane::Xz, px).unwrap();
    assert_eq!((xz.origin, xz.width, xz.height), ([-1, -51], 4, 102));
    assert!((xz.area() - 4.0 * px * px).abs() < 1e-18);
    // y–z merges the last two (same y and z).
    let yz = projection(&points, Plane::Yz, px).unwrap();
    assert_eq!(yz.plane.axes(), [1, 2]);
    assert!((yz.area() - 3.0 * px * px).abs() < 1e-18);
    let empty = projection(&[], Plane::Xy, px).unwrap();
    assert_eq!((empty.width, empty.height, empty.area()), (0, 0, 0.0));
}

#[test]
fn spec_check_49_jpl_comparison() {
    // SPEC E7: the JPL-type arm of §1.7 (fixture file) against the proposed arm, N = 10⁶,
    // seed 0, 5 mm voxels and pixels.
    let robots = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots");
    let jpl = Model::from_description(
        &modex_kinematics::named_robot("jpl-serpentine", &robots).expect("the JPL fixture loads"),
    )
    .expect("the JPL fixture builds");
    let ours = dissertation_7dof();
    let (p_jpl, p_ours) = (
        sample_tool_positions(&jpl, 1_000_000, 0).unwrap(),
        sample_tool_positions(&ours, 1_000_000, 0).unwrap(),
    );
    let (v_jpl, v_ours) = (
        voxel_volume(&p_jpl, 0.005).unwrap(),
        voxel_volume(&p_ours, 0.005).unwrap(),
    );
    let (iou_jpl, iou_ours) = (
        rotated_iou(&p_jpl, 0.005, FRAC_PI_4).unwrap(),
        rotated_iou(&p_ours, 0.005, FRAC_PI_4).unwrap(),
    );
    println!(
        "check 49: V_JPL = {:.0} cm³, V_proposed = {:.0} cm³; IoU(45°) JPL {iou_jpl:.4}, proposed {iou_ours:.4}",
        v_jpl * 1e6,
        v_ours * 1e6
    );
    assert!(v_jpl > v_ours);
    assert!(iou_ours > iou_jpl && iou_ours >= 0.97);
}

#[test]
fn voxel_counts_agree_with_a_hash_set_on_every_counting_path() {
    // Compact clouds take the bitmap, sparse wide ones the sorted linear indices, and the
    // widest (index box beyond u64) the sorted keys: all must equal a plain set count.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for (spread, n) in [(0.05, 20_000), (3.0, 20_000), (1e15, 2_000)] {
        let points: Vec<DVec3> = (0..n)
            .map(|_| {
                DVec3::new(
                    spread * (rng.random::<f64>() - 0.5),
                    spread * (rng.random::<f64>() - 0.5),
                    spread * (rng.random::<f64>() - 0.5),
                )
            })
            .collect();
        let h = 0.005;
        let set: std::collections::HashSet<[i64; 3]> = points
            .iter()
            .map(|p| {
                [
                    (p.x / h).floor() as i64,
                    (p.y / h).floor() as i64,
                    (p.z / h).floor() as i64,
                ]
            })
            .collect();
        let v = voxel_volume(&points, h).unwrap();
        assert_eq!(
            (v / h.powi(3)).round() as usize,
            set.len(),
            "spread {spread}"
        );
    }
}
