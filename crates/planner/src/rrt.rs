//! RRT-Connect in joint space (Kuffner & LaValle, ICRA 2000), the sampling-based baseline for
//! the potential field, with a certified collision checker on the link capsules.
//!
//! Edges are checked without a resolution parameter: if the capsules are d away from every
//! obstacle at q, no capsule axis point can move more than Σ_i |Δq_i| r_i along the straight
//! joint-space segment, where r_i bounds the lever arm of joint i (1 for a prismatic joint), so
//! the segment is free up to the fraction d / Σ_i |Δq_i| r_i; the checker steps by exactly that
//! (a "free bubble", Quinlan 1994). Every configuration it visits has clearance ≥
//! `min_clearance` and the whole edge has clearance > 0.
//!
//! Randomness: `ChaCha8Rng::seed_from_u64(seed)` with `set_stream(stream)`, one stream per
//! query, so a run depends on (seed, stream) only. Joint distances are measured in units of
//! each joint's range (2π for continuous joints). Self-collision is not checked (adjacent
//! capsules always touch at their shared joint).

use crate::apf::PlanStatus;
use crate::error::PlannerError;
use glam::DVec3;
use modex_kinematics::scene::{capsule_segment, link_obstacle_distance};
use modex_kinematics::{Data, Model, Scene, forward_kinematics, tool_pose};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Settings of [`rrt_connect`].
#[derive(Clone, Debug, PartialEq)]
pub struct RrtOptions {
    /// Seed of the random generator.
    pub seed: u64,
    /// Stream of the generator (the query's id).
    pub stream: u64,
    /// Iteration budget (one random sample, one extension and one connection attempt each).
    pub max_iterations: usize,
    /// Longest tree extension, in units of joint range (normalised joint space).
    pub step: f64,
    /// Clearance (m) every visited configuration must keep from every obstacle.
    pub min_clearance: f64,
    /// Random shortcut attempts on the found path (0: none).
    pub shortcut_attempts: usize,
}

impl Default for RrtOptions {
    fn default() -> Self {
        Self {
            seed: 0,
            stream: 0,
            max_iterations: 20_000,
            step: 0.05,
            min_clearance: 0.5e-3,
            shortcut_attempts: 200,
        }
    }
}

/// Checks configurations and straight joint-space motions against the capsule obstacles.
#[derive(Clone, Debug)]
pub struct CapsuleChecker<'a> {
    model: &'a Model,
    scene: &'a Scene,
    data: Data,
    min_clearance: f64,
    /// Lever-arm bound r_i per joint (m per rad, or 1 for prismatic joints).
    lever: Vec<f64>,
    /// World bounding sphere (centre, radius) of each obstacle, to skip exact queries.
    bounds: Vec<(DVec3, f64)>,
    /// Work configuration of the edge walks.
    scratch: Vec<f64>,
    /// Clearance evaluations made (one FK and all capsule–obstacle distances each).
    pub evaluations: u64,
}

impl<'a> CapsuleChecker<'a> {
    /// A checker for `model` among `scene`, requiring `min_clearance` (m, ≥ 0) at every
    /// visited configuration.
    pub fn new(
        model: &'a Model,
        scene: &'a Scene,
        min_clearance: f64,
    ) -> Result<Self, PlannerError> {
        if !(min_clearance.is_finite() && min_clearance > 0.0) {
            return Err(PlannerError::InvalidParameter {
                name: "min_clearance",
                value: min_clearance,
                allowed: "finite and > 0 m (the certified edge check steps by the clearance)",
            });
        }
        let n = model.nq();
        let mut lever = vec![0.0; n];
        for i in 0..n {
            lever[i] = if model.joints[i].motion.kind() == modex_kinematics::JointKind::Prismatic {
                1.0
            } else {
                // Every point moved by joint i lies within the chain's length beyond joint i
                // (placements, the tool offset and the largest extensions) of its origin.
                let mut r = model.last_from_tool.translation.length();
                for k in i + 1..n {
                    let j = &model.joints[k];
                    r += j.parent_from_joint.translation.length();
                    if j.motion.kind() == modex_kinematics::JointKind::Prismatic {
                        r += j.limits.lower.abs().max(j.limits.upper.abs());
                    }
                }
                r
            };
            if !lever[i].is_finite() {
                return Err(PlannerError::InvalidParameter {
                    name: "prismatic joint range (for the lever-arm bound)",
                    value: lever[i],
                    allowed: "finite limits on every prismatic joint",
                });
            }
        }
        let bounds = scene
            .obstacles
            .iter()
            .map(|o| {
                let s = o.collider().compute_local_bounding_sphere();
                (
                    o.world_from_obstacle.transform_point(s.center()),
                    s.radius(),
                )
            })
            .collect();
        Ok(Self {
            model,
            scene,
            data: model.create_data(),
            min_clearance,
            lever,
            bounds,
            scratch: vec![0.0; n],
            evaluations: 0,
        })
    }

