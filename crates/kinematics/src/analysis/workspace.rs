//! Monte-Carlo reachable workspace (SPEC §2.15; dissertation Figs. 18–20): seeded uniform
//! sampling of the joint ranges, voxel volumes with the N/2N and h/h/2 convergence rule,
//! 2-D occupancy projections and the axisymmetry IoU.
//!
//! Determinism (DESIGN §9): samples are split into chunks of [`CHUNK`]; chunk `c` draws from
//! `ChaCha8Rng::seed_from_u64(seed)` with `set_stream(c)`, one 32-bit word per joint in sample
//! order then joint order, each mapped to the unit fraction u = w·2⁻³² ∈ [0, 1) (a resolution of
//! 1.5·10⁻⁹ rad on a full turn: plenty, at half the generator cost of 53-bit draws), and
//! evaluated by the backward recursion of the batch FK [`tool_positions`]. The positions depend on `(seed, samples)`
//! only, never on the thread count or the CPU's vector width, and a longer run extends a
//! shorter one: the first N of 2N samples are the N samples.

use crate::error::KinematicsError;
use crate::fk::{LANES, tool_positions, tool_positions_tiled};
use crate::model::Model;
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};

/// Samples per random stream: chunk `c` of a run draws from stream `c` (the determinism unit).
pub const CHUNK: usize = 65_536;

/// Rows generated and evaluated together inside a chunk, so the joint values stay in cache
/// and no buffer of all configurations is ever built (10⁷ × 7 joints would be 560 MB).
const SAMPLE_BLOCK: usize = 1024;

/// Points per parallel work item of the voxel counting.
const BLOCK: usize = 4096;

/// Largest dense bitmap (bits) before counting falls back to sorting keys: 32 MB.
const DENSE_LIMIT: u64 = 1 << 28;

/// Relative change below which a volume estimate counts as converged (SPEC §2.15).
pub const CONVERGENCE_TOLERANCE: f64 = 0.05;

/// Tool positions of `samples` configurations drawn uniformly within the joint limits
/// (continuous joints over [−π, π)), reproducible from `seed` (see the module docs).
pub fn sample_tool_positions(
    model: &Model,
    samples: usize,
    seed: u64,
) -> Result<Vec<DVec3>, KinematicsError> {
    let n = model.nq();
    // q = offset + span·u, the same arithmetic as `Model::configuration_from_unit` (the same
    // configurations bit for bit), without a Vec per sample.
    let maps: Vec<(f64, f64)> = model
        .joints
        .iter()
        .map(|j| {
            if j.limits.is_continuous() {
                (-std::f64::consts::PI, 2.0 * std::f64::consts::PI)
            } else {
                (j.limits.lower, j.limits.upper - j.limits.lower)
            }
        })
        .collect();
    // |q| ≤ |offset| + |span| then, so every sampled configuration is finite and the batch
    // kernel needs no per-value check.
    for (index, &(offset, span)) in maps.iter().enumerate() {
        let bound = offset.abs() + span.abs();
        if !bound.is_finite() {
            return Err(KinematicsError::NotFinite {
                what: "joint range (|lower| + |upper - lower|)",
                index,
                value: bound,
            });
        }
    }
    let mut out = vec![DVec3::ZERO; samples];
    if n == 0 {
        tool_positions(model, &[], &mut out)?;
        return Ok(out);
    }
    out.par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(c, chunk)| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(c as u64);
            let mut words = vec![0u32; SAMPLE_BLOCK * n];
            let mut tiled = vec![0.0; SAMPLE_BLOCK * n];
            for block in chunk.chunks_mut(SAMPLE_BLOCK) {
                let rows = block.len();
                let words = &mut words[..rows * n];
                let tiled = &mut tiled[..rows.next_multiple_of(LANES) * n];
                // A bulk fill yields the same words as successive `next_u32` calls, faster.
                rng.fill(words);
                map_units(words, &maps, tiled);
                tool_positions_tiled(model, tiled, block);
            }
        });
    Ok(out)
}

