//! Mesh and point-cloud scenes: loaders (valid and malformed files), the TriMesh / convex
//! decomposition / voxel-ball obstacles, the rubble fixtures, and the accuracy of the
//! approximations against the TriMesh.

use glam::DVec3;
use modex_kinematics::scene::{
    Obstacle, ObstacleShape, Scene, link_obstacle_distance_from_segment,
};
use modex_kinematics::scene_data::rubble::{
    RubbleParams, fixture_files, rubble_mesh, write_ply_ascii, write_stl_binary, write_xyz,
};
use modex_kinematics::scene_data::{
    CloudFormat, DecompositionParams, MeshFormat, parse_mesh, parse_point_cloud, voxel_ball_centres,
};
use modex_kinematics::{
    LengthUnit, MeshRepresentation, PointCloud, TriangleMesh, cloud_obstacles, dissertation_7dof,
    load_mesh, load_point_cloud, mesh_obstacles,
};
use modex_lie::Se3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenes")
}

/// The unit cube [0, 1]³ as 12 outward triangles.
fn cube(half: f64) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let v: Vec<DVec3> = (0..8)
        .map(|i| {
            DVec3::new(
                if i & 1 == 0 { -half } else { half },
                if i & 2 == 0 { -half } else { half },
                if i & 4 == 0 { -half } else { half },
            )
        })
        .collect();
    // Quads (counter-clockwise seen from outside) split in two.
    let quads = [
        [0, 2, 3, 1], // z−
        [4, 5, 7, 6], // z+
        [0, 1, 5, 4], // y−
        [2, 6, 7, 3], // y+
        [0, 4, 6, 2], // x−
        [1, 3, 7, 5], // x+
    ];
    let t = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    (v, t)
}

#[test]
fn every_malformed_file_gives_a_located_error() {
    let dir = scenes().join("invalid");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 20, "{} files", files.len());
    // Lines that must be reported exactly (the rest only ≥ 1).
    let exact = [
        ("06-ascii-missing-endloop.stl", 14),
        ("07-ascii-bad-number.stl", 5),
        ("10-obj-index-out-of-range.obj", 5),
        ("11-obj-zero-index.obj", 4),
        ("13-obj-infinite-vertex.obj", 2),
        ("16-ply-nan.ply", 9),
        ("19-ply-absurd-count.ply", 3),
        ("20-ply-short-line.ply", 9),
        ("21-xyz-two-columns.xyz", 3),
        ("23-xyz-not-a-number.xyz", 2),
    ];
    for path in &files {
        let name = path.file_name().unwrap().to_str().unwrap();
        let ext = path.extension().unwrap().to_str().unwrap();
        let err = match ext {
            "stl" | "obj" => load_mesh(path, LengthUnit::Millimetre).map(|_| ()),
            _ => load_point_cloud(path, LengthUnit::Millimetre).map(|_| ()),
        }
        .expect_err(name);
        assert_eq!(err.file.file_name().unwrap(), name);
        assert!(!err.problem.trim().is_empty(), "{name}: {err:?}");
        assert!(err.to_string().contains(name), "{name}: {err}");
        if name.contains("binary") {
            assert!(
                err.byte_offset.is_some() || err.item.is_some(),
                "{name}: a binary error needs a byte offset or item: {err:?}"
            );
        } else {
            assert!(err.line >= 1, "{name}: a text error needs a line: {err:?}");
        }
        if let Some((_, line)) = exact.iter().find(|(n, _)| *n == name) {
            assert_eq!(err.line, *line, "{name}: {err}");
        }
        eprintln!("{err}");
    }
}

