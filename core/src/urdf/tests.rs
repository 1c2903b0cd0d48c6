//! Unit tests of the URDF reader.

use super::*;

const OK: &str = r#"<?xml version="1.0"?>
<robot name="t" xmlns:flexstage="https://flexstage.dev/urdf">
  <link name="base"/>
  <link name="arm"><inertial><mass value="0.1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="1e-5"/></inertial></link>
  <link name="tip"/>
  <joint name="h1" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0.01 0 0"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="1" velocity="1"/></joint>
  <joint name="h2" type="revolute"><parent link="arm"/><child link="tip"/><origin xyz="0.02 0 0"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="1" velocity="1"/></joint>
  <flexstage:loop_joint name="h3" type="revolute" parent="tip" child="base"><origin xyz="0.03 0.01 0"/></flexstage:loop_joint>
  <flexstage:flexure joint="h1" kind="circular_notch" material="AA7075-T651" radius="2e-3" thickness="0.8e-3" width="12e-3"/>
  <flexstage:beam link="arm" material="AA7075-T651" height="5e-3" width="12e-3"/>
</robot>"#;

#[test]
fn reads_tree_loop_joints_flexures_and_beams() {
    let u = StageUrdf::parse(OK, "t.urdf").unwrap();
    assert_eq!(u.joints.len(), 3);
    assert!(u.joint("h3").unwrap().loop_closure);
    assert_eq!(u.joint("h3").unwrap().origin.xyz, [0.03, 0.01, 0.0]);
    assert_eq!(u.flexure("h1").unwrap().get("thickness").unwrap(), 0.8e-3);
    assert_eq!(u.beam("arm").unwrap().material.youngs_modulus, 71.7e9);
    assert_eq!(u.inertia("arm").unwrap().mass, 0.1);
    assert_eq!(u.movable_joint_names(), vec!["h1", "h2"]);
}

#[test]
fn missing_hinge_geometry_names_file_and_joint() {
    let u = StageUrdf::parse(OK, "t.urdf").unwrap();
    let e = u.flexure("h2").unwrap_err().to_string();
    assert!(e.contains("t.urdf") && e.contains("h2"), "{e}");
}

#[test]
fn negative_thickness_and_nan_are_refused_with_place() {
    let bad = OK.replace("thickness=\"0.8e-3\"", "thickness=\"-0.8e-3\"");
    let e = StageUrdf::parse(&bad, "t.urdf").unwrap_err().to_string();
    assert!(
        e.contains("t.urdf")
            && e.contains("h1")
            && e.contains("thickness")
            && e.contains("positive"),
        "{e}"
    );
    let nan = OK.replace("radius=\"2e-3\"", "radius=\"NaN\"");
    let e = StageUrdf::parse(&nan, "t.urdf").unwrap_err().to_string();
    assert!(e.contains("radius") && e.contains("not finite"), "{e}");
}

#[test]
fn unknown_material_and_malformed_xml_are_errors() {
    let bad = OK.replace(
        "material=\"AA7075-T651\" height",
        "material=\"unobtainium\" height",
    );
    let e = StageUrdf::parse(&bad, "t.urdf").unwrap_err().to_string();
    assert!(e.contains("unobtainium") && e.contains("arm"), "{e}");
    let e = StageUrdf::parse("<robot name='x'><link", "x.urdf")
        .unwrap_err()
        .to_string();
    assert!(e.contains("x.urdf"), "{e}");
}
