//! Experiment `singularity` (SPEC E4, §2.4): every row of the dissertation's Table 2
//! instantiated and tested by SVD, the corrected singular set S1 ∪ S2 checked on random and
//! constructed configurations, and σ_min near each branch (figures).

use crate::figures::{Series, line_plot};
use crate::output::write_atomic;
use crate::reproduce::{Claim, Config, Erratum, Error, Outcome, verdict};
use modex_kinematics::analysis::singularity::{
    RANK_TOLERANCE, SingularBranch, rank, seven_dof_singular_branch, singular_values,
};
use modex_kinematics::{Model, jacobian_space};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, FRAC_PI_4, PI};
use std::fmt::Write as _;
use std::path::Path;

/// Seed of the random configurations.
pub const SEED: u64 = 0;
/// Random in-limit configurations tested against S1 ∪ S2.
pub const RANDOM_STATES: usize = 1000;
/// Values substituted for the table's "≠" entries (SPEC E4).
pub const NOT_EQUAL_VALUES: [f64; 2] = [FRAC_PI_3, 0.3];
/// Values of the angles a row leaves blank: θ₂, θ₃, θ₅, θ₆ (generic, none on S1 ∪ S2).
const FREE: [f64; 4] = [0.2, 0.35, 0.4, 0.3];

/// The table's lengths A = L₁+L₂+L₃+θ₁ and B = L₄+L₅+L₆+θ₄ (as printed, inconsistent with
/// the FK grouping), with L₆.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PrintedLengths {
    /// A (m).
    #[serde(rename = "A")]
    pub a: f64,
    /// B (m).
    #[serde(rename = "B")]
    pub b: f64,
    /// L₆ (m).
    #[serde(rename = "L6")]
    pub l6: f64,
}

/// One entry of Table 2: a value, a "≠" condition (substituted), or blank.
#[derive(Clone, Copy)]
enum Entry {
    Is(f64),
    Not,
    Blank,
}

/// A row of Table 2 for the integer n and the sign of "±": entries for θ₂, θ₃, θ₅, θ₆, each an
/// angle, or `Err` with why the printed expression has no value.
type Row = fn(f64, f64, PrintedLengths) -> [Result<Entry, String>; 4];

fn acos_entry(x: f64, what: &str) -> Result<Entry, String> {
    if (-1.0..=1.0).contains(&x) {
        Ok(Entry::Is(x.acos()))
    } else {
        Err(format!("{what}: arccos of {x:.6} is undefined"))
    }
}

