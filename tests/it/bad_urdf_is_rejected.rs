//! Every malformed URDF gives its documented
//! [`ModelError`] variant, and the message names the offending joint or link.
//! urdf-rs fills silent defaults (no `<limit>` parses as [0, 0], no
//! `<inertial>` as mass 0) and accepts `nan`; the loader must not.

use dynimp::model::{ModelError, RobotModel};

/// A valid two-joint chain; each case edits one piece of it.
const VALID: &str = r#"<?xml version="1.0"?>
<robot name="chain2">
  <link name="base"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="2"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="2"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="0.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link2"/><child link="tool"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
"#;

const LINK2_INERTIAL: &str = r#"<inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="0.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.002"/>
    </inertial>"#;

/// The valid chain with `from` (which must occur exactly once) replaced by `to`.
fn edited(from: &str, to: &str) -> String {
    assert_eq!(
        VALID.matches(from).count(),
        1,
        "fixture edit '{from}' is not unique"
    );
    VALID.replace(from, to)
}

/// Loads `text` as a two-joint model, expecting failure.
fn rejected(text: &str) -> ModelError {
    match RobotModel::<2>::from_urdf_str(text) {
        Ok(_) => panic!("accepted a bad URDF:\n{text}"),
        Err(e) => e,
    }
}

fn assert_names(err: &ModelError, name: &str) {
    let message = err.to_string();
    assert!(
        message.contains(&format!("'{name}'")),
        "message does not name '{name}': {message}"
    );
}

#[test]
fn the_unedited_chain_loads() {
    let model = RobotModel::<2>::from_urdf_str(VALID).unwrap();
    assert_eq!(model.joints[1].name, "joint2");
}

#[test]
fn moving_link_without_inertial_is_rejected() {
    let err = rejected(&edited(LINK2_INERTIAL, ""));
    assert!(
        matches!(&err, ModelError::NoInertia { link } if link == "link2"),
        "{err:?}"
    );
    assert_names(&err, "link2");
}

#[test]
fn nan_mass_is_rejected() {
    let err = rejected(&edited(r#"<mass value="0.5"/>"#, r#"<mass value="nan"/>"#));
    assert!(
        matches!(&err, ModelError::BadMass { link, mass } if link == "link2" && mass.is_nan()),
        "{err:?}"
    );
    assert_names(&err, "link2");
    assert!(err.to_string().contains("NaN"), "{err}");
}

#[test]
fn negative_mass_is_rejected() {
    let err = rejected(&edited(r#"<mass value="0.5"/>"#, r#"<mass value="-0.5"/>"#));
    assert!(
        matches!(&err, ModelError::BadMass { link, mass } if link == "link2" && *mass == -0.5),
        "{err:?}"
    );
    assert_names(&err, "link2");
    assert!(err.to_string().contains("-0.5"), "{err}");
}

#[test]
fn zero_mass_on_a_moving_link_is_rejected() {
    let err = rejected(&edited(r#"<mass value="0.5"/>"#, r#"<mass value="0"/>"#));
    assert!(
        matches!(&err, ModelError::NoInertia { link } if link == "link2"),
        "{err:?}"
    );
    assert_names(&err, "link2");
}

#[test]
fn inertia_that_is_not_positive_definite_is_rejected() {
    // |ixy| > ixx: the 2x2 minor ixx iyy - ixy^2 is negative.
    let err = rejected(&edited(
        r#"ixx="0.004" ixy="0" ixz="0" iyy="0.004""#,
        r#"ixx="0.004" ixy="0.005" ixz="0" iyy="0.004""#,
    ));
    assert!(
        matches!(&err, ModelError::InertiaNotPositiveDefinite { link, inertia }
            if link == "link2" && inertia[3] == 0.005),
        "{err:?}"
    );
    assert_names(&err, "link2");
}

#[test]
fn revolute_joint_without_limit_is_rejected() {
    let err = rejected(&edited(
        r#"<limit lower="-2" upper="2" effort="30" velocity="2"/>"#,
        "",
    ));
    assert!(
        matches!(&err, ModelError::MissingLimits { joint, .. } if joint == "joint2"),
        "{err:?}"
    );
    assert_names(&err, "joint2");
}

#[test]
fn branching_tree_is_rejected() {
    let branch = r#"<joint name="side" type="revolute">
    <parent link="link1"/><child link="side_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <link name="side_link">
    <inertial><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="tool"/>"#;
    let err = rejected(&edited(r#"<link name="tool"/>"#, branch));
    assert!(
        matches!(&err, ModelError::Branching { link, count: 2, joints }
            if link == "link1" && joints.contains("joint2") && joints.contains("side")),
        "{err:?}"
    );
    assert_names(&err, "link1");
}

#[test]
fn prismatic_and_continuous_joints_are_rejected() {
    for kind in ["prismatic", "continuous"] {
        let err = rejected(&edited(
            r#"<joint name="joint2" type="revolute">"#,
            &format!(r#"<joint name="joint2" type="{kind}">"#),
        ));
        assert!(
            matches!(&err, ModelError::UnsupportedJointType { joint, kind: k }
                if joint == "joint2" && k == kind),
            "{err:?}"
        );
        assert_names(&err, "joint2");
        assert!(err.to_string().contains(kind), "{err}");
    }
}

#[test]
fn missing_tool_frame_is_rejected() {
    let text = edited(r#"<link name="tool"/>"#, r#"<link name="flange"/>"#)
        .replace(r#"<child link="tool"/>"#, r#"<child link="flange"/>"#);
    let err = rejected(&text);
    assert!(matches!(&err, ModelError::Tool(_)), "{err:?}");
    assert_names(&err, "tool");
}

#[test]
fn tool_frame_before_a_moving_joint_is_rejected() {
    // Rename link1 to `tool`: joint2 then moves after the tool frame.
    let text = VALID
        .replace(r#"<link name="tool"/>"#, r#"<link name="tip"/>"#)
        .replace(r#"<child link="tool"/>"#, r#"<child link="tip"/>"#)
        .replace("\"link1\"", "\"tool\"");
    let err = rejected(&text);
    assert!(matches!(&err, ModelError::Tool(_)), "{err:?}");
    assert_names(&err, "joint2");
}

#[test]
fn wrong_dof_count_is_rejected() {
    let err = RobotModel::<3>::from_urdf_str(VALID).unwrap_err();
    assert!(
        matches!(
            err,
            ModelError::WrongDof {
                expected: 3,
                found: 2
            }
        ),
        "{err:?}"
    );
    assert!(
        err.to_string().contains("2 revolute joints, expected 3"),
        "{err}"
    );
}