crate::simd::widest_fn! {
/// q = offset + span·u(w) for every sample word, from row-major words (joint j of row r is
/// `words[r * n + j]`) to the lane-tiled layout the batch FK kernel reads
/// (`tool_positions_tiled`; a short last tile padded with copies of its last row): per tile
/// and joint, the eight words are gathered from the tile's adjacent rows (a few cache lines)
/// and mapped as one vector.
fn map_units / map_units_baseline(words: &[u32], maps: &[(f64, f64)], tiled: &mut [f64]) {
    let n = maps.len();
    for (words, out) in words.chunks(LANES * n).zip(tiled.chunks_exact_mut(LANES * n)) {
        let last = words.len() / n - 1;
        let mut rows: [&[u32]; LANES] = [&[]; LANES];
        for (l, row) in rows.iter_mut().enumerate() {
            *row = &words[l.min(last) * n..(l.min(last) + 1) * n];
        }
        for (j, (out, &(offset, span))) in out.chunks_exact_mut(LANES).zip(maps).enumerate() {
            let mut w = [0u32; LANES];
            for l in 0..LANES {
                w[l] = rows[l][j];
            }
            for l in 0..LANES {
                out[l] = offset + span * unit_fraction(w[l]);
            }
        }
    }
}
}

/// The unit fraction of a sample word: w·2⁻³² ∈ [0, 1), exact.
#[inline(always)]
fn unit_fraction(w: u32) -> f64 {
    const SCALE: f64 = 1.0 / (1u64 << 32) as f64;
    // w as f64 without a conversion instruction (baseline x86-64 has no packed one): the bits
    // of 2⁵² + w, minus 2⁵², both exact. Vectorises.
    const TWO_52: f64 = 4_503_599_627_370_496.0;
    SCALE * (f64::from_bits(TWO_52.to_bits() | u64::from(w)) - TWO_52)
}

/// Reachable volume estimate: occupied cubic voxels of edge `voxel` × voxel³. Voxel indices are
/// ⌊p / voxel⌋ per axis. Points must be finite (FK output is); a voxel size that is not
/// positive and finite is an error.
pub fn voxel_volume(points: &[DVec3], voxel: f64) -> Result<f64, KinematicsError> {
    if !(voxel > 0.0) || !voxel.is_finite() {
        return Err(KinematicsError::InvalidDescription {
            key: "voxel".into(),
            value: format!("{voxel:?}"),
            problem: "the voxel size must be positive and finite (m)".into(),
        });
    }
    let key = |p: &DVec3| {
        [
            floor_i64(p.x / voxel),
            floor_i64(p.y / voxel),
            floor_i64(p.z / voxel),
        ]
    };
    let Some(bx) = IndexBox::around_grid(points, voxel, [0, 1, 2]) else {
        return Ok(0.0);
    };
    let occupied = match bx.cells() {
        // The linear cell index of every point, computed eight points at a time (the same
        // value as `bx.linear(key(p))`), then counted by a bitmap over the box (set without
        // atomics, it pays off up to a map as large as the index list: 64 bits per point) or
        // by a radix sort on just the bits the box needs.
        Some(cells) => {
            let mut indices = vec![0u64; points.len()];
            indices
                .par_chunks_mut(BLOCK)
                .zip(points.par_chunks(BLOCK))
                .for_each(|(out, pts)| {
                    voxel_indices(&bx, voxel, pts, out);
                });
            if cells <= DENSE_LIMIT && cells <= 64 * points.len() as u64 {
                bitmap_count(&indices, cells)
            } else {
                distinct_count(indices, cells)
            }
        }
        // A box of more than 2⁶⁴ cells: sort the keys themselves.
        None => sorted_keys(points, key).len(),
    };
    Ok(occupied as f64 * voxel.powi(3))
}

