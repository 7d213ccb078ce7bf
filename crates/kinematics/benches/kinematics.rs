//! FK, FK with all link frames, spatial Jacobian on the 7-DOF robot and 5/10/33/100-module
//! chains, and batch tool-position FK with rayon (throughput in poses per second).

// A benchmark may abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use modex_kinematics::module::defaults;
use modex_kinematics::{Model, forward_kinematics, jacobian_space, tool_pose, tool_positions};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn robots() -> Vec<(String, Model)> {
    defaults::benchmark_robots()
        .into_iter()
        .map(|(name, d)| (name, Model::from_description(&d).unwrap()))
        .collect()
}

fn configurations(model: &Model, count: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    (0..count)
        .flat_map(|_| {
            let u: Vec<f64> = (0..model.nq()).map(|_| rng.random::<f64>()).collect();
            model.configuration_from_unit(&u)
        })
        .collect()
}

fn bench_fk(c: &mut Criterion) {
    for (group, f) in [
        ("fk_tool_pose", 0),
        ("fk_all_frames", 1),
        ("fk_jacobian_space", 2),
    ] {
        let mut g = c.benchmark_group(group);
        for (name, model) in robots() {
            let qs = configurations(&model, 64);
            let n = model.nq();
            let mut data = model.create_data();
            let mut k = 0;
            g.bench_function(BenchmarkId::from_parameter(&name), |b| {
                b.iter(|| {
                    k = (k + 1) % 64;
                    let q = black_box(&qs[k * n..(k + 1) * n]);
                    match f {
                        0 => {
                            black_box(tool_pose(&model, q).unwrap());
                        }
                        1 => {
                            black_box(forward_kinematics(&model, &mut data, q).unwrap());
                        }
                        _ => {
                            black_box(jacobian_space(&model, &mut data, q).unwrap());
                        }
                    }
                })
            });
        }
        g.finish();
    }
}

fn bench_batch(c: &mut Criterion) {
    let model = Model::from_description(&defaults::dissertation_7dof()).unwrap();
    let count = 1 << 20;
    let qs = configurations(&model, count);
    let mut out = vec![glam::DVec3::ZERO; count];
    let mut g = c.benchmark_group("batch_tool_positions");
    g.throughput(Throughput::Elements(count as u64));
    g.sample_size(20);
    g.bench_function("7dof_1M_rayon", |b| {
        b.iter(|| tool_positions(&model, black_box(&qs), &mut out).unwrap())
    });
    g.finish();
}

/// Issue target: ≥ 20 M sampled tool positions per second on 2 cores, so a converged
/// 10⁷-sample volume (N and 2N, two voxel sizes) takes about a second.
fn bench_workspace(c: &mut Criterion) {
    use modex_kinematics::analysis::workspace::{sample_tool_positions, voxel_volume};
    let model = Model::from_description(&defaults::dissertation_7dof()).unwrap();
    let count = 1 << 20;
    let mut g = c.benchmark_group("workspace");
    g.throughput(Throughput::Elements(count as u64));
    g.sample_size(20);
    g.bench_function("sample_tool_positions_7dof_1M", |b| {
        b.iter(|| sample_tool_positions(&model, black_box(count), 0).unwrap())
    });
    let points = sample_tool_positions(&model, count, 0).unwrap();
    g.bench_function("voxel_volume_5mm_1M", |b| {
        b.iter(|| voxel_volume(black_box(&points), 0.005).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench_fk, bench_batch, bench_workspace);
criterion_main!(benches);
