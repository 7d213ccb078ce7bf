//! Experiment `singularity` (SPEC E4, §2.4): every row of the dissertation's Table 2
//! instantiated and tested by SVD, the corrected singular set S1 ∪ S2 checked on random and
//! constructed configurations, and σ_min near each branch (figures).

use crate::figures::{Series, line_plot};
use crate::output::{write_atomic, write_json};
use crate::reproduce::{Budget, Claim, Experiment, verdict};
use modex_kinematics::analysis::singularity::{
    RANK_TOLERANCE, SingularBranch, rank, seven_dof_singular_branch, singular_values,
};
use modex_kinematics::{Model, jacobian_space};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;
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
#[derive(Clone, Copy)]
struct PrintedLengths {
    a: f64,
    b: f64,
    l6: f64,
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

struct Instance {
    row: usize,
    n: i32,
    sign: f64,
    not_equal: f64,
    q: [f64; 7],
    sigma_min: f64,
    sigma_ratio: f64,
    rank: usize,
    branch: Option<SingularBranch>,
    within_limits: bool,
}

fn sigmas(model: &Model, data: &mut modex_kinematics::Data, q: &[f64]) -> Result<Vec<f64>, String> {
    let j = jacobian_space(model, data, q).map_err(|e| e.to_string())?;
    singular_values(j).map_err(|e| e.to_string())
}

fn segment_lengths(model: &Model) -> Result<[f64; 7], String> {
    let l: Vec<f64> = model.joints.iter().map(|j| j.length).collect();
    l.try_into()
        .map_err(|_| "the singularity experiment needs the 7-DOF robot".to_string())
}

fn branch_name(b: Option<SingularBranch>) -> &'static str {
    match b {
        Some(SingularBranch::FirstPitchStraight) => "S1 (sin θ3 = 0)",
        Some(SingularBranch::WristAligned) => "S2 (sin θ5 = 0, cos θ6 = −l6/B)",
        None => "none",
    }
}

