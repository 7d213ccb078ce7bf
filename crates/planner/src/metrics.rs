//! Path metrics shared by the planners and the baseline comparison: length, clearance to the
//! tool-point obstacles, the intervals during which an obstacle's repulsion acts, and how
//! much a path turns and oscillates (the "oscillating, non-smooth segment" of SPEC E9).

use crate::apf::PathSample;
use glam::DVec3;
use modex_kinematics::Obstacle;

/// Length of a polyline (m).
#[must_use]
pub fn polyline_length(points: &[DVec3]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).length()).sum()
}

/// Smallest distance from any of `points` to the surface of any of `obstacles` (m; negative
/// inside; +∞ when either is empty). Exact point–shape distances, no culling.
pub fn point_clearance<'o>(
    points: &[DVec3],
    obstacles: impl IntoIterator<Item = &'o Obstacle>,
) -> f64 {
    obstacles
        .into_iter()
        .flat_map(|o| points.iter().map(move |p| o.distance_to_point(*p).0))
        .fold(f64::INFINITY, f64::min)
}

/// A contiguous stretch of a planned path inside an obstacle's distance of influence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InfluenceWindow {
    /// Time of the first sample with ρ ≤ ρ₀ (s).
    pub start: f64,
    /// Time of the last sample with ρ ≤ ρ₀ (s).
    pub end: f64,
    /// Component-wise minimum of the positions inside (m).
    pub min: DVec3,
    /// Component-wise maximum of the positions inside (m).
    pub max: DVec3,
    /// Smallest ρ inside (m).
    pub clearance: f64,
}

/// The stretches of `path` where the tool point is within `rho0` of `obstacle`'s surface
/// (SPEC E9: the window in which the planner "re-calculates quickly" and its region).
#[must_use]
pub fn influence_windows(
    path: &[PathSample],
    obstacle: &Obstacle,
    rho0: f64,
) -> Vec<InfluenceWindow> {
    let mut out: Vec<InfluenceWindow> = Vec::new();
    let mut open = false;
    for s in path {
        let rho = obstacle.distance_to_point(s.position).0;
        if rho <= rho0 {
            match out.last_mut() {
                Some(w) if open => {
                    w.end = s.time;
                    w.min = w.min.min(s.position);
                    w.max = w.max.max(s.position);
                    w.clearance = w.clearance.min(rho);
                }
                _ => out.push(InfluenceWindow {
                    start: s.time,
                    end: s.time,
                    min: s.position,
                    max: s.position,
                    clearance: rho,
                }),
            }
            open = true;
        } else {
            open = false;
        }
    }
    out
}

/// Turning of the commanded direction between consecutive planner steps (deg), for the steps
/// whose time lies inside (`inside = true`) or outside [t0, t1]: (largest, mean, steps).
#[must_use]
pub fn turning(path: &[PathSample], t0: f64, t1: f64, inside: bool) -> (f64, f64, usize) {
    let (mut max, mut sum, mut n) = (0.0_f64, 0.0, 0);
    for w in path.windows(2) {
        let (a, b) = (w[0].velocity, w[1].velocity);
        if a.length() == 0.0 || b.length() == 0.0 {
            continue;
        }
        if ((t0..=t1).contains(&w[0].time)) != inside {
            continue;
        }
        let angle = (a.dot(b) / (a.length() * b.length()))
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees();
        max = max.max(angle);
        sum += angle;
        n += 1;
    }
    (max, if n > 0 { sum / n as f64 } else { 0.0 }, n)
}

/// Oscillation of a path segment: the lateral velocity (perpendicular to the start–goal line
/// `from` → `to`, along the segment's largest lateral offset) over the samples with time in
/// [t0, t1]. Returns (sign reversals of the lateral velocity, largest lateral offset (m),
/// reversals of any Cartesian velocity component). A single out-and-back detour reverses
/// once; an oscillation reverses at least twice. Rates below 10⁻³ of the step's speed count
/// as zero and do not reverse.
#[must_use]
pub fn oscillation(
    path: &[PathSample],
    from: DVec3,
    to: DVec3,
    t0: f64,
    t1: f64,
) -> (usize, f64, usize) {
    let axis = (to - from).normalize_or_zero();
    let lateral = |p: DVec3| {
        let d = p - from;
        d - axis * d.dot(axis)
    };
    let inside: Vec<&PathSample> = path
        .iter()
        .filter(|p| (t0..=t1).contains(&p.time) && p.velocity.length() > 0.0)
        .collect();
    let widest = inside
        .iter()
        .map(|p| lateral(p.position))
        .max_by(|a, b| a.length().total_cmp(&b.length()))
        .unwrap_or(DVec3::ZERO);
    let dir = widest.normalize_or_zero();
    let reversals = |value: &dyn Fn(&PathSample) -> f64| {
        let mut last = 0.0_f64;
        let mut count = 0;
        for p in &inside {
            let v = value(p);
            if v.abs() <= 1e-3 * p.velocity.length() {
                continue;
            }
            if last != 0.0 && v.signum() != last {
                count += 1;
            }
            last = v.signum();
        }
        count
    };
    let lateral_reversals = reversals(&|p| (p.velocity - axis * p.velocity.dot(axis)).dot(dir));
    let component_reversals =
        reversals(&|p| p.velocity.x) + reversals(&|p| p.velocity.y) + reversals(&|p| p.velocity.z);
    (lateral_reversals, widest.length(), component_reversals)
}
