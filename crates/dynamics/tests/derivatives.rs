//! The analytical derivatives against independent references: central finite differences of
//! `rnea`, `generalized_gravity` and `aba` with a step-size sweep, on every fixture robot, on
//! hyper chains and on random robots of the property strategies; the identities
//! M ∂q̈/∂x = −∂τ/∂x, M⁻¹M = I and ∂τ/∂q̇ = 2C; typed errors for bad input.
//! (Pinocchio's values are compared in `pinocchio_reference.rs`.)

use modex_dynamics::{
    Data, DynamicsError, aba, aba_derivatives, coriolis_matrix, crba, generalized_gravity,
    gravity_derivative, mass_matrix_cholesky, minverse, rnea, rnea_derivatives, solve_mass_matrix,
};
use modex_kinematics::{KinematicsError, Model};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

/// The steps of the sweep, 1e-2 … 1e-9 in half decades.
const STEPS: [f64; 15] = [
    1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9,
];

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// Every fixture robot (`fixtures/robots/*.toml`) and the named hyper chains.
fn robots(hyper: &[usize]) -> Vec<Model> {
    let dir = fixtures().join("robots");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| {
            let p = e.expect("directory entry").path();
            (p.extension()? == "toml").then(|| p.file_stem()?.to_str().map(str::to_string))?
        })
        .collect();
    names.sort();
    assert!(names.len() >= 4, "fixture robots: {names:?}");
    names.extend(hyper.iter().map(|n| format!("hyper-{n}")));
    names
        .iter()
        .map(|name| {
            let d = modex_kinematics::named_robot(name, &dir).unwrap_or_else(|e| panic!("{e}"));
            Model::from_description(&d).unwrap_or_else(|e| panic!("{name}: {e}"))
        })
        .collect()
}

/// A seeded state (q in the limits, q̇, q̈, τ) drawn like the Pinocchio reference states.
fn state(model: &Model, rng: &mut ChaCha8Rng) -> [Vec<f64>; 4] {
    let n = model.nq();
    let u: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
    let mut draw = |r: f64| {
        (0..n)
            .map(|_| rng.random_range(-r..r))
            .collect::<Vec<f64>>()
    };
    let (qd, qdd, tau) = (draw(1.5), draw(3.0), draw(2.0));
    [model.configuration_from_unit(&u), qd, qdd, tau]
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// max |a − b| / max |b|: the error relative to the size of the reference matrix.
fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let d = a
        .iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    d / max_abs(b).max(1e-300)
}

/// The central difference (f(x + h e_j) − f(x − h e_j)) / 2h of a vector function, column by
/// column, as an n×n row-major matrix.
fn central_difference(x: &[f64], h: f64, mut f: impl FnMut(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let n = x.len();
    let mut out = vec![0.0; n * n];
    let mut y = x.to_vec();
    for j in 0..n {
        y[j] = x[j] + h;
        let plus = f(&y);
        y[j] = x[j] - h;
        let minus = f(&y);
        y[j] = x[j];
        for i in 0..n {
            out[i * n + j] = (plus[i] - minus[i]) / (2.0 * h);
        }
    }
    out
}

/// The error of central differences against `exact` at every step of [`STEPS`].
fn sweep(x: &[f64], exact: &[f64], mut f: impl FnMut(&[f64]) -> Vec<f64>) -> [f64; STEPS.len()] {
    STEPS.map(|h| relative_error(&central_difference(x, h, &mut f), exact))
}

fn matmul(n: usize, a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut c = vec![0.0; n * n];
    for i in 0..n {
        for k in 0..n {
            for j in 0..n {
                c[i * n + j] += a[i * n + k] * b[k * n + j];
            }
        }
    }
    c
}

/// The worst error curve (entry-wise maximum over states) of one robot and quantity.
struct Curve {
    robot: String,
    quantity: &'static str,
    errors: [f64; STEPS.len()],
}

impl Curve {
    fn minimum(&self) -> (f64, f64) {
        let (k, e) =
            self.errors
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |(bk, be), (k, &e)| {
                        if e < be { (k, e) } else { (bk, be) }
                    },
                );
        (STEPS[k], e)
    }

    fn line(&self) -> String {
        let (h, e) = self.minimum();
        let curve: Vec<String> = self.errors.iter().map(|e| format!("{e:.0e}")).collect();
        format!(
            "{:>18} {:>9}: min {e:.1e} at h = {h:.0e}; by h: {}",
            self.robot,
            self.quantity,
            curve.join(" ")
        )
    }
}

