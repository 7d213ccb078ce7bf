//! Sparse motion subspaces of axis-aligned joints: S q̇ and Sᵀ F without 6-vector products.

use glam::DVec3;
use modex_kinematics::JointMotion;
use modex_lie::{Se3, Twist, Wrench};

/// S q for the joint's unit screw S (linear first).
#[inline(always)]
pub(crate) fn twist(m: JointMotion, x: f64) -> Twist {
    match m {
        JointMotion::RevoluteX => Twist::new(DVec3::ZERO, DVec3::new(x, 0.0, 0.0)),
        JointMotion::RevoluteY => Twist::new(DVec3::ZERO, DVec3::new(0.0, x, 0.0)),
        JointMotion::RevoluteZ => Twist::new(DVec3::ZERO, DVec3::new(0.0, 0.0, x)),
        JointMotion::PrismaticX => Twist::new(DVec3::new(x, 0.0, 0.0), DVec3::ZERO),
        JointMotion::PrismaticY => Twist::new(DVec3::new(0.0, x, 0.0), DVec3::ZERO),
        JointMotion::PrismaticZ => Twist::new(DVec3::new(0.0, 0.0, x), DVec3::ZERO),
    }
}

/// Sᵀ F: the component of the wrench along the joint's screw.
#[inline(always)]
pub(crate) fn project(m: JointMotion, f: &Wrench) -> f64 {
    match m {
        JointMotion::RevoluteX => f.t.x,
        JointMotion::RevoluteY => f.t.y,
        JointMotion::RevoluteZ => f.t.z,
        JointMotion::PrismaticX => f.f.x,
        JointMotion::PrismaticY => f.f.y,
        JointMotion::PrismaticZ => f.f.z,
    }
}

/// f_{i−1,i}(q) = M_i e^{[S_i] q}: the pose of joint frame i in its parent's frame.
#[inline(always)]
pub(crate) fn parent_from_joint(
    placement: &Se3,
    translation_only: bool,
    m: JointMotion,
    q: f64,
) -> Se3 {
    let (s, c) = modex_lie::trig::sin_cos(q);
    let rot = |r: glam::DMat3| {
        if translation_only {
            Se3::from_rotation_translation(r, placement.translation)
        } else {
            *placement * Se3::from_rotation(r)
        }
    };
    match m {
        JointMotion::RevoluteX => rot(glam::DMat3::from_cols(
            DVec3::X,
            DVec3::new(0.0, c, s),
            DVec3::new(0.0, -s, c),
        )),
        JointMotion::RevoluteY => rot(glam::DMat3::from_cols(
            DVec3::new(c, 0.0, -s),
            DVec3::Y,
            DVec3::new(s, 0.0, c),
        )),
        JointMotion::RevoluteZ => rot(glam::DMat3::from_cols(
            DVec3::new(c, s, 0.0),
            DVec3::new(-s, c, 0.0),
            DVec3::Z,
        )),
        JointMotion::PrismaticX | JointMotion::PrismaticY | JointMotion::PrismaticZ => {
            let d = twist(m, q).v;
            *placement * Se3::from_translation(d)
        }
    }
}
