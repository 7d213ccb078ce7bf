//! The Christoffel-consistent Coriolis matrix C(q, q̇): C q̇ = h − φ and Ṁ − 2C skew-symmetric
//! (what passivity-based control needs; the same factorisation as Pinocchio's
//! `computeCoriolisMatrix`).
//!
//! With world-frame screws s_k, their rates ṡ_k = ad_{V_k} s_k and the body inertias I_i in
//! world coordinates, C = Σ_i J_iᵀ (I_i J̇_i + B_i J_i) with the skew-symmetric
//! B(V) = ½[(V×*) I − I (V×) + (I V)×̄*], where (f×̄*) v = v ×* f. Composites over the bodies
//! beyond each joint make it O(n²) with a dozen flops per entry.

use crate::crba::world_pass;
use crate::data::Data;
use crate::error::DynamicsError;
use crate::rnea::check;
use modex_kinematics::Model;
use modex_lie::{Mat6, Twist, Wrench, hat};

/// The matrix of v ↦ v ×* f (the "bar-cross-star" of a wrench f), (v, ω) order.
fn bar_cross_star(f: &Wrench) -> Mat6 {
    let fl = -hat(f.f);
    Mat6::from_blocks(glam::DMat3::ZERO, fl, fl, -hat(f.t))
}

fn mat_apply(m: &Mat6, x: &Twist) -> Wrench {
    Wrench::from_vec6(&(*m * x.to_vec6()))
}

fn mat_transpose_apply(m: &Mat6, x: &Twist) -> Wrench {
    let mut out = [0.0; 6];
    let v = x.to_vec6();
    for r in 0..6 {
        for c in 0..6 {
            out[c] += m.0[r][c] * v[r];
        }
    }
    Wrench::from_vec6(&modex_lie::Vec6(out))
}

/// Coriolis matrix C(q, q̇), n×n row-major. Writes `data.coriolis`.
pub fn coriolis_matrix<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    check(model, "q", q)?;
    check(model, "qd", qd)?;
    let n = model.nq();
    world_pass(model, data, q);
    // Spatial velocities, screw rates and per-body B(V) (world frame).
    let mut v = Twist::ZERO;
    for i in 0..n {
        let s = data.screw_world[i];
        v += s * qd[i];
        data.world_scratch[i] = (v, v.ad(&s));
        let inertia = data.composite[i].matrix();
        let ad = Mat6::ad_matrix(&v);
        let iv = data.composite[i].apply(&v);
        // (V×*) = −ad_Vᵀ
        data.composite6[i] =
            (ad.transpose() * inertia * -1.0 - inertia * ad + bar_cross_star(&iv)) * 0.5;
    }
    // Composites beyond each joint: I^c_i (origin form, in data.composite) and B^c_i.
    for i in (1..n).rev() {
        let (c, b) = (data.composite[i], data.composite6[i]);
        data.composite[i - 1] = data.composite[i - 1].add(&c);
        data.composite6[i - 1] = data.composite6[i - 1] + b;
    }
    for k in 0..n {
        let (s_k, sdot_k) = (data.screw_world[k], data.world_scratch[k].1);
        // w_k = I^c_k ṡ_k + B^c_k s_k serves the entries C_jk with j ≤ k.
        let w = data.composite[k].apply(&sdot_k) + mat_apply(&data.composite6[k], &s_k);
        for j in 0..=k {
            data.coriolis[j * n + k] = w.dot(&data.screw_world[j]);
        }
        // For j > k: C_jk = (I^c_j s_j)·ṡ_k + (B^c_jᵀ s_j)·s_k.
        let _ = sdot_k;
    }
    for j in 0..n {
        let s_j = data.screw_world[j];
        let a = data.composite[j].apply(&s_j);
        let b = mat_transpose_apply(&data.composite6[j], &s_j);
        for k in 0..j {
            data.coriolis[j * n + k] =
                a.dot(&data.world_scratch[k].1) + b.dot(&data.screw_world[k]);
        }
    }
    Ok(&data.coriolis)
}