    /// Smallest capsule–obstacle distance at `q` (m; +∞ without obstacles), with the capsule
    /// and obstacle that realise it.
    pub fn closest(&mut self, q: &[f64]) -> Result<(f64, usize, usize), PlannerError> {
        forward_kinematics(self.model, &mut self.data, q)?;
        self.evaluations += 1;
        let mut best = (f64::INFINITY, 0, 0);
        for k in 0..self.model.capsules.len() {
            let (a, b) = capsule_segment(self.model, &self.data, k)?;
            let radius = self.model.capsules[k].radius;
            for (o, &(centre, bound)) in self.bounds.iter().enumerate() {
                // A pair whose bounding sphere is farther than the best so far cannot be the
                // closest; the minimum stays exact.
                if point_segment_distance(centre, a, b) - bound - radius >= best.0 {
                    continue;
                }
                let d = link_obstacle_distance(self.model, &self.data, self.scene, k, o)?;
                if d.distance < best.0 {
                    best = (d.distance, k, o);
                }
            }
        }
        Ok(best)
    }

    /// Smallest capsule–obstacle distance at `q` (m).
    pub fn clearance(&mut self, q: &[f64]) -> Result<f64, PlannerError> {
        Ok(self.closest(q)?.0)
    }

    /// Bound on how far any capsule axis point moves along the straight segment qa → qb (m).
    #[must_use]
    pub fn displacement_bound(&self, qa: &[f64], qb: &[f64]) -> f64 {
        qa.iter()
            .zip(qb)
            .zip(&self.lever)
            .map(|((a, b), r)| (b - a).abs() * r)
            .sum()
    }

    /// Walks the straight segment qa → qb by certified steps. Returns the smallest clearance
    /// seen at the visited configurations, or `None` as soon as one is below `min_clearance`.
    /// `scratch` must hold n values.
    fn walk(
        &mut self,
        qa: &[f64],
        qb: &[f64],
        scratch: &mut [f64],
    ) -> Result<Option<f64>, PlannerError> {
        self.model.check_joint_vector("qa", qa)?;
        self.model.check_joint_vector("qb", qb)?;
        let bound = self.displacement_bound(qa, qb);
        let mut s = 0.0;
        let mut seen = f64::INFINITY;
        loop {
            for ((x, a), b) in scratch.iter_mut().zip(qa).zip(qb) {
                *x = a + s * (b - a);
            }
            let d = self.clearance(scratch)?;
            if d < self.min_clearance {
                return Ok(None);
            }
            seen = seen.min(d);
            if s >= 1.0 || bound == 0.0 {
                return Ok(Some(seen));
            }
            s = (s + d / bound).min(1.0);
        }
    }

    /// Whether `q` keeps `min_clearance`.
    pub fn is_free(&mut self, q: &[f64]) -> Result<bool, PlannerError> {
        Ok(self.clearance(q)? >= self.min_clearance)
    }

    /// Whether the straight joint-space motion qa → qb is certified free.
    pub fn motion_is_free(&mut self, qa: &[f64], qb: &[f64]) -> Result<bool, PlannerError> {
        let mut scratch = std::mem::take(&mut self.scratch);
        let free = self.walk(qa, qb, &mut scratch);
        self.scratch = scratch;
        Ok(free?.is_some())
    }

    /// Smallest clearance at the configurations a certified walk along `path` visits (m);
    /// `None` if some edge is not free.
    pub fn path_clearance(&mut self, path: &[Vec<f64>]) -> Result<Option<f64>, PlannerError> {
        let Some(first) = path.first() else {
            return Ok(None);
        };
        let mut best = self.clearance(first)?;
        let mut scratch = std::mem::take(&mut self.scratch);
        let mut result = Ok(Some(0.0));
        for w in path.windows(2) {
            match self.walk(&w[0], &w[1], &mut scratch) {
                Ok(Some(d)) => best = best.min(d),
                other => {
                    result = other;
                    break;
                }
            }
        }
        self.scratch = scratch;
        match result {
            Ok(Some(_)) => Ok(Some(best)),
            other => other,
        }
    }
}

