//! The DFM as the two-mass chain it is: ground —(outer parallelogram, k₁)— secondary stage
//! —(inner parallelogram, k₂)— motion head (primary stage), read from the URDF.
//!
//! Stiffness (docs/papers.md §4(b), §4(g)2). Each BeCu beam is clamped to rigid stages at both
//! ends and, because the beams come in parallel pairs, its ends cannot rotate: a fixed-guided
//! beam, k_b = 12·E·I/L_f³ with I = w·t³/12 (paper Eq. 1's I, the area moment). A
//! parallelogram is two beams in parallel, k_par = 24·E·I/L_f³ — with E = 130 GPa and the
//! nominal L = 100 mm this is exactly the paper's "theoretical 0.65 N/mm". The DFM puts two
//! parallelograms in series through the secondary stage, so the motion head sees
//! k = k₁k₂/(k₁+k₂) = 12·E·I/L_f³, the paper's own Eq. (1) δ = F·L³/(12·E·I). At L = 100 mm
//! that is 0.325 N/mm, half of Table 1's measured 0.646 N/mm; the model therefore takes the
//! free length L_f = L − 2·clamp_length, with the clamped length calibrated to Table 1
//! (docs/dfm_1dof.md explains why this, and not E, is the parameter to move).
//!
//! Coordinates q = [x_s, x_p]: absolute displacements [m] of the secondary stage and of the
//! motion head along the joint axis. URDF joint values are relative (x_s, x_p − x_s).

use nalgebra::{Complex, DMatrix, DVector};

use super::DfmError;
use crate::flexure::beam::rect_second_moment;
use crate::material::Material;
use crate::modal::{modal_damping, modes, Modes};
use crate::urdf::{JointInfo, StageUrdf};

/// The flexure kind this model understands.
pub const FLEXURE_KIND: &str = "beam_parallelogram";

/// A parallelogram of identical fixed-guided leaf beams (one stage of the DFM).
#[derive(Debug, Clone, PartialEq)]
pub struct BeamParallelogram {
    /// The URDF joint it realises.
    pub joint: String,
    /// Beam material.
    pub material: Material,
    /// Number of beams in parallel [-].
    pub beams: f64,
    /// Overall beam length L (the paper's 100 mm) [m].
    pub length: f64,
    /// Beam width w (out of the plane of motion) [m].
    pub width: f64,
    /// Beam thickness t (in the plane of motion) [m].
    pub thickness: f64,
    /// Length held in the clamp at each end [m].
    pub clamp_length: f64,
}

impl BeamParallelogram {
    /// Free (bending) length L_f = L − 2·clamp [m].
    pub fn free_length(&self) -> f64 {
        self.length - 2.0 * self.clamp_length
    }

    /// Area moment of the section I = w·t³/12 [m⁴] (paper: "I = wt³/12").
    pub fn second_moment(&self) -> f64 {
        rect_second_moment(self.width, self.thickness)
    }

    /// Fixed-guided beam stiffness 12·E·I/L³ at length `l` [N/m].
    pub fn beam_stiffness_at(&self, l: f64) -> f64 {
        12.0 * self.material.youngs_modulus * self.second_moment() / l.powi(3)
    }

    /// Stiffness of the parallelogram along the motion axis, n·12·E·I/L_f³ [N/m].
    pub fn stiffness(&self) -> f64 {
        self.beams * self.beam_stiffness_at(self.free_length())
    }

    /// Mass of one beam strip ρ·L·w·t [kg].
    pub fn beam_mass(&self) -> f64 {
        self.material.density * self.length * self.width * self.thickness
    }

    /// Peak bending stress of a beam whose guided end is displaced by `deflection` [m]:
    /// σ = 3·E·t·δ/L_f² (moment 6EIδ/L² at the clamps) [Pa].
    pub fn max_stress(&self, deflection: f64) -> f64 {
        3.0 * self.material.youngs_modulus * self.thickness * deflection.abs()
            / self.free_length().powi(2)
    }
}