crate::simd::widest_fn! {
/// Linear cell indices of `points` in `bx` (their voxel box) for voxels of edge `voxel`, in
/// lanes of eight points.
fn voxel_indices / voxel_indices_baseline(bx: &IndexBox<3>, voxel: f64, points: &[DVec3], out: &mut [u64]) {
    const L: usize = 8;
    let mut o = out.chunks_exact_mut(L);
    let mut p = points.chunks_exact(L);
    for (o, p) in (&mut o).zip(&mut p) {
        // Plain loops, not `array::from_fn` (not always inlined, and baseline out of line).
        let (mut xs, mut ys, mut zs) = ([0.0; L], [0.0; L], [0.0; L]);
        for l in 0..L {
            (xs[l], ys[l], zs[l]) = (p[l].x, p[l].y, p[l].z);
        }
        voxel_index_lanes(bx, voxel, [&xs, &ys, &zs], o);
    }
    let (o, p) = (o.into_remainder(), p.remainder());
    let lane = |f: fn(&DVec3) -> f64| std::array::from_fn(|l| p.get(l).map_or(0.0, f));
    voxel_index_lanes(
        bx,
        voxel,
        [&lane(|v| v.x), &lane(|v| v.y), &lane(|v| v.z)],
        o,
    );
}
}

crate::simd::widest_fn! {
/// The componentwise (min, max) of `points` (finite) and `bounds`, into `bounds`, with eight
/// points per lane vector.
fn bounds / bounds_baseline(points: &[DVec3], bounds: &mut (DVec3, DVec3)) {
    const L: usize = 8;
    let (mut lo, mut hi) = ([[f64::INFINITY; L]; 3], [[f64::NEG_INFINITY; L]; 3]);
    let mut chunks = points.chunks_exact(L);
    for p in &mut chunks {
        for l in 0..L {
            let v = [p[l].x, p[l].y, p[l].z];
            for a in 0..3 {
                // Compare-and-select, which is one min/max instruction (the points are finite).
                lo[a][l] = if v[a] < lo[a][l] { v[a] } else { lo[a][l] };
                hi[a][l] = if v[a] > hi[a][l] { v[a] } else { hi[a][l] };
            }
        }
    }
    let (mut min, mut max) = *bounds;
    for p in chunks.remainder() {
        (min, max) = (min.min(*p), max.max(*p));
    }
    for l in 0..L {
        min = min.min(DVec3::new(lo[0][l], lo[1][l], lo[2][l]));
        max = max.max(DVec3::new(hi[0][l], hi[1][l], hi[2][l]));
    }
    *bounds = (min, max);
}
}

/// The cell indices of up to eight points given by coordinate lanes (the first `out.len()`).
#[inline(always)]
fn voxel_index_lanes(bx: &IndexBox<3>, voxel: f64, p: [&[f64; 8]; 3], out: &mut [u64]) {
    let mut cell = [[0u64; 8]; 3];
    if bx.within_float_range() {
        // ⌊x⌋ − min in f64 arithmetic, exact below 2⁵⁰, then to u64 by the bits of 2⁵² + v:
        // the same indices as the integer path, but every step vectorises (a saturating
        // `as i64` does not).
        const ROUNDER: f64 = 6_755_399_441_055_744.0; // 1.5·2⁵²: x + R − R rounds to nearest
        const TWO_52: f64 = 4_503_599_627_370_496.0;
        for a in 0..3 {
            let min = bx.min[a] as f64;
            for l in 0..8 {
                let x = p[a][l] / voxel;
                let nearest = (x + ROUNDER) - ROUNDER;
                let floor = if nearest > x { nearest - 1.0 } else { nearest };
                // (Wrapping: the padding lanes of a short last batch may lie outside the box;
                // their indices are discarded.)
                cell[a][l] = (floor - min + TWO_52)
                    .to_bits()
                    .wrapping_sub(TWO_52.to_bits());
            }
        }
    } else {
        for a in 0..3 {
            for l in 0..8 {
                cell[a][l] = (floor_i64(p[a][l] / voxel) as u64).wrapping_sub(bx.min[a] as u64);
            }
        }
    }
    let [ix, iy, iz] = cell;
    for l in 0..out.len() {
        // Below `cells` (a u64) for a point in the box; wrapping for the discarded padding.
        out[l] = iz[l]
            .wrapping_mul(bx.span[1])
            .wrapping_add(iy[l])
            .wrapping_mul(bx.span[0])
            .wrapping_add(ix[l]);
    }
}

