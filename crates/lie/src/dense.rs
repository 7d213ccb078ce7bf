//! Dense row-major factorisations for matrices whose size is known only at run time (the mass
//! matrix of a chain, the blocks of a Riccati equation): Cholesky L Lᵀ with its solves, and LU
//! with partial pivoting with its inverse. Written once for every crate; each works in the
//! caller's buffers and allocates nothing. Sizes are checked: a short buffer is an error, not
//! a panic.

/// What a factorisation refused.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DenseError {
    /// A buffer is shorter than the matrix or vector it must hold.
    #[error("`{what}` has {got} entries, needs {expected}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// The entries required.
        expected: usize,
        /// The entries given.
        got: usize,
    },
    /// A Cholesky pivot is ≤ 0 or not finite: the matrix is not positive definite.
    #[error("not positive definite: pivot {pivot} = {value:e}")]
    NotPositiveDefinite {
        /// Index of the failing pivot.
        pivot: usize,
        /// Its value before the square root.
        value: f64,
    },
    /// An LU pivot column holds no finite non-zero entry: the matrix is singular.
    #[error("singular: no usable pivot in column {column}")]
    Singular {
        /// The column.
        column: usize,
    },
}

fn need(what: &'static str, got: usize, expected: usize) -> Result<(), DenseError> {
    if got < expected {
        Err(DenseError::Dimension {
            what,
            expected,
            got,
        })
    } else {
        Ok(())
    }
}

/// The lower Cholesky factor L of the symmetric positive-definite n × n `a` (only its lower
/// triangle is read) into `l`, zeros above the diagonal.
pub fn cholesky(a: &[f64], l: &mut [f64], n: usize) -> Result<(), DenseError> {
    need("a", a.len(), n * n)?;
    need("l", l.len(), n * n)?;
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= l[j * n + k] * l[j * n + k];
        }
        if !(d > 0.0) || !d.is_finite() {
            return Err(DenseError::NotPositiveDefinite { pivot: j, value: d });
        }
        let d = d.sqrt();
        l[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            l[i * n + j] = s / d;
        }
        for i in 0..j {
            l[i * n + j] = 0.0;
        }
    }
    Ok(())
}

/// Solves L Lᵀ x = b in place, L from [`cholesky`].
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) -> Result<(), DenseError> {
    cholesky_solve_strided(l, n, b, 1)
}

/// Solves L Lᵀ x = b in place for the vector held at `b[0], b[stride], b[2 stride], …` (a
/// column of a row-major matrix with `stride` columns).
pub fn cholesky_solve_strided(
    l: &[f64],
    n: usize,
    b: &mut [f64],
    stride: usize,
) -> Result<(), DenseError> {
    need("l", l.len(), n * n)?;
    if n > 0 {
        need("b", b.len(), (n - 1) * stride + 1)?;
    }
    for i in 0..n {
        let mut s = b[i * stride];
        for k in 0..i {
            s -= l[i * n + k] * b[k * stride];
        }
        b[i * stride] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i * stride];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k * stride];
        }
        b[i * stride] = s / l[i * n + i];
    }
    Ok(())
}

