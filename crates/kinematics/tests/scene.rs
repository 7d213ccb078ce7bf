//! Link–obstacle distances against analytic geometry.

use glam::DVec3;
use modex_kinematics::scene::{Obstacle, ObstacleShape, Scene, link_obstacle_distance};
use modex_kinematics::{dissertation_7dof, forward_kinematics};
use modex_lie::Se3;

#[test]
fn ball_beside_the_straight_arm_has_the_analytic_distance() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    forward_kinematics(&model, &mut data, &[0.0; 7]).unwrap();
    // Capsule 0 runs from the base to the pitch-1 axis (0, 0, 0.18) with radius 0.02.
    let scene = Scene {
        obstacles: vec![Obstacle::ball("b", DVec3::new(0.1, 0.0, 0.05), 0.01).unwrap()],
    };
    let d = link_obstacle_distance(&model, &data, &scene, 0, 0).unwrap();
    assert!((d.distance - (0.1 - 0.01 - 0.02)).abs() < 1e-12, "{d:?}");
    assert!((d.point_link - DVec3::new(0.0, 0.0, 0.05)).length() < 1e-12);
    assert!((d.point_obstacle - DVec3::new(0.09, 0.0, 0.05)).length() < 1e-12);
    assert!((d.normal - DVec3::new(-1.0, 0.0, 0.0)).length() < 1e-12);
}

#[test]
fn cuboid_hull_and_capsule_obstacles() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    forward_kinematics(&model, &mut data, &[0.0; 7]).unwrap();
    let at = Se3::from_translation(DVec3::new(0.0, 0.2, 0.1));
    let cube = Obstacle::new(
        "c",
        ObstacleShape::Cuboid {
            half_extents: [0.05, 0.05, 0.05],
        },
        at,
    )
    .unwrap();
    let corners: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { -0.05 } else { 0.05 },
                if i & 2 == 0 { -0.05 } else { 0.05 },
                if i & 4 == 0 { -0.05 } else { 0.05 },
            ]
        })
        .collect();
    let hull = Obstacle::new("h", ObstacleShape::ConvexHull { points: corners }, at).unwrap();
    let cap = Obstacle::new(
        "k",
        ObstacleShape::Capsule {
            a: [-0.1, 0.0, 0.0],
            b: [0.1, 0.0, 0.0],
            radius: 0.05,
        },
        at,
    )
    .unwrap();
    let scene = Scene {
        obstacles: vec![cube, hull, cap],
    };
    for o in 0..3 {
        let d = link_obstacle_distance(&model, &data, &scene, 0, o).unwrap();
        // The arm axis is the z axis; the obstacles' faces are 0.15 m from it, minus the radius.
        assert!(
            (d.distance - (0.15 - 0.02)).abs() < 1e-9,
            "obstacle {o}: {d:?}"
        );
        assert!(
            (d.normal - DVec3::new(0.0, -1.0, 0.0)).length() < 1e-9,
            "obstacle {o}: {d:?}"
        );
    }
}

#[test]
fn overlapping_obstacles_give_negative_distances() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    forward_kinematics(&model, &mut data, &[0.0; 7]).unwrap();
    // Surface overlap but axis outside: d = 0.025 − 0.01 − 0.02 < 0.
    let scene = Scene {
        obstacles: vec![Obstacle::ball("b", DVec3::new(0.025, 0.0, 0.1), 0.01).unwrap()],
    };
    let d = link_obstacle_distance(&model, &data, &scene, 0, 0).unwrap();
    assert!((d.distance + 0.005).abs() < 1e-12, "{d:?}");
    // Axis inside the obstacle.
    let scene = Scene {
        obstacles: vec![Obstacle::ball("b", DVec3::new(0.005, 0.0, 0.1), 0.01).unwrap()],
    };
    let d = link_obstacle_distance(&model, &data, &scene, 0, 0).unwrap();
    assert!(d.distance < -0.02, "{d:?}");
    assert!(d.distance.is_finite() && d.normal.is_finite());
}

#[test]
fn invalid_obstacles_are_errors() {
    assert!(Obstacle::ball("neg", DVec3::ZERO, -1.0).is_err());
    assert!(Obstacle::ball("nan", DVec3::ZERO, f64::NAN).is_err());
    let flat = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    let e = Obstacle::new(
        "flat",
        ObstacleShape::ConvexHull { points: flat },
        Se3::IDENTITY,
    );
    assert!(e.is_err());
}

