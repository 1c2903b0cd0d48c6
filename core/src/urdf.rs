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

mod parse;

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

impl StageUrdf {
    /// Parse URDF text. `source_name` (e.g. the file path) appears in every error message.
    pub fn parse(text: &str, source_name: &str) -> Result<Self, UrdfError> {
        parse::parse(text, source_name)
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

/// Geometric parameter `name` [SI] of a flexstage element from `place`, described in the
/// error as `element`.
fn required(
    params: &BTreeMap<String, f64>,
    place: &str,
    element: String,
    name: &str,
) -> Result<f64, UrdfError> {
    params.get(name).copied().ok_or_else(|| UrdfError::Missing {
        source_name: place.into(),
        element,
        what: format!("attribute {name}"),
    })
}

impl FlexureSpec {
    /// A required geometric parameter [SI]; the error names the flexure.
    pub fn get(&self, name: &str) -> Result<f64, UrdfError> {
        required(
            &self.params,
            &self.place,
            format!("kind {}", self.kind),
            name,
        )
    }
}

impl BeamSpec {
    /// A required geometric parameter [SI]; the error names the beam.
    pub fn get(&self, name: &str) -> Result<f64, UrdfError> {
        required(&self.params, &self.place, "rect beam".into(), name)
    }
}

#[cfg(test)]
mod tests;