/// ∂/∂q: central differences of τ, g and q̈ approach the analytical derivatives as h², until
/// rounding (≈ ε|τ|/h) takes over, so the error curve is a V with its minimum near
/// h = ε^{1/3} ≈ 1e-5. ∂/∂q̇: τ and q̈ are quadratic in q̇, so central differences are exact but
/// for rounding and the error only grows as h shrinks. On every fixture robot, hyper-3 and
/// hyper-10 (3 seeded states each) the measured worst minima are 5.4e-10 (∂q̈/∂q, hyper-10, at
/// h = 3e-6) and 5.1e-11 (∂q̈/∂q̇, hyper-3, at h = 1e-2), relative to the largest entry.
#[test]
fn derivatives_match_central_differences_with_the_error_minimum_near_1e_5() {
    let mut rng = ChaCha8Rng::seed_from_u64(20240614);
    let mut curves = Vec::new();
    for model in robots(&[3, 10]) {
        let mut data = Data::new(&model);
        let mut fd = Data::new(&model);
        let mut worst: Vec<Curve> = ["rnea_dq", "rnea_dqd", "gravity_dq", "aba_dq", "aba_dqd"]
            .into_iter()
            .map(|quantity| Curve {
                robot: model.name.clone(),
                quantity,
                errors: [0.0; STEPS.len()],
            })
            .collect();
        for _ in 0..3 {
            let [q, qd, qdd, tau] = state(&model, &mut rng);
            let (dq, dqd) = rnea_derivatives(&model, &mut data, &q, &qd, &qdd).unwrap();
            let (dq, dqd) = (dq.to_vec(), dqd.to_vec());
            let g_dq = gravity_derivative(&model, &mut data, &q).unwrap().to_vec();
            let (a_dq, a_dqd, _) = aba_derivatives(&model, &mut data, &q, &qd, &tau).unwrap();
            let (a_dq, a_dqd) = (a_dq.to_vec(), a_dqd.to_vec());
            let curves = [
                sweep(&q, &dq, |x| {
                    rnea(&model, &mut fd, x, &qd, &qdd).unwrap().to_vec()
                }),
                sweep(&qd, &dqd, |x| {
                    rnea(&model, &mut fd, &q, x, &qdd).unwrap().to_vec()
                }),
                sweep(&q, &g_dq, |x| {
                    generalized_gravity(&model, &mut fd, x).unwrap().to_vec()
                }),
                sweep(&q, &a_dq, |x| {
                    aba(&model, &mut fd, x, &qd, &tau).unwrap().to_vec()
                }),
                sweep(&qd, &a_dqd, |x| {
                    aba(&model, &mut fd, &q, x, &tau).unwrap().to_vec()
                }),
            ];
            for (w, c) in worst.iter_mut().zip(curves) {
                for (a, b) in w.errors.iter_mut().zip(c) {
                    *a = a.max(b);
                }
            }
        }
        curves.extend(worst);
    }
    for c in &curves {
        println!("{}", c.line());
    }
    let at = |c: &Curve, h: f64| c.errors[STEPS.iter().position(|&s| s == h).unwrap()];
    for c in &curves {
        let (h, e) = c.minimum();
        if c.quantity.ends_with("_dqd") {
            assert!(h == STEPS[0] && e <= 1e-9, "{}", c.line());
        } else {
            assert!(e <= 1e-8, "{}", c.line());
            assert!((1e-6..=1e-4).contains(&h), "{}", c.line());
            // The left branch falls as h² (×100 per decade): the analytical value is the
            // derivative, not a value off by some δ where the curve would level out at δ.
            let slope = at(c, 1e-3) / at(c, 1e-4);
            assert!(
                (30.0..=300.0).contains(&slope),
                "slope {slope}: {}",
                c.line()
            );
        }
    }
}