/// LU with partial pivoting of the n × n `a` in place (unit-lower L below the diagonal, U on
/// and above it); `pivots[k]` is the row swapped with row k. Returns log |det a|.
pub fn lu(a: &mut [f64], n: usize, pivots: &mut [usize]) -> Result<f64, DenseError> {
    need("a", a.len(), n * n)?;
    need("pivots", pivots.len(), n)?;
    let mut log_det = 0.0;
    for k in 0..n {
        let (mut best, mut row) = (0.0, k);
        for r in k..n {
            let x = a[r * n + k].abs();
            if x > best {
                (best, row) = (x, r);
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return Err(DenseError::Singular { column: k });
        }
        pivots[k] = row;
        if row != k {
            for c in 0..n {
                a.swap(k * n + c, row * n + c);
            }
        }
        let pivot = a[k * n + k];
        log_det += pivot.abs().ln();
        for r in k + 1..n {
            let m = a[r * n + k] / pivot;
            a[r * n + k] = m;
            if m != 0.0 {
                for c in k + 1..n {
                    a[r * n + c] -= m * a[k * n + c];
                }
            }
        }
    }
    Ok(log_det)
}

/// A⁻¹ into `out` from the factor and pivots of [`lu`].
pub fn lu_inverse(
    factor: &[f64],
    n: usize,
    pivots: &[usize],
    out: &mut [f64],
) -> Result<(), DenseError> {
    need("factor", factor.len(), n * n)?;
    need("pivots", pivots.len(), n)?;
    need("out", out.len(), n * n)?;
    out[..n * n].fill(0.0);
    for i in 0..n {
        out[i * n + i] = 1.0;
    }
    // P applied to the identity, swaps in the order they were made.
    for (k, &row) in pivots.iter().enumerate().take(n) {
        if row != k {
            if row >= n {
                return Err(DenseError::Dimension {
                    what: "pivots (a row index)",
                    expected: n,
                    got: row,
                });
            }
            for c in 0..n {
                out.swap(k * n + c, row * n + c);
            }
        }
    }
    for c in 0..n {
        for r in 1..n {
            let mut x = out[r * n + c];
            for k in 0..r {
                x -= factor[r * n + k] * out[k * n + c];
            }
            out[r * n + c] = x;
        }
        for r in (0..n).rev() {
            let mut x = out[r * n + c];
            for k in r + 1..n {
                x -= factor[r * n + k] * out[k * n + c];
            }
            out[r * n + c] = x / factor[r * n + r];
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matmul(a: &[f64], b: &[f64], n: usize) -> Vec<f64> {
        let mut c = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                c[i * n + j] = (0..n).map(|k| a[i * n + k] * b[k * n + j]).sum();
            }
        }
        c
    }

    /// A = Bᵀ B + I for a fixed, non-symmetric B (entries from a small LCG).
    fn spd(n: usize) -> Vec<f64> {
        let mut x = 7_u64;
        let mut next = || {
            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (x >> 11) as f64 / (1_u64 << 53) as f64 - 0.5
        };
        let b: Vec<f64> = (0..n * n).map(|_| next()).collect();
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = (0..n).map(|k| b[k * n + i] * b[k * n + j]).sum::<f64>()
                    + if i == j { 1.0 } else { 0.0 };
            }
        }
        a
    }

    #[test]
    fn cholesky_reproduces_the_matrix_and_solves() {
        for n in [1, 2, 5, 12] {
            let a = spd(n);
            let mut l = vec![f64::NAN; n * n];
            cholesky(&a, &mut l, n).unwrap();
            let mut lt = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    lt[j * n + i] = l[i * n + j];
                }
            }
            let llt = matmul(&l, &lt, n);
            for (x, y) in llt.iter().zip(&a) {
                assert!((x - y).abs() < 1e-14 * (1.0 + y.abs()), "n {n}: {x} vs {y}");
            }
            // A x = b for b = A·1.
            let mut b: Vec<f64> = (0..n).map(|i| a[i * n..(i + 1) * n].iter().sum()).collect();
            cholesky_solve(&l, n, &mut b).unwrap();
            assert!(b.iter().all(|x| (x - 1.0).abs() < 1e-13), "n {n}: {b:?}");
        }
    }

    #[test]
    fn lu_inverse_is_an_inverse_and_log_det_matches_cholesky() {
        for n in [1, 3, 9] {
            let mut a = spd(n);
            // Break the symmetry so pivoting matters: swap the first and last rows.
            for c in 0..n {
                a.swap(c, (n - 1) * n + c);
            }
            let mut factor = a.clone();
            let mut pivots = vec![0; n];
            let log_det = lu(&mut factor, n, &mut pivots).unwrap();
            let mut inv = vec![0.0; n * n];
            lu_inverse(&factor, n, &pivots, &mut inv).unwrap();
            let eye = matmul(&a, &inv, n);
            for i in 0..n {
                for j in 0..n {
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!((eye[i * n + j] - want).abs() < 1e-13, "n {n} ({i}, {j})");
                }
            }
            // |det| is unchanged by a row swap: log det A = 2 Σ log L_ii of the SPD matrix.
            let mut l = vec![0.0; n * n];
            cholesky(&spd(n), &mut l, n).unwrap();
            let chol: f64 = (0..n).map(|i| 2.0 * l[i * n + i].ln()).sum();
            assert!((log_det - chol).abs() < 1e-12, "n {n}: {log_det} vs {chol}");
        }
    }

    #[test]
    fn bad_matrices_and_short_buffers_are_errors() {
        let mut l = [0.0; 4];
        assert_eq!(
            cholesky(&[1.0, 2.0, 2.0, 1.0], &mut l, 2),
            Err(DenseError::NotPositiveDefinite {
                pivot: 1,
                value: -3.0
            })
        );
        let err = cholesky(&[1.0; 3], &mut l, 2).unwrap_err();
        assert_eq!(err.to_string(), "`a` has 3 entries, needs 4");
        let mut a = [1.0, 2.0, 2.0, 4.0];
        assert_eq!(
            lu(&mut a, 2, &mut [0; 2]),
            Err(DenseError::Singular { column: 1 })
        );
        let err = cholesky_solve_strided(&[1.0; 4], 2, &mut [1.0; 2], 2).unwrap_err();
        assert!(err.to_string().contains("`b`"), "{err}");
    }
}