#[test]
fn text_and_binary_formats_load_the_same_cube() {
    let (v, t) = cube(5.0);
    let mm = LengthUnit::Millimetre;
    // ASCII STL.
    let mut stl = String::from("solid cube\n");
    for tri in &t {
        stl += "  facet normal 0 0 0\n    outer loop\n";
        for i in tri {
            let p = v[*i as usize];
            stl += &format!("      vertex {} {} {}\n", p.x, p.y, p.z);
        }
        stl += "    endloop\n  endfacet\n";
    }
    stl += "endsolid cube\n";
    let a = parse_mesh(Path::new("c.stl"), stl.as_bytes(), MeshFormat::Stl, mm).unwrap();
    // Binary STL whose header starts with `solid`, as many exporters write.
    let metres: Vec<DVec3> = v.iter().map(|p| *p / 1000.0).collect();
    let m = TriangleMesh::new(metres.clone(), t.clone()).unwrap();
    let mut bin = write_stl_binary(&m, mm, "");
    bin[..5].copy_from_slice(b"solid");
    let b = parse_mesh(Path::new("c.stl"), &bin, MeshFormat::Stl, mm).unwrap();
    // OBJ with quads, comments, normals and negative indices.
    let mut obj = String::from("# cube\no cube\n");
    for p in &v {
        obj += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    obj += "vn 0 0 1\nf 1//1 3//1 4//1 2//1\nf -4 -3 -1 -2\nf 1/1 2/1 6/1 5/1\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
    let c = parse_mesh(Path::new("c.obj"), obj.as_bytes(), MeshFormat::Obj, mm).unwrap();
    for mesh in [&a, &b, &c] {
        assert_eq!(mesh.indices().len(), 12);
        assert_eq!(mesh.vertices().len(), 8);
        assert!(mesh.is_closed_oriented());
        assert!(
            (mesh.signed_volume() - 1e-6).abs() < 1e-15,
            "{}",
            mesh.signed_volume()
        );
        let (lo, hi) = mesh.bounds();
        assert_eq!((lo, hi), (DVec3::splat(-0.005), DVec3::splat(0.005)));
    }
    // Point clouds: XYZ, ascii PLY, binary PLY (double, an extra property, faces after).
    let cloud = PointCloud::new(metres.clone()).unwrap();
    let xyz = write_xyz(&cloud, LengthUnit::Metre, 6, "in metres");
    let p1 = parse_point_cloud(
        Path::new("c.xyz"),
        xyz.as_bytes(),
        CloudFormat::Xyz,
        LengthUnit::Metre,
    )
    .unwrap();
    let ply = write_ply_ascii(&cloud, mm, 3);
    let p2 = parse_point_cloud(Path::new("c.ply"), ply.as_bytes(), CloudFormat::Ply, mm).unwrap();
    let mut bply = format!(
        "ply\nformat binary_little_endian 1.0\ncomment test\nelement vertex {}\nproperty double x\nproperty uchar intensity\nproperty double y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n",
        v.len()
    )
    .into_bytes();
    for p in &v {
        bply.extend_from_slice(&p.x.to_le_bytes());
        bply.push(7);
        bply.extend_from_slice(&p.y.to_le_bytes());
        bply.extend_from_slice(&(p.z as f32).to_le_bytes());
    }
    bply.extend_from_slice(&[3, 0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0]);
    let p3 = parse_point_cloud(Path::new("b.ply"), &bply, CloudFormat::Ply, mm).unwrap();
    for p in [&p1, &p2, &p3] {
        assert_eq!(p.points(), &metres[..]);
    }
}

#[test]
fn committed_rubble_fixtures_are_what_the_generator_writes() {
    for (name, bytes) in fixture_files().unwrap() {
        let committed = std::fs::read(scenes().join(name)).unwrap();
        assert!(
            committed == bytes,
            "fixtures/scenes/{name} differs from the generator: run \
             `cargo run -p modex-kinematics --example generate_rubble`"
        );
        assert!(bytes.len() <= 300_000, "{name}: {} bytes", bytes.len());
    }
}

#[test]
fn committed_rubble_fixtures_load_and_sit_beside_the_arm() {
    let mesh = load_mesh(&scenes().join("rubble.stl"), LengthUnit::Millimetre).unwrap();
    let cloud = load_point_cloud(&scenes().join("rubble.xyz"), LengthUnit::Millimetre).unwrap();
    assert!(mesh.is_closed_oriented());
    assert!(mesh.signed_volume() > 0.0);
    let (lo, hi) = mesh.bounds();
    // Beside the tool's start (0, 0, 0.4) m and its ~0.06 m reach, not on it.
    assert!(lo.x > 0.09 && hi.x < 0.21, "{lo} {hi}");
    assert!(lo.z > 0.3 && hi.z < 0.5, "{lo} {hi}");
    assert_eq!(cloud.points().len(), 5000);
    // Every sampled point is on the surface (to the files' rounding: 0.5 µm, f32 at 0.4 m).
    let o = &mesh_obstacles("r", &mesh, Se3::IDENTITY, &MeshRepresentation::TriMesh).unwrap()[0];
    assert!(o.is_solid_mesh());
    for p in cloud.points() {
        let (d, _) = o.distance_to_point(*p);
        assert!(d.abs() < 1e-6, "{p}: {d}");
    }
    // The generator is seeded: another seed gives another pile.
    let other = rubble_mesh(7, &RubbleParams::dissertation_7dof()).unwrap();
    assert_ne!(
        other.vertices(),
        rubble_mesh(2024, &RubbleParams::dissertation_7dof())
            .unwrap()
            .vertices()
    );
}

#[test]
fn closed_trimesh_distances_are_signed_and_match_the_box() {
    let model = dissertation_7dof();
    let k = 3;
    let r = model.capsules[k].radius;
    let (v, t) = cube(0.05);
    let at = Se3::from_translation(DVec3::new(0.3, -0.1, 0.2));
    let mesh = TriangleMesh::new(v, t).unwrap();
    let obstacles = mesh_obstacles("box", &mesh, at, &MeshRepresentation::TriMesh).unwrap();
    assert_eq!(obstacles.len(), 1);
    assert!(obstacles[0].is_solid_mesh());
    let scene = Scene { obstacles };
    let c = at.translation;
    let d = |a: DVec3, b: DVec3| {
        link_obstacle_distance_from_segment(&model, &scene, k, (c + a, c + b), 0).unwrap()
    };
    // Outside: 0.1 − 0.05 to the x+ face.
    let out = d(DVec3::new(0.1, -0.02, 0.0), DVec3::new(0.1, 0.02, 0.01));
    assert!((out.distance + r - 0.05).abs() < 1e-12, "{out:?}");
    assert!((out.normal - DVec3::X).length() < 1e-9);
    // Wholly inside: 0.04 deep at the ends, deepest (0.05) at the centre.
    let inside = d(DVec3::new(-0.01, 0.0, 0.0), DVec3::new(0.01, 0.0, 0.0));
    assert!((inside.distance + r + 0.05).abs() < 2e-5, "{inside:?}");
    assert!((inside.point_link - c).length() < 2e-5, "{inside:?}");
    // Crossing the z+ face: deepest at the inner end, 0.02 deep; the normal points out (+z).
    let crossing = d(DVec3::new(0.0, 0.0, 0.03), DVec3::new(0.0, 0.0, 0.2));
    assert!((crossing.distance + r + 0.02).abs() < 2e-5, "{crossing:?}");
    assert!((crossing.normal - DVec3::Z).length() < 1e-6, "{crossing:?}");
    assert!((crossing.point_link - (c + DVec3::new(0.0, 0.0, 0.03))).length() < 2e-5);
    // Point queries: signed.
    assert!((scene.obstacles[0].distance_to_point(c).0 + 0.05).abs() < 1e-12);
    assert!(
        (scene.obstacles[0]
            .distance_to_point(c + DVec3::new(0.0, 0.08, 0.0))
            .0
            - 0.03)
            .abs()
            < 1e-12
    );
}

#[test]
fn open_trimesh_distances_are_unsigned() {
    let model = dissertation_7dof();
    let k = 3;
    let r = model.capsules[k].radius;
    // A 0.2 m square in the plane z = 0.
    let v = vec![
        DVec3::new(-0.1, -0.1, 0.0),
        DVec3::new(0.1, -0.1, 0.0),
        DVec3::new(0.1, 0.1, 0.0),
        DVec3::new(-0.1, 0.1, 0.0),
    ];
    let mesh = TriangleMesh::new(v, vec![[0, 1, 2], [0, 2, 3]]).unwrap();
    assert!(!mesh.is_closed_oriented());
    let scene = Scene {
        obstacles: mesh_obstacles("wall", &mesh, Se3::IDENTITY, &MeshRepresentation::TriMesh)
            .unwrap(),
    };
    let o = &scene.obstacles[0];
    assert!(!o.is_solid_mesh());
    assert!((o.distance_to_point(DVec3::new(0.0, 0.0, -0.03)).0 - 0.03).abs() < 1e-12);
    assert!((o.distance_to_point(DVec3::new(0.0, 0.0, 0.03)).0 - 0.03).abs() < 1e-12);
    let below = link_obstacle_distance_from_segment(
        &model,
        &scene,
        k,
        (DVec3::new(0.0, 0.0, -0.05), DVec3::new(0.02, 0.0, -0.04)),
        0,
    )
    .unwrap();
    assert!((below.distance + r - 0.04).abs() < 1e-12, "{below:?}");
    let crossing = link_obstacle_distance_from_segment(
        &model,
        &scene,
        k,
        (DVec3::new(0.01, 0.0, -0.05), DVec3::new(0.01, 0.0, 0.05)),
        0,
    )
    .unwrap();
    assert!((crossing.distance + r).abs() < 1e-12, "{crossing:?}");
    assert!((crossing.point_link - DVec3::new(0.01, 0.0, 0.0)).length() < 1e-12);
    assert!(crossing.normal.is_finite());
}

#[test]
fn invalid_meshes_and_parameters_are_errors() {
    let tri = |v: Vec<DVec3>, t: Vec<[u32; 3]>| TriangleMesh::new(v, t);
    assert!(tri(vec![DVec3::ZERO; 3], vec![]).is_err());
    assert!(tri(vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 3]]).is_err());
    assert!(tri(vec![DVec3::ZERO, DVec3::X, DVec3::X * 2.0], vec![[0, 1, 2]]).is_err());
    assert!(tri(vec![DVec3::ZERO, DVec3::X, DVec3::NAN], vec![[0, 1, 2]]).is_err());
    assert!(PointCloud::new(vec![]).is_err());
    assert!(PointCloud::new(vec![DVec3::INFINITY]).is_err());
    let cloud = PointCloud::new(vec![DVec3::ZERO]).unwrap();
    for voxel in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-300] {
        let c = if voxel == 1e-300 {
            PointCloud::new(vec![DVec3::splat(1.0)]).unwrap()
        } else {
            cloud.clone()
        };
        assert!(
            cloud_obstacles("c", &c, Se3::IDENTITY, voxel).is_err(),
            "{voxel}"
        );
    }
    let (v, t) = cube(0.05);
    let mesh = TriangleMesh::new(v, t).unwrap();
    for p in [
        DecompositionParams {
            resolution: 2,
            ..Default::default()
        },
        DecompositionParams {
            concavity: f64::NAN,
            ..Default::default()
        },
        DecompositionParams {
            max_hulls: 0,
            ..Default::default()
        },
    ] {
        let rep = MeshRepresentation::ConvexDecomposition(p);
        assert!(
            mesh_obstacles("m", &mesh, Se3::IDENTITY, &rep).is_err(),
            "{p:?}"
        );
    }
    // A TriMesh shape given directly with a bad index.
    let bad = Obstacle::new(
        "t",
        ObstacleShape::TriMesh {
            vertices: vec![[0.0; 3]; 3],
            indices: vec![[0, 1, 5]],
        },
        Se3::IDENTITY,
    );
    assert!(bad.is_err());
}

