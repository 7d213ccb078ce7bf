//! Link–obstacle distance of one capsule segment against the committed rubble
//! (`fixtures/scenes/rubble.stl`, `rubble.xyz`) as a TriMesh, as its V-HACD convex decomposition
//! and as 5 mm voxel balls of its point cloud: one query = the distance to every obstacle of
//! the representation, over 64 seeded segments around the pile.

// A benchmark may abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use modex_kinematics::scene::{Scene, link_obstacle_distance_from_segment};
use modex_kinematics::scene_data::DecompositionParams;
use modex_kinematics::{
    LengthUnit, MeshRepresentation, cloud_obstacles, dissertation_7dof, load_mesh,
    load_point_cloud, mesh_obstacles,
};
use modex_lie::Se3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::path::Path;

fn bench_representations(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenes");
    let mesh = load_mesh(&dir.join("rubble.stl"), LengthUnit::Millimetre).unwrap();
    let cloud = load_point_cloud(&dir.join("rubble.xyz"), LengthUnit::Millimetre).unwrap();
    let pose = Se3::IDENTITY;
    let decomposition = MeshRepresentation::ConvexDecomposition(DecompositionParams::default());
    let scenes = [
        (
            "trimesh",
            mesh_obstacles("m", &mesh, pose, &MeshRepresentation::TriMesh).unwrap(),
        ),
        (
            "convex_decomposition",
            mesh_obstacles("d", &mesh, pose, &decomposition).unwrap(),
        ),
        (
            "voxel_balls_5mm",
            cloud_obstacles("v", &cloud, pose, 0.005).unwrap(),
        ),
    ];
    let (lo, hi) = mesh.bounds();
    let (lo, hi) = (lo - 0.03, hi + 0.03);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let segments: Vec<(DVec3, DVec3)> = (0..64)
        .map(|_| {
            let u = DVec3::new(
                rng.random::<f64>(),
                rng.random::<f64>(),
                rng.random::<f64>(),
            );
            let a = lo + (hi - lo) * u;
            let d = DVec3::new(
                rng.random::<f64>(),
                rng.random::<f64>(),
                rng.random::<f64>(),
            );
            (a, a + (d - 0.5) * 0.08)
        })
        .collect();
    let model = dissertation_7dof();
    let mut g = c.benchmark_group("rubble_segment_distance");
    for (name, obstacles) in scenes {
        let scene = Scene { obstacles };
        let mut i = 0;
        g.bench_function(format!("{name}_{}obstacles", scene.obstacles.len()), |b| {
            b.iter(|| {
                i = (i + 1) % segments.len();
                let seg = black_box(segments[i]);
                let mut best = f64::INFINITY;
                for o in 0..scene.obstacles.len() {
                    let d = link_obstacle_distance_from_segment(&model, &scene, 3, seg, o).unwrap();
                    best = best.min(d.distance);
                }
                black_box(best)
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("rubble_build");
    g.sample_size(10);
    g.bench_function("convex_decomposition", |b| {
        b.iter(|| mesh_obstacles("d", black_box(&mesh), pose, &decomposition).unwrap())
    });
    g.bench_function("trimesh", |b| {
        b.iter(|| {
            mesh_obstacles("m", black_box(&mesh), pose, &MeshRepresentation::TriMesh).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench_representations);
criterion_main!(benches);