/// Runs E4 on the 7-DOF robot.
pub fn run(model: &Model, dir: &Path, budget: Budget) -> Result<Experiment, String> {
    let random_states = budget.pick(RANDOM_STATES, 100);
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
                        undefined.push(json!({"row": row + 1, "n": n, "sign": sign, "reason": w}));
                        continue;
                    }
                    let q = [0.0, angles[0], angles[1], 0.0, angles[2], angles[3], 0.0];
                    let s = sigmas(model, &mut data, &q)?;
                    let jac = jacobian_space(model, &mut data, &q).map_err(|e| e.to_string())?;
                    instances.push(Instance {
                        row,
                        n,
                        sign,
                        not_equal,
                        q,
                        sigma_min: s[5],
                        sigma_ratio: s[5] / s[0],
                        rank: rank(jac, RANK_TOLERANCE).map_err(|e| e.to_string())?,
                        branch: seven_dof_singular_branch(&l, &q, 1e-9),
                        within_limits: inside(&q),
                    });
                }
            }
        }
    }
    let mut csv = String::from(
        "row,n,sign,not_equal_value,theta2,theta3,theta5,theta6,sigma_min,sigma_min_over_max,rank,singular,branch,within_limits\n",
    );
    for i in &instances {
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
    write_atomic(&dir.join("table2_instances.csv"), csv.as_bytes())?;

    // Per row: is it singular, and is that explained by S1 ∪ S2?
    let mut errata = String::from(
        "| row | Table 2 conditions | instances | singular | explained by | within limits | verdict |\n|---|---|---|---|---|---|---|\n",
    );
    let mut rows_json = Vec::new();
    let mut unexplained = 0;
    for (row, (text, _)) in TABLE2.iter().enumerate() {
        let mine: Vec<&Instance> = instances.iter().filter(|i| i.row == row).collect();
        let singular = mine.iter().filter(|i| i.rank < 6).count();
        let explained = mine
            .iter()
            .filter(|i| (i.rank < 6) == i.branch.is_some())
            .count();
        unexplained += mine.len() - explained;
        let branches: Vec<&str> = {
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
        let verdict = if singular == mine.len() && !mine.is_empty() {
            if branches.iter().all(|b| b.starts_with("S1")) {
                reasons.push("(d) singular only because θ3 = nπ (S1)");
            }
            "singular"
        } else if singular == 0 {
            reasons.push("(e) not singular");
            "not singular"
        } else {
            "singular for some instances only"
        };
        let undefined_here: Vec<_> = undefined
            .iter()
            .filter(|u| u["row"] == row + 1)
            .map(|u| u["reason"].as_str().unwrap_or("").to_string())
            .collect();
        let _ = writeln!(
            errata,
            "| {} | {} | {} | {} | {} | {} | {}{}; σ_min ≥ {:.3e} |",
            row + 1,
            text,
            mine.len(),
            singular,
            branches.join(", "),
            in_limits,
            verdict,
            if reasons.is_empty() {
                String::new()
            } else {
                format!(" — {}", reasons.join("; "))
            },
            smallest
        );
        rows_json.push(json!({
            "row": row + 1, "conditions": text, "instances": mine.len(), "singular": singular,
            "branches": branches, "within_limits": in_limits, "verdict": verdict,
            "smallest_sigma_min": smallest, "reasons": reasons, "undefined": undefined_here,
        }));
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
        let jac = jacobian_space(model, &mut data, &straight).map_err(|e| e.to_string())?;
        if rank(jac, RANK_TOLERANCE).map_err(|e| e.to_string())? == 5 {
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

    // Figures: σ_min across each branch.
    let across_s1: Vec<(f64, f64)> = (-100..=100)
        .map(|k| {
            let t3 = f64::from(k) * FRAC_PI_4 / 100.0;
            sigmas(model, &mut data, &[0.0, 0.0, t3, 0.0, 0.4, 0.3, 0.0])
                .map(|s| (t3.to_degrees(), s[5]))
        })
        .collect::<Result<_, _>>()?;
    line_plot(
        &dir.join("fig_singular_s1.svg"),
        "S1: σ_min(J_s) across θ3 = 0 (θ5 = 0.4, θ6 = 0.3 rad)",
        "θ3 (deg)",
        "σ_min (SI)",
        &[Series {
            label: "σ_min".into(),
            points: across_s1,
        }],
    )?;
    let across_s2: Vec<(f64, f64)> = (0..=360)
        .map(|k| {
            let t6 = f64::from(k) * PI / 360.0;
            sigmas(model, &mut data, &[0.0, 0.0, 0.5, 0.0, 0.0, t6, 0.0])
                .map(|s| (t6.to_degrees(), s[5] / s[0]))
        })
        .collect::<Result<_, _>>()?;
    line_plot(
        &dir.join("fig_singular_s2.svg"),
        &format!(
            "S2: σ_min/σ_max at θ3 = 0.5, θ5 = 0 (zero at θ6 = acos(−l6/B) = {:.1}°, limit ±45°)",
            s2_q[5].to_degrees()
        ),
        "θ6 (deg)",
        "σ_min / σ_max",
        &[Series {
            label: "σ_min/σ_max".into(),
            points: across_s2,
        }],
    )?;

    let row = |k: usize| {
        instances
            .iter()
            .find(|i| i.row == k && i.not_equal == FRAC_PI_3 && i.n == 0)
    };
    let row11 = row(10).map(|i| i.sigma_min).unwrap_or(f64::NAN);
    let row12 = row(11).map(|i| i.sigma_min).unwrap_or(f64::NAN);
    let table_singular_rows = rows_json
        .iter()
        .filter(|r| r["verdict"] == "singular")
        .count();
    let claims = vec![
        Claim::new(
            "E4-table2",
            "Table 2 lists the analytical conditions of the kinematic singularities",
            // Every instance of every row must be singular, with a value, and explained.
            verdict::reproduced_if(
                table_singular_rows == rows_json.len() && undefined.is_empty() && unexplained == 0,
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
            verdict::reproduced_if(home[5] > RANK_TOLERANCE * home[0]),
            format!(
                "home is on S1: σ_min/σ_max = {:.1e}, rank {}; the IK must be damped there",
                home[5] / home[0],
                if home[5] <= RANK_TOLERANCE * home[0] {
                    5
                } else {
                    6
                }
            ),
        ),
    ];
    let errata_entries: Vec<serde_json::Value> = rows_json
        .iter()
        .map(|r| {
            json!({
                "id": "D2.6",
                "equation": format!("Table 2 row {}", r["row"]),
                "printed": r["conditions"],
                "corrected": "singular iff sin θ3 = 0 (S1) or sin θ5 = 0 and cos θ6 = −l6/B (S2)",
                "evidence": format!("{}: {} of {} instances singular (branches {}), smallest σ_min {:.3e}; {}", r["verdict"].as_str().unwrap_or(""), r["singular"], r["instances"], r["branches"], r["smallest_sigma_min"].as_f64().unwrap_or(f64::NAN), r["reasons"]),
            })
        })
        .collect();
    let summary = json!({
        "experiment": "singularity",
        "errata": errata_entries,
        "seed": SEED,
        "random_states": random_states,
        "rank_tolerance": RANK_TOLERANCE,
        "not_equal_values": NOT_EQUAL_VALUES,
        "free_values": {"theta2": FREE[0], "theta3": FREE[1], "theta5": FREE[2], "theta6": FREE[3]},
        "printed_lengths": {"A": printed.a, "B": printed.b, "L6": printed.l6},
        "table2": rows_json,
        "table2_undefined": undefined,
        "table2_unexplained_instances": unexplained,
        "s1_rank5_states": s1_rank5,
        "smallest_sigma_min_off_s1": smallest_off_s1,
        "s2_instance": {"q": s2_q, "sigma_ratio": s2[5] / s2[0]},
        "home_sigma_ratio": home[5] / home[0],
        "sigma_min_over_theta3": slope,
        "claims": claims,
    });
    write_json(&dir.join("summary.json"), &summary)?;
    let mut report = String::from(
        "# E4 — singularities (eq. 23, Table 2)\n\nEvery row of Table 2 instantiated (n ∈ {0, 1}; both signs of ±; \"≠\" replaced by π/3 and 0.3; blank angles θ2, θ3, θ5, θ6 = 0.2, 0.35, 0.4, 0.3 rad; q1 = q4 = θ7 = 0; A, B as printed) and tested by the SVD of J_s (SI units, rank tolerance 1e-9·σ_max). Instance data: `table2_instances.csv`.\n\n",
    );
    report.push_str(&errata);
    let _ = writeln!(
        report,
        "\nThe corrected singular set (SPEC §2.4) is S1 ∪ S2: S1 = {{sin θ3 = 0}}, S2 = {{sin θ5 = 0, cos θ6 = −l6/B}}; within the ±45° limits only S1 is reachable. Figures: `fig_singular_s1.svg`, `fig_singular_s2.svg`."
    );
    write_atomic(&dir.join("report.md"), report.as_bytes())?;
    Ok(Experiment {
        name: "singularity".into(),
        claims,
        summary,
    })
}
