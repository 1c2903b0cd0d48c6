//! The planar stage built from `urdf/planar_3dof.urdf`: the generic planar FE mechanism plus
//! the names of the nodes this stage's analyses need (ports, lever points, plate).

use nalgebra::DVector;
use thiserror::Error;

use crate::fe::frame2d::{FrameError, NodeId, ReducedFrame};
use crate::fe::mechanism::{MechanismError, PlanarMechanism};
use crate::urdf::{StageUrdf, UrdfError};

/// Number of actuation chains.
pub const CHAINS: usize = 3;

/// Errors of the planar stage model.
#[derive(Debug, Error, PartialEq)]
pub enum PlanarError {
    /// Reading the URDF.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// Building the mechanism.
    #[error(transparent)]
    Mechanism(#[from] MechanismError),
    /// The FE solve.
    #[error("planar_3dof: {0}")]
    Frame(#[from] FrameError),
    /// The URDF lacks an element this stage needs.
    #[error("{source_name}: planar_3dof needs {what}")]
    Missing { source_name: String, what: String },
    /// A parameter out of range.
    #[error("planar_3dof: {0}")]
    Invalid(String),
    /// A params-file value out of its range.
    #[error("planar_3dof: {0}")]
    Param(#[from] crate::rules::BadParam),
    /// A controller filter that cannot be built.
    #[error("planar_3dof: {0}")]
    Filter(#[from] crate::control::filter_error::FilterError),
}

/// FE nodes of one actuation chain (paper 000's names, chain index i = 1..3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainNodes {
    /// PPCA slider (the platform input port) and its unit push direction.
    pub port: (NodeId, [f64; 2]),
    /// Lever 1 nodes at pivot a, input k, output b.
    pub lever1: [NodeId; 3],
    /// Lever 2 (master bar) nodes at pivot A, input c, output B.
    pub lever2: [NodeId; 3],
    /// Link b–c node at c (for the b→c loss).
    pub link_c: NodeId,
    /// Unit vector of the lever-1 arm direction a→b (world).
    pub lever1_dir: [f64; 2],
    /// Unit vector of the master bar A→B (world).
    pub lever2_dir: [f64; 2],
    /// PRBM ratio |ab|/|ak| of lever 1 (from the geometry) [-].
    pub ratio1: f64,
    /// PRBM ratio |AB|/|Ac| of lever 2 [-].
    pub ratio2: f64,
}

/// The planar stage's elastic model.
#[derive(Debug, Clone)]
pub struct PlanarModel {
    /// The assembled mechanism.
    pub mech: PlanarMechanism,
    /// Per-chain nodes.
    pub chains: [ChainNodes; CHAINS],
    /// Moving plate master node (at its centre p).
    pub plate: NodeId,
    /// The URDF it came from.
    pub urdf: StageUrdf,
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn unit(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let d = dist(a, b);
    [(b[0] - a[0]) / d, (b[1] - a[1]) / d]
}

impl PlanarModel {
    /// Build from URDF text; `source_name` names the file in errors.
    pub fn from_urdf_text(text: &str, source_name: &str) -> Result<Self, PlanarError> {
        let urdf = StageUrdf::parse(text, source_name)?;
        Self::from_urdf(urdf)
    }

    /// Build from a parsed URDF.
    pub fn from_urdf(urdf: StageUrdf) -> Result<Self, PlanarError> {
        let mech = PlanarMechanism::from_urdf(&urdf)?;
        let missing = |what: String| PlanarError::Missing {
            source_name: urdf.source_name.clone(),
            what,
        };
        let node = |l: String, j: String| mech.node(&l, &j).map_err(|e| missing(e.to_string()));
        let mut chains = Vec::with_capacity(CHAINS);
        for i in 1..=CHAINS {
            let port = *mech
                .sliders
                .get(&format!("ppca_{i}"))
                .ok_or_else(|| missing(format!("prismatic joint \"ppca_{i}\"")))?;
            let l1 = format!("lever1_{i}");
            let l2 = format!("lever2_{i}");
            let lever1 = [
                node(l1.clone(), format!("hinge_a{i}"))?,
                node(l1.clone(), format!("hinge_k{i}"))?,
                node(l1.clone(), format!("hinge_b{i}"))?,
            ];
            let lever2 = [
                node(l2.clone(), format!("hinge_A{i}"))?,
                node(l2.clone(), format!("hinge_c{i}"))?,
                node(l2.clone(), format!("hinge_B{i}"))?,
            ];
            let link_c = node(format!("link_bc_{i}"), format!("hinge_c{i}"))?;
            let f = &mech.frame;
            let p = |n: NodeId| f.position(n);
            let ratio1 = dist(p(lever1[0]), p(lever1[2])) / dist(p(lever1[0]), p(lever1[1]));
            let ratio2 = dist(p(lever2[0]), p(lever2[2])) / dist(p(lever2[0]), p(lever2[1]));
            chains.push(ChainNodes {
                port,
                lever1,
                lever2,
                link_c,
                lever1_dir: unit(p(lever1[0]), p(lever1[2])),
                lever2_dir: unit(p(lever2[0]), p(lever2[2])),
                ratio1,
                ratio2,
            });
        }
        let plate = *mech
            .rigid_master
            .get("plate")
            .ok_or_else(|| missing("link \"plate\"".into()))?;
        Ok(PlanarModel {
            chains: chains.try_into().expect("three chains"),
            plate,
            mech,
            urdf,
        })
    }

    /// The constrained FE model.
    pub fn reduced(&self) -> ReducedFrame {
        self.mech.frame.reduce()
    }

    /// Reduced coordinate of chain `i`'s port (the PPCA slider).
    pub fn port_coordinate(&self, r: &ReducedFrame, i: usize) -> usize {
        r.coordinate(self.chains[i].port.0)
            .expect("a slider owns one coordinate")
    }

    /// Reduced coordinates (x, y, θ) of the plate.
    pub fn plate_coordinates(&self, r: &ReducedFrame) -> [usize; 3] {
        let c = r.coordinate(self.plate).expect("the plate is free");
        [c, c + 1, c + 2]
    }

    /// Displacement of node `n` along unit direction `dir` from nodal displacements `d` [m].
    pub fn along(d: &DVector<f64>, n: NodeId, dir: [f64; 2]) -> f64 {
        d[3 * n] * dir[0] + d[3 * n + 1] * dir[1]
    }

    /// Plate pose (x [m], y [m], θ [rad]) from nodal displacements.
    pub fn plate_pose(&self, d: &DVector<f64>) -> [f64; 3] {
        [
            d[3 * self.plate],
            d[3 * self.plate + 1],
            d[3 * self.plate + 2],
        ]
    }
}