/// Table 2 of the dissertation, verbatim (n integer; "±" as `sign`).
const TABLE2: [(&str, Row); 12] = [
    ("θ2=(2n±1)π/4, θ3=2nπ, θ6=(2n±1)π/2", |n, s, _| {
        [
            Ok(Entry::Is((2.0 * n + s) * FRAC_PI_4)),
            Ok(Entry::Is(2.0 * n * PI)),
            Ok(Entry::Blank),
            Ok(Entry::Is((2.0 * n + s) * FRAC_PI_2)),
        ]
    }),
    ("θ2=(2n±1)π/4, θ3=2nπ, θ5=(4n−1)π/4", |n, s, _| {
        [
            Ok(Entry::Is((2.0 * n + s) * FRAC_PI_4)),
            Ok(Entry::Is(2.0 * n * PI)),
            Ok(Entry::Is((4.0 * n - 1.0) * FRAC_PI_4)),
            Ok(Entry::Blank),
        ]
    }),
    (
        "θ2=(2n±1)π/4, θ3=2nπ, θ5≠(2n−1)π/2, θ6=L6/(3B)",
        |n, s, l| {
            [
                Ok(Entry::Is((2.0 * n + s) * FRAC_PI_4)),
                Ok(Entry::Is(2.0 * n * PI)),
                Ok(Entry::Not),
                Ok(Entry::Is(l.l6 / (3.0 * l.b))),
            ]
        },
    ),
    (
        "θ2=(2n±1)π/4, θ3=(2n−1)π, θ5=(2n−1)π, θ6=(2n−1)π",
        |n, s, _| {
            let odd = (2.0 * n - 1.0) * PI;
            [
                Ok(Entry::Is((2.0 * n + s) * FRAC_PI_4)),
                Ok(Entry::Is(odd)),
                Ok(Entry::Is(odd)),
                Ok(Entry::Is(odd)),
            ]
        },
    ),
    (
        "θ2=(2n±1)π/4, θ3=(2n−1)π, θ5=atan[B/(A+B)], θ6=acos[−2BL6/(AA+AB+2BB)]",
        |n, s, l| {
            [
                Ok(Entry::Is((2.0 * n + s) * FRAC_PI_4)),
                Ok(Entry::Is((2.0 * n - 1.0) * PI)),
                Ok(Entry::Is((l.b / (l.a + l.b)).atan())),
                acos_entry(
                    -2.0 * l.b * l.l6 / (l.a * l.a + l.a * l.b + 2.0 * l.b * l.b),
                    "θ6",
                ),
            ]
        },
    ),
    ("θ2≠nπ/2, θ3=(2n−1)π, θ5=(2n−1)π", |n, _, _| {
        [
            Ok(Entry::Not),
            Ok(Entry::Is((2.0 * n - 1.0) * PI)),
            Ok(Entry::Is((2.0 * n - 1.0) * PI)),
            Ok(Entry::Blank),
        ]
    }),
    (
        "θ2=(2n−1)π, θ3=2nπ, θ5=(2n−1)π, θ6=acos[L6/(c3A−c3−B)]",
        |n, _, l| {
            let c3 = (2.0 * n * PI).cos();
            [
                Ok(Entry::Is((2.0 * n - 1.0) * PI)),
                Ok(Entry::Is(2.0 * n * PI)),
                Ok(Entry::Is((2.0 * n - 1.0) * PI)),
                acos_entry(l.l6 / (c3 * l.a - c3 - l.b), "θ6"),
            ]
        },
    ),
    ("θ2=(2n−1)π, θ3=(2n−1)π", |n, _, _| {
        [
            Ok(Entry::Is((2.0 * n - 1.0) * PI)),
            Ok(Entry::Is((2.0 * n - 1.0) * PI)),
            Ok(Entry::Blank),
            Ok(Entry::Blank),
        ]
    }),
    ("θ2=nπ, θ3=(2n−1)π, θ5=(2n−1)π", |n, _, _| {
        [
            Ok(Entry::Is(n * PI)),
            Ok(Entry::Is((2.0 * n - 1.0) * PI)),
            Ok(Entry::Is((2.0 * n - 1.0) * PI)),
            Ok(Entry::Blank),
        ]
    }),
    (
        "θ2=nπ, θ3≠nπ/2, θ5=(2n−1)π, θ6=(2n−1)π",
        |n, _, _| {
            [
                Ok(Entry::Is(n * PI)),
                Ok(Entry::Not),
                Ok(Entry::Is((2.0 * n - 1.0) * PI)),
                Ok(Entry::Is((2.0 * n - 1.0) * PI)),
            ]
        },
    ),
    (
        "θ2=2nπ, θ3=(2n+1)π/2, θ5≠nπ/2, θ6≠nπ",
        |n, _, _| {
            [
                Ok(Entry::Is(2.0 * n * PI)),
                Ok(Entry::Is((2.0 * n + 1.0) * FRAC_PI_2)),
                Ok(Entry::Not),
                Ok(Entry::Not),
            ]
        },
    ),
    (
        "θ2=2nπ, θ3=(2n−1)π/2, θ5=nπ, θ6≠nπ",
        |n, _, _| {
            [
                Ok(Entry::Is(2.0 * n * PI)),
                Ok(Entry::Is((2.0 * n - 1.0) * FRAC_PI_2)),
                Ok(Entry::Is(n * PI)),
                Ok(Entry::Not),
            ]
        },
    ),
];

/// Rows whose conditions fix θ₂ (SPEC D2.6 (a): rows 1–5 and 7–12; row 6 only excludes values)
/// — spurious: rank does not depend on θ₂.
fn names_theta2(row: usize) -> bool {
    !TABLE2[row].0.starts_with("θ2≠")
}