/// The DFM mechanics.
#[derive(Debug, Clone, PartialEq)]
pub struct DfmModel {
    /// URDF source name (for messages).
    pub source_name: String,
    /// Ground → secondary stage parallelogram.
    pub outer: BeamParallelogram,
    /// Secondary stage → motion head parallelogram.
    pub inner: BeamParallelogram,
    /// Secondary stage link name.
    pub secondary_link: String,
    /// Motion head (primary stage) link name.
    pub head_link: String,
    /// Moving mass of the secondary stage incl. half of each beam attached to it [kg].
    pub secondary_mass: f64,
    /// Moving mass of the motion head incl. VCM coil, encoder scale and half of each inner beam [kg].
    pub head_mass: f64,
    /// Travel of the motion head, ± [m] (sum of the two joints' URDF limits).
    pub travel: f64,
}

fn model_err(src: &str, element: &str, message: impl Into<String>) -> DfmError {
    DfmError::Model {
        source_name: src.into(),
        element: element.into(),
        message: message.into(),
    }
}

/// The two prismatic joints, ground → secondary stage first, along one axis.
fn serial_chain(urdf: &StageUrdf) -> Result<(&JointInfo, &JointInfo), DfmError> {
    let src = urdf.source_name.as_str();
    let movable: Vec<_> = urdf
        .joints
        .iter()
        .filter(|j| !j.loop_closure && j.joint_type != "fixed")
        .collect();
    let robot = format!("robot \"{}\"", urdf.robot);
    if movable.len() != 2 || movable.iter().any(|j| j.joint_type != "prismatic") {
        return Err(model_err(
            src,
            &robot,
            format!(
                "a DFM needs exactly two prismatic flexure joints (ground→secondary stage, secondary stage→motion head); found {:?}",
                movable.iter().map(|j| format!("{} ({})", j.name, j.joint_type)).collect::<Vec<_>>()
            ),
        ));
    }
    let children: Vec<&str> = urdf.joints.iter().map(|j| j.child.as_str()).collect();
    let is_root = |l: &str| !children.contains(&l);
    let (j1, j2) = if is_root(&movable[0].parent) && movable[1].parent == movable[0].child {
        (movable[0], movable[1])
    } else if is_root(&movable[1].parent) && movable[0].parent == movable[1].child {
        (movable[1], movable[0])
    } else {
        return Err(model_err(
            src,
            &robot,
            format!(
                "joints \"{}\" and \"{}\" must form the chain root → secondary stage → motion head",
                movable[0].name, movable[1].name
            ),
        ));
    };
    let dot: f64 = j1.axis.iter().zip(j2.axis.iter()).map(|(a, b)| a * b).sum();
    let n1: f64 = j1.axis.iter().map(|a| a * a).sum::<f64>().sqrt();
    let n2: f64 = j2.axis.iter().map(|a| a * a).sum::<f64>().sqrt();
    if (dot / (n1 * n2) - 1.0).abs() > 1e-9 {
        return Err(model_err(
            src,
            &format!("joint \"{}\"", j2.name),
            format!(
                "axis {:?} must be parallel to joint \"{}\" axis {:?} (a DFM moves along one line)",
                j2.axis, j1.name, j1.axis
            ),
        ));
    }
    Ok((j1, j2))
}

/// Rigid mass of a stage [kg]: its link plus every link fixed to it, recursively.
fn rigid_mass(u: &StageUrdf, link: &str) -> f64 {
    let own = u.inertia(link).map(|i| i.mass).unwrap_or(0.0);
    own + u
        .joints
        .iter()
        .filter(|j| !j.loop_closure && j.joint_type == "fixed" && j.parent == link)
        .map(|j| rigid_mass(u, &j.child))
        .sum::<f64>()
}