#[test]
fn a_point_at_a_ball_centre_is_a_radius_deep() {
    // The projection of the centre has no direction: the distance must still be −r (a start
    // or waypoint placed there was once accepted as outside, its distance NaN).
    let c = glam::DVec3::new(0.012, 0.014, 0.418);
    let ball = modex_kinematics::Obstacle::ball("O1", c, 3e-3).unwrap();
    let (d, p) = ball.distance_to_point(c);
    assert_eq!(d, -3e-3);
    assert!(p.is_finite() && ((p - c).length() - 3e-3).abs() < 1e-15);
    let (d, _) = ball.distance_to_point(c + glam::DVec3::X * 5e-3);
    assert!((d - 2e-3).abs() < 1e-15);
}

/// The surface mesh's vertices lie on each obstacle's surface, and the shell's at R_o outside
/// it (distances from the obstacle's own point query, not from the meshing); the shell of a
/// rotated cuboid keeps its flat faces at exactly R_o.
#[test]
fn surface_and_offset_meshes_lie_on_their_surfaces() {
    let at = Se3 {
        rotation: glam::DMat3::from_rotation_z(0.4) * glam::DMat3::from_rotation_x(0.3),
        translation: DVec3::new(0.1, -0.2, 0.3),
    };
    let corners: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { -0.03 } else { 0.05 },
                if i & 2 == 0 { -0.02 } else { 0.04 },
                if i & 4 == 0 { -0.01 } else { 0.02 },
            ]
        })
        .collect();
    let shapes = [
        ObstacleShape::Ball { radius: 0.02 },
        ObstacleShape::Cuboid {
            half_extents: [0.05, 0.02, 0.01],
        },
        ObstacleShape::Capsule {
            a: [-0.1, 0.0, 0.0],
            b: [0.1, 0.0, 0.0],
            radius: 0.03,
        },
        ObstacleShape::ConvexHull { points: corners },
    ];
    let offset = 0.01;
    for shape in shapes {
        let o = Obstacle::new("o", shape.clone(), at).unwrap();
        let surface = o.surface_mesh();
        assert!(surface.indices.len() >= 12, "{shape:?}");
        for v in &surface.vertices {
            let (d, _) = o.distance_to_point(*v);
            assert!(d.abs() < 1e-12, "{shape:?}: surface vertex at {d:e} m");
        }
        let shell = o.offset_surface_mesh(offset).unwrap();
        assert!(shell.indices.len() >= 12, "{shape:?}");
        for v in &shell.vertices {
            let (d, _) = o.distance_to_point(*v);
            assert!(
                (d - offset).abs() < 1e-12,
                "{shape:?}: shell vertex at {d:e} m, not {offset} m"
            );
        }
        // Every triangle faces outward: its normal points away from the obstacle's centre.
        let centre = at.translation;
        for t in &shell.indices {
            let [a, b, c] = t.map(|i| shell.vertices[i as usize]);
            let n = (b - a).cross(c - a);
            assert!(
                n.dot((a + b + c) / 3.0 - centre) > 0.0,
                "{shape:?}: inward face"
            );
        }
    }
    // A cuboid's shell: the face centres of the box pushed out by R_o are on the shell's hull,
    // so its extent along each box axis is exactly half extent + R_o.
    let o = Obstacle::new(
        "c",
        ObstacleShape::Cuboid {
            half_extents: [0.05, 0.02, 0.01],
        },
        at,
    )
    .unwrap();
    let shell = o.offset_surface_mesh(offset).unwrap();
    for (axis, h) in [(0, 0.05), (1, 0.02), (2, 0.01)] {
        let u = at.rotation.col(axis);
        let extent = shell
            .vertices
            .iter()
            .map(|v| (*v - at.translation).dot(u))
            .fold(f64::MIN, f64::max);
        assert!(
            (extent - (h + offset)).abs() < 1e-12,
            "axis {axis}: {extent}"
        );
    }
    assert!(o.offset_surface_mesh(-1.0).is_err());
    assert!(o.offset_surface_mesh(f64::NAN).is_err());
}
