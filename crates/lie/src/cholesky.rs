//! Small dense symmetric solves on fixed-size arrays: Cholesky (LLᵀ) and LDLᵀ.
//!
//! These serve the hot paths (6×6 spatial inertias, the n×n normal equations of a damped
//! least-squares step with small n) where a general dense library costs more in setup than the
//! arithmetic itself.

/// Cholesky factor L (lower triangular, LLᵀ = A) of a symmetric positive-definite N×N matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cholesky<const N: usize> {
    /// The lower factor, row-major; entries above the diagonal are zero.
    pub l: [[f64; N]; N],
}

/// LDLᵀ factorisation (unit lower L, diagonal D) of a symmetric N×N matrix with non-zero pivots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ldlt<const N: usize> {
    /// Unit lower-triangular factor, row-major (diagonal stored as 1).
    pub l: [[f64; N]; N],
    /// The diagonal D.
    pub d: [f64; N],
}

impl<const N: usize> Cholesky<N> {
    /// Factors `a` (only its lower triangle is read).
    ///
    /// Returns `None` if `a` is not (numerically) positive definite: a pivot ≤ 0 or not finite.
    #[must_use]
    pub fn new(a: &[[f64; N]; N]) -> Option<Self> {
        let mut l = [[0.0; N]; N];
        for j in 0..N {
            let mut d = a[j][j];
            for k in 0..j {
                d -= l[j][k] * l[j][k];
            }
            if !(d > 0.0) || !d.is_finite() {
                return None;
            }
            let d = d.sqrt();
            l[j][j] = d;
            let inv = 1.0 / d;
            for i in j + 1..N {
                let mut s = a[i][j];
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                l[i][j] = s * inv;
            }
        }
        Some(Self { l })
    }

    /// Solves A x = b in place.
    pub fn solve_in_place(&self, b: &mut [f64; N]) {
        let l = &self.l;
        for i in 0..N {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i][k] * b[k];
            }
            b[i] = s / l[i][i];
        }
        for i in (0..N).rev() {
            let mut s = b[i];
            for k in i + 1..N {
                s -= l[k][i] * b[k];
            }
            b[i] = s / l[i][i];
        }
    }

    /// Solves A x = b.
    #[must_use = "did you mean solve_in_place()?"]
    pub fn solve(&self, b: &[f64; N]) -> [f64; N] {
        let mut x = *b;
        self.solve_in_place(&mut x);
        x
    }

    /// det(A) = Π L_ii².
    #[must_use]
    pub fn determinant(&self) -> f64 {
        (0..N).map(|i| self.l[i][i] * self.l[i][i]).product()
    }
}

impl<const N: usize> Ldlt<N> {
    /// Factors the symmetric `a` (lower triangle read) without pivoting.
    ///
    /// Returns `None` when a pivot is zero or not finite; indefinite matrices with non-zero
    /// pivots factor fine (use [`Cholesky`] to test definiteness).
    #[must_use]
    pub fn new(a: &[[f64; N]; N]) -> Option<Self> {
        let mut l = [[0.0; N]; N];
        let mut d = [0.0; N];
        for j in 0..N {
            let mut dj = a[j][j];
            for k in 0..j {
                dj -= l[j][k] * l[j][k] * d[k];
            }
            if dj == 0.0 || !dj.is_finite() {
                return None;
            }
            d[j] = dj;
            l[j][j] = 1.0;
            for i in j + 1..N {
                let mut s = a[i][j];
                for k in 0..j {
                    s -= l[i][k] * l[j][k] * d[k];
                }
                l[i][j] = s / dj;
            }
        }
        Some(Self { l, d })
    }

    /// Solves A x = b in place.
    pub fn solve_in_place(&self, b: &mut [f64; N]) {
        let l = &self.l;
        for i in 0..N {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i][k] * b[k];
            }
            b[i] = s;
        }
        for (bi, di) in b.iter_mut().zip(self.d.iter()) {
            *bi /= di;
        }
        for i in (0..N).rev() {
            let mut s = b[i];
            for k in i + 1..N {
                s -= l[k][i] * b[k];
            }
            b[i] = s;
        }
    }

    /// Solves A x = b.
    #[must_use = "did you mean solve_in_place()?"]
    pub fn solve(&self, b: &[f64; N]) -> [f64; N] {
        let mut x = *b;
        self.solve_in_place(&mut x);
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd() -> [[f64; 6]; 6] {
        let mut b = [[0.0; 6]; 6];
        for (i, row) in b.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = ((i * 7 + j * 3) % 5) as f64 - 2.0 + if i == j { 0.5 } else { 0.0 };
            }
        }
        let mut a = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                a[i][j] =
                    (0..6).map(|k| b[i][k] * b[j][k]).sum::<f64>() + if i == j { 0.1 } else { 0.0 };
            }
        }
        a
    }

    fn mul(a: &[[f64; 6]; 6], x: &[f64; 6]) -> [f64; 6] {
        std::array::from_fn(|i| (0..6).map(|k| a[i][k] * x[k]).sum())
    }

    #[test]
    fn cholesky_solves_and_rebuilds() {
        let a = spd();
        let c = Cholesky::new(&a).expect("spd");
        for i in 0..6 {
            for j in 0..6 {
                let r: f64 = (0..6).map(|k| c.l[i][k] * c.l[j][k]).sum();
                assert!((r - a[i][j]).abs() < 1e-12 * (1.0 + a[i][j].abs()));
            }
        }
        let b = [1.0, -2.0, 0.5, 3.0, 0.0, 4.0];
        let x = c.solve(&b);
        let r = mul(&a, &x);
        for i in 0..6 {
            assert!((r[i] - b[i]).abs() < 1e-10);
        }
        let l = Ldlt::new(&a).expect("nonzero pivots");
        let y = l.solve(&b);
        for i in 0..6 {
            assert!((x[i] - y[i]).abs() < 1e-10);
        }
    }

    #[test]
    fn cholesky_rejects_indefinite_and_nan() {
        let mut a = spd();
        a[2][2] = -1.0;
        assert!(Cholesky::new(&a).is_none());
        let mut a = spd();
        a[0][0] = f64::NAN;
        assert!(Cholesky::new(&a).is_none());
        // LDLᵀ still factors an indefinite matrix with non-zero pivots.
        let ind = [[1.0, 0.0], [0.0, -1.0]];
        assert!(Ldlt::new(&ind).is_some());
        assert!(Cholesky::new(&ind).is_none());
    }
}
