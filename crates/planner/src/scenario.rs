//! Scenario files: a robot, a start and a goal, obstacles (listed or generated), sensors and
//! planner settings, in strict TOML (unknown keys are errors) with errors that name the file,
//! line, key, value and allowed range, as `modex_kinematics::robot_file` does for robots.
//!
//! ```toml
//! name = "case-study"
//! robot = "dissertation-7dof"     # fixtures/robots/<robot>.toml (searched upwards), hyper-N,
//!                                 # or a robot file's path relative to this file ("arm.toml")
//! description = "SPEC E9"         # optional
//! duration_s = 4.0                # optional
//!
//! [start]                         # q, or position_mm (+ rpy), or both (then they must agree)
//! q = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
//! position_mm = [0.0, 0.0, 400.0]
//! rpy = [0.0, 0.0, 0.0]           # rad, fixed axes: R = Rz(yaw) Ry(pitch) Rx(roll)
//!
//! [goal]                          # the same keys; q is the joint-space planners' goal and
//! position_mm = [40.0, 50.0, 450.0]   # must put the tool within 1 mm of position_mm
//! rpy = [0.2, 0.4, 0.25]
//!
//! [[waypoints]]                   # optional: tool poses visited in order before the goal
//! position_mm = [30.0, 20.0, 430.0]   # (the keys of [start]; q alone gives FK(q))
//!
//! [sensors]                       # optional; these defaults (SPEC §1.6)
//! range_mm = 10.0
//! surface_of_influence_mm = 10.0  # R_o ≤ range
//!
//! [planner]                       # optional overrides of the SPEC §2.8 defaults
//! k_att = 1.0                     # 1/s
//! eta_mm4_per_s = 2000.0
//! rho0_mm = 10.0
//! v_max_mm_s = 100.0
//! dt_s = 0.001
//! eps_goal_mm = 0.5
//! goal_reached_mm = 4.0
//! tangential = true
//!
//! [[obstacles]]
//! name = "O1"
//! shape = "ball"                  # ball | cuboid | capsule | convex_hull
//! acts_on = "ee_point"            # ee_point | link_capsules | both (default)
//! centre_mm = [12.0, 14.0, 418.0] # ball, cuboid (+ half_extents_mm, optional rpy)
//! radius_mm = 3.0                 # ball, capsule (+ a_mm, b_mm); convex_hull: points_mm
//!
//! [[obstacles]]                   # obstacles from data (a scan, a CAD export)
//! name = "pile"
//! shape = "mesh"                  # mesh (STL, OBJ) | point_cloud (PLY, XYZ)
//! file = "../scenes/rubble.stl"   # relative to this file
//! unit = "mm"                     # the file's unit: m (default) | mm
//! centre_mm = [0.0, 0.0, 0.0]     # optional pose of the file's frame (+ rpy)
//! representation = "tri_mesh"     # tri_mesh (default) | convex_decomposition (`pile[k]`,
//!                                 # + decomposition = { resolution, concavity, max_hulls })
//!                                 # point_cloud: voxel_mm = 5.0 (a ball per occupied voxel)
//!
//! [rubble]                        # optional: `count` random convex obstacles, generated
//! seed = 7                        # deterministically from the seed (obstacle k draws from
//! count = 24                      # ChaCha8 stream k)
//! region_min_mm = [0.0, 0.0, 410.0]
//! region_max_mm = [40.0, 50.0, 440.0]
//! size_mm = [1.0, 3.0]            # half-size range
//! keep_out_mm = 5.0               # from the start and goal tool points, and from the link
//!                                 # capsules at start.q and goal.q when given
//!
//! [paper]                         # optional: what the dissertation reports, for comparison
//! influence_window_s = [0.2, 0.5]
//! influence_region_mm = { x = [5.0, 15.0], y = [5.0, 20.0], z = [410.0, 420.0] }
//! ```
//!
//! A scenario may also describe a whole mission: `[mission]`, `[[controller]]` and `[[plant]]`
//! tables belong to the mission loop of `modex-sim`, which reads them with
//! [`parse_mission_str`] (their schema is that crate's; this parser keeps their spans).
//! [`parse_scenario_str`] reads the scenario part only.

use crate::apf::{Plan, plan};
use crate::error::PlannerError;
use crate::options::PlannerOptions;
use crate::potential::PotentialField;
use crate::sensing::RangeSensors;
use crate::world::{ActsOn, World};
use glam::{DMat3, DVec3};
use modex_kinematics::scene::link_obstacle_distance;
use modex_kinematics::scene_data::DecompositionParams;
use modex_kinematics::{
    LengthUnit, MeshRepresentation, Model, Obstacle, ObstacleShape, RobotDescription,
    RobotFileWarning, Scene, forward_kinematics, load_robot_file, named_robot, tool_pose,
};
use modex_lie::{Se3, so3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use serde::de::DeserializeOwned;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

pub use crate::error::ScenarioFileError;

/// A start or goal: the tool pose the tool-point planner uses and, when given, the joint
/// configuration joint-space planners use.
#[derive(Clone, Debug, PartialEq)]
pub struct Endpoint {
    /// Tool pose in the world.
    pub pose: Se3,
    /// Joint configuration (within limits), if the file gives one.
    pub q: Option<Vec<f64>>,
}

/// How the rubble field is generated.
#[derive(Clone, Debug, PartialEq)]
pub struct RubbleSpec {
    /// Generator seed.
    pub seed: u64,
    /// Number of obstacles.
    pub count: usize,
    /// Lower corner of the region holding the obstacle centres (m).
    pub region_min: DVec3,
    /// Upper corner (m).
    pub region_max: DVec3,
    /// Range of the obstacles' half sizes (m).
    pub size: [f64; 2],
    /// Least distance from the start and goal tool points, and from the capsules at the start
    /// and goal configurations (m).
    pub keep_out: f64,
    /// What the generated obstacles act on.
    pub acts_on: ActsOn,
}

/// What the dissertation reports for a scenario (SI), for reports only.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PaperClaims {
    /// The window (s) in which the planner "re-calculates quickly".
    pub influence_window: Option<[f64; 2]>,
    /// The region (m) of the non-smooth path segment: [x, y, z] ranges.
    pub influence_region: Option<[[f64; 2]; 3]>,
}