/// Half the travel of joint `name` [m]: the smaller of its URDF limits, which must bracket 0.
fn half_range(urdf: &StageUrdf, robot: &urdf_rs::Robot, name: &str) -> Result<f64, DfmError> {
    let src = urdf.source_name.as_str();
    let j = robot
        .joints
        .iter()
        .find(|j| j.name == name)
        .ok_or_else(|| {
            model_err(
                src,
                &format!("robot \"{}\"", urdf.robot),
                format!("joint \"{name}\" missing"),
            )
        })?;
    let r = j.limit.upper.min(-j.limit.lower);
    if r.is_nan() || r <= 0.0 {
        return Err(model_err(
            src,
            &format!("joint \"{name}\" limit"),
            format!(
                "lower {} / upper {} must bracket 0",
                j.limit.lower, j.limit.upper
            ),
        ));
    }
    Ok(r)
}

impl BeamParallelogram {
    /// The parallelogram realising joint `joint`: its `<flexstage:flexure>` of kind
    /// [`FLEXURE_KIND`], a whole number of beams with some free length left by the clamps.
    fn from_urdf(urdf: &StageUrdf, joint: &str) -> Result<Self, DfmError> {
        let src = urdf.source_name.as_str();
        let f = urdf.flexure(joint)?;
        if f.kind != FLEXURE_KIND {
            return Err(model_err(
                src,
                &f.place,
                format!("kind \"{}\" is not \"{FLEXURE_KIND}\"", f.kind),
            ));
        }
        let p = BeamParallelogram {
            joint: joint.into(),
            material: f.material,
            beams: f.get("beams")?,
            length: f.get("length")?,
            width: f.get("width")?,
            thickness: f.get("thickness")?,
            clamp_length: f.params.get("clamp_length").copied().unwrap_or(0.0),
        };
        if p.free_length() <= 0.0 {
            return Err(model_err(
                src,
                &f.place,
                format!(
                    "clamp_length {} m leaves no free length of the {} m beam",
                    p.clamp_length, p.length
                ),
            ));
        }
        if p.beams.fract() != 0.0 {
            return Err(model_err(
                src,
                &f.place,
                format!("beams = {} must be a whole number", p.beams),
            ));
        }
        Ok(p)
    }
}

impl DfmModel {
    /// Build from a parsed URDF. `text` is the same URDF text (joint limits are read through
    /// urdf-rs, which `StageUrdf` does not keep).
    ///
    /// Expected structure: root link → prismatic joint (flexure `beam_parallelogram`) →
    /// secondary stage → prismatic joint (flexure `beam_parallelogram`) → motion head, both
    /// joints along the same axis. Links fixed to a stage add their mass to it.
    pub fn from_urdf(urdf: &StageUrdf, text: &str) -> Result<Self, DfmError> {
        let src = urdf.source_name.as_str();
        let (j1, j2) = serial_chain(urdf)?;
        let outer = BeamParallelogram::from_urdf(urdf, &j1.name)?;
        let inner = BeamParallelogram::from_urdf(urdf, &j2.name)?;
        // Lumped beams: half of each strip moves with each end (the consistent-mass value
        // 13/35 differs by 3 g on a 1 kg head, far below anything the paper resolves).
        let secondary_mass = rigid_mass(urdf, &j1.child)
            + 0.5 * outer.beams * outer.beam_mass()
            + 0.5 * inner.beams * inner.beam_mass();
        let head_mass = rigid_mass(urdf, &j2.child) + 0.5 * inner.beams * inner.beam_mass();
        for (link, m) in [(&j1.child, secondary_mass), (&j2.child, head_mass)] {
            if m.is_nan() || m <= 0.0 {
                return Err(model_err(
                    src,
                    &format!("link \"{link}\""),
                    "a moving stage needs a positive <inertial> mass",
                ));
            }
        }
        let robot_rs = urdf_rs::read_from_string(text).map_err(|e| DfmError::Model {
            source_name: src.into(),
            element: format!("robot \"{}\"", urdf.robot),
            message: e.to_string(),
        })?;
        let travel =
            half_range(urdf, &robot_rs, &j1.name)? + half_range(urdf, &robot_rs, &j2.name)?;
        Ok(DfmModel {
            source_name: src.into(),
            outer,
            inner,
            secondary_link: j1.child.clone(),
            head_link: j2.child.clone(),
            secondary_mass,
            head_mass,
            travel,
        })
    }