/// The worst residuals of the identities over the states of one robot.
#[derive(Default)]
struct Residuals {
    /// max |M⁻¹M − I| entry by entry against Σ_k |M⁻¹_ik||M_kj| ([`inverse_residual`]).
    inverse: f64,
    /// The same for M⁻¹ by Cholesky factor and 2n triangular solves, for comparison.
    cholesky: f64,
    /// `minverse` against the columns ABA(q, 0, e_k) of a gravity-free copy (body frames, one
    /// solve per column: the code shares only the articulated inertia operations).
    aba_columns: f64,
    /// The largest condition number of M over the states.
    cond: f64,
    /// M ∂q̈/∂x + ∂τ/∂x over x = q, q̇ ([`solve_residual`]).
    forward_inverse: f64,
    /// max |∂τ/∂q̇ − 2C| / max |2C|.
    coriolis: f64,
    /// ∂g/∂q against ∂τ/∂q at q̇ = q̈ = 0, and `minverse` against `aba_derivatives`' M⁻¹.
    same: f64,
}

/// max_ij |(XM − I)_ij| / Σ_k |X_ik||M_kj|: each entry of XM − I against the size of the terms
/// that cancel in it.
fn inverse_residual(n: usize, x: &[f64], m: &[f64]) -> f64 {
    let id = matmul(n, x, m);
    let abs = |x: &[f64]| x.iter().map(|v| v.abs()).collect::<Vec<f64>>();
    let size = matmul(n, &abs(x), &abs(m));
    let mut worst = 0.0_f64;
    for i in 0..n {
        for j in 0..n {
            let e = id[i * n + j] - if i == j { 1.0 } else { 0.0 };
            worst = worst.max(e.abs() / size[i * n + j]);
        }
    }
    worst
}

/// max_ij |(MA + T)_ij| / (max_ij Σ_k |M_ik||A_kj| + max_ij |T_ij|): the residual of M A = −T
/// against the size of the terms that cancel in it (normwise: an ill-conditioned M makes A
/// large and its entries inexact to ε·cond(M), but M A still reproduces −T).
fn solve_residual(n: usize, m: &[f64], a: &[f64], t: &[f64]) -> f64 {
    let ma = matmul(n, m, a);
    let abs = |x: &[f64]| x.iter().map(|v| v.abs()).collect::<Vec<f64>>();
    let size = max_abs(&matmul(n, &abs(m), &abs(a))) + max_abs(t);
    let worst = ma
        .iter()
        .zip(t)
        .fold(0.0_f64, |w, (x, y)| w.max((x + y).abs()));
    worst / size.max(1e-300)
}

/// The n×n matrix whose column j is f(e_j).
fn columns(n: usize, mut f: impl FnMut(&mut Vec<f64>)) -> Vec<f64> {
    let mut out = vec![0.0; n * n];
    for j in 0..n {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        f(&mut e);
        for i in 0..n {
            out[i * n + j] = e[i];
        }
    }
    out
}

