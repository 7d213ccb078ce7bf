//! URDF export → urdf-rs import reproduces every parameter; MJCF is well-formed and complete.

mod common;

use modex_kinematics::export::{to_mjcf, to_urdf};
use modex_kinematics::{JointKind, Model, load_robot_file};
use proptest::prelude::*;
use urdf_rs::JointType;

fn check_urdf_round_trip(model: &Model) -> Result<(), String> {
    let text = to_urdf(model);
    let robot = urdf_rs::read_from_string(&text).map_err(|e| format!("urdf-rs: {e}"))?;
    let moving: Vec<_> = robot
        .joints
        .iter()
        .filter(|j| j.joint_type != JointType::Fixed)
        .collect();
    if moving.len() != model.nq() {
        return Err(format!(
            "{} moving joints, expected {}",
            moving.len(),
            model.nq()
        ));
    }
    let link = |name: &str| {
        robot
            .links
            .iter()
            .find(|l| l.name == name)
            .ok_or(format!("no link {name}"))
    };
    for (j, u) in model.joints.iter().zip(&moving) {
        let err = |what: &str, a: String, b: String| {
            Err(format!("joint {}: {what}: ours {a}, urdf {b}", j.name))
        };
        if u.name != j.name {
            return err("name", j.name.clone(), u.name.clone());
        }
        let kind = match (j.motion.kind(), j.limits.is_continuous()) {
            (JointKind::Prismatic, _) => JointType::Prismatic,
            (JointKind::Revolute, true) => JointType::Continuous,
            (JointKind::Revolute, false) => JointType::Revolute,
        };
        if u.joint_type != kind {
            return err("type", format!("{kind:?}"), format!("{:?}", u.joint_type));
        }
        if u.axis.xyz.0 != j.motion.axis().unit().to_array() {
            return err(
                "axis",
                format!("{:?}", j.motion.axis()),
                format!("{:?}", u.axis.xyz.0),
            );
        }
        if u.origin.xyz.0 != j.parent_from_joint.translation.to_array()
            || u.origin.rpy.0 != [0.0; 3]
        {
            return err(
                "origin",
                format!("{:?}", j.parent_from_joint),
                format!("{:?}", u.origin),
            );
        }
        if !j.limits.is_continuous()
            && (u.limit.lower != j.limits.lower || u.limit.upper != j.limits.upper)
        {
            return err(
                "limits",
                format!("{:?}", j.limits),
                format!("{:?}", u.limit),
            );
        }
        if u.limit.velocity != j.limits.velocity || u.limit.effort != j.limits.effort.unwrap_or(0.0)
        {
            return err(
                "velocity/effort",
                format!("{:?}", j.limits),
                format!("{:?}", u.limit),
            );
        }
        let l = link(&u.child.link)?;
        let i = &l.inertial;
        let ours = j.inertia.inertia;
        let expect = [
            ours.x_axis.x,
            ours.y_axis.x,
            ours.z_axis.x,
            ours.y_axis.y,
            ours.z_axis.y,
            ours.z_axis.z,
        ];
        let got = [
            i.inertia.ixx,
            i.inertia.ixy,
            i.inertia.ixz,
            i.inertia.iyy,
            i.inertia.iyz,
            i.inertia.izz,
        ];
        if i.mass.value != j.inertia.mass
            || i.origin.xyz.0 != j.inertia.com.to_array()
            || got != expect
        {
            return err("inertial", format!("{:?}", j.inertia), format!("{i:?}"));
        }
        match (l.collision.first().map(|c| &c.geometry), j.length > 0.0) {
            (Some(urdf_rs::Geometry::Cylinder { radius, length }), true) => {
                if *radius != 0.5 * j.cross_section || *length != j.length {
                    return err(
                        "collision",
                        format!("r {} l {}", 0.5 * j.cross_section, j.length),
                        format!("r {radius} l {length}"),
                    );
                }
            }
            (None, false) => {}
            (g, _) => {
                return err(
                    "collision",
                    format!("length {}", j.length),
                    format!("{g:?}"),
                );
            }
        }
    }
    let tool = robot
        .joints
        .iter()
        .find(|j| j.name == "tool_joint")
        .ok_or("no tool_joint")?;
    if tool.child.link != "tool" || tool.origin.xyz.0 != model.last_from_tool.translation.to_array()
    {
        return Err(format!("tool joint {tool:?}"));
    }
    Ok(())
}

