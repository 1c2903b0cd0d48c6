//! Reading a stage's URDF: the standard kinematic tree through `urdf-rs`, plus flexstage's own
//! namespaced elements (which `urdf-rs` drops silently, see docs/design.md, pitfalls) through
//! `roxmltree` on the same text.
//!
//! Conventions (namespace `xmlns:flexstage="https://flexstage.dev/urdf"`):
//! - `<flexstage:material name=… youngs_modulus=… poisson_ratio=… density=… yield_strength=…/>`
//!   (SI units). A name also known to [`crate::material::Material::by_name`] need not be declared.
//! - `<flexstage:flexure joint="J" kind="circular_notch" material="M" radius=… thickness=… width=…/>`:
//!   the compliant element realising joint J (a URDF joint or a loop joint). Every numeric
//!   attribute other than `joint`, `kind`, `material` is a geometric parameter in SI units; the
//!   stage module knows which ones its kinds need and asks for them by name.
//! - `<flexstage:beam link="L" material="M" height=… width=…/>`: the link's body is an
//!   elastic beam of rectangular section (height in the plane of motion, width out of it) [m].
//! - `<flexstage:rigid link="L" mass=… inertia_zz=…/>` is not used: rigid-body mass comes
//!   from the standard `<inertial>`.
//! - `<flexstage:loop_joint name=… type="revolute" parent=… child=…><origin xyz=… rpy=…/></flexstage:loop_joint>`:
//!   a joint that closes a kinematic loop. URDF is a tree, so parallel mechanisms keep a spanning
//!   tree as ordinary joints and declare their closures here (urdfdom and RViz ignore them).
//!
//! The text is parsed, never a path: the caller names the source for the error messages.

use std::collections::BTreeMap;

use thiserror::Error;

use crate::material::Material;

/// The flexstage XML namespace.
pub const NAMESPACE: &str = "https://flexstage.dev/urdf";

/// Errors reading a stage URDF; each names the source (file) and the element.
#[derive(Debug, Error, PartialEq)]
pub enum UrdfError {
    /// The text is not well-formed XML or not a URDF.
    #[error("{source_name}: not a valid URDF: {message}")]
    Malformed {
        source_name: String,
        message: String,
    },
    /// A required element or attribute is missing.
    #[error("{source_name}: {element}: missing {what}")]
    Missing {
        source_name: String,
        element: String,
        what: String,
    },
    /// An attribute value is not a finite number, or out of its physical range.
    #[error("{source_name}: {element}: attribute {attribute}=\"{value}\" {reason}")]
    BadValue {
        source_name: String,
        element: String,
        attribute: String,
        value: String,
        reason: String,
    },
    /// A reference to a joint, link or material that does not exist.
    #[error("{source_name}: {element}: refers to unknown {kind} \"{name}\"")]
    UnknownReference {
        source_name: String,
        element: String,
        kind: String,
        name: String,
    },
}

/// A rigid transform of a joint origin: translation [m] and roll-pitch-yaw [rad].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Origin {
    /// Translation of the joint frame in the parent frame [m].
    pub xyz: [f64; 3],
    /// Fixed-axis roll, pitch, yaw [rad].
    pub rpy: [f64; 3],
}

/// A joint of the tree or a loop closure.
#[derive(Debug, Clone, PartialEq)]
pub struct JointInfo {
    /// Joint name (used as the `joint_states` name).
    pub name: String,
    /// URDF joint type ("revolute", "prismatic", "fixed", …).
    pub joint_type: String,
    /// Parent link.
    pub parent: String,
    /// Child link.
    pub child: String,
    /// Joint frame relative to the parent link frame.
    pub origin: Origin,
    /// Joint axis in the joint frame (unit vector).
    pub axis: [f64; 3],
    /// True for a `<flexstage:loop_joint>` closing a kinematic loop.
    pub loop_closure: bool,
}

/// The compliant element behind a joint.
#[derive(Debug, Clone, PartialEq)]
pub struct FlexureSpec {
    /// The joint it realises.
    pub joint: String,
    /// Kind, interpreted by the stage module (e.g. "circular_notch", "leaf_parallelogram").
    pub kind: String,
    /// Its material.
    pub material: Material,
    /// Geometric parameters by attribute name [SI].
    pub params: BTreeMap<String, f64>,
    /// Where it came from, for messages: "file: flexure of joint J".
    pub place: String,
}

/// An elastic link body of rectangular section.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamSpec {
    /// The link.
    pub link: String,
    /// Its material.
    pub material: Material,
    /// Geometric parameters by attribute name [SI].
    pub params: BTreeMap<String, f64>,
    /// Where it came from, for messages.
    pub place: String,
}