    /// Mass matrix M = diag(m_s, m_p) [kg].
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&DVector::from_vec(vec![
            self.secondary_mass,
            self.head_mass,
        ]))
    }

    /// Stiffness matrix K = [[k₁+k₂, −k₂], [−k₂, k₂]] [N/m].
    pub fn stiffness_matrix(&self) -> DMatrix<f64> {
        let (k1, k2) = (self.outer.stiffness(), self.inner.stiffness());
        DMatrix::from_row_slice(2, 2, &[k1 + k2, -k2, -k2, k2])
    }

    /// Input matrix: the VCM force acts on the motion head [-].
    pub fn input_matrix(&self) -> DMatrix<f64> {
        DMatrix::from_column_slice(2, 1, &[0.0, 1.0])
    }

    /// Static stiffness at the motion head k = k₁k₂/(k₁+k₂) [N/m].
    pub fn static_stiffness(&self) -> f64 {
        let (k1, k2) = (self.outer.stiffness(), self.inner.stiffness());
        k1 * k2 / (k1 + k2)
    }

    /// Static displacements [x_s, x_p] [m] under a force `force` [N] on the motion head.
    pub fn static_deflection(&self, force: f64) -> [f64; 2] {
        let (k1, k2) = (self.outer.stiffness(), self.inner.stiffness());
        let xp = force / self.static_stiffness();
        [k2 * xp / (k1 + k2), xp]
    }

    /// Undamped modes (primary mode first) [rad/s].
    pub fn modes(&self) -> Result<Modes, DfmError> {
        Ok(modes(&self.mass_matrix(), &self.stiffness_matrix())?)
    }

    /// Mechanical damping with modal ratio `zeta` for both modes [N·s/m].
    pub fn mechanical_damping(&self, zeta: f64) -> Result<DMatrix<f64>, DfmError> {
        let md = self.modes()?;
        Ok(modal_damping(&self.mass_matrix(), &md, &[zeta]))
    }

    /// Damping with the amplifier driving the coil: mechanical plus the back-EMF damping
    /// `c_e` [N·s/m] acting on the motion head [N·s/m].
    pub fn total_damping(&self, zeta: f64, c_e: f64) -> Result<DMatrix<f64>, DfmError> {
        let mut c = self.mechanical_damping(zeta)?;
        c[(1, 1)] += c_e;
        Ok(c)
    }

    /// Continuous-time poles with positive imaginary part, ascending |λ| [rad/s], of
    /// M q̈ + C q̇ + K q = 0. Each gives ω_n = |λ| and ζ = −Re λ/|λ|.
    pub fn poles(&self, c: &DMatrix<f64>) -> Vec<Complex<f64>> {
        let m = self.mass_matrix();
        let minv = m.try_inverse().expect("diagonal positive mass");
        let mut a = DMatrix::zeros(4, 4);
        a.view_mut((0, 2), (2, 2))
            .copy_from(&DMatrix::identity(2, 2));
        a.view_mut((2, 0), (2, 2))
            .copy_from(&(-&minv * self.stiffness_matrix()));
        a.view_mut((2, 2), (2, 2)).copy_from(&(-&minv * c));
        let mut p: Vec<Complex<f64>> = a
            .complex_eigenvalues()
            .iter()
            .copied()
            .filter(|l| l.im > 0.0)
            .collect();
        p.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
        p
    }

    /// Receptance of the motion head x_p/F at angular frequency `omega` [m/N].
    pub fn receptance(&self, c: &DMatrix<f64>, omega: f64) -> Complex<f64> {
        let (m, k) = (self.mass_matrix(), self.stiffness_matrix());
        let z = |i: usize, j: usize| {
            Complex::new(k[(i, j)] - omega * omega * m[(i, j)], omega * c[(i, j)])
        };
        let det = z(0, 0) * z(1, 1) - z(0, 1) * z(1, 0);
        z(0, 0) / det
    }
}