/// Whether a row uses "±" (then both signs are instantiated).
fn has_sign(row: usize) -> bool {
    TABLE2[row].0.contains('±')
}

/// E4's result: every Table 2 row instantiated and tested by SVD, and the corrected singular
/// set S1 ∪ S2 checked on random and constructed configurations.
#[derive(Clone, Debug, Serialize)]
pub struct SingularityTable {
    /// One erratum (D2.6) per Table 2 row, with the numbers that show it.
    pub errata: Vec<Erratum>,
    /// The seed of the random configurations.
    pub seed: u64,
    /// Random in-limit configurations tested against S1 ∪ S2.
    pub random_states: usize,
    /// Relative rank tolerance on σ_min/σ_max.
    pub rank_tolerance: f64,
    /// Values substituted for the table's "≠" entries.
    pub not_equal_values: [f64; 2],
    /// Values of the angles a row leaves blank.
    pub free_values: FreeValues,
    /// A, B and L₆ as the table uses them.
    pub printed_lengths: PrintedLengths,
    /// Per Table 2 row: its instances, how many are singular, and why.
    pub table2: Vec<Table2Row>,
    /// Instances whose printed expression has no value.
    pub table2_undefined: Vec<UndefinedEntry>,
    /// Instances whose rank disagrees with membership of S1 ∪ S2.
    pub table2_unexplained_instances: usize,
    /// Random states that have rank 5 once θ₃ is set to 0 (S1).
    pub s1_rank5_states: usize,
    /// The smallest σ_min over the random states with |θ₃| ≥ 0.05 (SI).
    pub smallest_sigma_min_off_s1: f64,
    /// The constructed S2 configuration.
    pub s2_instance: S2Instance,
    /// σ_min/σ_max at home (q = 0).
    pub home_sigma_ratio: f64,
    /// (θ₃, σ_min/θ₃) at θ₅ = 0.4, θ₆ = 0.3: the linear growth of σ_min near S1.
    pub sigma_min_over_theta3: Vec<(f64, f64)>,
    /// The claims.
    pub claims: Vec<Claim>,
    /// Every instance tested, for `table2_instances.csv` (not in the summary).
    #[serde(skip)]
    pub instances: Vec<Table2Instance>,
    /// (θ₃ in deg, σ_min) across S1, for its figure (not in the summary).
    #[serde(skip)]
    pub across_s1: Vec<(f64, f64)>,
    /// (θ₆ in deg, σ_min/σ_max) across S2, for its figure (not in the summary).
    #[serde(skip)]
    pub across_s2: Vec<(f64, f64)>,
}

/// The blank angles' values (rad).
#[derive(Clone, Debug, Serialize)]
pub struct FreeValues {
    /// θ₂.
    pub theta2: f64,
    /// θ₃.
    pub theta3: f64,
    /// θ₅.
    pub theta5: f64,
    /// θ₆.
    pub theta6: f64,
}

/// What the SVD says of a row's instances.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum RowFinding {
    /// Every instance is singular.
    #[serde(rename = "singular")]
    Singular,
    /// No instance is singular.
    #[serde(rename = "not singular")]
    NotSingular,
    /// Some are, some are not (or the row has no instance).
    #[serde(rename = "singular for some instances only")]
    Partly,
}

impl RowFinding {
    /// The words written to the summary and report.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            RowFinding::Singular => "singular",
            RowFinding::NotSingular => "not singular",
            RowFinding::Partly => "singular for some instances only",
        }
    }
}

/// One row of Table 2 and what its instances show.
#[derive(Clone, Debug, Serialize)]
pub struct Table2Row {
    /// Its number (1-based).
    pub row: usize,
    /// The printed conditions.
    pub conditions: &'static str,
    /// Instances tested.
    pub instances: usize,
    /// Of which singular (rank < 6).
    pub singular: usize,
    /// The S1 ∪ S2 branches the instances lie on ("none" off the set).
    pub branches: Vec<&'static str>,
    /// Instances within the joint limits.
    pub within_limits: usize,
    /// Singular, not singular, or partly.
    pub verdict: RowFinding,
    /// The smallest σ_min over its instances (SI).
    pub smallest_sigma_min: f64,
    /// Which of SPEC D2.6 (a)–(e) apply.
    pub reasons: Vec<&'static str>,
    /// Why printed expressions of this row have no value.
    pub undefined: Vec<String>,
}