/// Rigid-body inertia of a link from its URDF `<inertial>`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkInertia {
    /// Mass [kg].
    pub mass: f64,
    /// Centre of mass in the link frame [m].
    pub com: [f64; 3],
    /// Inertia about the z axis through the centre of mass [kg·m²].
    pub izz: f64,
}

/// A parsed stage URDF.
#[derive(Debug, Clone)]
pub struct StageUrdf {
    /// Source name used in messages (usually the file path).
    pub source_name: String,
    /// Robot name.
    pub robot: String,
    /// Links with their inertia, in document order.
    pub links: Vec<(String, LinkInertia)>,
    /// Tree joints followed by loop joints, in document order.
    pub joints: Vec<JointInfo>,
    /// Flexures by joint name.
    pub flexures: BTreeMap<String, FlexureSpec>,
    /// Elastic beams by link name.
    pub beams: BTreeMap<String, BeamSpec>,
}

fn parse_f64(src: &str, element: &str, attribute: &str, value: &str) -> Result<f64, UrdfError> {
    let v: f64 = value.trim().parse().map_err(|_| UrdfError::BadValue {
        source_name: src.into(),
        element: element.into(),
        attribute: attribute.into(),
        value: value.into(),
        reason: "is not a number".into(),
    })?;
    if !v.is_finite() {
        return Err(UrdfError::BadValue {
            source_name: src.into(),
            element: element.into(),
            attribute: attribute.into(),
            value: value.into(),
            reason: "is not finite".into(),
        });
    }
    Ok(v)
}

fn parse_vec3(
    src: &str,
    element: &str,
    attribute: &str,
    value: Option<&str>,
) -> Result<[f64; 3], UrdfError> {
    let Some(value) = value else {
        return Ok([0.0; 3]);
    };
    let parts: Vec<&str> = value.split_whitespace().collect();
    if parts.len() != 3 {
        return Err(UrdfError::BadValue {
            source_name: src.into(),
            element: element.into(),
            attribute: attribute.into(),
            value: value.into(),
            reason: "needs three numbers".into(),
        });
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = parse_f64(src, element, attribute, p)?;
    }
    Ok(out)
}