/// The result of [`rrt_connect`].
#[derive(Clone, Debug, PartialEq)]
pub struct RrtReport {
    /// `Converged` when the trees connected, else `MaxIterations`.
    pub status: PlanStatus,
    /// Joint-space waypoints from start to goal (straight segments between them); empty when
    /// not converged.
    pub path: Vec<Vec<f64>>,
    /// Iterations used.
    pub iterations: usize,
    /// Nodes in both trees.
    pub nodes: usize,
    /// Clearance evaluations (FK + every capsule–obstacle distance) made.
    pub collision_checks: u64,
    /// Waypoints removed by shortcutting.
    pub shortcut_removed: usize,
}

/// One tree: flat node storage (n values per node) and parents.
struct Tree {
    n: usize,
    nodes: Vec<f64>,
    parent: Vec<usize>,
}

impl Tree {
    fn new(root: &[f64]) -> Self {
        Self {
            n: root.len(),
            nodes: root.to_vec(),
            parent: vec![0],
        }
    }
    fn len(&self) -> usize {
        self.parent.len()
    }
    fn node(&self, i: usize) -> &[f64] {
        &self.nodes[i * self.n..(i + 1) * self.n]
    }
    fn nearest(&self, q: &[f64], scale: &[f64]) -> usize {
        let mut best = (f64::INFINITY, 0);
        for i in 0..self.len() {
            let d = scaled_distance(self.node(i), q, scale);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }
    fn push(&mut self, q: &[f64], parent: usize) {
        self.nodes.extend_from_slice(q);
        self.parent.push(parent);
    }
    /// Root-to-node path.
    fn path_to(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut out = vec![self.node(i).to_vec()];
        while i != 0 {
            i = self.parent[i];
            out.push(self.node(i).to_vec());
        }
        out.reverse();
        out
    }
}

fn point_segment_distance(x: DVec3, a: DVec3, b: DVec3) -> f64 {
    let d = b - a;
    let dd = d.length_squared();
    let t = if dd > 0.0 {
        ((x - a).dot(d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (x - (a + d * t)).length()
}

fn scaled_distance(a: &[f64], b: &[f64], scale: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(scale)
        .map(|((x, y), s)| ((x - y) * s).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Extend {
    Reached,
    Advanced,
    Trapped,
}

fn extend(
    tree: &mut Tree,
    target: &[f64],
    step: f64,
    scale: &[f64],
    checker: &mut CapsuleChecker<'_>,
    q_new: &mut [f64],
) -> Result<Extend, PlannerError> {
    let near = tree.nearest(target, scale);
    let q_near = tree.node(near).to_vec();
    let d = scaled_distance(&q_near, target, scale);
    let reached = d <= step;
    let f = if reached { 1.0 } else { step / d };
    for ((x, a), b) in q_new.iter_mut().zip(&q_near).zip(target) {
        *x = if reached { *b } else { a + f * (b - a) };
    }
    // The walk checks both ends too, so no separate check of q_new.
    if checker.motion_is_free(&q_near, q_new)? {
        tree.push(q_new, near);
        Ok(if reached {
            Extend::Reached
        } else {
            Extend::Advanced
        })
    } else {
        Ok(Extend::Trapped)
    }
}

fn check_endpoint(
    model: &Model,
    checker: &mut CapsuleChecker<'_>,
    which: &'static str,
    q: &[f64],
    required: f64,
) -> Result<(), PlannerError> {
    model.check_joint_vector(which, q)?;
    for (joint, (j, &value)) in model.joints.iter().zip(q).enumerate() {
        if !j.limits.contains(value) {
            return Err(PlannerError::OutsideJointLimits {
                which,
                joint,
                value,
                lower: j.limits.lower,
                upper: j.limits.upper,
            });
        }
    }
    let (clearance, k, o) = checker.closest(q)?;
    if clearance < required {
        return Err(PlannerError::ConfigurationInCollision {
            which,
            capsule: model.capsules[k].name.clone(),
            obstacle: checker.scene.obstacles[o].name.clone(),
            clearance,
            required,
        });
    }
    Ok(())
}

/// RRT-Connect from `start` to `goal` (joint configurations within limits) among `scene`'s
/// obstacles, checked on the link capsules. Invalid or colliding end points are errors; not
/// connecting within the budget is the status `MaxIterations`.
pub fn rrt_connect(
    model: &Model,
    scene: &Scene,
    start: &[f64],
    goal: &[f64],
    options: &RrtOptions,
) -> Result<RrtReport, PlannerError> {
    if !(options.step.is_finite() && options.step > 0.0) {
        return Err(PlannerError::InvalidParameter {
            name: "RrtOptions::step",
            value: options.step,
            allowed: "finite and > 0 (joint ranges)",
        });
    }
    let mut checker = CapsuleChecker::new(model, scene, options.min_clearance)?;
    check_endpoint(model, &mut checker, "start", start, options.min_clearance)?;
    check_endpoint(model, &mut checker, "goal", goal, options.min_clearance)?;
    let n = model.nq();
    let scale: Vec<f64> = model
        .joints
        .iter()
        .map(|j| {
            if j.limits.is_continuous() {
                1.0 / std::f64::consts::TAU
            } else {
                1.0 / (j.limits.upper - j.limits.lower).max(f64::MIN_POSITIVE)
            }
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    rng.set_stream(options.stream);
    let mut report = RrtReport {
        status: PlanStatus::MaxIterations,
        path: Vec::new(),
        iterations: 0,
        nodes: 2,
        collision_checks: 0,
        shortcut_removed: 0,
    };
    if checker.motion_is_free(start, goal)? {
        report.status = PlanStatus::Converged;
        report.path = vec![start.to_vec(), goal.to_vec()];
        report.collision_checks = checker.evaluations;
        return Ok(report);
    }
    let mut trees = [Tree::new(start), Tree::new(goal)];
    // trees[a] grows towards the sample; `a` alternates, tree 0 is rooted at the start.
    let mut a = 0;
    let mut unit = vec![0.0; n];
    let mut q_new = vec![0.0; n];
    let mut q_conn = vec![0.0; n];
    for it in 0..options.max_iterations {
        report.iterations = it + 1;
        for u in &mut unit {
            *u = rng.random::<f64>();
        }
        let q_rand = model.configuration_from_unit(&unit);
        let [t0, t1] = &mut trees;
        let (ta, tb) = if a == 0 { (t0, t1) } else { (t1, t0) };
        if extend(ta, &q_rand, options.step, &scale, &mut checker, &mut q_new)? != Extend::Trapped {
            let target = ta.node(ta.len() - 1).to_vec();
            let mut r = Extend::Advanced;
            while r == Extend::Advanced {
                r = extend(tb, &target, options.step, &scale, &mut checker, &mut q_conn)?;
            }
            if r == Extend::Reached {
                let from_a = ta.path_to(ta.len() - 1);
                let mut from_b = tb.path_to(tb.len() - 1);
                from_b.pop(); // the connection node appears in both halves
                from_b.reverse();
                let mut path = from_a;
                path.extend(from_b);
                if a == 1 {
                    path.reverse();
                }
                report.status = PlanStatus::Converged;
                report.path = path;
                break;
            }
        }
        a = 1 - a;
    }
    report.nodes = trees[0].len() + trees[1].len();
    if report.status == PlanStatus::Converged {
        let before = report.path.len();
        for _ in 0..options.shortcut_attempts {
            let len = report.path.len();
            if len < 3 {
                break;
            }
            let i = rng.random_range(0..len - 2);
            let j = rng.random_range(i + 2..len);
            if checker.motion_is_free(&report.path[i], &report.path[j])? {
                report.path.drain(i + 1..j);
            }
        }
        report.shortcut_removed = before - report.path.len();
    }
    report.collision_checks = checker.evaluations;
    Ok(report)
}

/// Length of a joint-space path in units of joint range.
#[must_use]
pub fn joint_path_length(model: &Model, path: &[Vec<f64>]) -> f64 {
    let scale: Vec<f64> = model
        .joints
        .iter()
        .map(|j| {
            if j.limits.is_continuous() {
                1.0 / std::f64::consts::TAU
            } else {
                1.0 / (j.limits.upper - j.limits.lower)
            }
        })
        .collect();
    path.windows(2)
        .map(|w| scaled_distance(&w[0], &w[1], &scale))
        .sum()
}

/// Tool-tip positions along a joint-space path, `per_edge` points per straight segment (the
/// first point of each edge and the path's last point), for tip path lengths and clearances.
pub fn tip_positions(
    model: &Model,
    path: &[Vec<f64>],
    per_edge: usize,
) -> Result<Vec<DVec3>, PlannerError> {
    let per_edge = per_edge.max(1);
    let mut out = Vec::new();
    let mut q = vec![0.0; model.nq()];
    for w in path.windows(2) {
        for k in 0..per_edge {
            let s = k as f64 / per_edge as f64;
            for ((x, a), b) in q.iter_mut().zip(&w[0]).zip(&w[1]) {
                *x = a + s * (b - a);
            }
            out.push(tool_pose(model, &q)?.translation);
        }
    }
    if let Some(last) = path.last() {
        out.push(tool_pose(model, last)?.translation);
    }
    Ok(out)
}