fn residuals(model: &Model, rng: &mut ChaCha8Rng, states: usize) -> Residuals {
    let n = model.nq();
    let mut data = Data::new(model);
    let mut free = model.clone();
    free.gravity = glam::DVec3::ZERO;
    let mut free_data = Data::new(&free);
    let zero = vec![0.0; n];
    let mut r = Residuals::default();
    for _ in 0..states {
        let [q, qd, _, tau] = state(model, rng);
        let m = crba(model, &mut data, &q).expect("crba").to_vec();
        let eigenvalues = faer::Mat::from_fn(n, n, |i, j| m[i * n + j])
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .expect("eigenvalues of M");
        r.cond = r.cond.max(eigenvalues[n - 1] / eigenvalues[0]);
        mass_matrix_cholesky(model, &mut data).expect("mass_matrix_cholesky");
        let cholesky = columns(n, |e| {
            solve_mass_matrix(model, &data, e).expect("solve_mass_matrix")
        });
        let by_aba = columns(n, |e| {
            *e = aba(&free, &mut free_data, &q, &zero, e)
                .expect("aba")
                .to_vec();
        });
        let c = coriolis_matrix(model, &mut data, &q, &qd)
            .expect("coriolis_matrix")
            .to_vec();
        let minv = minverse(model, &mut data, &q).expect("minverse").to_vec();
        r.inverse = r.inverse.max(inverse_residual(n, &minv, &m));
        r.cholesky = r.cholesky.max(inverse_residual(n, &cholesky, &m));
        r.aba_columns = r.aba_columns.max(relative_error(&minv, &by_aba));
        let (a_dq, a_dqd, minv2) =
            aba_derivatives(model, &mut data, &q, &qd, &tau).expect("aba_derivatives");
        let (a_dq, a_dqd, minv2) = (a_dq.to_vec(), a_dqd.to_vec(), minv2.to_vec());
        // aba_derivatives leaves ∂τ/∂x at its q̈ in data.
        let (t_dq, t_dqd) = (data.dtau_dq.clone(), data.dtau_dqd.clone());
        for (a, t) in [(&a_dq, &t_dq), (&a_dqd, &t_dqd)] {
            r.forward_inverse = r.forward_inverse.max(solve_residual(n, &m, a, t));
        }
        let two_c: Vec<f64> = c.iter().map(|x| 2.0 * x).collect();
        let (_, dqd) = rnea_derivatives(model, &mut data, &q, &qd, &tau).expect("rnea_derivatives");
        r.coriolis = r.coriolis.max(relative_error(dqd, &two_c));
        let (dq0, _) =
            rnea_derivatives(model, &mut data, &q, &zero, &zero).expect("rnea_derivatives");
        let dq0 = dq0.to_vec();
        let g = gravity_derivative(model, &mut data, &q).expect("gravity_derivative");
        r.same = r
            .same
            .max(relative_error(g, &dq0))
            .max(relative_error(&minv2, &minv));
    }
    r
}

/// M⁻¹ from `minverse` is the inverse of M from CRBA, M ∂q̈/∂x = −∂τ/∂x with that independent
/// M, and ∂τ/∂q̇ = 2C with C from `coriolis_matrix`; on every fixture robot, hyper-10 and
/// hyper-33 (5 seeded states each).
///
/// Measured worst: |M⁻¹M − I| 2.1e-14 on the fixture robots, 2.5e-12 on hyper-10 (cond(M)
/// 1.5e6) and 2.3e-11 on hyper-33 (cond 6.3e7): ABA's own accuracy (its columns agree with
/// `minverse` to 4e-15), 30–130 × a Cholesky inverse's, far inside ε·cond(M). The
/// forward/inverse residual 1.1e-15, ∂τ/∂q̇ against 2C 1.0e-15, relative.
#[test]
fn inverse_and_forward_inverse_identities_hold() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for model in robots(&[10, 33]) {
        let r = residuals(&model, &mut rng, 5);
        println!(
            "{:>18}: |M⁻¹M − I| {:.1e} (Cholesky's {:.1e}, ε·cond(M) {:.1e}), vs ABA columns {:.1e}, \
             |M ∂q̈/∂x + ∂τ/∂x| {:.1e}, |∂τ/∂q̇ − 2C| {:.1e}, same {:.1e}",
            model.name,
            r.inverse,
            r.cholesky,
            f64::EPSILON * r.cond,
            r.aba_columns,
            r.forward_inverse,
            r.coriolis,
            r.same
        );
        let name = &model.name;
        assert!(
            r.inverse <= 1e-12_f64.max(f64::EPSILON * r.cond),
            "{name}: {:e}",
            r.inverse
        );
        assert!(r.aba_columns <= 1e-13, "{name}: {:e}", r.aba_columns);
        assert!(
            r.forward_inverse <= 1e-13,
            "{name}: {:e}",
            r.forward_inverse
        );
        assert!(r.coriolis <= 1e-13, "{name}: {:e}", r.coriolis);
        assert!(r.same <= 1e-13, "{name}: {:e}", r.same);
    }
}

