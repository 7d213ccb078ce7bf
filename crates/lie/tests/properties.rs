//! Lie-group identities as properties over random transforms, twists, wrenches and inertias.

use modex_lie::strategies::{rotation, se3, spatial_inertia, twist, wrench};
use modex_lie::{Mat6, Se3, so3};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn so3_exp_log_is_identity(r in rotation()) {
        let back = so3::exp(so3::log(r));
        let err = (back - r).to_cols_array().iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        prop_assert!(err < 1e-14, "err = {err:e}");
    }

    #[test]
    fn se3_exp_log_is_identity(g in se3()) {
        let back = Se3::exp(&g.log());
        prop_assert!(back.max_abs_diff(&g) < 2e-14, "err = {:e}", back.max_abs_diff(&g));
    }

    #[test]
    fn adjoint_is_a_homomorphism(g in se3(), h in se3()) {
        let lhs = (g * h).adjoint_matrix();
        let rhs = g.adjoint_matrix() * h.adjoint_matrix();
        prop_assert!((lhs - rhs).max_abs() < 1e-13);
    }

    #[test]
    fn adjoint_conjugates_ad(g in se3(), xi in twist(), eta in twist()) {
        // Ad_g ad_ξ Ad_g⁻¹ = ad_{Ad_g ξ}
        let lhs = g.adjoint_matrix() * Mat6::ad_matrix(&xi) * g.adjoint_inverse_matrix();
        let rhs = Mat6::ad_matrix(&g.adjoint_act(&xi));
        prop_assert!((lhs - rhs).max_abs() < 1e-12);
        // and the same on vectors
        let a = g.adjoint_act(&xi.ad(&eta));
        let b = g.adjoint_act(&xi).ad(&g.adjoint_act(&eta));
        prop_assert!((a - b).norm() < 1e-12);
    }

    #[test]
    fn jacobi_identity(a in twist(), b in twist(), c in twist()) {
        let s = a.ad(&b.ad(&c)) + b.ad(&c.ad(&a)) + c.ad(&a.ad(&b));
        prop_assert!(s.norm() < 1e-12);
    }

    #[test]
    fn coadjoint_is_the_dual_of_adjoint(g in se3(), f in wrench(), xi in twist()) {
        // ⟨Ad*_g F, ξ⟩ = ⟨F, Ad_g ξ⟩
        let lhs = g.coadjoint(&f).dot(&xi);
        let rhs = f.dot(&g.adjoint_act(&xi));
        prop_assert!((lhs - rhs).abs() < 1e-11 * (1.0 + lhs.abs()));
        // and ad* is the dual of ad
        let lhs = xi.ad_dual(&f).dot(&xi.ad(&xi));
        prop_assert!(lhs.is_finite());
        let eta = xi * 0.5 + xi.ad(&xi);
        prop_assert!((xi.ad_dual(&f).dot(&eta) - f.dot(&xi.ad(&eta))).abs() < 1e-10);
    }

    #[test]
    fn kinetic_energy_is_frame_invariant(g in se3(), i in spatial_inertia(), xi in twist()) {
        // The same motion seen from frame a: inertia transformed, twist Ad_g ξ.
        let t_b = i.kinetic_energy(&xi);
        let t_a = i.transformed(&g).kinetic_energy(&g.adjoint_act(&xi));
        prop_assert!((t_a - t_b).abs() < 1e-11 * (1.0 + t_b.abs()), "{t_a} vs {t_b}");
        prop_assert!(t_b >= 0.0);
        // The 6×6 form transforms as Ad_g⁻ᵀ I Ad_g⁻¹.
        let lhs = i.transformed(&g).matrix();
        let ai = g.adjoint_inverse_matrix();
        let rhs = ai.transpose() * i.matrix() * ai;
        prop_assert!((lhs - rhs).max_abs() < 1e-11);
    }

    #[test]
    fn random_inertias_are_physical(i in spatial_inertia()) {
        prop_assert!(i.validate().is_ok());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn origin_form_agrees_with_the_com_form(g in se3(), i in spatial_inertia(), j in spatial_inertia(), xi in twist()) {
        use modex_lie::inertia::OriginInertia;
        let o = OriginInertia::from(&i);
        prop_assert!((o.matrix() - i.matrix()).max_abs() < 1e-14);
        prop_assert!((o.apply(&xi) - i.apply(&xi)).norm() < 1e-13);
        let moved = OriginInertia::from(&i.transformed(&g));
        prop_assert!((o.transformed(&g).matrix() - moved.matrix()).max_abs() < 1e-12);
        let sum = o.add(&OriginInertia::from(&j));
        prop_assert!((sum.matrix() - (i.matrix() + j.matrix())).max_abs() < 1e-14);
    }
}
