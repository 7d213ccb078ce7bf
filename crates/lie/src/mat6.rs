//! Fixed-size 6-vectors and 6×6 matrices for spatial algebra (row-major, no allocation).

use crate::{Twist, hat};
use glam::{DMat3, DVec3};
use std::ops::{Add, Index, IndexMut, Mul, Neg, Sub};

/// A 6-vector (coordinates of a twist (v, ω) or a wrench (f, τ)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec6(pub [f64; 6]);

/// A 6×6 matrix, row-major: `m.0[row][col]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mat6(pub [[f64; 6]; 6]);

impl Vec6 {
    /// The zero vector.
    pub const ZERO: Self = Self([0.0; 6]);

    /// Euclidean norm.
    #[must_use]
    pub fn norm(&self) -> f64 {
        self.dot(self).sqrt()
    }

    /// Inner product.
    #[must_use]
    pub fn dot(&self, o: &Vec6) -> f64 {
        self.0.iter().zip(o.0.iter()).map(|(a, b)| a * b).sum()
    }

    /// Largest absolute entry.
    #[must_use]
    pub fn max_abs(&self) -> f64 {
        self.0.iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    /// The top (linear) and bottom (angular) 3-vectors.
    #[must_use]
    pub fn split(&self) -> (DVec3, DVec3) {
        let a = &self.0;
        (DVec3::new(a[0], a[1], a[2]), DVec3::new(a[3], a[4], a[5]))
    }
}

impl Mat6 {
    /// The zero matrix.
    pub const ZERO: Self = Self([[0.0; 6]; 6]);

    /// The identity matrix.
    #[must_use]
    pub fn identity() -> Self {
        let mut m = Self::ZERO;
        for i in 0..6 {
            m.0[i][i] = 1.0;
        }
        m
    }

    /// Assembles [[a, b], [c, d]] from four 3×3 blocks.
    #[must_use]
    pub fn from_blocks(a: DMat3, b: DMat3, c: DMat3, d: DMat3) -> Self {
        let mut m = Self::ZERO;
        for (r0, c0, blk) in [(0, 0, a), (0, 3, b), (3, 0, c), (3, 3, d)] {
            for r in 0..3 {
                for c in 0..3 {
                    // glam is column-major: col(c)[r] is entry (r, c).
                    m.0[r0 + r][c0 + c] = blk.col(c)[r];
                }
            }
        }
        m
    }

    /// The 3×3 block starting at (`row`, `col`) (each 0 or 3).
    #[must_use]
    pub fn block(&self, row: usize, col: usize) -> DMat3 {
        let col_of = |c: usize| {
            DVec3::new(
                self.0[row][col + c],
                self.0[row + 1][col + c],
                self.0[row + 2][col + c],
            )
        };
        DMat3::from_cols(col_of(0), col_of(1), col_of(2))
    }

    /// Matrix of the Lie bracket, ad_ξ = [[ω̂, v̂], [0, ω̂]].
    #[must_use]
    pub fn ad_matrix(xi: &Twist) -> Self {
        let w = hat(xi.w);
        Self::from_blocks(w, hat(xi.v), DMat3::ZERO, w)
    }

    /// Transpose.
    #[must_use]
    pub fn transpose(&self) -> Self {
        let mut t = Self::ZERO;
        for r in 0..6 {
            for c in 0..6 {
                t.0[c][r] = self.0[r][c];
            }
        }
        t
    }

    /// Largest absolute entry.
    #[must_use]
    pub fn max_abs(&self) -> f64 {
        self.0.iter().flatten().fold(0.0, |m, x| m.max(x.abs()))
    }

    /// Determinant by Gaussian elimination with partial pivoting.
    #[must_use]
    pub fn determinant(&self) -> f64 {
        let mut a = self.0;
        let mut det = 1.0;
        for k in 0..6 {
            let p = (k..6)
                .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
                .unwrap_or(k);
            if a[p][k] == 0.0 {
                return 0.0;
            }
            if p != k {
                a.swap(p, k);
                det = -det;
            }
            det *= a[k][k];
            for i in k + 1..6 {
                let f = a[i][k] / a[k][k];
                for j in k..6 {
                    a[i][j] -= f * a[k][j];
                }
            }
        }
        det
    }
}

impl Index<usize> for Vec6 {
    type Output = f64;
    fn index(&self, i: usize) -> &f64 {
        &self.0[i]
    }
}
impl IndexMut<usize> for Vec6 {
    fn index_mut(&mut self, i: usize) -> &mut f64 {
        &mut self.0[i]
    }
}
impl Add for Vec6 {
    type Output = Vec6;
    fn add(self, o: Vec6) -> Vec6 {
        Vec6(std::array::from_fn(|i| self.0[i] + o.0[i]))
    }
}
impl Sub for Vec6 {
    type Output = Vec6;
    fn sub(self, o: Vec6) -> Vec6 {
        Vec6(std::array::from_fn(|i| self.0[i] - o.0[i]))
    }
}
impl Neg for Vec6 {
    type Output = Vec6;
    fn neg(self) -> Vec6 {
        Vec6(self.0.map(|x| -x))
    }
}
impl Mul<f64> for Vec6 {
    type Output = Vec6;
    fn mul(self, s: f64) -> Vec6 {
        Vec6(self.0.map(|x| x * s))
    }
}
impl Mul<Vec6> for Mat6 {
    type Output = Vec6;
    fn mul(self, x: Vec6) -> Vec6 {
        Vec6(std::array::from_fn(|r| {
            (0..6).map(|c| self.0[r][c] * x.0[c]).sum()
        }))
    }
}
impl Mul for Mat6 {
    type Output = Mat6;
    fn mul(self, o: Mat6) -> Mat6 {
        Mat6(std::array::from_fn(|r| {
            std::array::from_fn(|c| (0..6).map(|k| self.0[r][k] * o.0[k][c]).sum())
        }))
    }
}
impl Add for Mat6 {
    type Output = Mat6;
    fn add(self, o: Mat6) -> Mat6 {
        Mat6(std::array::from_fn(|r| {
            std::array::from_fn(|c| self.0[r][c] + o.0[r][c])
        }))
    }
}
impl Sub for Mat6 {
    type Output = Mat6;
    fn sub(self, o: Mat6) -> Mat6 {
        Mat6(std::array::from_fn(|r| {
            std::array::from_fn(|c| self.0[r][c] - o.0[r][c])
        }))
    }
}
impl Mul<f64> for Mat6 {
    type Output = Mat6;
    fn mul(self, s: f64) -> Mat6 {
        Mat6(self.0.map(|row| row.map(|x| x * s)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_round_trip() {
        let a = DMat3::from_cols_array(&[1., 2., 3., 4., 5., 6., 7., 8., 9.]);
        let m = Mat6::from_blocks(a, a * 2.0, a * 3.0, a * 4.0);
        assert_eq!(m.block(0, 0), a);
        assert_eq!(m.block(3, 3), a * 4.0);
        // row 0 col 1 of a is a.col(1)[0] = 4
        assert_eq!(m.0[0][1], 4.0);
        assert_eq!(Mat6::identity().determinant(), 1.0);
    }
}
