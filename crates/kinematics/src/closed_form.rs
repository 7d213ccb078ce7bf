//! Closed forms of the dissertation's 7-DOF robot (SPEC §2.2–2.3), kept as independent checks
//! of the general algorithms and to demonstrate the errata of eqs. 11, 13 and 16.
//!
//! `l` are the segment lengths l₁…l₇ (m) and `q` the joint values (q₁, q₄ in m, others rad).
//! A = l₁ + l₂ + q₁ is the height of the joint-3 axis, B = l₃ + l₄ + l₅ + q₄ the joint-3 →
//! joint-6 distance.

use glam::{DMat3, DVec3};
use modex_lie::{Se3, Twist};

struct Trig {
    c: [f64; 8],
    s: [f64; 8],
    a: f64,
    b: f64,
}

fn trig(l: &[f64; 7], q: &[f64; 7]) -> Trig {
    let mut c = [0.0; 8];
    let mut s = [0.0; 8];
    for i in 1..=7 {
        (s[i], c[i]) = q[i - 1].sin_cos();
    }
    Trig {
        c,
        s,
        a: l[0] + l[1] + q[0],
        b: l[2] + l[3] + l[4] + q[3],
    }
}

/// Closed-form FK: R = R_z(θ₂)R_y(θ₃)R_z(θ₅)R_y(θ₆)R_x(θ₇),
/// p = (0,0,A) + R_z(θ₂)R_y(θ₃)[(0,0,B) + R_z(θ₅)R_y(θ₆)((0,0,l₆) + R_x(θ₇)(0,0,l₇))].
#[must_use]
pub fn fk_7dof(l: &[f64; 7], q: &[f64; 7]) -> Se3 {
    let t = trig(l, q);
    let r23 = DMat3::from_rotation_z(q[1]) * DMat3::from_rotation_y(q[2]);
    let r56 = DMat3::from_rotation_z(q[4]) * DMat3::from_rotation_y(q[5]);
    let r7 = DMat3::from_rotation_x(q[6]);
    let p = DVec3::new(0.0, 0.0, t.a)
        + r23
            * (DVec3::new(0.0, 0.0, t.b)
                + r56 * (DVec3::new(0.0, 0.0, l[5]) + r7 * DVec3::new(0.0, 0.0, l[6])));
    Se3::from_rotation_translation(r23 * r56 * r7, p)
}

/// The entries of eq. 13 that the dissertation prints, in its own variables, next to the
/// corrected ones: `(name, printed, corrected)`. Only T32 and T34 differ (SPEC §2.2).
#[must_use]
pub fn eq13_entries(l: &[f64; 7], q: &[f64; 7]) -> Vec<(&'static str, f64, f64)> {
    let Trig { c, s, a, b } = trig(l, q);
    let (l6, l7) = (l[5], l[6]);
    let t11 = c[6] * (c[2] * c[3] * c[5] - s[2] * s[5]) - c[2] * s[3] * s[6];
    let t21 = c[6] * (s[2] * c[3] * c[5] + c[2] * s[5]) - s[2] * s[3] * s[6];
    let t31 = -c[3] * s[6] - s[3] * c[5] * c[6];
    let t32 = s[3] * s[5] * c[7] + (c[3] * c[6] - s[3] * c[5] * s[6]) * s[7];
    let t32_printed = s[3] * s[5] * c[7] + (c[3] * s[5] - s[3] * c[5] * s[6]) * s[7];
    let tail = l7 * (c[3] * c[6] * c[7] - s[3] * s[5] * s[7]);
    let t34 = a + (b + l6 * c[6]) * c[3] - (l6 + l7 * c[7]) * s[3] * c[5] * s[6] + tail;
    let t34_printed = a + (b + l6 * c[6]) * c[3] + (l6 - l7 * c[7]) * s[3] * c[5] * s[6] + tail;
    let t14 = (b + l6 * c[6]) * c[2] * s[3]
        + (c[2] * c[3] * c[5] - s[2] * s[5]) * (l6 * s[6] + l7 * s[6] * c[7])
        + l7 * (c[2] * s[3] * c[6] * c[7] + s[2] * c[5] * s[7] + c[2] * c[3] * s[5] * s[7]);
    vec![
        ("T11", t11, t11),
        ("T21", t21, t21),
        ("T31", t31, t31),
        ("T32", t32_printed, t32),
        ("T14", t14, t14),
        ("T34", t34_printed, t34),
    ]
}

