//! Manipulability (dissertation eqs. 24–30, corrected in SPEC §2.5): Yoshikawa's measure, the
//! velocity-scaled Jacobian J̃ = J R, the translational and rotational velocity ellipsoids as
//! full 3×3 matrices with semi-axes and directions, and condition numbers.
//!
//! Which Jacobian goes in is the caller's choice: the spatial J_s reproduces the
//! dissertation's numbers (in mm), the tip J_t gives the engineering ellipsoid of the tool tip.

use crate::error::KinematicsError;
use crate::model::Model;
use crate::module::JointKind;
use faer::{Mat, Side};
use modex_lie::{Mat6, Twist};

/// The length unit of the scaled Jacobian (angles are always radians).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    /// SI.
    Metre,
    /// The dissertation's unit for its ellipsoid numbers.
    Millimetre,
}

impl LengthUnit {
    /// Metres → this unit.
    #[must_use]
    pub fn per_metre(self) -> f64 {
        match self {
            LengthUnit::Metre => 1.0,
            LengthUnit::Millimetre => 1000.0,
        }
    }
}

/// Yoshikawa's manipulability w = √det(J Jᵀ) of an unscaled 6×n Jacobian: exactly 0 with fewer
/// than 6 columns; at a singular configuration with n ≥ 6 it is rounding-level (≈ √ε·σ_max³),
/// not exactly 0 — test singularity with `analysis::singularity::rank`.
#[must_use]
pub fn yoshikawa(jacobian: &[Twist]) -> f64 {
    if jacobian.len() < 6 {
        return 0.0;
    }
    // J̃J̃ᵀ is symmetric: accumulate the upper triangle and mirror it (v_r v_k = v_k v_r
    // exactly, so the matrix is the same to the bit).
    let mut m = Mat6::ZERO;
    for c in jacobian {
        let v = c.to_vec6();
        for r in 0..6 {
            for k in r..6 {
                m.0[r][k] += v[r] * v[k];
            }
        }
    }
    for r in 0..6 {
        for k in 0..r {
            m.0[r][k] = m.0[k][r];
        }
    }
    m.determinant().max(0.0).sqrt()
}

/// A velocity ellipsoid {x : xᵀ A x ≤ 1} of one 3-row block (linear or angular) of J̃.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Ellipsoid {
    /// A = (J̃_b J̃_bᵀ)⁻¹, row-major; `None` when the block is rank-deficient.
    pub matrix: Option<[[f64; 3]; 3]>,
    /// Semi-axes, descending: √ of the eigenvalues of J̃_b J̃_bᵀ (the block's singular values).
    pub semi_axes: [f64; 3],
    /// Unit direction of each semi-axis, in the same order.
    pub directions: [[f64; 3]; 3],
    /// The diagonal of A: the dissertation's axis-aligned form a X² + b Y² + c Z² ≤ 1 (eqs. 28–29),
    /// which ignores the off-diagonal terms.
    pub axis_aligned_coefficients: Option<[f64; 3]>,
    /// κ = largest / smallest semi-axis (∞ when singular).
    pub condition_number: f64,
}

/// Manipulability of one configuration.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Manipulability {
    /// J̃ = J R in the chosen unit: 6 rows (linear, then angular) of n values.
    pub scaled_jacobian: Vec<Vec<f64>>,
    /// Singular values of J̃, descending (the semi-axes of the 6-D ellipsoid).
    pub singular_values: Vec<f64>,
    /// √det(J̃ J̃ᵀ) = Π σ_i.
    pub yoshikawa: f64,
    /// κ = σ_max / σ_min of J̃ (≥ 1; ∞ when singular).
    pub condition_number: f64,
    /// 1/κ ∈ [0, 1]: the minor-to-major axis ratio (the number eq. 30 reports).
    pub inverse_condition_number: f64,
    /// Ellipsoid of the linear velocity.
    pub translational: Ellipsoid,
    /// Ellipsoid of the angular velocity.
    pub rotational: Ellipsoid,
}