/// The SPEC §2.15 convergence check of a Monte-Carlo volume: the estimate at (N, h) against
/// (2N, h) and (N, h/2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VolumeEstimate {
    /// N, the number of samples of the main estimate.
    pub samples: usize,
    /// h, the voxel edge of the main estimate (m).
    pub voxel: f64,
    /// Volume at (N, h) (m³).
    pub volume: f64,
    /// Volume at (2N, h) (m³).
    pub volume_double_samples: f64,
    /// Volume at (N, h/2) (m³).
    pub volume_half_voxel: f64,
    /// Both relative changes are below [`CONVERGENCE_TOLERANCE`].
    pub converged: bool,
    /// |V(2N, h) − V(N, h)| / V(N, h).
    pub relative_change_samples: f64,
    /// |V(N, h/2) − V(N, h)| / V(N, h).
    pub relative_change_voxel: f64,
}

/// Monte-Carlo volume at (N = `samples`, h = `voxel`) with the SPEC §2.15 convergence rule:
/// converged when doubling N and halving h each change it by less than 5 %.
pub fn volume_with_convergence(
    model: &Model,
    samples: usize,
    voxel: f64,
    seed: u64,
) -> Result<VolumeEstimate, KinematicsError> {
    if samples == 0 {
        return Err(KinematicsError::InvalidDescription {
            key: "samples".into(),
            value: "0".into(),
            problem: "a volume estimate needs at least one sample".into(),
        });
    }
    if !(voxel > 0.0) || !voxel.is_finite() {
        return Err(KinematicsError::InvalidDescription {
            key: "voxel".into(),
            value: format!("{voxel:?}"),
            problem: "the voxel edge must be positive and finite (m)".into(),
        });
    }
    let double = samples
        .checked_mul(2)
        .ok_or_else(|| KinematicsError::InvalidDescription {
            key: "samples".into(),
            value: samples.to_string(),
            problem: "2 × samples overflows usize".into(),
        })?;
    // One 2N run serves all three estimates: its first N positions are the N-sample run.
    let points = sample_tool_positions(model, double, seed)?;
    let first = &points[..samples];
    let volume = voxel_volume(first, voxel)?;
    let volume_double_samples = voxel_volume(&points, voxel)?;
    let volume_half_voxel = voxel_volume(first, 0.5 * voxel)?;
    let relative_change_samples = (volume_double_samples - volume).abs() / volume;
    let relative_change_voxel = (volume_half_voxel - volume).abs() / volume;
    Ok(VolumeEstimate {
        samples,
        voxel,
        volume,
        volume_double_samples,
        volume_half_voxel,
        converged: relative_change_samples < CONVERGENCE_TOLERANCE
            && relative_change_voxel < CONVERGENCE_TOLERANCE,
        relative_change_samples,
        relative_change_voxel,
    })
}

/// A coordinate plane for projections.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Plane {
    /// Horizontal: image columns along x, rows along y.
    Xy,
    /// Vertical: columns along x, rows along z.
    Xz,
    /// Vertical: columns along y, rows along z.
    Yz,
}

impl Plane {
    /// The coordinate indices (0 = x, 1 = y, 2 = z) of the image's columns and rows.
    #[must_use]
    pub fn axes(self) -> [usize; 2] {
        match self {
            Plane::Xy => [0, 1],
            Plane::Xz => [0, 2],
            Plane::Yz => [1, 2],
        }
    }
}

/// A 2-D occupancy image of projected points: pixel (col, row) covers
/// [(origin + (col, row)) · pixel, (origin + (col, row) + 1) · pixel) on the plane's axes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Occupancy {
    /// The projection plane.
    pub plane: Plane,
    /// Pixel edge (m).
    pub pixel: f64,
    /// Integer pixel index of column 0, row 0 (⌊coordinate / pixel⌋ per axis).
    pub origin: [i64; 2],
    /// Columns (along the plane's first axis).
    pub width: usize,
    /// Rows (along the plane's second axis).
    pub height: usize,
    /// Row-major occupancy, `cells[row * width + col]`.
    pub cells: Vec<bool>,
}

