//! Test support: forward kinematics of a URDF read straight from its text with roxmltree
//! (not through [`crate::urdf`]), so that the stages' joint positions are checked against the
//! file itself: link poses from joint positions, and both sides of each
//! `<flexstage:loop_joint>` to measure how well a closed chain closes.

use std::collections::HashMap;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

/// One joint (tree or loop) as written in the file.
struct Joint {
    name: String,
    kind: String,
    parent: String,
    child: String,
    origin: Isometry3<f64>,
    axis: Vector3<f64>,
    is_loop: bool,
}

fn triple(s: Option<&str>) -> Vector3<f64> {
    let v: Vec<f64> = s
        .unwrap_or("0 0 0")
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    Vector3::new(v[0], v[1], v[2])
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name(tag))
}

fn joints(text: &str) -> Vec<Joint> {
    let doc = roxmltree::Document::parse(text).unwrap();
    let mut out = Vec::new();
    for n in doc.descendants() {
        let is_loop = n.has_tag_name("loop_joint");
        if !(n.has_tag_name("joint") || is_loop) || n.attribute("name").is_none() {
            continue;
        }
        let (parent, child_link) = if is_loop {
            (n.attribute("parent"), n.attribute("child"))
        } else {
            (
                child(n, "parent").and_then(|c| c.attribute("link")),
                child(n, "child").and_then(|c| c.attribute("link")),
            )
        };
        let o = child(n, "origin");
        let xyz = triple(o.and_then(|o| o.attribute("xyz")));
        let rpy = triple(o.and_then(|o| o.attribute("rpy")));
        let axis = child(n, "axis").map_or(Vector3::x(), |a| triple(a.attribute("xyz")));
        out.push(Joint {
            name: n.attribute("name").unwrap().into(),
            kind: n.attribute("type").unwrap_or("fixed").into(),
            parent: parent.unwrap().into(),
            child: child_link.unwrap().into(),
            origin: Isometry3::from_parts(
                Translation3::from(xyz),
                UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z),
            ),
            axis,
            is_loop,
        });
    }
    out
}

/// Link poses in the root frame `root` for the joint positions `q` (by name; missing = 0)
/// [m, rad].
pub fn link_poses(
    text: &str,
    root: &str,
    q: &HashMap<String, f64>,
) -> HashMap<String, Isometry3<f64>> {
    let js = joints(text);
    let mut poses = HashMap::from([(root.to_string(), Isometry3::identity())]);
    loop {
        let before = poses.len();
        for j in js.iter().filter(|j| !j.is_loop) {
            if poses.contains_key(&j.child) {
                continue;
            }
            let Some(parent) = poses.get(&j.parent).copied() else {
                continue;
            };
            let v = q.get(&j.name).copied().unwrap_or(0.0);
            let axis = Unit::new_normalize(j.axis);
            let motion = match j.kind.as_str() {
                "revolute" | "continuous" => Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&axis, v),
                ),
                "prismatic" => Isometry3::translation(axis.x * v, axis.y * v, axis.z * v),
                _ => Isometry3::identity(),
            };
            poses.insert(j.child.clone(), parent * j.origin * motion);
        }
        if poses.len() == before {
            return poses;
        }
    }
}

/// For every loop joint: its name and its location [m] as its parent link carries it and as
/// its child link carries it (the point fixed in the child where the two coincide at zero).
pub fn loop_ends(
    text: &str,
    root: &str,
    q: &HashMap<String, f64>,
) -> Vec<(String, Vector3<f64>, Vector3<f64>)> {
    let rest = link_poses(text, root, &HashMap::new());
    let now = link_poses(text, root, q);
    joints(text)
        .into_iter()
        .filter(|j| j.is_loop)
        .map(|j| {
            let at_rest = rest[&j.parent] * j.origin;
            let in_child = rest[&j.child].inverse() * at_rest;
            let by_parent = (now[&j.parent] * j.origin).translation.vector;
            let by_child = (now[&j.child] * in_child).translation.vector;
            (j.name, by_parent, by_child)
        })
        .collect()
}