/// An instance whose printed expression has no value.
#[derive(Clone, Debug, Serialize)]
pub struct UndefinedEntry {
    /// The row (1-based).
    pub row: usize,
    /// The integer n.
    pub n: i32,
    /// The sign of "±".
    pub sign: f64,
    /// Why.
    pub reason: String,
}

/// The constructed S2 configuration (θ₃ = 0.5, θ₅ = 0, cos θ₆ = −l₆/B).
#[derive(Clone, Debug, Serialize)]
pub struct S2Instance {
    /// The configuration.
    pub q: [f64; 7],
    /// Its σ_min/σ_max.
    pub sigma_ratio: f64,
}

/// One instantiation of a Table 2 row.
#[derive(Clone, Debug)]
pub struct Table2Instance {
    /// The row (0-based).
    pub row: usize,
    /// The integer n.
    pub n: i32,
    /// The sign of "±".
    pub sign: f64,
    /// The value substituted for "≠".
    pub not_equal: f64,
    /// The configuration.
    pub q: [f64; 7],
    /// σ_min of J_s (SI).
    pub sigma_min: f64,
    /// σ_min/σ_max.
    pub sigma_ratio: f64,
    /// rank J_s.
    pub rank: usize,
    /// The branch of S1 ∪ S2 it lies on.
    pub branch: Option<SingularBranch>,
    /// Whether it is within the joint limits.
    pub within_limits: bool,
}

fn sigmas(model: &Model, data: &mut modex_kinematics::Data, q: &[f64]) -> Result<Vec<f64>, Error> {
    let j = jacobian_space(model, data, q)?;
    Ok(singular_values(j)?)
}

fn segment_lengths(model: &Model) -> Result<[f64; 7], Error> {
    let l: Vec<f64> = model.joints.iter().map(|j| j.length).collect();
    l.try_into().map_err(|_| {
        Error::Input(format!(
            "the singularity experiment needs the 7-DOF robot; `{}` has {} joints",
            model.name,
            model.nq()
        ))
    })
}

fn branch_name(b: Option<SingularBranch>) -> &'static str {
    match b {
        Some(SingularBranch::FirstPitchStraight) => "S1 (sin θ3 = 0)",
        Some(SingularBranch::WristAligned) => "S2 (sin θ5 = 0, cos θ6 = −l6/B)",
        None => "none",
    }
}

/// A list as compact JSON (`["a","b"]`), the form the errata's evidence has always used.
fn json_list(items: &[&str]) -> String {
    serde_json::to_string(items).unwrap_or_default()
}

