//! proptest strategies: random modular robots of mixed module types and random in-limit
//! states (enabled by the `proptest-support` feature).

use crate::model::Model;
use crate::module::{
    Axis, EndEffector, Extendable3, JointBody, Module, Rigid1, RobotDescription, Serpentine2,
};
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;

fn joint_body(
    length: std::ops::Range<f64>,
    bounded: bool,
    prismatic: bool,
) -> impl Strategy<Value = JointBody> {
    (length, 0.02..1.0_f64, 0.1..1.5_f64, 0.005..0.05_f64).prop_map(
        move |(length, mass, lim, stroke)| {
            let (lower, upper) = match (bounded, prismatic) {
                (false, _) => (None, None),
                (true, true) => (Some(0.0), Some(stroke)),
                (true, false) => (Some(-lim), Some(lim)),
            };
            JointBody {
                length,
                mass,
                lower,
                upper,
                velocity: 1.0,
                effort: None,
                inertia: None,
                com: None,
            }
        },
    )
}

/// One module of a random type with plausible random parameters.
pub fn module() -> impl Strategy<Value = Module> {
    let w = 0.03..0.06_f64;
    prop_oneof![
        (
            w.clone(),
            joint_body(0.02..0.12, true, true),
            joint_body(0.02..0.12, false, false),
            joint_body(0.0..0.05, true, false)
        )
            .prop_map(
                |(cross_section, extension, roll, pitch)| Module::Extendable3(Extendable3 {
                    cross_section,
                    extension,
                    roll,
                    pitch
                })
            ),
        (
            w.clone(),
            joint_body(0.0..0.01, true, false),
            joint_body(0.05..0.2, true, false)
        )
            .prop_map(
                |(cross_section, pitch, yaw)| Module::Serpentine2(Serpentine2 {
                    cross_section,
                    pitch,
                    yaw
                })
            ),
        (
            w.clone(),
            prop_oneof![Just(Axis::X), Just(Axis::Y), Just(Axis::Z)],
            joint_body(0.03..0.2, true, false)
        )
            .prop_map(|(cross_section, axis, joint)| Module::Rigid1(Rigid1 {
                cross_section,
                axis,
                joint
            })),
        (w, joint_body(0.01..0.05, true, false)).prop_map(|(cross_section, joint)| {
            Module::EndEffector(EndEffector {
                cross_section,
                joint,
            })
        }),
    ]
}

/// A random robot of 1..=`max_modules` modules of mixed types.
pub fn robot(max_modules: usize) -> impl Strategy<Value = RobotDescription> {
    prop::collection::vec(module(), 1..=max_modules).prop_map(|modules| RobotDescription {
        name: format!("random-{}", modules.len()),
        base_translation: [0.0; 3],
        base_rpy: [0.0; 3],
        gravity: [0.0, 0.0, -9.81],
        modules,
    })
}

/// A random robot built into a model.
pub fn model(max_modules: usize) -> impl Strategy<Value = Model> {
    robot(max_modules).prop_map(|d| Model::from_description(&d).expect("random robots are valid"))
}

/// A configuration within the model's limits; see [`Model::configuration_from_unit`].
#[must_use]
pub fn state_from_unit(model: &Model, u: &[f64]) -> Vec<f64> {
    model.configuration_from_unit(u)
}

/// A model together with one random in-limit configuration and a random velocity.
pub fn model_and_state(max_modules: usize) -> impl Strategy<Value = (Model, Vec<f64>, Vec<f64>)> {
    model(max_modules).prop_flat_map(|m| {
        let n = m.nq();
        (
            Just(m),
            prop::collection::vec(0.0..1.0_f64, n),
            prop::collection::vec(-FRAC_PI_2..FRAC_PI_2, n),
        )
            .prop_map(|(m, u, v)| {
                let q = state_from_unit(&m, &u);
                (m, q, v)
            })
    })
}

/// One edit of a text file: delete, insert or replace a byte range (positions are taken
/// modulo the length, at char boundaries, by [`apply_text_edits`]).
#[derive(Clone, Debug)]
pub enum TextEdit {
    /// Delete `n` bytes at a position.
    Delete(usize, usize),
    /// Insert a string at a position.
    Insert(usize, String),
    /// Replace `n` bytes at a position by a string.
    Replace(usize, usize, String),
}

/// Random edits of TOML input files for loader fuzzing: the tokens that matter to TOML and to
/// numbers (NaN, overflow, brackets, quotes), the file kind's own `keys` (e.g. `"repeat = -1"`),
/// and random printable text.
pub fn toml_text_edit(keys: &'static [&'static str]) -> impl Strategy<Value = TextEdit> {
    let common = [
        "=", "[", "]]", "\"", "\n", "-1e309", "nan", "inf", "0", "1e-300",
    ];
    let fixed: Vec<String> = common.iter().chain(keys).map(|s| s.to_string()).collect();
    let token = prop_oneof![proptest::sample::select(fixed), "[ -~]{0,12}", "\\PC{0,4}",];
    prop_oneof![
        (any::<usize>(), 0usize..40).prop_map(|(a, n)| TextEdit::Delete(a, n)),
        (any::<usize>(), token.clone()).prop_map(|(a, t)| TextEdit::Insert(a, t)),
        (any::<usize>(), 0usize..20, token).prop_map(|(a, n, t)| TextEdit::Replace(a, n, t)),
    ]
}

/// `text` with `edits` applied in order.
#[must_use]
pub fn apply_text_edits(text: &str, edits: &[TextEdit]) -> String {
    let mut s = text.to_string();
    let boundary = |s: &str, at: usize| -> usize {
        let mut i = if s.is_empty() { 0 } else { at % (s.len() + 1) };
        while !s.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    for e in edits {
        match e {
            TextEdit::Delete(a, n) => {
                let i = boundary(&s, *a);
                let j = boundary(&s, i + n);
                s.replace_range(i..j.max(i), "");
            }
            TextEdit::Insert(a, t) => {
                let i = boundary(&s, *a);
                s.insert_str(i, t);
            }
            TextEdit::Replace(a, n, t) => {
                let i = boundary(&s, *a);
                let j = boundary(&s, i + n);
                s.replace_range(i..j.max(i), t);
            }
        }
    }
    s
}