/// A loaded scenario: everything in SI, obstacles built, rubble generated.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Scenario name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The robot's name or path as written.
    pub robot: String,
    /// The robot's description (the modules; what a perturbed plant is built from).
    pub robot_description: RobotDescription,
    /// Warnings the robot file raised (suspicious values that were accepted).
    pub robot_warnings: Vec<RobotFileWarning>,
    /// The robot.
    pub model: Model,
    /// The start.
    pub start: Endpoint,
    /// The goal.
    pub goal: Endpoint,
    /// Tool poses visited in order before the goal (empty: straight to the goal).
    pub waypoints: Vec<Endpoint>,
    /// Obstacles (listed ones first, then the rubble) and their roles.
    pub world: World,
    /// The link range sensors.
    pub sensors: RangeSensors,
    /// The OCA surface of influence R_o (m), ≤ the sensor range.
    pub surface_of_influence: f64,
    /// Potential-field settings.
    pub planner: PlannerOptions,
    /// The "goal reached" radius of reports (m; the paper's 4 mm).
    pub goal_reached: f64,
    /// Simulated duration (s), if given.
    pub duration: Option<f64>,
    /// How the rubble was generated, if it was.
    pub rubble: Option<RubbleSpec>,
    /// The dissertation's reported values.
    pub paper: PaperClaims,
}

impl Scenario {
    /// The potential field with every tool-point obstacle known (offline planning).
    pub fn potential_field(
        &self,
        options: &PlannerOptions,
    ) -> Result<PotentialField, PlannerError> {
        PotentialField::new(options, self.world.point_obstacles().cloned())
    }

