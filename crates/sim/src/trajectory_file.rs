//! Joint trajectory files: CSV a user exports from their own planner or logger, read as a
//! track to view or a reference to track.
//!
//! A header row names the columns: `t_s` (s, increasing), one position column per joint —
//! `q_0` … `q_{n-1}` or the joint's name in the robot (`m1_extension`, …) — and, optionally,
//! every joint's rate `qd_j` and acceleration `qdd_j` (m/s, rad/s; m/s², rad/s²). Values are SI.
//! Other columns are ignored; blank lines are skipped.
//!
//! ```
//! use modex_sim::trajectory_file::parse_joint_trajectory;
//! let text = "t_s,q_0,q_1\n0,0,0\n0.5,0.1,0.2\n1,0.2,0.4\n";
//! let trajectory = parse_joint_trajectory(text, "path.csv", &["base", "elbow"]).unwrap();
//! let reference = trajectory.to_reference().unwrap();
//! assert_eq!(reference.period, 0.5);
//! // q̇ by central differences: (0.4 − 0) / (2 · 0.5) at the middle row.
//! assert!((reference.qd[1][1] - 0.4).abs() < 1e-15);
//! ```

use crate::error::SimError;
use crate::joint_reference::SampledJointReference;
use std::path::Path;

/// A joint trajectory as read: rows of time, positions and (when the file has them) rates
/// and accelerations.
#[derive(Clone, Debug, PartialEq)]
pub struct JointTrajectory {
    /// The file it came from (for messages).
    pub file: String,
    /// t per row (s).
    pub time: Vec<f64>,
    /// q per row.
    pub q: Vec<Vec<f64>>,
    /// q̇ per row, when the file gives `qd_j` for every joint.
    pub qd: Option<Vec<Vec<f64>>>,
    /// q̈ per row, when the file gives `qdd_j` for every joint.
    pub qdd: Option<Vec<Vec<f64>>>,
    /// The file's line of each row (1-based, the header is line 1).
    pub lines: Vec<usize>,
}

fn file_error(file: &str, line: Option<usize>, problem: impl Into<String>) -> SimError {
    SimError::TrajectoryFile {
        file: file.into(),
        line,
        problem: problem.into(),
    }
}

/// Reads a trajectory file for a robot whose joints are named `joint_names`.
pub fn read_joint_trajectory(
    path: &Path,
    joint_names: &[&str],
) -> Result<JointTrajectory, SimError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| file_error(&file, None, format!("cannot read: {e}")))?;
    parse_joint_trajectory(&text, &file, joint_names)
}