#[test]
fn voxel_balls_cover_every_point_in_a_fixed_order() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let pts: Vec<DVec3> = (0..2000)
        .map(|_| {
            DVec3::new(
                rng.random::<f64>(),
                rng.random::<f64>(),
                rng.random::<f64>(),
            ) * 0.1
                - 0.03
        })
        .collect();
    let cloud = PointCloud::new(pts.clone()).unwrap();
    let voxel = 0.01;
    let centres = voxel_ball_centres(&cloud, voxel).unwrap();
    assert!(
        centres
            .windows(2)
            .all(|w| (w[0].x, w[0].y, w[0].z) < (w[1].x, w[1].y, w[1].z))
    );
    // Shuffling the cloud gives the same balls.
    let mut rev = pts.clone();
    rev.reverse();
    assert_eq!(
        voxel_ball_centres(&PointCloud::new(rev).unwrap(), voxel).unwrap(),
        centres
    );
    let pose = Se3::from_translation(DVec3::new(0.0, 0.0, 0.4));
    let balls = cloud_obstacles("pc", &cloud, pose, voxel).unwrap();
    assert_eq!(balls.len(), centres.len());
    assert_eq!(balls[3].name, "pc[3]");
    let radius = 0.5 * 3f64.sqrt() * voxel;
    assert_eq!(balls[0].shape, ObstacleShape::Ball { radius });
    for p in &pts {
        let w = pose.transform_point(*p);
        let inside = balls.iter().any(|b| b.distance_to_point(w).0 <= 1e-15);
        assert!(inside, "{p} is in no ball");
    }
}