impl Occupancy {
    /// Projected area: occupied pixels × pixel² (m²).
    #[must_use]
    pub fn area(&self) -> f64 {
        self.cells.iter().filter(|&&c| c).count() as f64 * self.pixel * self.pixel
    }
}

fn check_pixel(pixel: f64) -> Result<(), KinematicsError> {
    if pixel > 0.0 && pixel.is_finite() {
        Ok(())
    } else {
        Err(KinematicsError::InvalidDescription {
            key: "pixel".into(),
            value: format!("{pixel:?}"),
            problem: "the pixel size must be positive and finite (m)".into(),
        })
    }
}

/// The occupancy image of `points` projected on `plane`, spanning their bounding box (empty,
/// 0 × 0, without points). Errors on a pixel size that is not positive and finite, or an image
/// too large for memory (non-finite points).
pub fn projection(
    points: &[DVec3],
    plane: Plane,
    pixel: f64,
) -> Result<Occupancy, KinematicsError> {
    check_pixel(pixel)?;
    let [a, b] = plane.axes();
    let key = |p: &DVec3| [floor_i64(p[a] / pixel), floor_i64(p[b] / pixel)];
    let Some(bx) = IndexBox::around_grid(points, pixel, [a, b]) else {
        return Ok(Occupancy {
            plane,
            pixel,
            origin: [0, 0],
            width: 0,
            height: 0,
            cells: Vec::new(),
        });
    };
    let count = bx.cells().and_then(|c| usize::try_from(c).ok());
    if count.is_none_or(|c| c > isize::MAX as usize / 8) {
        return Err(KinematicsError::InvalidDescription {
            key: "points".into(),
            value: format!("{} x {} pixels", bx.span[0], bx.span[1]),
            problem: "the projection does not fit in memory (non-finite points?)".into(),
        });
    }
    let (width, height) = (bx.span[0] as usize, bx.span[1] as usize);
    let bits = bx.dense_bits(points, key);
    let cells = (0..width * height)
        .map(|i| (bits[i / 64] >> (i % 64)) & 1 == 1)
        .collect();
    Ok(Occupancy {
        plane,
        pixel,
        origin: bx.min,
        width,
        height,
        cells,
    })
}

/// IoU of the y–z occupancy of `points` (pixels of side `pixel`, m) and its mirror image
/// y → −y: 1 for a workspace symmetric about the x–z plane (the "generally symmetric" y–z
/// claim of SPEC E6–E7).
pub fn mirror_iou_yz(points: &[DVec3], pixel: f64) -> Result<f64, KinematicsError> {
    if !(pixel.is_finite() && pixel > 0.0) {
        return Err(KinematicsError::NotFinite {
            what: "pixel (finite and > 0 m)",
            index: 0,
            value: pixel,
        });
    }
    let key = |p: &DVec3| ((p.y / pixel).floor() as i64, (p.z / pixel).floor() as i64);
    let a: std::collections::HashSet<(i64, i64)> = points.iter().map(key).collect();
    // Cell k covers [k·h, (k+1)·h); its mirror covers (−(k+1)·h, −k·h], i.e. cell −k−1.
    let b: std::collections::HashSet<(i64, i64)> = a.iter().map(|&(y, z)| (-y - 1, z)).collect();
    let inter = a.intersection(&b).count();
    let union = a.len() + b.len() - inter;
    Ok(if union == 0 {
        1.0
    } else {
        inter as f64 / union as f64
    })
}