/// Wrong lengths, non-finite values and a `Data` made for another model are typed errors.
#[test]
fn bad_input_is_a_typed_error_not_a_panic() {
    let small =
        Model::from_description(&modex_kinematics::module::defaults::hyper_chain(1)).unwrap();
    let model = modex_kinematics::dissertation_7dof();
    let n = model.nq();
    let mut data = Data::new(&model);
    let ok = vec![0.1; n];
    let short = vec![0.1; n - 1];
    let mut nan = ok.clone();
    nan[3] = f64::NAN;
    let dimension = |e: DynamicsError, want: &str| {
        assert!(
            matches!(
                &e,
                DynamicsError::Kinematics(KinematicsError::DimensionMismatch { what, .. })
                    if *what == want
            ),
            "{want}: {e:?}"
        );
    };
    let not_finite = |e: DynamicsError, want: &str| {
        assert!(
            matches!(
                &e,
                DynamicsError::Kinematics(KinematicsError::NotFinite { what, index: 3, .. })
                    if *what == want
            ),
            "{want}: {e:?}"
        );
    };
    dimension(
        rnea_derivatives(&model, &mut data, &short, &ok, &ok).unwrap_err(),
        "q",
    );
    dimension(
        rnea_derivatives(&model, &mut data, &ok, &ok, &short).unwrap_err(),
        "qdd",
    );
    not_finite(
        rnea_derivatives(&model, &mut data, &ok, &nan, &ok).unwrap_err(),
        "qd",
    );
    dimension(
        aba_derivatives(&model, &mut data, &ok, &short, &ok).unwrap_err(),
        "qd",
    );
    not_finite(
        aba_derivatives(&model, &mut data, &ok, &ok, &nan).unwrap_err(),
        "tau",
    );
    not_finite(
        gravity_derivative(&model, &mut data, &nan).unwrap_err(),
        "q",
    );
    dimension(minverse(&model, &mut data, &short).unwrap_err(), "q");
    let mut other = Data::new(&small);
    for e in [
        rnea_derivatives(&model, &mut other, &ok, &ok, &ok).map(|_| ()),
        aba_derivatives(&model, &mut other, &ok, &ok, &ok).map(|_| ()),
        gravity_derivative(&model, &mut other, &ok).map(|_| ()),
        minverse(&model, &mut other, &ok).map(|_| ()),
    ] {
        let e = e.unwrap_err();
        assert!(
            matches!(
                &e,
                DynamicsError::Kinematics(KinematicsError::DimensionMismatch { what, .. })
                    if what.starts_with("data.")
            ),
            "{e:?}"
        );
    }
}

mod random_robots {
    use super::*;
    use modex_kinematics::strategies::model_and_state;
    use proptest::prelude::*;