    /// The offline plan with the scenario's own planner settings and every obstacle known.
    pub fn plan(&self) -> Result<Plan, PlannerError> {
        plan(
            &self.potential_field(&self.planner)?,
            &self.start.pose,
            &self.goal.pose,
        )
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[serde(bound = "M: DeserializeOwned, C: DeserializeOwned, P: DeserializeOwned")]
struct FileScenario<M, C, P> {
    name: Spanned<String>,
    robot: Spanned<String>,
    description: Option<String>,
    duration_s: Option<Spanned<f64>>,
    start: Spanned<FileEndpoint>,
    goal: Spanned<FileEndpoint>,
    waypoints: Option<Vec<Spanned<FileEndpoint>>>,
    mission: Option<Spanned<M>>,
    controller: Option<Vec<Spanned<C>>>,
    plant: Option<Vec<Spanned<P>>>,
    sensors: Option<Spanned<FileSensors>>,
    planner: Option<Spanned<FilePlanner>>,
    obstacles: Option<Vec<Spanned<FileObstacle>>>,
    rubble: Option<Spanned<FileRubble>>,
    paper: Option<Spanned<FilePaper>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileEndpoint {
    q: Option<Spanned<Vec<f64>>>,
    position_mm: Option<Spanned<[f64; 3]>>,
    rpy: Option<Spanned<[f64; 3]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSensors {
    range_mm: Option<Spanned<f64>>,
    surface_of_influence_mm: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FilePlanner {
    k_att: Option<Spanned<f64>>,
    eta_mm4_per_s: Option<Spanned<f64>>,
    rho0_mm: Option<Spanned<f64>>,
    v_max_mm_s: Option<Spanned<f64>>,
    dt_s: Option<Spanned<f64>>,
    eps_goal_mm: Option<Spanned<f64>>,
    goal_reached_mm: Option<Spanned<f64>>,
    force_floor_mm_s: Option<Spanned<f64>>,
    tangential: Option<bool>,
    max_iterations: Option<Spanned<i64>>,
    stall_window: Option<Spanned<i64>>,
    stall_progress_mm: Option<Spanned<f64>>,
}

#[derive(Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum ShapeKind {
    Ball,
    Cuboid,
    Capsule,
    ConvexHull,
    Mesh,
    PointCloud,
}

/// How a mesh file becomes obstacles (the file's `representation`).
#[derive(Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum FileRepresentation {
    TriMesh,
    ConvexDecomposition,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileObstacle {
    name: Spanned<String>,
    shape: Spanned<ShapeKind>,
    acts_on: Option<ActsOn>,
    centre_mm: Option<Spanned<[f64; 3]>>,
    radius_mm: Option<Spanned<f64>>,
    half_extents_mm: Option<Spanned<[f64; 3]>>,
    rpy: Option<Spanned<[f64; 3]>>,
    a_mm: Option<Spanned<[f64; 3]>>,
    b_mm: Option<Spanned<[f64; 3]>>,
    points_mm: Option<Spanned<Vec<[f64; 3]>>>,
    file: Option<Spanned<String>>,
    unit: Option<LengthUnit>,
    representation: Option<FileRepresentation>,
    decomposition: Option<Spanned<DecompositionParams>>,
    voxel_mm: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRubble {
    seed: Spanned<i64>,
    count: Spanned<i64>,
    region_min_mm: Spanned<[f64; 3]>,
    region_max_mm: Spanned<[f64; 3]>,
    size_mm: Spanned<[f64; 2]>,
    keep_out_mm: Option<Spanned<f64>>,
    acts_on: Option<ActsOn>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FilePaper {
    influence_window_s: Option<Spanned<[f64; 2]>>,
    influence_region_mm: Option<Spanned<FileRegion>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRegion {
    x: [f64; 2],
    y: [f64; 2],
    z: [f64; 2],
}

/// Builds located errors from spans.
struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
}

type Located = Box<ScenarioFileError>;

impl Ctx<'_> {
    fn error(
        &self,
        span: &Range<usize>,
        key: impl Into<String>,
        value: impl Into<String>,
        problem: impl Into<String>,
    ) -> Located {
        ScenarioFileError::at(self.file, self.text, span, key, value, problem)
    }

    /// A finite number in (lo, hi] or [lo, hi] (`inclusive_low`), else an error naming it.
    fn number(
        &self,
        v: &Spanned<f64>,
        key: &str,
        lo: f64,
        inclusive_low: bool,
        hi: f64,
        range: &str,
    ) -> Result<f64, Located> {
        let x = *v.get_ref();
        let low_ok = if inclusive_low { x >= lo } else { x > lo };
        if x.is_finite() && low_ok && x <= hi {
            Ok(x)
        } else {
            Err(self.error(&v.span(), key, format!("{x:?}"), format!("must be {range}")))
        }
    }

    fn finite3(&self, v: &Spanned<[f64; 3]>, key: &str) -> Result<DVec3, Located> {
        let a = *v.get_ref();
        if a.iter().all(|x| x.is_finite()) {
            Ok(DVec3::from_array(a))
        } else {
            Err(self.error(
                &v.span(),
                key,
                format!("{a:?}"),
                "every entry must be finite",
            ))
        }
    }
}

fn rpy_matrix(rpy: [f64; 3]) -> DMat3 {
    so3::rot_z(rpy[2]) * so3::rot_y(rpy[1]) * so3::rot_x(rpy[0])
}

fn mm(v: DVec3) -> String {
    format!("({:?}, {:?}, {:?}) mm", v.x * 1e3, v.y * 1e3, v.z * 1e3)
}

/// Largest distance (m) allowed between FK(q) and `position_mm` when a file gives both.
pub const ENDPOINT_AGREEMENT: f64 = 1e-3;

fn endpoint(
    ctx: &Ctx,
    which: &str,
    e: &Spanned<FileEndpoint>,
    model: &Model,
) -> Result<Endpoint, Located> {
    let f = e.get_ref();
    let q = match &f.q {
        Some(q) => {
            let key = format!("{which}.q");
            let v = q.get_ref();
            if v.len() != model.nq() {
                return Err(ctx.error(
                    &q.span(),
                    key,
                    format!("{v:?}"),
                    format!(
                        "needs one value per joint of `{}`: {} values, got {}",
                        model.name,
                        model.nq(),
                        v.len()
                    ),
                ));
            }
            for (i, (j, &x)) in model.joints.iter().zip(v).enumerate() {
                if !(x.is_finite() && j.limits.contains(x)) {
                    return Err(ctx.error(
                        &q.span(),
                        format!("{key}[{i}]"),
                        format!("{x:?}"),
                        format!(
                            "joint `{}` must stay within [{:?}, {:?}] (m or rad)",
                            j.name, j.limits.lower, j.limits.upper
                        ),
                    ));
                }
            }
            Some(v.clone())
        }
        None => None,
    };
    let rotation = match &f.rpy {
        Some(r) => {
            if f.position_mm.is_none() {
                return Err(ctx.error(
                    &r.span(),
                    format!("{which}.rpy"),
                    "",
                    "`rpy` needs `position_mm` beside it (with `q` alone the pose is FK(q))",
                ));
            }
            Some(rpy_matrix(
                ctx.finite3(r, &format!("{which}.rpy"))?.to_array(),
            ))
        }
        None => None,
    };
    let fk = match &q {
        Some(q) => Some(
            tool_pose(model, q)
                .map_err(|err| ctx.error(&e.span(), format!("{which}.q"), "", err.to_string()))?,
        ),
        None => None,
    };
    let pose = match (&f.position_mm, fk) {
        (Some(p), fk) => {
            let key = format!("{which}.position_mm");
            let position = ctx.finite3(p, &key)? * 1e-3;
            if let Some(g) = fk {
                let gap = (g.translation - position).length();
                if gap > ENDPOINT_AGREEMENT {
                    return Err(ctx.error(
                        &p.span(),
                        key,
                        format!("{:?}", p.get_ref()),
                        format!(
                            "FK({which}.q) puts the tool at {}, {:?} mm away; allowed {:?} mm",
                            mm(g.translation),
                            gap * 1e3,
                            ENDPOINT_AGREEMENT * 1e3
                        ),
                    ));
                }
            }
            Se3::from_rotation_translation(rotation.unwrap_or(DMat3::IDENTITY), position)
        }
        (None, Some(g)) => g,
        (None, None) => {
            return Err(ctx.error(
                &e.span(),
                which,
                "",
                "needs `q` (a joint configuration) or `position_mm` (a tool position), or both",
            ));
        }
    };
    Ok(Endpoint { pose, q })
}

fn obstacle(
    ctx: &Ctx,
    i: usize,
    so: &Spanned<FileObstacle>,
) -> Result<(Vec<Obstacle>, ActsOn), Located> {
    let o = so.get_ref();
    let key = format!("obstacles[{i}]");
    let name = o.name.get_ref().trim().to_string();
    if name.is_empty() {
        return Err(ctx.error(
            &o.name.span(),
            format!("{key}.name"),
            format!("{:?}", o.name.get_ref()),
            "an obstacle needs a non-blank name",
        ));
    }
    let kind = *o.shape.get_ref();
    let (allowed, shape_name): (&[&str], &str) = match kind {
        ShapeKind::Ball => (&["centre_mm", "radius_mm"], "ball"),
        ShapeKind::Cuboid => (&["centre_mm", "half_extents_mm", "rpy"], "cuboid"),
        ShapeKind::Capsule => (&["a_mm", "b_mm", "radius_mm"], "capsule"),
        ShapeKind::ConvexHull => (&["points_mm"], "convex_hull"),
        ShapeKind::Mesh => (
            &[
                "file",
                "unit",
                "centre_mm",
                "rpy",
                "representation",
                "decomposition",
            ],
            "mesh",
        ),
        ShapeKind::PointCloud => (
            &["file", "unit", "centre_mm", "rpy", "voxel_mm"],
            "point_cloud",
        ),
    };
    let flag = |present: bool| present.then(|| so.span());
    let present: [(&str, Option<Range<usize>>); 12] = [
        ("centre_mm", o.centre_mm.as_ref().map(Spanned::span)),
        ("radius_mm", o.radius_mm.as_ref().map(Spanned::span)),
        (
            "half_extents_mm",
            o.half_extents_mm.as_ref().map(Spanned::span),
        ),
        ("rpy", o.rpy.as_ref().map(Spanned::span)),
        ("a_mm", o.a_mm.as_ref().map(Spanned::span)),
        ("b_mm", o.b_mm.as_ref().map(Spanned::span)),
        ("points_mm", o.points_mm.as_ref().map(Spanned::span)),
        ("file", o.file.as_ref().map(Spanned::span)),
        ("unit", flag(o.unit.is_some())),
        ("representation", flag(o.representation.is_some())),
        ("decomposition", o.decomposition.as_ref().map(Spanned::span)),
        ("voxel_mm", o.voxel_mm.as_ref().map(Spanned::span)),
    ];
    // Keys with defaults: a data obstacle's pose (identity), unit (m), representation
    // (TriMesh), decomposition parameters (parry's).
    let optional = [
        "rpy",
        "centre_mm",
        "unit",
        "representation",
        "decomposition",
    ];
    for (k, span) in &present {
        if let Some(span) = span
            && !allowed.contains(k)
        {
            return Err(ctx.error(
                span,
                format!("{key}.{k}"),
                "",
                format!(
                    "`{k}` is not a key of a {shape_name} obstacle; its keys are name, shape, acts_on, {}",
                    allowed.join(", ")
                ),
            ));
        }
    }
    for k in allowed {
        let optional_here = *k == "rpy"
            || (matches!(kind, ShapeKind::Mesh | ShapeKind::PointCloud) && optional.contains(k));
        if !optional_here && present.iter().any(|(n, s)| n == k && s.is_none()) {
            return Err(ctx.error(
                &so.span(),
                format!("{key}.{k}"),
                "",
                format!("a {shape_name} obstacle needs `{k}`"),
            ));
        }
    }
    let positive = |v: &Option<Spanned<f64>>, k: &str| -> Result<f64, Located> {
        let v = v
            .as_ref()
            .ok_or_else(|| ctx.error(&so.span(), format!("{key}.{k}"), "", "missing"))?;
        Ok(ctx.number(
            v,
            &format!("{key}.{k}"),
            0.0,
            false,
            f64::INFINITY,
            "finite and > 0 mm",
        )? * 1e-3)
    };
    let vec3 = |v: &Option<Spanned<[f64; 3]>>, k: &str| -> Result<DVec3, Located> {
        let v = v
            .as_ref()
            .ok_or_else(|| ctx.error(&so.span(), format!("{key}.{k}"), "", "missing"))?;
        ctx.finite3(v, &format!("{key}.{k}"))
    };
    if matches!(kind, ShapeKind::Mesh | ShapeKind::PointCloud) {
        return data_obstacles(ctx, &key, &name, so, kind)
            .map(|v| (v, o.acts_on.unwrap_or(ActsOn::Both)));
    }
    let (shape, pose) = match kind {
        ShapeKind::Mesh | ShapeKind::PointCloud => unreachable!("handled above"),
        ShapeKind::Ball => (
            ObstacleShape::Ball {
                radius: positive(&o.radius_mm, "radius_mm")?,
            },
            Se3::from_translation(vec3(&o.centre_mm, "centre_mm")? * 1e-3),
        ),
        ShapeKind::Cuboid => {
            let h = o.half_extents_mm.as_ref().ok_or_else(|| {
                ctx.error(&so.span(), format!("{key}.half_extents_mm"), "", "missing")
            })?;
            let he = *h.get_ref();
            if !he.iter().all(|x| x.is_finite() && *x > 0.0) {
                return Err(ctx.error(
                    &h.span(),
                    format!("{key}.half_extents_mm"),
                    format!("{he:?}"),
                    "every half extent must be finite and > 0 mm",
                ));
            }
            let rotation = match &o.rpy {
                Some(r) => rpy_matrix(ctx.finite3(r, &format!("{key}.rpy"))?.to_array()),
                None => DMat3::IDENTITY,
            };
            (
                ObstacleShape::Cuboid {
                    half_extents: he.map(|x| x * 1e-3),
                },
                Se3::from_rotation_translation(rotation, vec3(&o.centre_mm, "centre_mm")? * 1e-3),
            )
        }
        ShapeKind::Capsule => (
            ObstacleShape::Capsule {
                a: (vec3(&o.a_mm, "a_mm")? * 1e-3).to_array(),
                b: (vec3(&o.b_mm, "b_mm")? * 1e-3).to_array(),
                radius: positive(&o.radius_mm, "radius_mm")?,
            },
            Se3::IDENTITY,
        ),
        ShapeKind::ConvexHull => {
            let p = o
                .points_mm
                .as_ref()
                .ok_or_else(|| ctx.error(&so.span(), format!("{key}.points_mm"), "", "missing"))?;
            (
                ObstacleShape::ConvexHull {
                    points: p.get_ref().iter().map(|x| x.map(|v| v * 1e-3)).collect(),
                },
                Se3::IDENTITY,
            )
        }
    };
    let built = Obstacle::new(name, shape, pose)
        .map_err(|e| ctx.error(&so.span(), key.clone(), "", e.to_string()))?;
    Ok((vec![built], o.acts_on.unwrap_or(ActsOn::Both)))
}

/// The obstacles of a `mesh` or `point_cloud` entry: the file (relative to the scenario
/// file's folder) in its unit, placed at `centre_mm` / `rpy`, as one TriMesh, a convex
/// decomposition (`name[k]`) or balls on the occupied voxels of the cloud (`name[k]`).
fn data_obstacles(
    ctx: &Ctx,
    key: &str,
    name: &str,
    so: &Spanned<FileObstacle>,
    kind: ShapeKind,
) -> Result<Vec<Obstacle>, Located> {
    let o = so.get_ref();
    let file = o.file.as_ref().ok_or_else(|| {
        ctx.error(
            &so.span(),
            format!("{key}.file"),
            "",
            "a data obstacle needs `file`",
        )
    })?;
    let path = Path::new(ctx.file)
        .parent()
        .unwrap_or(Path::new(""))
        .join(file.get_ref());
    let unit = o.unit.unwrap_or(LengthUnit::Metre);
    let translation = match &o.centre_mm {
        Some(c) => ctx.finite3(c, &format!("{key}.centre_mm"))? * 1e-3,
        None => DVec3::ZERO,
    };
    let rotation = match &o.rpy {
        Some(r) => rpy_matrix(ctx.finite3(r, &format!("{key}.rpy"))?.to_array()),
        None => DMat3::IDENTITY,
    };
    let pose = Se3::from_rotation_translation(rotation, translation);
    let file_error = |e: modex_kinematics::SceneFileError| {
        ctx.error(
            &file.span(),
            format!("{key}.file"),
            format!("{:?}", file.get_ref()),
            e.to_string(),
        )
    };
    let built = match kind {
        ShapeKind::Mesh => {
            let mesh = modex_kinematics::load_mesh(&path, unit).map_err(file_error)?;
            let representation = match o.representation.unwrap_or(FileRepresentation::TriMesh) {
                FileRepresentation::TriMesh => MeshRepresentation::TriMesh,
                FileRepresentation::ConvexDecomposition => MeshRepresentation::ConvexDecomposition(
                    o.decomposition
                        .as_ref()
                        .map_or_else(DecompositionParams::default, |d| *d.get_ref()),
                ),
            };
            modex_kinematics::mesh_obstacles(name, &mesh, pose, &representation)
        }
        _ => {
            let cloud = modex_kinematics::load_point_cloud(&path, unit).map_err(file_error)?;
            let voxel = o.voxel_mm.as_ref().ok_or_else(|| {
                ctx.error(
                    &so.span(),
                    format!("{key}.voxel_mm"),
                    "",
                    "a point cloud needs `voxel_mm`",
                )
            })?;
            let voxel = ctx.number(
                voxel,
                &format!("{key}.voxel_mm"),
                0.0,
                false,
                f64::INFINITY,
                "finite and > 0 mm",
            )? * 1e-3;
            modex_kinematics::cloud_obstacles(name, &cloud, pose, voxel)
        }
    };
    built.map_err(|e| ctx.error(&so.span(), key.to_string(), "", e.to_string()))
}

/// Generates the rubble field: obstacle k draws from `ChaCha8Rng::seed_from_u64(seed)` with
/// `set_stream(k)` (so it does not depend on the others), a ball, a box or the hull of 8
/// points in turn, re-drawn from the same stream until it keeps `keep_out` from the start and
/// goal tool points and from the capsules at the start and goal configurations.
pub fn generate_rubble(
    spec: &RubbleSpec,
    model: &Model,
    start: &Endpoint,
    goal: &Endpoint,
) -> Result<Vec<Obstacle>, String> {
    const ATTEMPTS: usize = 10_000;
    let mut data = model.create_data();
    let arms: Vec<&Vec<f64>> = [&start.q, &goal.q].into_iter().flatten().collect();
    let mut out = Vec::with_capacity(spec.count);
    for k in 0..spec.count {
        let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
        rng.set_stream(k as u64);
        let mut accepted = None;
        for _ in 0..ATTEMPTS {
            let u = DVec3::new(rng.random(), rng.random(), rng.random());
            let centre = spec.region_min + (spec.region_max - spec.region_min) * u;
            let h = spec.size[0] + (spec.size[1] - spec.size[0]) * rng.random::<f64>();
            let rpy = [0; 3].map(|_| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI));
            let (shape, pose) = match k % 3 {
                0 => (
                    ObstacleShape::Ball { radius: h },
                    Se3::from_translation(centre),
                ),
                1 => {
                    let e = [0; 3].map(|_| h * rng.random_range(0.5..1.0));
                    (
                        ObstacleShape::Cuboid { half_extents: e },
                        Se3::from_rotation_translation(rpy_matrix(rpy), centre),
                    )
                }
                _ => {
                    let points = (0..8)
                        .map(|_| {
                            let d = DVec3::new(
                                rng.random_range(-1.0..1.0),
                                rng.random_range(-1.0..1.0),
                                rng.random_range(-1.0..1.0),
                            );
                            (d.normalize_or(DVec3::X) * h * rng.random_range(0.5..1.0)).to_array()
                        })
                        .collect();
                    (
                        ObstacleShape::ConvexHull { points },
                        Se3::from_translation(centre),
                    )
                }
            };
            let Ok(o) = Obstacle::new(format!("rubble[{k}]"), shape, pose) else {
                continue;
            };
            let mut ok = [start.pose.translation, goal.pose.translation]
                .iter()
                .all(|p| o.distance_to_point(*p).0 > spec.keep_out);
            if ok {
                let scene = Scene {
                    obstacles: vec![o.clone()],
                };
                for q in &arms {
                    forward_kinematics(model, &mut data, q).map_err(|e| e.to_string())?;
                    for c in 0..model.capsules.len() {
                        let d = link_obstacle_distance(model, &data, &scene, c, 0)
                            .map_err(|e| e.to_string())?;
                        ok &= d.distance > spec.keep_out;
                    }
                }
            }
            if ok {
                accepted = Some(o);
                break;
            }
        }
        match accepted {
            Some(o) => out.push(o),
            None => {
                return Err(format!(
                    "rubble obstacle {k} found no place keeping {:?} mm clear of the start and goal in {ATTEMPTS} draws; enlarge the region or reduce keep_out_mm",
                    spec.keep_out * 1e3
                ));
            }
        }
    }
    Ok(out)
}

fn rubble(ctx: &Ctx, r: &Spanned<FileRubble>) -> Result<RubbleSpec, Located> {
    let f = r.get_ref();
    let seed = *f.seed.get_ref();
    if seed < 0 {
        return Err(ctx.error(
            &f.seed.span(),
            "rubble.seed",
            seed.to_string(),
            "must be an integer ≥ 0",
        ));
    }
    let count = *f.count.get_ref();
    if !(1..=10_000).contains(&count) {
        return Err(ctx.error(
            &f.count.span(),
            "rubble.count",
            count.to_string(),
            "must be an integer in [1, 10000]",
        ));
    }
    let lo = ctx.finite3(&f.region_min_mm, "rubble.region_min_mm")? * 1e-3;
    let hi = ctx.finite3(&f.region_max_mm, "rubble.region_max_mm")? * 1e-3;
    if !(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z) {
        return Err(ctx.error(
            &f.region_max_mm.span(),
            "rubble.region_max_mm",
            format!("{:?}", f.region_max_mm.get_ref()),
            format!(
                "must exceed region_min_mm {:?} in every coordinate",
                f.region_min_mm.get_ref()
            ),
        ));
    }
    let size = *f.size_mm.get_ref();
    if !(size[0].is_finite() && size[1].is_finite() && 0.0 < size[0] && size[0] <= size[1]) {
        return Err(ctx.error(
            &f.size_mm.span(),
            "rubble.size_mm",
            format!("{size:?}"),
            "must be [smallest, largest] half size with 0 < smallest ≤ largest (mm)",
        ));
    }
    let keep_out = match &f.keep_out_mm {
        Some(k) => {
            ctx.number(
                k,
                "rubble.keep_out_mm",
                0.0,
                true,
                f64::INFINITY,
                "finite and ≥ 0 mm",
            )? * 1e-3
        }
        None => 0.0,
    };
    Ok(RubbleSpec {
        seed: seed as u64,
        count: count as usize,
        region_min: lo,
        region_max: hi,
        size: size.map(|x| x * 1e-3),
        keep_out,
        acts_on: f.acts_on.unwrap_or(ActsOn::Both),
    })
}

fn planner(ctx: &Ctx, p: Option<&Spanned<FilePlanner>>) -> Result<(PlannerOptions, f64), Located> {
    let mut o = PlannerOptions::default();
    let mut goal_reached = 4e-3;
    let Some(p) = p else {
        return Ok((o, goal_reached));
    };
    let f = p.get_ref();
    let pos = |v: &Option<Spanned<f64>>,
               key: &str,
               unit: &str,
               scale: f64,
               target: &mut f64|
     -> Result<(), Located> {
        if let Some(v) = v {
            *target = ctx.number(
                v,
                key,
                0.0,
                false,
                f64::INFINITY,
                &format!("finite and > 0 {unit}"),
            )? * scale;
        }
        Ok(())
    };
    pos(&f.k_att, "planner.k_att", "1/s", 1.0, &mut o.k_att)?;
    pos(&f.rho0_mm, "planner.rho0_mm", "mm", 1e-3, &mut o.rho0)?;
    pos(
        &f.v_max_mm_s,
        "planner.v_max_mm_s",
        "mm/s",
        1e-3,
        &mut o.v_max,
    )?;
    pos(&f.dt_s, "planner.dt_s", "s", 1.0, &mut o.dt)?;
    pos(
        &f.eps_goal_mm,
        "planner.eps_goal_mm",
        "mm",
        1e-3,
        &mut o.eps_goal,
    )?;
    pos(
        &f.goal_reached_mm,
        "planner.goal_reached_mm",
        "mm",
        1e-3,
        &mut goal_reached,
    )?;
    if let Some(v) = &f.eta_mm4_per_s {
        o.eta = ctx.number(
            v,
            "planner.eta_mm4_per_s",
            0.0,
            true,
            f64::INFINITY,
            "finite and ≥ 0 mm⁴/s",
        )? * 1e-12;
    }
    if let Some(v) = &f.force_floor_mm_s {
        o.force_floor = ctx.number(
            v,
            "planner.force_floor_mm_s",
            0.0,
            true,
            f64::INFINITY,
            "finite and ≥ 0 mm/s",
        )? * 1e-3;
    }
    if let Some(v) = &f.stall_progress_mm {
        o.stall_progress = ctx.number(
            v,
            "planner.stall_progress_mm",
            0.0,
            true,
            f64::INFINITY,
            "finite and ≥ 0 mm",
        )? * 1e-3;
    }
    if let Some(t) = f.tangential {
        o.tangential = t;
    }
    for (v, key, target) in [
        (
            &f.max_iterations,
            "planner.max_iterations",
            &mut o.max_iterations,
        ),
        (&f.stall_window, "planner.stall_window", &mut o.stall_window),
    ] {
        if let Some(v) = v {
            let x = *v.get_ref();
            if !(1..=100_000_000).contains(&x) {
                return Err(ctx.error(
                    &v.span(),
                    key,
                    x.to_string(),
                    "must be an integer in [1, 100000000] steps",
                ));
            }
            *target = x as usize;
        }
    }
    Ok((o, goal_reached))
}

/// The mission sections of a scenario file (`[mission]`, `[[controller]]`, `[[plant]]`) as
/// deserialised by the caller's types, with their spans and the file's text, so that the
/// crate owning them can validate them with located errors ([`ScenarioFileError::at`]).
#[derive(Debug)]
pub struct MissionSections<M, C, P> {
    /// The file's name as given.
    pub file: String,
    /// The file's text (the spans index it).
    pub text: String,
    /// `[mission]`, if present.
    pub mission: Option<Spanned<M>>,
    /// Every `[[controller]]` table, in file order.
    pub controller: Vec<Spanned<C>>,
    /// Every `[[plant]]` table, in file order.
    pub plant: Vec<Spanned<P>>,
}

/// Parses and validates scenario text; `file` names it in messages, and `robots_dir` holds the
/// robot files its `robot` key names (`hyper-N` needs none) and is the folder a robot file
/// path is relative to. Mission sections (`[mission]`, `[[controller]]`, `[[plant]]`) must be
/// TOML tables but are not read here: the mission loop reads them ([`parse_mission_str`]).
pub fn parse_scenario_str(text: &str, file: &str, robots_dir: &Path) -> Result<Scenario, Located> {
    use serde::de::IgnoredAny;
    parse_mission_str::<IgnoredAny, IgnoredAny, IgnoredAny>(text, file, robots_dir).map(|(s, _)| s)
}

/// Whether a `robot` value names a file rather than a fixture or `hyper-N`.
fn is_robot_path(robot: &str) -> bool {
    robot.ends_with(".toml") || robot.contains('/') || robot.contains('\\')
}

/// [`parse_scenario_str`] for a mission file: the `[mission]`, `[[controller]]` and
/// `[[plant]]` tables are deserialised as `M`, `C` and `P` (strict types of the caller) and
/// handed back with their spans.
pub fn parse_mission_str<M: DeserializeOwned, C: DeserializeOwned, P: DeserializeOwned>(
    text: &str,
    file: &str,
    robots_dir: &Path,
) -> Result<(Scenario, MissionSections<M, C, P>), Located> {
    let ctx = Ctx { file, text };
    let raw: FileScenario<M, C, P> =
        modex_kinematics::error::SourceText { file, text }.parse_toml()?;
    let name = raw.name.get_ref().trim().to_string();
    if name.is_empty() {
        return Err(ctx.error(
            &raw.name.span(),
            "name",
            format!("{:?}", raw.name.get_ref()),
            "a scenario needs a non-blank name",
        ));
    }
    let robot = raw.robot.get_ref().clone();
    let loaded = if is_robot_path(&robot) {
        let path = robots_dir.join(&robot);
        load_robot_file(&path).map(|l| (l.description, l.warnings))
    } else {
        named_robot(&robot, robots_dir).map(|d| (d, Vec::new()))
    };
    let (robot_description, robot_warnings) = loaded.map_err(|e| {
        ctx.error(
            &raw.robot.span(),
            "robot",
            format!("{robot:?}"),
            if is_robot_path(&robot) {
                format!(
                    "cannot load the robot file {}: {e}",
                    robots_dir.join(&robot).display()
                )
            } else {
                format!("cannot load the robot from {}: {e}", robots_dir.display())
            },
        )
    })?;
    let model = Model::from_description(&robot_description).map_err(|e| {
        ctx.error(
            &raw.robot.span(),
            "robot",
            format!("{robot:?}"),
            format!("the robot is invalid: {e}"),
        )
    })?;
    let start = endpoint(&ctx, "start", &raw.start, &model)?;
    let goal = endpoint(&ctx, "goal", &raw.goal, &model)?;
    let waypoints = raw
        .waypoints
        .iter()
        .flatten()
        .enumerate()
        .map(|(i, w)| endpoint(&ctx, &format!("waypoints[{i}]"), w, &model))
        .collect::<Result<Vec<_>, _>>()?;
    let duration = match &raw.duration_s {
        Some(d) => Some(ctx.number(
            d,
            "duration_s",
            0.0,
            false,
            f64::INFINITY,
            "finite and > 0 s",
        )?),
        None => None,
    };
    let (range, soi) = match &raw.sensors {
        Some(s) => {
            let f = s.get_ref();
            let range = match &f.range_mm {
                Some(r) => {
                    ctx.number(
                        r,
                        "sensors.range_mm",
                        0.0,
                        true,
                        f64::INFINITY,
                        "finite and ≥ 0 mm",
                    )? * 1e-3
                }
                None => RangeSensors::DISSERTATION_RANGE,
            };
            let soi = match &f.surface_of_influence_mm {
                Some(r) => {
                    ctx.number(
                        r,
                        "sensors.surface_of_influence_mm",
                        0.0,
                        false,
                        range * 1e3,
                        &format!("finite, > 0 and ≤ the sensor range {:?} mm (SPEC §1.6: beyond it nothing is read)", range * 1e3),
                    )? * 1e-3
                }
                None => range.min(RangeSensors::DISSERTATION_RANGE),
            };
            (range, soi)
        }
        None => (
            RangeSensors::DISSERTATION_RANGE,
            RangeSensors::DISSERTATION_RANGE,
        ),
    };
    let sensors = RangeSensors::new(range)
        .map_err(|e| ctx.error(&(0..0), "sensors.range_mm", "", e.to_string()))?;
    let (planner, goal_reached) = planner(&ctx, raw.planner.as_ref())?;
    let mut obstacles = Vec::new();
    let mut acts_on = Vec::new();
    let mut names: HashMap<String, usize> = HashMap::new();
    for (i, o) in raw.obstacles.iter().flatten().enumerate() {
        let (built, role) = obstacle(&ctx, i, o)?;
        for b in built {
            if let Some(first) = names.insert(b.name.clone(), i) {
                return Err(ctx.error(
                    &o.get_ref().name.span(),
                    format!("obstacles[{i}].name"),
                    format!("{:?}", b.name),
                    format!("obstacle names must be unique; obstacles[{first}] has it already"),
                ));
            }
            obstacles.push(b);
            acts_on.push(role);
        }
    }
    let rubble_spec = match &raw.rubble {
        Some(r) => {
            let spec = rubble(&ctx, r)?;
            let generated = generate_rubble(&spec, &model, &start, &goal)
                .map_err(|e| ctx.error(&r.span(), "rubble", "", e))?;
            acts_on.extend(std::iter::repeat_n(spec.acts_on, generated.len()));
            obstacles.extend(generated);
            Some(spec)
        }
        None => None,
    };
    let mut endpoints = vec![
        ("start".to_string(), &start, raw.start.span()),
        ("goal".to_string(), &goal, raw.goal.span()),
    ];
    for (i, (w, raw_w)) in waypoints
        .iter()
        .zip(raw.waypoints.iter().flatten())
        .enumerate()
    {
        endpoints.push((format!("waypoints[{i}]"), w, raw_w.span()));
    }
    for (which, e, span) in endpoints {
        for (o, a) in obstacles.iter().zip(&acts_on) {
            let (rho, _) = o.distance_to_point(e.pose.translation);
            if a.on_point() && rho <= 0.0 {
                return Err(ctx.error(
                    &span,
                    which.clone(),
                    "",
                    format!(
                        "the {which} tool point {} is inside obstacle `{}` ({:?} mm deep); it must lie outside every obstacle acting on the tool point",
                        mm(e.pose.translation),
                        o.name,
                        -rho * 1e3
                    ),
                ));
            }
        }
    }
    let mut paper = PaperClaims::default();
    if let Some(p) = &raw.paper {
        let f = p.get_ref();
        if let Some(w) = &f.influence_window_s {
            let [a, b] = *w.get_ref();
            if !(a.is_finite() && b.is_finite() && 0.0 <= a && a <= b) {
                return Err(ctx.error(
                    &w.span(),
                    "paper.influence_window_s",
                    format!("{:?}", w.get_ref()),
                    "must be [start, end] with 0 ≤ start ≤ end (s)",
                ));
            }
            paper.influence_window = Some([a, b]);
        }
        if let Some(r) = &f.influence_region_mm {
            let g = r.get_ref();
            let axes = [g.x, g.y, g.z];
            if !axes
                .iter()
                .all(|[a, b]| a.is_finite() && b.is_finite() && a <= b)
            {
                return Err(ctx.error(
                    &r.span(),
                    "paper.influence_region_mm",
                    "",
                    "each of x, y, z must be [low, high] with low ≤ high (mm)",
                ));
            }
            paper.influence_region = Some(axes.map(|a| a.map(|v| v * 1e-3)));
        }
    }
    let world = World {
        scene: Scene { obstacles },
        acts_on,
    };
    let scenario = Scenario {
        name,
        description: raw.description.unwrap_or_default(),
        robot,
        robot_description,
        robot_warnings,
        model,
        start,
        goal,
        waypoints,
        world,
        sensors,
        surface_of_influence: soi,
        planner,
        goal_reached,
        duration,
        rubble: rubble_spec,
        paper,
    };
    let sections = MissionSections {
        file: file.to_string(),
        text: text.to_string(),
        mission: raw.mission,
        controller: raw.controller.unwrap_or_default(),
        plant: raw.plant.unwrap_or_default(),
    };
    Ok((scenario, sections))
}

/// The `robots/` folder nearest above `scenario` that holds `<robot>.toml` (for `hyper-N` or a
/// robot file path, the scenario's own folder).
fn robots_dir_for(scenario: &Path, robot: &str) -> Option<PathBuf> {
    let start = scenario.parent()?;
    if robot.starts_with("hyper-") || is_robot_path(robot) {
        return Some(start.to_path_buf());
    }
    start
        .ancestors()
        .map(|a| a.join("robots"))
        .find(|d| d.join(format!("{robot}.toml")).is_file())
}

/// A scenario file's text, its name for messages, and the folder its robot is found in.
pub struct ScenarioSource {
    /// The file's text.
    pub text: String,
    /// The path as given (for messages).
    pub file: String,
    /// Where `robot` is looked up (see [`parse_scenario_str`]).
    pub robots_dir: PathBuf,
}

/// Reads a scenario file and finds its robot's folder: the nearest `robots/` above it that
/// holds `<robot>.toml` (`fixtures/robots/` for `fixtures/scenarios/**`), or the file's own
/// folder for `hyper-N` and robot file paths.
pub fn read_scenario_source(path: &Path) -> Result<ScenarioSource, PlannerError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        Box::new(ScenarioFileError {
            file: name.clone(),
            line: 0,
            column: 0,
            key: String::new(),
            value: String::new(),
            problem: format!("cannot read the file: {e}"),
        })
    })?;
    // The robot name is needed before the full parse to find its folder; a file whose robot
    // cannot be read yet still gets the full parser's located error.
    #[derive(Deserialize)]
    struct RobotOnly {
        robot: Option<String>,
    }
    let robot = toml::from_str::<toml::Table>(&text)
        .ok()
        .and_then(|t| toml::Value::Table(t).try_into::<RobotOnly>().ok())
        .and_then(|r| r.robot)
        .unwrap_or_default();
    let robots_dir = robots_dir_for(path, &robot)
        .unwrap_or_else(|| path.parent().map(Path::to_path_buf).unwrap_or_default());
    Ok(ScenarioSource {
        text,
        file: name,
        robots_dir,
    })
}

/// Reads, parses and validates a scenario file (see [`read_scenario_source`] for where its
/// robot is found).
pub fn load_scenario(path: &Path) -> Result<Scenario, PlannerError> {
    let src = read_scenario_source(path)?;
    Ok(parse_scenario_str(&src.text, &src.file, &src.robots_dir)?)
}