impl StageUrdf {
    /// Parse URDF text. `source_name` (e.g. the file path) appears in every error message.
    pub fn parse(text: &str, source_name: &str) -> Result<Self, UrdfError> {
        let src = source_name;
        let malformed = |m: String| UrdfError::Malformed {
            source_name: src.into(),
            message: m,
        };
        // urdf-rs validates the standard part (types, required parent/child, …).
        let robot = urdf_rs::read_from_string(text).map_err(|e| malformed(e.to_string()))?;
        let doc = roxmltree::Document::parse(text).map_err(|e| malformed(e.to_string()))?;
        let root = doc.root_element();

        let mut materials: BTreeMap<String, Material> = BTreeMap::new();
        for n in root
            .children()
            .filter(|n| n.has_tag_name((NAMESPACE, "material")))
        {
            let name = n.attribute("name").ok_or_else(|| UrdfError::Missing {
                source_name: src.into(),
                element: "flexstage:material".into(),
                what: "attribute name".into(),
            })?;
            let el = format!("flexstage:material \"{name}\"");
            let get = |a: &str| -> Result<f64, UrdfError> {
                let v = n.attribute(a).ok_or_else(|| UrdfError::Missing {
                    source_name: src.into(),
                    element: el.clone(),
                    what: format!("attribute {a}"),
                })?;
                parse_f64(src, &el, a, v)
            };
            let m = Material {
                youngs_modulus: get("youngs_modulus")?,
                poisson_ratio: get("poisson_ratio")?,
                density: get("density")?,
                yield_strength: get("yield_strength")?,
            };
            m.validate().map_err(|e| UrdfError::BadValue {
                source_name: src.into(),
                element: el.clone(),
                attribute: e.property.into(),
                value: e.value.to_string(),
                reason: e.reason,
            })?;
            materials.insert(name.to_string(), m);
        }
        let material = |el: &str, name: Option<&str>| -> Result<Material, UrdfError> {
            let name = name.ok_or_else(|| UrdfError::Missing {
                source_name: src.into(),
                element: el.into(),
                what: "attribute material".into(),
            })?;
            materials
                .get(name)
                .copied()
                .or_else(|| Material::by_name(name))
                .ok_or_else(|| UrdfError::UnknownReference {
                    source_name: src.into(),
                    element: el.into(),
                    kind: "material".into(),
                    name: name.into(),
                })
        };

        let links: Vec<(String, LinkInertia)> = robot
            .links
            .iter()
            .map(|l| {
                let i = &l.inertial;
                (
                    l.name.clone(),
                    LinkInertia {
                        mass: i.mass.value,
                        com: i.origin.xyz.0,
                        izz: i.inertia.izz,
                    },
                )
            })
            .collect();
        for (name, li) in &links {
            if li.mass < 0.0 || li.izz < 0.0 {
                return Err(UrdfError::BadValue {
                    source_name: src.into(),
                    element: format!("link \"{name}\" inertial"),
                    attribute: "mass/izz".into(),
                    value: format!("{} / {}", li.mass, li.izz),
                    reason: "must not be negative".into(),
                });
            }
        }
        let link_exists = |n: &str| links.iter().any(|(l, _)| l == n);

        let mut joints: Vec<JointInfo> = robot
            .joints
            .iter()
            .map(|j| JointInfo {
                name: j.name.clone(),
                joint_type: format!("{:?}", j.joint_type).to_lowercase(),
                parent: j.parent.link.clone(),
                child: j.child.link.clone(),
                origin: Origin {
                    xyz: j.origin.xyz.0,
                    rpy: j.origin.rpy.0,
                },
                axis: j.axis.xyz.0,
                loop_closure: false,
            })
            .collect();
        for n in root
            .children()
            .filter(|n| n.has_tag_name((NAMESPACE, "loop_joint")))
        {
            let name = n.attribute("name").ok_or_else(|| UrdfError::Missing {
                source_name: src.into(),
                element: "flexstage:loop_joint".into(),
                what: "attribute name".into(),
            })?;
            let el = format!("flexstage:loop_joint \"{name}\"");
            let attr = |a: &str| {
                n.attribute(a)
                    .map(str::to_string)
                    .ok_or_else(|| UrdfError::Missing {
                        source_name: src.into(),
                        element: el.clone(),
                        what: format!("attribute {a}"),
                    })
            };
            let origin_node = n.children().find(|c| c.has_tag_name("origin"));
            let origin = Origin {
                xyz: parse_vec3(
                    src,
                    &el,
                    "origin xyz",
                    origin_node.and_then(|o| o.attribute("xyz")),
                )?,
                rpy: parse_vec3(
                    src,
                    &el,
                    "origin rpy",
                    origin_node.and_then(|o| o.attribute("rpy")),
                )?,
            };
            let axis_node = n.children().find(|c| c.has_tag_name("axis"));
            let axis = match axis_node.and_then(|a| a.attribute("xyz")) {
                Some(v) => parse_vec3(src, &el, "axis xyz", Some(v))?,
                None => [1.0, 0.0, 0.0],
            };
            joints.push(JointInfo {
                name: name.into(),
                joint_type: attr("type")?,
                parent: attr("parent")?,
                child: attr("child")?,
                origin,
                axis,
                loop_closure: true,
            });
        }
        for j in &joints {
            for l in [&j.parent, &j.child] {
                if !link_exists(l) {
                    return Err(UrdfError::UnknownReference {
                        source_name: src.into(),
                        element: format!("joint \"{}\"", j.name),
                        kind: "link".into(),
                        name: l.clone(),
                    });
                }
            }
        }

        let reserved = ["joint", "link", "kind", "material"];
        let numeric = |n: &roxmltree::Node, el: &str| -> Result<BTreeMap<String, f64>, UrdfError> {
            let mut p = BTreeMap::new();
            for a in n.attributes().filter(|a| !reserved.contains(&a.name())) {
                let v = parse_f64(src, el, a.name(), a.value())?;
                if v <= 0.0 {
                    return Err(UrdfError::BadValue {
                        source_name: src.into(),
                        element: el.into(),
                        attribute: a.name().into(),
                        value: a.value().into(),
                        reason: "must be positive".into(),
                    });
                }
                p.insert(a.name().to_string(), v);
            }
            Ok(p)
        };

        // A flexstage element names the URDF joint/link it describes: read that attribute and
        // check that the referenced element exists; returns (name, element description).
        let referenced = |n: &roxmltree::Node,
                          tag: &str,
                          kind: &str,
                          exists: &dyn Fn(&str) -> bool|
         -> Result<(String, String), UrdfError> {
            let name = n.attribute(kind).ok_or_else(|| UrdfError::Missing {
                source_name: src.into(),
                element: format!("flexstage:{tag}"),
                what: format!("attribute {kind}"),
            })?;
            let el = format!("flexstage:{tag} of {kind} \"{name}\"");
            if !exists(name) {
                return Err(UrdfError::UnknownReference {
                    source_name: src.into(),
                    element: el,
                    kind: kind.into(),
                    name: name.into(),
                });
            }
            Ok((name.to_string(), el))
        };
        let joint_exists = |j: &str| joints.iter().any(|x| x.name == j);

        let mut flexures = BTreeMap::new();
        for n in root
            .children()
            .filter(|n| n.has_tag_name((NAMESPACE, "flexure")))
        {
            let (joint, el) = referenced(&n, "flexure", "joint", &joint_exists)?;
            let kind = n.attribute("kind").ok_or_else(|| UrdfError::Missing {
                source_name: src.into(),
                element: el.clone(),
                what: "attribute kind".into(),
            })?;
            let spec = FlexureSpec {
                joint: joint.clone(),
                kind: kind.into(),
                material: material(&el, n.attribute("material"))?,
                params: numeric(&n, &el)?,
                place: format!("{src}: {el}"),
            };
            flexures.insert(joint, spec);
        }
        let mut beams = BTreeMap::new();
        for n in root
            .children()
            .filter(|n| n.has_tag_name((NAMESPACE, "beam")))
        {
            let (link, el) = referenced(&n, "beam", "link", &link_exists)?;
            let spec = BeamSpec {
                link: link.clone(),
                material: material(&el, n.attribute("material"))?,
                params: numeric(&n, &el)?,
                place: format!("{src}: {el}"),
            };
            beams.insert(link, spec);
        }
        Ok(StageUrdf {
            source_name: src.into(),
            robot: robot.name,
            links,
            joints,
            flexures,
            beams,
        })
    }