    /// The smallest central-difference error over steps around the optimum of a derivative in
    /// q; in q̇, where τ and q̈ are quadratic and central differences exact, over large steps.
    /// Relative to the largest entry, or to 1e-3 of the function's largest value (or 1e-12)
    /// when that is larger: a difference quotient carries rounding noise ε|τ|/h, which swamps
    /// a derivative much smaller than τ (a slider holding the arm's weight while the rest barely
    /// moves it: |τ| 6 N, |∂τ/∂q| 1e-4), and τ may not depend on q̇ at all (one joint).
    fn best(
        x: &[f64],
        exact: &[f64],
        velocity: bool,
        mut f: impl FnMut(&[f64]) -> Vec<f64>,
    ) -> f64 {
        let steps = if velocity {
            [1e-1, 1e-2, 1e-3]
        } else {
            [3e-5, 1e-5, 3e-6]
        };
        let scale = max_abs(exact).max(1e-3 * max_abs(&f(x))).max(1e-12);
        steps
            .map(|h| {
                let d = central_difference(x, h, &mut f);
                d.iter()
                    .zip(exact)
                    .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
                    / scale
            })
            .into_iter()
            .fold(f64::INFINITY, f64::min)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]

        /// Random robots of mixed module types (1–8 modules): every derivative against central
        /// differences to 1e-7 of its largest entry, and M ∂q̈/∂q = −∂τ/∂q with CRBA's M.
        /// Measured over 3 × 3 000 cases: FD 1.1e-8 worst (∂q̈/∂q; ∂τ/∂q 4.5e-9, ∂τ/∂q̇
        /// 2.4e-12), the residual at most 0.14 of max(1e-13, ε·cond(M)) (5.1e-12 at cond 1.3e6).
        #[test]
        fn derivatives_match_central_differences((model, q, qd) in model_and_state(8), seed in 0u64..1000) {
            let n = model.nq();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let [_, _, qdd, tau] = state(&model, &mut rng);
            let mut data = Data::new(&model);
            let mut fd = Data::new(&model);
            let (dq, dqd) = rnea_derivatives(&model, &mut data, &q, &qd, &qdd).unwrap();
            let (dq, dqd) = (dq.to_vec(), dqd.to_vec());
            let g_dq = gravity_derivative(&model, &mut data, &q).unwrap().to_vec();
            let (a_dq, a_dqd, _) = aba_derivatives(&model, &mut data, &q, &qd, &tau).unwrap();
            let (a_dq, a_dqd) = (a_dq.to_vec(), a_dqd.to_vec());
            let t_dq = data.dtau_dq.clone();
            let errors = [
                ("rnea_dq", best(&q, &dq, false, |x| rnea(&model, &mut fd, x, &qd, &qdd).unwrap().to_vec())),
                ("rnea_dqd", best(&qd, &dqd, true, |x| rnea(&model, &mut fd, &q, x, &qdd).unwrap().to_vec())),
                ("gravity_dq", best(&q, &g_dq, false, |x| generalized_gravity(&model, &mut fd, x).unwrap().to_vec())),
                ("aba_dq", best(&q, &a_dq, false, |x| aba(&model, &mut fd, x, &qd, &tau).unwrap().to_vec())),
                ("aba_dqd", best(&qd, &a_dqd, true, |x| aba(&model, &mut fd, &q, x, &tau).unwrap().to_vec())),
            ];
            for (what, e) in errors {
                prop_assert!(e <= 1e-7, "{} ({n} joints): {what} {e:e}", model.name);
            }
            let m = crba(&model, &mut fd, &q).unwrap().to_vec();
            // ABA's factorisation is not backward stable in the way Cholesky is: the residual
            // grows with cond(M), so the bound is ε·cond(M).
            let eigenvalues = faer::Mat::from_fn(n, n, |i, j| m[i * n + j])
                .self_adjoint_eigenvalues(faer::Side::Lower)
                .unwrap();
            let cond = eigenvalues[n - 1] / eigenvalues[0];
            let e = solve_residual(n, &m, &a_dq, &t_dq);
            prop_assert!(e <= 1e-13_f64.max(f64::EPSILON * cond), "{}: M ∂q̈/∂q + ∂τ/∂q {e:e}, cond(M) {cond:e}", model.name);
        }
    }
}