/// Axisymmetry metric (SPEC §2.15): IoU |A ∩ B| / |A ∪ B| of the x–y occupancy A of `points`
/// and the x–y occupancy B of the points rotated about the world z axis by `angle` (rad), on
/// the common grid of `pixel`-sized cells. 1 for an empty set. Points must be finite; errors
/// on a pixel size that is not positive and finite.
pub fn rotated_iou(points: &[DVec3], pixel: f64, angle: f64) -> Result<f64, KinematicsError> {
    check_pixel(pixel)?;
    let (s, c) = angle.sin_cos();
    let key = |p: &DVec3| [floor_i64(p.x / pixel), floor_i64(p.y / pixel)];
    let rotated_key = |p: &DVec3| key(&DVec3::new(c * p.x - s * p.y, s * p.x + c * p.y, p.z));
    let (Some(ba), Some(bb)) = (
        IndexBox::around_grid(points, pixel, [0, 1]),
        IndexBox::around(points, rotated_key),
    ) else {
        return Ok(1.0);
    };
    let bx = ba.union(&bb);
    let (inter, union) = match bx.cells() {
        Some(cells) if cells <= DENSE_LIMIT => {
            let a = bx.dense_bits(points, key);
            let b = bx.dense_bits(points, rotated_key);
            a.iter().zip(&b).fold((0u64, 0u64), |(i, u), (x, y)| {
                (
                    i + (x & y).count_ones() as u64,
                    u + (x | y).count_ones() as u64,
                )
            })
        }
        _ => {
            let a = sorted_keys(points, key);
            let b = sorted_keys(points, rotated_key);
            let inter = count_common(&a, &b) as u64;
            (inter, (a.len() + b.len()) as u64 - inter)
        }
    };
    Ok(inter as f64 / union as f64)
}

/// `x.floor() as i64` (saturating, NaN → 0) without `floor`, a libm call on baseline x86-64
/// that dominated voxel counting: truncate, then step down when that rounded up.
#[inline(always)]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    t.saturating_sub(i64::from(t as f64 > x))
}

/// A box of integer cell indices: `min` and the number of cells `span` per axis.
struct IndexBox<const D: usize> {
    min: [i64; D],
    span: [u64; D],
}

impl<const D: usize> IndexBox<D> {
    /// The smallest box holding every key; `None` without points.
    fn around<F>(points: &[DVec3], key: F) -> Option<Self>
    where
        F: Fn(&DVec3) -> [i64; D] + Sync + Send,
    {
        let (min, max) = points
            .par_iter()
            .with_min_len(BLOCK)
            .map(|p| {
                let k = key(p);
                (k, k)
            })
            .reduce_with(|(a0, a1), (b0, b1)| {
                (
                    std::array::from_fn(|i| a0[i].min(b0[i])),
                    std::array::from_fn(|i| a1[i].max(b1[i])),
                )
            })?;
        // i128: a pathological (saturated) index range does not overflow.
        let span = std::array::from_fn(|i| {
            u64::try_from(max[i] as i128 - min[i] as i128 + 1).unwrap_or(u64::MAX)
        });
        Some(Self { min, span })
    }

    /// The box of the grid keys ⌊p[axes[i]] / cell⌋ of the points, from the points' bounds:
    /// one vectorised min/max pass instead of a key per point, and the same box as
    /// [`IndexBox::around`] of those keys, because p ↦ ⌊p / cell⌋ is monotone (a correctly
    /// rounded division by a positive number is).
    fn around_grid(points: &[DVec3], cell: f64, axes: [usize; D]) -> Option<Self> {
        if points.is_empty() {
            return None;
        }
        let (lo, hi) = points
            .par_chunks(BLOCK)
            .map(|chunk| {
                let mut b = (DVec3::INFINITY, DVec3::NEG_INFINITY);
                bounds(chunk, &mut b);
                b
            })
            .reduce_with(|(a0, a1), (b0, b1)| (a0.min(b0), a1.max(b1)))?;
        let min = axes.map(|a| floor_i64(lo[a] / cell));
        let max = axes.map(|a| floor_i64(hi[a] / cell));
        let span = std::array::from_fn(|i| {
            u64::try_from(max[i] as i128 - min[i] as i128 + 1).unwrap_or(u64::MAX)
        });
        Some(Self { min, span })
    }

    fn union(&self, other: &Self) -> Self {
        let min = std::array::from_fn(|i| self.min[i].min(other.min[i]));
        let span = std::array::from_fn(|i| {
            let max = (self.min[i] as i128 + self.span[i] as i128)
                .max(other.min[i] as i128 + other.span[i] as i128);
            u64::try_from(max - min[i] as i128).unwrap_or(u64::MAX)
        });
        Self { min, span }
    }