/// Distance of a segment to a whole scene (the minimum over its obstacles).
fn scene_distance(scene: &Scene, k: usize, seg: (DVec3, DVec3)) -> f64 {
    let model = dissertation_7dof();
    (0..scene.obstacles.len())
        .map(|o| {
            link_obstacle_distance_from_segment(&model, scene, k, seg, o)
                .expect("a valid query")
                .distance
        })
        .fold(f64::INFINITY, f64::min)
}

/// Seeded query segments (20–80 mm long) around the rubble.
fn query_segments(mesh: &TriangleMesh, count: usize) -> Vec<(DVec3, DVec3)> {
    let (lo, hi) = mesh.bounds();
    let (lo, hi) = (lo - 0.03, hi + 0.03);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    rng.set_stream(1);
    (0..count)
        .map(|_| {
            let u = DVec3::new(
                rng.random::<f64>(),
                rng.random::<f64>(),
                rng.random::<f64>(),
            );
            let c = lo + (hi - lo) * u;
            let d = loop {
                let d = DVec3::new(
                    rng.random::<f64>(),
                    rng.random::<f64>(),
                    rng.random::<f64>(),
                ) * 2.0
                    - 1.0;
                if d.length_squared() > 1e-3 && d.length_squared() <= 1.0 {
                    break d.normalize();
                }
            };
            let half = 0.01 + 0.03 * rng.random::<f64>();
            (c - d * half, c + d * half)
        })
        .collect()
}