/// Parses a trajectory file's text; `file` names it in errors.
pub fn parse_joint_trajectory(
    text: &str,
    file: &str,
    joint_names: &[&str],
) -> Result<JointTrajectory, SimError> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| file_error(file, None, "empty file"))?
        .split(',')
        .map(str::trim)
        .collect();
    let find = |name: &str| header.iter().position(|h| *h == name);
    let t_col = find("t_s")
        .ok_or_else(|| file_error(file, Some(1), "the header has no time column `t_s`"))?;
    let q_cols = joint_names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            find(&format!("q_{j}"))
                .or_else(|| find(name))
                .ok_or_else(|| {
                    file_error(
                        file,
                        Some(1),
                        format!("the header has no column for joint {j} (`q_{j}` or `{name}`)"),
                    )
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    // Rates and accelerations: all joints or none, so a half-given derivative is not
    // silently mixed with differenced ones.
    let optional = |prefix: &str| -> Result<Option<Vec<usize>>, SimError> {
        let cols: Vec<Option<usize>> = (0..joint_names.len())
            .map(|j| find(&format!("{prefix}_{j}")))
            .collect();
        match cols.iter().filter(|c| c.is_some()).count() {
            0 => Ok(None),
            k if k == cols.len() => Ok(Some(cols.into_iter().flatten().collect())),
            _ => {
                let missing = cols.iter().position(Option::is_none).unwrap_or(0);
                Err(file_error(
                    file,
                    Some(1),
                    format!(
                        "the header has `{prefix}_j` for some joints but not `{prefix}_{missing}`: give every joint's or none"
                    ),
                ))
            }
        }
    };
    let (qd_cols, qdd_cols) = (optional("qd")?, optional("qdd")?);
    let n = joint_names.len();
    let mut out = JointTrajectory {
        file: file.into(),
        time: Vec::new(),
        q: Vec::new(),
        qd: qd_cols.as_ref().map(|_| Vec::new()),
        qdd: qdd_cols.as_ref().map(|_| Vec::new()),
        lines: Vec::new(),
    };
    for (i, line) in lines.enumerate() {
        let number = i + 2;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != header.len() {
            return Err(file_error(
                file,
                Some(number),
                format!("has {} fields, the header {}", fields.len(), header.len()),
            ));
        }
        let value = |c: usize| -> Result<f64, SimError> {
            fields[c].trim().parse::<f64>().map_err(|_| {
                file_error(
                    file,
                    Some(number),
                    format!("column `{}`: `{}` is not a number", header[c], fields[c]),
                )
            })
        };
        let row = |cols: &[usize]| -> Result<Vec<f64>, SimError> {
            cols.iter().map(|&c| value(c)).collect()
        };
        out.time.push(value(t_col)?);
        out.q.push(row(&q_cols)?);
        if let (Some(cols), Some(rows)) = (&qd_cols, &mut out.qd) {
            rows.push(row(cols)?);
        }
        if let (Some(cols), Some(rows)) = (&qdd_cols, &mut out.qdd) {
            rows.push(row(cols)?);
        }
        out.lines.push(number);
    }
    debug_assert!(out.q.iter().all(|r| r.len() == n));
    Ok(out)
}

impl JointTrajectory {
    /// Rows read.
    #[must_use]
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether the file had no rows.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The trajectory as a reference to track: the rows must start at t = 0 and be evenly
    /// spaced (each step within 10⁻⁶ of the mean period), every value finite, at least
    /// three rows. Rates and accelerations the file does not give are central differences
    /// (second-order one-sided at the ends).
    pub fn to_reference(&self) -> Result<SampledJointReference, SimError> {
        let rows = self.len();
        if rows < 3 {
            return Err(file_error(
                &self.file,
                None,
                format!("{rows} rows: a reference needs at least 3 (rates are differenced)"),
            ));
        }
        for (k, (t, q)) in self.time.iter().zip(&self.q).enumerate() {
            let bad = std::iter::once(t)
                .chain(q)
                .chain(self.qd.iter().flat_map(|r| &r[k]))
                .chain(self.qdd.iter().flat_map(|r| &r[k]))
                .find(|v| !v.is_finite());
            if let Some(v) = bad {
                return Err(file_error(
                    &self.file,
                    Some(self.lines[k]),
                    format!("{v} is not finite: a reference must be"),
                ));
            }
        }
        if self.time[0] != 0.0 {
            return Err(file_error(
                &self.file,
                Some(self.lines[0]),
                format!("t_s = {:?}: a reference starts at t = 0", self.time[0]),
            ));
        }
        let period = self.time[rows - 1] / (rows - 1) as f64;
        for k in 1..rows {
            let dt = self.time[k] - self.time[k - 1];
            if !(dt > 0.0) || (dt - period).abs() > 1e-6 * period {
                return Err(file_error(
                    &self.file,
                    Some(self.lines[k]),
                    format!(
                        "t_s = {:?}: the step {dt:?} s differs from the mean period {period:?} s; a reference is evenly sampled",
                        self.time[k]
                    ),
                ));
            }
        }
        let qd = match &self.qd {
            Some(r) => r.clone(),
            None => differentiate(&self.q, period),
        };
        let qdd = match &self.qdd {
            Some(r) => r.clone(),
            None => differentiate(&qd, period),
        };
        SampledJointReference::new(period, self.q.clone(), qd, qdd)
    }
}

/// Row-wise derivative of evenly sampled rows: central differences inside, second-order
/// one-sided differences at the ends (≥ 3 rows).
fn differentiate(rows: &[Vec<f64>], h: f64) -> Vec<Vec<f64>> {
    let last = rows.len() - 1;
    (0..=last)
        .map(|k| {
            (0..rows[k].len())
                .map(|j| {
                    let x = |i: usize| rows[i][j];
                    if k == 0 {
                        (-3.0 * x(0) + 4.0 * x(1) - x(2)) / (2.0 * h)
                    } else if k == last {
                        (3.0 * x(last) - 4.0 * x(last - 1) + x(last - 2)) / (2.0 * h)
                    } else {
                        (x(k + 1) - x(k - 1)) / (2.0 * h)
                    }
                })
                .collect()
        })
        .collect()
}