    /// Every index of the box, and one past it, lies within ±2⁵⁰, where f64 holds integers
    /// exactly and x + 1.5·2⁵² − 1.5·2⁵² rounds x to the nearest one.
    fn within_float_range(&self) -> bool {
        const LIMIT: i128 = 1 << 50;
        (0..D).all(|a| {
            let (lo, hi) = (
                self.min[a] as i128,
                self.min[a] as i128 + self.span[a] as i128,
            );
            lo > -LIMIT && hi < LIMIT
        })
    }

    /// Number of cells, `None` if it overflows u64.
    fn cells(&self) -> Option<u64> {
        self.span
            .iter()
            .try_fold(1u64, |acc, &s| acc.checked_mul(s))
    }

    /// Row-major linear index of a key inside the box (first axis fastest).
    #[inline(always)]
    fn linear(&self, k: [i64; D]) -> u64 {
        // k − min lies in [0, span): exact in wrapping u64 arithmetic, without i128.
        (0..D).rev().fold(0u64, |acc, i| {
            acc * self.span[i] + (k[i] as u64).wrapping_sub(self.min[i] as u64)
        })
    }

    /// Occupancy bitmap of the box; call only when `cells()` ≤ [`DENSE_LIMIT`].
    fn dense_bits<F>(&self, points: &[DVec3], key: F) -> Vec<u64>
    where
        F: Fn(&DVec3) -> [i64; D] + Sync + Send,
    {
        let cells = self.cells().unwrap_or(0) as usize;
        let words: Vec<AtomicU64> = (0..cells.div_ceil(64)).map(|_| AtomicU64::new(0)).collect();
        points.par_iter().with_min_len(BLOCK).for_each(|p| {
            let i = self.linear(key(p)) as usize;
            let (word, bit) = (&words[i / 64], 1u64 << (i % 64));
            // Dense samples mostly hit marked cells: a plain load avoids the locked write.
            if word.load(Ordering::Relaxed) & bit == 0 {
                word.fetch_or(bit, Ordering::Relaxed);
            }
        });
        words.into_iter().map(AtomicU64::into_inner).collect()
    }
}

/// Number of distinct values among `indices`, all below `bound`, by a bitmap of `bound` bits.
fn bitmap_count(indices: &[u64], bound: u64) -> usize {
    let mut words = vec![0u64; bound.div_ceil(64) as usize];
    for &i in indices {
        words[(i / 64) as usize] |= 1 << (i % 64);
    }
    words.iter().map(|w| w.count_ones() as usize).sum()
}

/// Number of distinct values among `indices`, all below `bound`: an LSD radix sort over the
/// ⌈log₂ bound⌉ bits (two or three passes for a workspace box, where a comparison sort needs
/// log₂ n), then a count of the runs.
fn distinct_count(mut indices: Vec<u64>, bound: u64) -> usize {
    // Digits of at most 12 bits (a 32 KB count table stays in L1), as few passes as that allows.
    const MAX_DIGIT: u32 = 12;
    let bits = u64::BITS - bound.saturating_sub(1).leading_zeros();
    let passes = bits.div_ceil(MAX_DIGIT);
    let width = bits.div_ceil(passes.max(1));
    let buckets = 1usize << width;
    let mut scratch = vec![0u64; indices.len()];
    let mut counts = vec![0usize; buckets];
    for pass in 0..passes {
        let shift = pass * width;
        let digit = |v: u64| ((v >> shift) as usize) & (buckets - 1);
        counts.fill(0);
        for &v in &indices {
            counts[digit(v)] += 1;
        }
        let mut start = 0;
        for c in &mut counts {
            (*c, start) = (start, start + *c);
        }
        for &v in &indices {
            let d = digit(v);
            scratch[counts[d]] = v;
            counts[d] += 1;
        }
        std::mem::swap(&mut indices, &mut scratch);
    }
    indices.dedup();
    indices.len()
}

/// The distinct keys of the points, sorted.
fn sorted_keys<const D: usize, F>(points: &[DVec3], key: F) -> Vec<[i64; D]>
where
    F: Fn(&DVec3) -> [i64; D] + Sync + Send,
{
    let mut keys: Vec<[i64; D]> = points.par_iter().map(key).collect();
    keys.par_sort_unstable();
    keys.dedup();
    keys
}