/// A DFM with the paper's geometry and round masses, for unit tests that must not read files.
#[cfg(test)]
pub(crate) fn test_model() -> DfmModel {
    let p = BeamParallelogram {
        joint: "j".into(),
        material: Material::BECU_C17200,
        beams: 2.0,
        length: 0.1,
        width: 0.02,
        thickness: 0.5e-3,
        clamp_length: 0.0,
    };
    DfmModel {
        source_name: "test".into(),
        outer: BeamParallelogram {
            joint: "outer".into(),
            ..p.clone()
        },
        inner: BeamParallelogram {
            joint: "inner".into(),
            ..p
        },
        secondary_link: "s".into(),
        head_link: "h".into(),
        secondary_mass: 0.1,
        head_mass: 0.5,
        travel: 0.01,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beams(clamp: f64) -> BeamParallelogram {
        BeamParallelogram {
            joint: "j".into(),
            material: Material::BECU_C17200,
            beams: 2.0,
            length: 0.1,
            width: 0.02,
            thickness: 0.5e-3,
            clamp_length: clamp,
        }
    }

    /// Two nominal parallelograms in series, 0.1 kg secondary stage, 1 kg motion head.
    fn nominal_pair() -> DfmModel {
        let p = beams(0.0);
        DfmModel {
            source_name: "t".into(),
            outer: p.clone(),
            inner: p,
            secondary_link: "s".into(),
            head_link: "h".into(),
            secondary_mass: 0.1,
            head_mass: 1.0,
            travel: 0.01,
        }
    }

    #[test]
    fn parallelogram_of_nominal_beams_is_the_papers_0_65_n_per_mm() {
        // 24·E·I/L³ with E = 130 GPa, w = 20 mm, t = 0.5 mm, L = 100 mm (docs/papers.md §4(g)2).
        let p = beams(0.0);
        assert!((p.stiffness() - 650.0).abs() < 1e-9, "{}", p.stiffness());
        // One beam, and the paper's Eq. (1) for the whole DFM: 12·E·I/L³ = 0.325 N/mm.
        assert!((p.beam_stiffness_at(0.1) - 325.0).abs() < 1e-9);
    }

    #[test]
    fn series_parallelograms_halve_the_stiffness_and_the_secondary_moves_half() {
        let m = nominal_pair();
        assert!((m.static_stiffness() - 325.0).abs() < 1e-9);
        let [xs, xp] = m.static_deflection(1.0);
        assert!((xp - 1.0 / 325.0).abs() < 1e-12 && (xs - xp / 2.0).abs() < 1e-12);
        // K·q = B·F at the static solution.
        let r = m.stiffness_matrix() * DVector::from_vec(vec![xs, xp]) - m.input_matrix() * 1.0;
        assert!(r.norm() < 1e-12);
    }

    #[test]
    fn poles_match_receptance_peak_and_undamped_modes() {
        let m = nominal_pair();
        let c = m.mechanical_damping(0.02).unwrap();
        let poles = m.poles(&c);
        let md = m.modes().unwrap();
        for (p, w) in poles.iter().zip(md.omega.iter()) {
            assert!((p.norm() - w).abs() < 1e-9 * w);
            assert!((-p.re / p.norm() - 0.02).abs() < 1e-9);
        }
        // DC receptance = 1/k.
        assert!((m.receptance(&c, 0.0).re - 1.0 / 325.0).abs() < 1e-12);
    }
}