    /// The joint of this name.
    pub fn joint(&self, name: &str) -> Result<&JointInfo, UrdfError> {
        self.joints
            .iter()
            .find(|j| j.name == name)
            .ok_or_else(|| UrdfError::Missing {
                source_name: self.source_name.clone(),
                element: format!("robot \"{}\"", self.robot),
                what: format!("joint \"{name}\""),
            })
    }

    /// The flexure realising joint `name`.
    pub fn flexure(&self, name: &str) -> Result<&FlexureSpec, UrdfError> {
        self.flexures.get(name).ok_or_else(|| UrdfError::Missing {
            source_name: self.source_name.clone(),
            element: format!("joint \"{name}\""),
            what: "its <flexstage:flexure> (hinge geometry)".into(),
        })
    }

    /// The beam body of link `name`.
    pub fn beam(&self, name: &str) -> Result<&BeamSpec, UrdfError> {
        self.beams.get(name).ok_or_else(|| UrdfError::Missing {
            source_name: self.source_name.clone(),
            element: format!("link \"{name}\""),
            what: "its <flexstage:beam> (section)".into(),
        })
    }

    /// Rigid-body inertia of link `name`.
    pub fn inertia(&self, name: &str) -> Result<LinkInertia, UrdfError> {
        self.links
            .iter()
            .find(|(l, _)| l == name)
            .map(|(_, i)| *i)
            .ok_or_else(|| UrdfError::Missing {
                source_name: self.source_name.clone(),
                element: format!("robot \"{}\"", self.robot),
                what: format!("link \"{name}\""),
            })
    }

    /// Names of the movable tree joints in document order (the `joint_states` names).
    pub fn movable_joint_names(&self) -> Vec<String> {
        self.joints
            .iter()
            .filter(|j| !j.loop_closure && j.joint_type != "fixed")
            .map(|j| j.name.clone())
            .collect()
    }
}

impl FlexureSpec {
    /// A required geometric parameter [SI]; the error names the flexure.
    pub fn get(&self, name: &str) -> Result<f64, UrdfError> {
        self.params
            .get(name)
            .copied()
            .ok_or_else(|| UrdfError::Missing {
                source_name: self.place.clone(),
                element: format!("kind {}", self.kind),
                what: format!("attribute {name}"),
            })
    }
}

impl BeamSpec {
    /// A required geometric parameter [SI]; the error names the beam.
    pub fn get(&self, name: &str) -> Result<f64, UrdfError> {
        self.params
            .get(name)
            .copied()
            .ok_or_else(|| UrdfError::Missing {
                source_name: self.place.clone(),
                element: "rect beam".into(),
                what: format!("attribute {name}"),
            })
    }
}

#[cfg(test)]
mod tests {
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
}