fn block_ellipsoid(rows: &Mat<f64>, first: usize) -> Result<Ellipsoid, KinematicsError> {
    let n = rows.ncols();
    let b = Mat::<f64>::from_fn(3, 3, |i, j| {
        (0..n)
            .map(|k| rows[(first + i, k)] * rows[(first + j, k)])
            .sum()
    });
    let eig =
        b.self_adjoint_eigen(Side::Lower)
            .map_err(|_| KinematicsError::InvalidDescription {
                key: "jacobian".into(),
                value: "(not finite)".into(),
                problem: "the ellipsoid's eigen-decomposition failed".into(),
            })?;
    let s = eig.S();
    let u = eig.U();
    // faer sorts ascending; report descending.
    let lambda: [f64; 3] = std::array::from_fn(|k| s.column_vector()[2 - k].max(0.0));
    let directions: [[f64; 3]; 3] = std::array::from_fn(|k| std::array::from_fn(|r| u[(r, 2 - k)]));
    let semi_axes = lambda.map(f64::sqrt);
    let scale = lambda[0].max(f64::MIN_POSITIVE);
    let invertible = lambda[2] > 1e-14 * scale;
    let matrix = invertible.then(|| {
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                (0..3)
                    .map(|k| directions[k][i] * directions[k][j] / lambda[k])
                    .sum()
            })
        })
    });
    let axis_aligned_coefficients = matrix.map(|m: [[f64; 3]; 3]| [m[0][0], m[1][1], m[2][2]]);
    let condition_number = if invertible {
        semi_axes[0] / semi_axes[2]
    } else {
        f64::INFINITY
    };
    Ok(Ellipsoid {
        matrix,
        semi_axes,
        directions,
        axis_aligned_coefficients,
        condition_number,
    })
}

/// Manipulability of the Jacobian `jacobian` (columns (v, ω) in SI) scaled by the joint-velocity
/// limits `qd_max` (eq. 24: J̃ = J R, R = diag(q̇_max)). With `LengthUnit::Millimetre` the linear
/// rows are in mm and prismatic joint variables (and their `qd_max`) are read in mm.
pub fn manipulability(
    model: &Model,
    jacobian: &[Twist],
    qd_max: &[f64],
    unit: LengthUnit,
) -> Result<Manipulability, KinematicsError> {
    let n = model.nq();
    if jacobian.len() != n {
        return Err(KinematicsError::DimensionMismatch {
            what: "jacobian columns",
            expected: n,
            got: jacobian.len(),
        });
    }
    model.check_joint_vector("qd_max", qd_max)?;
    if let Some((index, &value)) = qd_max.iter().enumerate().find(|(_, v)| !(**v > 0.0)) {
        return Err(KinematicsError::InvalidDescription {
            key: format!("qd_max[{index}]"),
            value: format!("{value:?}"),
            problem: "velocity limits must be > 0".into(),
        });
    }
    let k = unit.per_metre();
    let scaled: Vec<[f64; 6]> = jacobian
        .iter()
        .zip(qd_max)
        .zip(&model.joints)
        .map(|((c, &r), j)| {
            // A prismatic variable in the chosen unit moves 1/k as far per unit.
            let q_scale = if j.motion.kind() == JointKind::Prismatic {
                1.0 / k
            } else {
                1.0
            };
            let v = c.to_vec6().0;
            std::array::from_fn(|row| v[row] * r * q_scale * if row < 3 { k } else { 1.0 })
        })
        .collect();
    let rows = Mat::<f64>::from_fn(6, n, |r, c| scaled[c][r]);
    let sv = rows
        .singular_values()
        .map_err(|_| KinematicsError::InvalidDescription {
            key: "jacobian".into(),
            value: "(not finite)".into(),
            problem: "the SVD of the scaled Jacobian failed".into(),
        })?;
    let rank_count = sv.len().min(6);
    let smax = sv.first().copied().unwrap_or(0.0);
    let smin = if n >= 6 {
        sv.get(5).copied().unwrap_or(0.0)
    } else {
        0.0
    };
    let condition_number = if smin > 0.0 {
        smax / smin
    } else {
        f64::INFINITY
    };
    let yoshikawa = if n >= 6 {
        sv[..rank_count].iter().product()
    } else {
        0.0
    };
    Ok(Manipulability {
        singular_values: sv[..rank_count].to_vec(),
        yoshikawa,
        condition_number,
        inverse_condition_number: if smax > 0.0 { smin / smax } else { 0.0 },
        translational: block_ellipsoid(&rows, 0)?,
        rotational: block_ellipsoid(&rows, 3)?,
        scaled_jacobian: (0..6)
            .map(|r| (0..n).map(|c| rows[(r, c)]).collect())
            .collect(),
    })
}
