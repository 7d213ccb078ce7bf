//! Path metrics shared by the planners and the baseline comparison: length, clearance to the
//! tool-point obstacles, and the intervals during which an obstacle's repulsion acts.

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