/// The accuracy of the decomposition and of the voxel balls against the TriMesh over 300 seeded
/// segments (printed with `--nocapture`; docs/scenes-from-data.md records a run).
///
/// Bounds asserted, for segments outside the mesh (TriMesh axis distance > 0):
/// - voxel balls: |error| ≤ one voxel diagonal. Each ball circumscribes a voxel holding a
///   surface point, so no ball point is more than a diagonal from the surface (error ≥ −diag);
///   and with 5000 samples on ~0.035 m² (one per ~7 mm², spacing ~3 mm < the 5 mm voxel) every
///   surface point is within a ball radius of a ball, so error ≤ diag;
/// - decomposition: error ≤ 0.5 mm (the exact hulls contain the surface up to V-HACD's voxel
///   clipping: conservative) and ≥ −12 mm (a hull may bridge a gap between blocks; the blocks
///   are ≥ 4 mm apart, so a bridge is short, and the bound is what its depth allows).
///
/// Penetrating segments are reported but not bounded: surface voxel balls are hollow.
#[test]
fn approximations_are_within_their_bounds_of_the_trimesh() {
    let mesh = load_mesh(&scenes().join("rubble.stl"), LengthUnit::Millimetre).unwrap();
    let cloud = load_point_cloud(&scenes().join("rubble.xyz"), LengthUnit::Millimetre).unwrap();
    let voxel = 0.005;
    let diag = 3f64.sqrt() * voxel;
    let tri = Scene {
        obstacles: mesh_obstacles("m", &mesh, Se3::IDENTITY, &MeshRepresentation::TriMesh).unwrap(),
    };
    let dec = Scene {
        obstacles: mesh_obstacles(
            "d",
            &mesh,
            Se3::IDENTITY,
            &MeshRepresentation::ConvexDecomposition(DecompositionParams::default()),
        )
        .unwrap(),
    };
    let vox = Scene {
        obstacles: cloud_obstacles("v", &cloud, Se3::IDENTITY, voxel).unwrap(),
    };
    let k = 3;
    let mut stats = [
        Stats::default(),
        Stats::default(),
        Stats::default(),
        Stats::default(),
    ];
    for seg in query_segments(&mesh, 300) {
        let t = scene_distance(&tri, k, seg);
        let d = scene_distance(&dec, k, seg) - t;
        let v = scene_distance(&vox, k, seg) - t;
        let outside = t + dissertation_7dof().capsules[k].radius > 0.0;
        let o = if outside { 0 } else { 2 };
        stats[o].add(d);
        stats[o + 1].add(v);
        if outside {
            assert!(v.abs() <= diag, "voxel error {v} at {seg:?}");
            assert!(
                (-0.012..=0.0005).contains(&d),
                "decomposition error {d} at {seg:?}"
            );
        }
    }
    eprintln!(
        "{} hulls, {} voxel balls ({voxel} m voxels, diagonal {diag:.5} m)",
        dec.obstacles.len(),
        vox.obstacles.len()
    );
    for (name, s) in [
        "decomposition, outside",
        "voxel balls, outside",
        "decomposition, penetrating",
        "voxel balls, penetrating",
    ]
    .iter()
    .zip(&stats)
    {
        eprintln!("{name}: {s}");
    }
    assert!(stats[0].n >= 100, "too few outside queries: {}", stats[0].n);
}