/// Runs E4 on the configuration's 7-DOF robot.
pub fn run(config: &Config) -> Result<SingularityTable, Error> {
    let model = &config.robot;
    let random_states = config.budget.pick(RANDOM_STATES, 100);
    let l = segment_lengths(model)?;
    let mut data = model.create_data();
    let printed = PrintedLengths {
        a: l[0] + l[1] + l[2],
        b: l[3] + l[4] + l[5],
        l6: l[5],
    };
    let (lower, upper) = model.position_limits();
    let inside = |q: &[f64; 7]| {
        q.iter()
            .zip(lower.iter().zip(&upper))
            .all(|(x, (lo, hi))| *lo - 1e-12 <= *x && *x <= *hi + 1e-12)
    };

    // Table 2, every row for n ∈ {0, 1}, both signs where the row has "±", both "≠" values.
    let mut instances = Vec::new();
    let mut undefined = Vec::new();
    for (row, (_, entries)) in TABLE2.iter().enumerate() {
        let signs: &[f64] = if has_sign(row) { &[1.0, -1.0] } else { &[1.0] };
        for n in [0, 1] {
            for &sign in signs {
                let e = entries(f64::from(n), sign, printed);
                let uses_not = e.iter().any(|x| matches!(x, Ok(Entry::Not)));
                let variants: &[f64] = if uses_not {
                    &NOT_EQUAL_VALUES
                } else {
                    &NOT_EQUAL_VALUES[..1]
                };
                for &not_equal in variants {
                    let mut angles = [0.0; 4];
                    let mut why = None;
                    for (k, entry) in e.iter().enumerate() {
                        angles[k] = match entry {
                            Ok(Entry::Is(v)) => *v,
                            Ok(Entry::Not) => not_equal,
                            Ok(Entry::Blank) => FREE[k],
                            Err(w) => {
                                why = Some(w.clone());
                                f64::NAN
                            }
                        };
                    }
                    if let Some(w) = why {
                        undefined.push(UndefinedEntry {
                            row: row + 1,
                            n,
                            sign,
                            reason: w,
                        });
                        continue;
                    }
                    let q = [0.0, angles[0], angles[1], 0.0, angles[2], angles[3], 0.0];
                    let s = sigmas(model, &mut data, &q)?;
                    let jac = jacobian_space(model, &mut data, &q)?;
                    instances.push(Table2Instance {
                        row,
                        n,
                        sign,
                        not_equal,
                        q,
                        sigma_min: s[5],
                        sigma_ratio: s[5] / s[0],
                        rank: rank(jac, RANK_TOLERANCE)?,
                        branch: seven_dof_singular_branch(&l, &q, 1e-9),
                        within_limits: inside(&q),
                    });
                }
            }
        }
    }

    // Per row: is it singular, and is that explained by S1 ∪ S2?
    let mut rows = Vec::new();
    let mut unexplained = 0;
    for (row, (text, _)) in TABLE2.iter().enumerate() {
        let mine: Vec<&Table2Instance> = instances.iter().filter(|i| i.row == row).collect();
        let singular = mine.iter().filter(|i| i.rank < 6).count();
        let explained = mine
            .iter()
            .filter(|i| (i.rank < 6) == i.branch.is_some())
            .count();
        unexplained += mine.len() - explained;
        let branches: Vec<&'static str> = {
            let mut b: Vec<&str> = mine.iter().map(|i| branch_name(i.branch)).collect();
            b.sort_unstable();
            b.dedup();
            b
        };
        let in_limits = mine.iter().filter(|i| i.within_limits).count();
        let smallest = mine
            .iter()
            .map(|i| i.sigma_min)
            .fold(f64::INFINITY, f64::min);
        let mut reasons = Vec::new();
        if names_theta2(row) {
            reasons.push("(a) θ2 condition spurious");
        }
        if text.contains('B') {
            reasons.push("(b)/(c) uses the printed A, B");
        }
        let finding = if singular == mine.len() && !mine.is_empty() {
            if branches.iter().all(|b| b.starts_with("S1")) {
                reasons.push("(d) singular only because θ3 = nπ (S1)");
            }
            RowFinding::Singular
        } else if singular == 0 {
            reasons.push("(e) not singular");
            RowFinding::NotSingular
        } else {
            RowFinding::Partly
        };
        rows.push(Table2Row {
            row: row + 1,
            conditions: text,
            instances: mine.len(),
            singular,
            branches,
            within_limits: in_limits,
            verdict: finding,
            smallest_sigma_min: smallest,
            reasons,
            undefined: undefined
                .iter()
                .filter(|u| u.row == row + 1)
                .map(|u| u.reason.clone())
                .collect(),
        });
    }

    // The corrected set on random in-limit states (seeded), and the constructed instances.
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let mut s1_rank5 = 0;
    let mut smallest_off_s1 = f64::INFINITY;
    let mut off_set_singular = 0;
    for _ in 0..random_states {
        let u: Vec<f64> = (0..7).map(|_| rng.random::<f64>()).collect();
        let mut q = model.configuration_from_unit(&u);
        let mut straight = q.clone();
        straight[2] = 0.0;
        let jac = jacobian_space(model, &mut data, &straight)?;
        if rank(jac, RANK_TOLERANCE)? == 5 {
            s1_rank5 += 1;
        }
        if q[2].abs() < 0.05 {
            q[2] = 0.05_f64.copysign(q[2]);
        }
        let s = sigmas(model, &mut data, &q)?;
        smallest_off_s1 = smallest_off_s1.min(s[5]);
        if s[5] <= RANK_TOLERANCE * s[0] {
            off_set_singular += 1;
        }
    }
    let b = l[2] + l[3] + l[4];
    let s2_q = [0.0, 0.0, 0.5, 0.0, 0.0, (-l[5] / b).acos(), 0.0];
    let s2 = sigmas(model, &mut data, &s2_q)?;
    let home = sigmas(model, &mut data, &[0.0; 7])?;
    let slope: Vec<(f64, f64)> = [0.01, 0.025, 0.05, 0.1]
        .iter()
        .map(|&t3| {
            sigmas(model, &mut data, &[0.0, 0.0, t3, 0.0, 0.4, 0.3, 0.0]).map(|s| (t3, s[5] / t3))
        })
        .collect::<Result<_, _>>()?;

    // σ_min across each branch, for the figures.
    let across_s1: Vec<(f64, f64)> = (-100..=100)
        .map(|k| {
            let t3 = f64::from(k) * FRAC_PI_4 / 100.0;
            sigmas(model, &mut data, &[0.0, 0.0, t3, 0.0, 0.4, 0.3, 0.0])
                .map(|s| (t3.to_degrees(), s[5]))
        })
        .collect::<Result<_, _>>()?;
    let across_s2: Vec<(f64, f64)> = (0..=360)
        .map(|k| {
            let t6 = f64::from(k) * PI / 360.0;
            sigmas(model, &mut data, &[0.0, 0.0, 0.5, 0.0, 0.0, t6, 0.0])
                .map(|s| (t6.to_degrees(), s[5] / s[0]))
        })
        .collect::<Result<_, _>>()?;

    let row = |k: usize| {
        instances
            .iter()
            .find(|i| i.row == k && i.not_equal == FRAC_PI_3 && i.n == 0)
    };
    let row11 = row(10).map_or(f64::NAN, |i| i.sigma_min);
    let row12 = row(11).map_or(f64::NAN, |i| i.sigma_min);
    let table_singular_rows = rows
        .iter()
        .filter(|r| r.verdict == RowFinding::Singular)
        .count();
    let home_singular = home[5] <= RANK_TOLERANCE * home[0];
    let claims = vec![
        Claim::new(
            "E4-table2",
            "Table 2 lists the analytical conditions of the kinematic singularities",
            // Every instance of every row must be singular, with a value, and explained.
            verdict::reproduced_if(
                table_singular_rows == rows.len() && undefined.is_empty() && unexplained == 0,
            ),
            format!(
                "{} instances of the 12 rows (n ∈ {{0,1}}, both signs, ≠ → π/3 and 0.3): {table_singular_rows} rows singular, all only through θ3 = nπ (S1); rows 11 and 12 are not singular (σ_min = {row11:.3} and {row12:.3} SI); the θ2 conditions are spurious (rank does not depend on θ2); {} printed expressions have no value; {unexplained} instances disagree with S1 ∪ S2",
                instances.len(),
                undefined.len()
            ),
        ),
        Claim::new(
            "E4-eq23",
            "a configuration is singular iff rank(JJᵀ) = rank J < 6 (eq. 23)",
            verdict::reproduced_if(s1_rank5 == random_states && off_set_singular == 0),
            format!(
                "true but trivially so; the complete set is S1 ∪ S2: θ3 = 0 gives rank 5 in {s1_rank5}/{random_states} random states; off S1 (|θ3| ≥ 0.05) the smallest σ_min is {smallest_off_s1:.4} ({off_set_singular} singular); the S2 instance has σ_min/σ_max = {:.1e} (outside the ±45° limits)",
                s2[5] / s2[0]
            ),
        ),
        Claim::new(
            "E4-home",
            "the case-study start pose (home) is a regular configuration (implicit in eqs. 17–19)",
            verdict::reproduced_if(!home_singular),
            format!(
                "home is on S1: σ_min/σ_max = {:.1e}, rank {}; the IK must be damped there",
                home[5] / home[0],
                if home_singular { 5 } else { 6 }
            ),
        ),
    ];
    let errata = rows
        .iter()
        .map(|r| Erratum {
            id: "D2.6".into(),
            equation: format!("Table 2 row {}", r.row),
            printed: r.conditions.into(),
            corrected: "singular iff sin θ3 = 0 (S1) or sin θ5 = 0 and cos θ6 = −l6/B (S2)".into(),
            evidence: format!(
                "{}: {} of {} instances singular (branches {}), smallest σ_min {:.3e}; {}",
                r.verdict.as_str(),
                r.singular,
                r.instances,
                json_list(&r.branches),
                r.smallest_sigma_min,
                json_list(&r.reasons)
            ),
        })
        .collect();
    Ok(SingularityTable {
        errata,
        seed: SEED,
        random_states,
        rank_tolerance: RANK_TOLERANCE,
        not_equal_values: NOT_EQUAL_VALUES,
        free_values: FreeValues {
            theta2: FREE[0],
            theta3: FREE[1],
            theta5: FREE[2],
            theta6: FREE[3],
        },
        printed_lengths: printed,
        table2: rows,
        table2_undefined: undefined,
        table2_unexplained_instances: unexplained,
        s1_rank5_states: s1_rank5,
        smallest_sigma_min_off_s1: smallest_off_s1,
        s2_instance: S2Instance {
            q: s2_q,
            sigma_ratio: s2[5] / s2[0],
        },
        home_sigma_ratio: home[5] / home[0],
        sigma_min_over_theta3: slope,
        claims,
        instances,
        across_s1,
        across_s2,
    })
}

