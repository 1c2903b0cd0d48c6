//! Reading the text of a stage URDF into a [`StageUrdf`]: the standard tree through `urdf-rs`
//! (which validates types and required parent/child), then each flexstage element kind by its
//! own reader on the `roxmltree` document of the same text. Every error carries the source
//! name and the element it is about.

use std::collections::BTreeMap;

use roxmltree::Node;

use super::{
    BeamSpec, FlexureSpec, JointInfo, LinkInertia, Origin, StageUrdf, UrdfError, NAMESPACE,
};
use crate::material::Material;

/// Attributes of a flexstage element that are not geometric parameters.
const RESERVED: [&str; 4] = ["joint", "link", "kind", "material"];

/// The source name (usually the file path) that every error names.
#[derive(Clone, Copy)]
struct Src<'a>(&'a str);

impl Src<'_> {
    fn missing(self, element: impl Into<String>, what: impl Into<String>) -> UrdfError {
        UrdfError::Missing {
            source_name: self.0.into(),
            element: element.into(),
            what: what.into(),
        }
    }

    fn bad_value(self, element: &str, attribute: &str, value: &str, reason: &str) -> UrdfError {
        UrdfError::BadValue {
            source_name: self.0.into(),
            element: element.into(),
            attribute: attribute.into(),
            value: value.into(),
            reason: reason.into(),
        }
    }

    fn unknown(self, element: impl Into<String>, kind: &str, name: &str) -> UrdfError {
        UrdfError::UnknownReference {
            source_name: self.0.into(),
            element: element.into(),
            kind: kind.into(),
            name: name.into(),
        }
    }

    /// Attribute `a` of `n`, which must be there.
    fn attribute<'n>(self, n: Node<'n, '_>, element: &str, a: &str) -> Result<&'n str, UrdfError> {
        n.attribute(a)
            .ok_or_else(|| self.missing(element, format!("attribute {a}")))
    }

    /// A finite number [SI] written as `value`.
    fn number(self, element: &str, attribute: &str, value: &str) -> Result<f64, UrdfError> {
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| self.bad_value(element, attribute, value, "is not a number"))?;
        if !v.is_finite() {
            return Err(self.bad_value(element, attribute, value, "is not finite"));
        }
        Ok(v)
    }

    /// Three numbers [SI] separated by white space; zero when the attribute is absent.
    fn vec3(
        self,
        element: &str,
        attribute: &str,
        value: Option<&str>,
    ) -> Result<[f64; 3], UrdfError> {
        let Some(value) = value else {
            return Ok([0.0; 3]);
        };
        let parts: Vec<&str> = value.split_whitespace().collect();
        if parts.len() != 3 {
            return Err(self.bad_value(element, attribute, value, "needs three numbers"));
        }
        let mut out = [0.0; 3];
        for (o, p) in out.iter_mut().zip(parts) {
            *o = self.number(element, attribute, p)?;
        }
        Ok(out)
    }
}

/// The direct children of the robot element with flexstage tag `tag`.
fn elements<'a, 'i>(root: Node<'a, 'i>, tag: &'static str) -> impl Iterator<Item = Node<'a, 'i>> {
    root.children()
        .filter(move |n| n.has_tag_name((NAMESPACE, tag)))
}

/// Parse URDF text; `source_name` appears in every error message.
pub(super) fn parse(text: &str, source_name: &str) -> Result<StageUrdf, UrdfError> {
    let src = Src(source_name);
    let malformed = |m: String| UrdfError::Malformed {
        source_name: source_name.into(),
        message: m,
    };
    let robot = urdf_rs::read_from_string(text).map_err(|e| malformed(e.to_string()))?;
    let doc = roxmltree::Document::parse(text).map_err(|e| malformed(e.to_string()))?;
    let root = doc.root_element();
    let materials = materials(src, root)?;
    let links = links(src, &robot)?;
    let mut joints = tree_joints(&robot);
    for n in elements(root, "loop_joint") {
        joints.push(loop_joint(src, n)?);
    }
    let link_exists = |n: &str| links.iter().any(|(l, _)| l == n);
    for j in &joints {
        for l in [&j.parent, &j.child] {
            if !link_exists(l) {
                return Err(src.unknown(format!("joint \"{}\"", j.name), "link", l));
            }
        }
    }
    let joint_exists = |n: &str| joints.iter().any(|x| x.name == n);
    let mut flexures = BTreeMap::new();
    for n in elements(root, "flexure") {
        let (joint, el) = referenced(src, n, "flexure", "joint", &joint_exists)?;
        let kind = src.attribute(n, &el, "kind")?;
        let spec = FlexureSpec {
            joint: joint.clone(),
            kind: kind.into(),
            material: material(src, &materials, &el, n.attribute("material"))?,
            params: geometric_params(src, n, &el)?,
            place: format!("{source_name}: {el}"),
        };
        flexures.insert(joint, spec);
    }
    let mut beams = BTreeMap::new();
    for n in elements(root, "beam") {
        let (link, el) = referenced(src, n, "beam", "link", &link_exists)?;
        let spec = BeamSpec {
            link: link.clone(),
            material: material(src, &materials, &el, n.attribute("material"))?,
            params: geometric_params(src, n, &el)?,
            place: format!("{source_name}: {el}"),
        };
        beams.insert(link, spec);
    }
    Ok(StageUrdf {
        source_name: source_name.into(),
        robot: robot.name,
        links,
        joints,
        flexures,
        beams,
    })
}