/// Size of the intersection of two sorted, deduplicated key lists.
fn count_common<T: Ord>(a: &[T], b: &[T]) -> usize {
    let (mut i, mut j, mut common) = (0, 0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                common += 1;
                i += 1;
                j += 1;
            }
        }
    }
    common
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The widest build of the voxel indexing this CPU runs gives the baseline build's
    /// indices, and both equal the generic key path's.
    /// The wide word mapping and bounds pass give the baseline builds' bits, and the mapping
    /// puts joint j of row r (a short last tile padded with its last row) where the FK kernel
    /// reads it.
    #[test]
    fn wide_mapping_and_bounds_equal_the_baseline() {
        let maps = [
            (-0.5, 1.0),
            (-std::f64::consts::PI, 2.0 * std::f64::consts::PI),
            (0.0, 0.03),
        ];
        let n = maps.len();
        let rows: usize = 13;
        let words: Vec<u32> = (0..(rows * n) as u32)
            .map(|i| i.wrapping_mul(2_654_435_761))
            .collect();
        let len = rows.next_multiple_of(LANES) * n;
        let (mut base, mut wide) = (vec![0.0; len], vec![0.0; len]);
        map_units_baseline(&words, &maps, &mut base);
        map_units(&words, &maps, &mut wide);
        assert_eq!(base, wide);
        for t in 0..len / (LANES * n) {
            for j in 0..n {
                for l in 0..LANES {
                    let r = (t * LANES + l).min(rows - 1);
                    let (offset, span) = maps[j];
                    let expected = offset + span * unit_fraction(words[r * n + j]);
                    assert_eq!(
                        wide[(t * n + j) * LANES + l],
                        expected,
                        "row {r}, joint {j}"
                    );
                }
            }
        }
        let points: Vec<DVec3> = (0..1003)
            .map(|i| {
                let t = f64::from(i);
                DVec3::new((t * 0.731).sin(), (t * 1.37).cos() * 0.4, t * 1e-3 - 0.2)
            })
            .collect();
        let start = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        let (mut b, mut w) = (start, start);
        bounds_baseline(&points, &mut b);
        bounds(&points, &mut w);
        assert_eq!(b, w);
        let folded = points
            .iter()
            .fold(start, |(lo, hi), p| (lo.min(*p), hi.max(*p)));
        assert_eq!(b, folded);
    }

    #[test]
    fn wide_voxel_indices_equal_the_baseline_and_the_generic_key() {
        // A compact cloud takes the f64 index arithmetic; one spanning 10¹³ m along x (over
        // 2⁵⁰ cells of 5 mm; thin in y and z, so the box still has under 2⁶⁴ cells) the
        // integer one.
        for (x_scale, yz_scale) in [(1.0, 1.0), (1e13, 0.01)] {
            let points: Vec<DVec3> = (0..1003)
                .map(|i| {
                    let t = i as f64;
                    DVec3::new(
                        x_scale * (t * 0.731).sin(),
                        yz_scale * (t * 1.37).cos() * 0.4,
                        yz_scale * ((t * 0.19).sin() - 0.2),
                    )
                })
                .collect();
            let voxel = 0.005;
            let bx = IndexBox::around_grid(&points, voxel, [0, 1, 2]).expect("points");
            assert_eq!(bx.within_float_range(), x_scale == 1.0);
            let key = |p: &DVec3| {
                [
                    floor_i64(p.x / voxel),
                    floor_i64(p.y / voxel),
                    floor_i64(p.z / voxel),
                ]
            };
            let generic = IndexBox::around(&points, key).expect("points");
            assert_eq!((bx.min, bx.span), (generic.min, generic.span));
            let mut base = vec![0u64; points.len()];
            let mut wide = vec![0u64; points.len()];
            voxel_indices_baseline(&bx, voxel, &points, &mut base);
            voxel_indices(&bx, voxel, &points, &mut wide);
            assert_eq!(base, wide);
            let by_key: Vec<u64> = points.iter().map(|p| bx.linear(key(p))).collect();
            assert_eq!(base, by_key);
        }
    }
}