impl Outcome for SingularityTable {
    const NAME: &'static str = "singularity";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        write_atomic(&dir.join("table2_instances.csv"), self.csv().as_bytes())?;
        line_plot(
            &dir.join("fig_singular_s1.svg"),
            "S1: σ_min(J_s) across θ3 = 0 (θ5 = 0.4, θ6 = 0.3 rad)",
            "θ3 (deg)",
            "σ_min (SI)",
            &[Series {
                label: "σ_min".into(),
                points: self.across_s1.clone(),
            }],
        )?;
        line_plot(
            &dir.join("fig_singular_s2.svg"),
            &format!(
                "S2: σ_min/σ_max at θ3 = 0.5, θ5 = 0 (zero at θ6 = acos(−l6/B) = {:.1}°, limit ±45°)",
                self.s2_instance.q[5].to_degrees()
            ),
            "θ6 (deg)",
            "σ_min / σ_max",
            &[Series {
                label: "σ_min/σ_max".into(),
                points: self.across_s2.clone(),
            }],
        )?;
        write_atomic(&dir.join("report.md"), self.report().as_bytes())
    }
}

impl SingularityTable {
    /// `table2_instances.csv`: every instance with its angles, σ and branch.
    fn csv(&self) -> String {
        let mut csv = String::from(
            "row,n,sign,not_equal_value,theta2,theta3,theta5,theta6,sigma_min,sigma_min_over_max,rank,singular,branch,within_limits\n",
        );
        for i in &self.instances {
            let _ = writeln!(
                csv,
                "{},{},{},{},{:.17e},{:.17e},{:.17e},{:.17e},{:.6e},{:.6e},{},{},{},{}",
                i.row + 1,
                i.n,
                i.sign,
                i.not_equal,
                i.q[1],
                i.q[2],
                i.q[4],
                i.q[5],
                i.sigma_min,
                i.sigma_ratio,
                i.rank,
                i.rank < 6,
                branch_name(i.branch),
                i.within_limits
            );
        }
        csv
    }