/// The `<flexstage:material>` declarations by name, each checked by [`Material::validate`].
fn materials(src: Src, root: Node) -> Result<BTreeMap<String, Material>, UrdfError> {
    let mut out = BTreeMap::new();
    for n in elements(root, "material") {
        let name = src.attribute(n, "flexstage:material", "name")?;
        let el = format!("flexstage:material \"{name}\"");
        let get = |a: &str| src.number(&el, a, src.attribute(n, &el, a)?);
        let m = Material {
            youngs_modulus: get("youngs_modulus")?,
            poisson_ratio: get("poisson_ratio")?,
            density: get("density")?,
            yield_strength: get("yield_strength")?,
        };
        m.validate()
            .map_err(|e| src.bad_value(&el, e.property, &e.value.to_string(), &e.reason))?;
        out.insert(name.to_string(), m);
    }
    Ok(out)
}

/// The material an element names: a declared one, else one [`Material::by_name`] knows.
fn material(
    src: Src,
    declared: &BTreeMap<String, Material>,
    el: &str,
    name: Option<&str>,
) -> Result<Material, UrdfError> {
    let name = name.ok_or_else(|| src.missing(el, "attribute material"))?;
    declared
        .get(name)
        .copied()
        .or_else(|| Material::by_name(name))
        .ok_or_else(|| src.unknown(el, "material", name))
}

/// Every link with its `<inertial>`; a negative mass or izz is refused.
fn links(src: Src, robot: &urdf_rs::Robot) -> Result<Vec<(String, LinkInertia)>, UrdfError> {
    let mut out = Vec::with_capacity(robot.links.len());
    for l in &robot.links {
        let i = &l.inertial;
        let li = LinkInertia {
            mass: i.mass.value,
            com: i.origin.xyz.0,
            izz: i.inertia.izz,
        };
        if li.mass < 0.0 || li.izz < 0.0 {
            return Err(src.bad_value(
                &format!("link \"{}\" inertial", l.name),
                "mass/izz",
                &format!("{} / {}", li.mass, li.izz),
                "must not be negative",
            ));
        }
        out.push((l.name.clone(), li));
    }
    Ok(out)
}

/// The standard joints of the tree, in document order.
fn tree_joints(robot: &urdf_rs::Robot) -> Vec<JointInfo> {
    robot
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
        .collect()
}

/// A `<flexstage:loop_joint>`: origin as in URDF (zero when absent), axis x when absent.
fn loop_joint(src: Src, n: Node) -> Result<JointInfo, UrdfError> {
    let name = src.attribute(n, "flexstage:loop_joint", "name")?;
    let el = format!("flexstage:loop_joint \"{name}\"");
    let origin_node = n.children().find(|c| c.has_tag_name("origin"));
    let origin_attr = |a: &str| origin_node.and_then(|o| o.attribute(a));
    let origin = Origin {
        xyz: src.vec3(&el, "origin xyz", origin_attr("xyz"))?,
        rpy: src.vec3(&el, "origin rpy", origin_attr("rpy"))?,
    };
    let axis_node = n.children().find(|c| c.has_tag_name("axis"));
    let axis = match axis_node.and_then(|a| a.attribute("xyz")) {
        Some(v) => src.vec3(&el, "axis xyz", Some(v))?,
        None => [1.0, 0.0, 0.0],
    };
    let attr = |a: &str| src.attribute(n, &el, a).map(str::to_string);
    Ok(JointInfo {
        name: name.into(),
        joint_type: attr("type")?,
        parent: attr("parent")?,
        child: attr("child")?,
        origin,
        axis,
        loop_closure: true,
    })
}

/// The geometric parameters of a flexstage element: every attribute but the reserved ones,
/// each a positive number [SI].
fn geometric_params(src: Src, n: Node, el: &str) -> Result<BTreeMap<String, f64>, UrdfError> {
    let mut p = BTreeMap::new();
    for a in n.attributes().filter(|a| !RESERVED.contains(&a.name())) {
        let v = src.number(el, a.name(), a.value())?;
        if v <= 0.0 {
            return Err(src.bad_value(el, a.name(), a.value(), "must be positive"));
        }
        p.insert(a.name().to_string(), v);
    }
    Ok(p)
}

/// A flexstage element names the URDF joint or link (`kind`) it describes: that name, which
/// must exist, and the element's description for messages.
fn referenced(
    src: Src,
    n: Node,
    tag: &str,
    kind: &str,
    exists: &dyn Fn(&str) -> bool,
) -> Result<(String, String), UrdfError> {
    let name = src.attribute(n, &format!("flexstage:{tag}"), kind)?;
    let el = format!("flexstage:{tag} of {kind} \"{name}\"");
    if !exists(name) {
        return Err(src.unknown(el, kind, name));
    }
    Ok((name.to_string(), el))
}