/// The twists of eq. 11 as printed (D2.3), in (v, ω) order, for the errata report.
#[must_use]
pub fn eq11_printed_twists(l: &[f64; 7]) -> [(&'static str, Twist); 3] {
    let h3 = l[0] + l[1];
    let big_l: f64 = l.iter().sum();
    [
        ("xi3", Twist::new(DVec3::new(h3, 0.0, 0.0), DVec3::Y)),
        (
            "xi6",
            Twist::new(DVec3::new(l[0] + l[1] + l[3] + l[4], 0.0, 0.0), DVec3::Y),
        ),
        ("xi7", Twist::new(DVec3::new(0.0, 0.0, big_l), DVec3::X)),
    ]
}

/// The corrected twists ξ₁…ξ₇ of SPEC §1.2 (space frame, home).
#[must_use]
pub fn corrected_twists(l: &[f64; 7]) -> [Twist; 7] {
    let h3 = l[0] + l[1];
    let h6 = h3 + l[2] + l[3] + l[4];
    let h7 = h6 + l[5];
    [
        Twist::prismatic(DVec3::Z),
        Twist::revolute(DVec3::Z, DVec3::ZERO),
        Twist::new(DVec3::new(-h3, 0.0, 0.0), DVec3::Y),
        Twist::prismatic(DVec3::Z),
        Twist::revolute(DVec3::Z, DVec3::ZERO),
        Twist::new(DVec3::new(-h6, 0.0, 0.0), DVec3::Y),
        Twist::new(DVec3::new(0.0, h7, 0.0), DVec3::X),
    ]
}

/// The compact closed form of the spatial Jacobian's columns (SPEC §2.3 table).
#[must_use]
pub fn jacobian_space_compact(l: &[f64; 7], q: &[f64; 7]) -> [Twist; 7] {
    let Trig { c, s, a, b } = trig(l, q);
    let l6 = l[5];
    let u = DVec3::new(c[2] * s[3], s[2] * s[3], c[3]);
    let w3 = DVec3::new(-s[2], c[2], 0.0);
    let w6 = DVec3::new(
        -c[2] * c[3] * s[5] - s[2] * c[5],
        -s[2] * c[3] * s[5] + c[2] * c[5],
        s[3] * s[5],
    );
    let x5 = DVec3::new(
        c[2] * c[3] * c[5] - s[2] * s[5],
        s[2] * c[3] * c[5] + c[2] * s[5],
        -s[3] * c[5],
    );
    let w7 = DVec3::new(
        c[6] * (c[2] * c[3] * c[5] - s[2] * s[5]) - c[2] * s[3] * s[6],
        c[6] * (s[2] * c[3] * c[5] + c[2] * s[5]) - s[2] * s[3] * s[6],
        -c[3] * s[6] - s[3] * c[5] * c[6],
    );
    let zc = |w: DVec3| DVec3::new(-a * w.y, a * w.x, 0.0);
    [
        Twist::new(DVec3::Z, DVec3::ZERO),
        Twist::new(DVec3::ZERO, DVec3::Z),
        Twist::new(DVec3::new(-a * c[2], -a * s[2], 0.0), w3),
        Twist::new(u, DVec3::ZERO),
        Twist::new(DVec3::new(-a * s[2] * s[3], a * c[2] * s[3], 0.0), u),
        Twist::new(zc(w6) - x5 * b, w6),
        Twist::new(zc(w7) + w6 * (b * c[6] + l6), w7),
    ]
}

/// The entries of eq. 16 that the dissertation prints wrongly (D2.4), as
/// `(name, printed, corrected)`; `J_rc` is row r (1–3 linear, 4–6 angular), column c.
#[must_use]
pub fn eq16_entries(l: &[f64; 7], q: &[f64; 7]) -> Vec<(&'static str, f64, f64)> {
    let Trig { c, s, a, b } = trig(l, q);
    let l6 = l[5];
    let bl = b * c[6] + l6;
    vec![
        (
            "J16",
            a * (s[2] * c[3] * c[5] - c[2] * c[5]) + b * (s[2] * c[5] - c[2] * c[3] * c[5]),
            a * (s[2] * c[3] * s[5] - c[2] * c[5]) + b * (s[2] * s[5] - c[2] * c[3] * c[5]),
        ),
        (
            "J26",
            -a * (s[2] * c[5] + c[2] * c[3] * c[5]) - b * (c[2] * s[5] + s[2] * c[3] * c[5]),
            -a * (s[2] * c[5] + c[2] * c[3] * s[5]) - b * (c[2] * s[5] + s[2] * c[3] * c[5]),
        ),
        (
            "J17",
            -a * (s[2] * c[3] * c[5] * c[6] + c[2] * c[5] * c[6] - s[2] * s[3] * s[6])
                + bl * (-c[2] * c[5] + s[2] * c[3] * c[5]),
            -a * (s[2] * c[3] * c[5] * c[6] + c[2] * s[5] * c[6] - s[2] * s[3] * s[6])
                - bl * (c[2] * c[3] * s[5] + s[2] * c[5]),
        ),
        (
            "J27",
            -a * (c[2] * c[3] * c[5] * c[6] - s[2] * c[5] * c[6] - c[2] * s[3] * s[6])
                + bl * (-c[2] * c[5] + s[2] * c[3] * c[5]),
            a * (c[2] * c[3] * c[5] * c[6] - s[2] * s[5] * c[6] - c[2] * s[3] * s[6])
                + bl * (c[2] * c[5] - s[2] * c[3] * s[5]),
        ),
        ("J43", 0.0, -s[2]),
        ("J53", 0.0, c[2]),
        (
            "J46",
            s[2] * c[5] + c[2] * c[3] * c[5],
            -(s[2] * c[5] + c[2] * c[3] * s[5]),
        ),
        (
            "J56",
            -c[2] * c[5] + s[2] * c[3] * c[5],
            c[2] * c[5] - s[2] * c[3] * s[5],
        ),
        ("J62", 0.0, 1.0),
        ("J36", b * s[3] * c[5], b * s[3] * c[5]),
        ("J37", bl * s[3] * s[5], bl * s[3] * s[5]),
    ]
}