    /// `report.md`.
    fn report(&self) -> String {
        let mut report = String::from(
            "# E4 — singularities (eq. 23, Table 2)\n\nEvery row of Table 2 instantiated (n ∈ {0, 1}; both signs of ±; \"≠\" replaced by π/3 and 0.3; blank angles θ2, θ3, θ5, θ6 = 0.2, 0.35, 0.4, 0.3 rad; q1 = q4 = θ7 = 0; A, B as printed) and tested by the SVD of J_s (SI units, rank tolerance 1e-9·σ_max). Instance data: `table2_instances.csv`.\n\n",
        );
        report.push_str(
            "| row | Table 2 conditions | instances | singular | explained by | within limits | verdict |\n|---|---|---|---|---|---|---|\n",
        );
        for r in &self.table2 {
            let _ = writeln!(
                report,
                "| {} | {} | {} | {} | {} | {} | {}{}; σ_min ≥ {:.3e} |",
                r.row,
                r.conditions,
                r.instances,
                r.singular,
                r.branches.join(", "),
                r.within_limits,
                r.verdict.as_str(),
                if r.reasons.is_empty() {
                    String::new()
                } else {
                    format!(" — {}", r.reasons.join("; "))
                },
                r.smallest_sigma_min
            );
        }
        let _ = writeln!(
            report,
            "\nThe corrected singular set (SPEC §2.4) is S1 ∪ S2: S1 = {{sin θ3 = 0}}, S2 = {{sin θ5 = 0, cos θ6 = −l6/B}}; within the ±45° limits only S1 is reachable. Figures: `fig_singular_s1.svg`, `fig_singular_s2.svg`."
        );
        report
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{Budget, Verdict};

    /// E4 on the quick budget against SPEC §4 checks 11 and 12 and the E4 references: θ₃ = 0
    /// gives rank 5, off S1 σ_min > 1e-3, σ_min/θ₃ within ±10 % of 0.134, the S2 instance below
    /// 1e-12, home singular, rows 1–9 singular only through S1 and rows 10–12 not singular
    /// (rows 11 and 12 with σ_min > 0.05); every verdict follows from those numbers.
    #[test]
    fn e4_refutes_table2_and_finds_s1_and_s2() {
        let r = run(&Config::new(Budget::Quick).unwrap()).unwrap();
        assert_eq!(r.s1_rank5_states, r.random_states);
        assert!(
            r.smallest_sigma_min_off_s1 > 1e-3,
            "{}",
            r.smallest_sigma_min_off_s1
        );
        for &(t3, ratio) in &r.sigma_min_over_theta3 {
            assert!((ratio / 0.134 - 1.0).abs() <= 0.1, "θ3 = {t3}: {ratio}");
        }
        assert!(r.s2_instance.sigma_ratio < 1e-12);
        assert!(r.home_sigma_ratio <= r.rank_tolerance);
        assert_eq!(r.table2.len(), 12);
        for row in &r.table2 {
            let want = if row.row <= 9 {
                RowFinding::Singular
            } else {
                RowFinding::NotSingular
            };
            assert_eq!(row.verdict, want, "row {}", row.row);
            if row.row <= 9 {
                assert_eq!(row.branches, ["S1 (sin θ3 = 0)"], "row {}", row.row);
            }
        }
        // Rows 11 and 12 at θ5 = θ6 = π/3 and θ5 = 0, θ6 = π/3 (SPEC: 0.115 and 0.076).
        for (row, want) in [(10, 0.115), (11, 0.076)] {
            let i = r
                .instances
                .iter()
                .find(|i| i.row == row && i.n == 0 && i.not_equal == FRAC_PI_3)
                .unwrap();
            assert!(
                i.sigma_min > 0.05 && (i.sigma_min - want).abs() < 5e-4,
                "{}",
                i.sigma_min
            );
            assert_eq!(i.rank, 6);
        }
        assert_eq!(r.table2_unexplained_instances, 0);
        assert!(r.table2_undefined.is_empty());
        let claim = |id: &str| r.claims.iter().find(|c| c.id == id).unwrap().verdict;
        // Table 2 holds only if every row is singular: rows 10–12 are not.
        let all_singular = r
            .table2
            .iter()
            .all(|row| row.verdict == RowFinding::Singular);
        assert_eq!(claim("E4-table2"), verdict::reproduced_if(all_singular));
        assert_eq!(claim("E4-table2"), Verdict::NotReproduced);
        assert_eq!(claim("E4-eq23"), Verdict::Reproduced);
        // Home is on S1, so the claim that it is regular fails.
        assert_eq!(
            claim("E4-home"),
            verdict::reproduced_if(r.home_sigma_ratio > r.rank_tolerance)
        );
        assert_eq!(claim("E4-home"), Verdict::NotReproduced);
    }
}