fn check_mjcf(model: &Model) -> Result<(), String> {
    let text = to_mjcf(model);
    for j in &model.joints {
        if !text.contains(&format!("<joint name=\"{}\"", j.name)) {
            return Err(format!("MJCF lacks joint {}", j.name));
        }
    }
    if !text.contains("<body name=\"tool\"") || !text.contains("<site name=\"tool_site\"/>") {
        return Err("MJCF lacks the tool body".into());
    }
    let opens = text.matches("<body ").count();
    let closes = text.matches("</body>").count();
    if opens != closes {
        return Err(format!("{opens} <body> vs {closes} </body>"));
    }
    Ok(())
}

#[test]
fn every_fixture_round_trips_through_urdf_rs() {
    let dir = common::fixtures().join("robots");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let model = Model::from_description(&load_robot_file(&path).unwrap().description).unwrap();
        check_urdf_round_trip(&model).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        check_mjcf(&model).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        n += 1;
    }
    assert!(n >= 4, "only {n} fixtures");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn random_robots_round_trip_through_urdf_rs(model in modex_kinematics::strategies::model(12)) {
        prop_assert!(check_urdf_round_trip(&model).is_ok(), "{:?}", check_urdf_round_trip(&model));
        prop_assert!(check_mjcf(&model).is_ok());
    }
}

/// Every element, attribute and character of `text` as an XML 1.0 parser reads them; the
/// `name` attribute of the root element.
fn parse_xml(text: &str) -> Result<String, String> {
    let mut root_name = None;
    for event in xml::reader::EventReader::from_str(text) {
        match event.map_err(|e| format!("XML: {e}"))? {
            xml::reader::XmlEvent::StartElement { attributes, .. } if root_name.is_none() => {
                root_name = Some(
                    attributes
                        .iter()
                        .find(|a| a.name.local_name == "name" || a.name.local_name == "model")
                        .map(|a| a.value.clone())
                        .unwrap_or_default(),
                );
            }
            _ => {}
        }
    }
    root_name.ok_or_else(|| "no root element".to_string())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Any printable name (markup characters, quotes, any script) exports to URDF and MJCF
    /// that an XML parser reads, and reads back as the same name.
    #[test]
    fn exports_of_any_accepted_name_parse_as_xml(
        robot in modex_kinematics::strategies::robot(4),
        name in "[a-z][\\PC]{0,24}",
    ) {
        let mut robot = robot;
        robot.name = name.clone();
        let model = Model::from_description(&robot).expect("a printable name is accepted");
        for (format, text) in [("urdf", to_urdf(&model)), ("mjcf", to_mjcf(&model))] {
            let read = parse_xml(&text);
            prop_assert_eq!(read.as_deref(), Ok(name.as_str()), "{}", format);
        }
    }

    /// A name with a control character is refused where it is given, never exported.
    #[test]
    fn a_name_with_a_control_character_is_refused(
        robot in modex_kinematics::strategies::robot(2),
        at in 0usize..8,
        c in prop::sample::select(vec!['\u{0}', '\u{7}', '\u{1b}', '\n', '\t', '\u{7f}', '\u{85}']),
    ) {
        let mut robot = robot;
        let mut name: Vec<char> = "robot-name".chars().collect();
        name.insert(at.min(name.len()), c);
        robot.name = name.into_iter().collect();
        let e = Model::from_description(&robot).expect_err("a control character is refused");
        prop_assert!(e.to_string().contains("control character"), "{}", e);
    }
}