#[derive(Default)]
struct Stats {
    n: usize,
    sum_abs: f64,
    max_abs: f64,
    min: f64,
    max: f64,
}

impl Stats {
    fn add(&mut self, e: f64) {
        if self.n == 0 {
            (self.min, self.max) = (e, e);
        }
        self.n += 1;
        self.sum_abs += e.abs();
        self.max_abs = self.max_abs.max(e.abs());
        self.min = self.min.min(e);
        self.max = self.max.max(e);
    }
}

impl std::fmt::Display for Stats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "n = {}, mean |err| = {:.3} mm, max |err| = {:.3} mm, range [{:.3}, {:.3}] mm",
            self.n,
            1e3 * self.sum_abs / self.n.max(1) as f64,
            1e3 * self.max_abs,
            1e3 * self.min,
            1e3 * self.max
        )
    }
}

#[test]
fn representations_and_units_read_from_toml() {
    #[derive(serde::Deserialize)]
    struct Keys {
        unit: LengthUnit,
        mesh: MeshRepresentation,
    }
    let k: Keys = toml::from_str(
        "unit = \"mm\"\nmesh = { representation = \"convex_decomposition\", resolution = 32 }",
    )
    .unwrap();
    assert_eq!(k.unit, LengthUnit::Millimetre);
    assert_eq!(
        k.mesh,
        MeshRepresentation::ConvexDecomposition(DecompositionParams {
            resolution: 32,
            ..Default::default()
        })
    );
    let k: Keys = toml::from_str("unit = \"m\"\nmesh = { representation = \"tri_mesh\" }").unwrap();
    assert_eq!(k.mesh, MeshRepresentation::TriMesh);
    let bad = "unit = \"m\"\nmesh = { representation = \"tri_mesh\", resolution = 3 }";
    assert!(toml::from_str::<Keys>(bad).is_err());
    let bad = "unit = \"m\"\nmesh = { representation = \"convex_decomposition\", hulls = 3 }";
    assert!(toml::from_str::<Keys>(bad).is_err());
    assert!(
        toml::from_str::<Keys>("unit = \"cm\"\nmesh = { representation = \"tri_mesh\" }").is_err()
    );
}
