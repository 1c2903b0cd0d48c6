//! The tripod as its URDF describes it: the position of every flexure of the three actuation
//! lines, their principal axes and Table 2 stiffness, the line masses and the platform inertia.
//!
//! Naming (urdf/tripod_3axis.urdf): for line `i` ∈ {a, b, c} the joints `flexure_1_i` (base →
//! beam_outer_i, P1), `apa_i` (beam_outer_i → beam_inner_i, prismatic along the APA axis),
//! `flexure_2_i` (loop, beam_inner_i → lever_i, P2), `flexure_3_i` (base → lever_i, the pivot
//! P3), `flexure_4_i` (lever_i → pillar_i, P4) and `flexure_5_i` (loop, pillar_i → platform,
//! P5); the platform link is `platform`. Each flexure joint carries
//! `<flexstage:flexure kind="lumped_hinge" k_b k_b2 k_t k_a k_s>` and each APA joint
//! `<flexstage:flexure kind="apa_mount" length k_lateral k_bend k_torsion>`.
//!
//! Torsion (ligament) axes are not in the URDF; they follow from the design: the beam
//! direction for flexures 1 and 2, the vertical for the pivot flexure 3, the pillar for
//! flexures 4 and 5. The principal axis is the joint axis.

use nalgebra::Vector3;

mod urdf_reader;

/// Stiffness of one lumped flexure hinge (paper 001 Table 2 plus k_s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexureStiffness {
    /// Bending stiffness about the principal (working) axis k_b [N·m/rad].
    pub k_b: f64,
    /// Bending stiffness about the third axis k_b2 [N·m/rad].
    pub k_b2: f64,
    /// Torsional stiffness about the ligament axis k_t [N·m/rad].
    pub k_t: f64,
    /// Axial stiffness along the ligament k_a [N/m].
    pub k_a: f64,
    /// Transverse translational stiffness of the lumped hinge k_s [N/m] (our assumption).
    pub k_s: f64,
}

/// The APA shell and its unions p1, p2 in the directions other than the APA axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApaMount {
    /// Length between the unions Pp1, Pp2 [m].
    pub length: f64,
    /// Lateral (shear) stiffness across the APA axis [N/m].
    pub k_lateral: f64,
    /// Bending stiffness about both axes across the APA axis [N·m/rad].
    pub k_bend: f64,
    /// Torsional stiffness about the APA axis [N·m/rad].
    pub k_torsion: f64,
}

/// A flexure placed in the world: position, ligament (torsion) axis, principal axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacedFlexure {
    /// Centre of the hinge in the base frame [m].
    pub position: Vector3<f64>,
    /// Unit ligament axis (torsion, axial force) in the base frame [-].
    pub ligament: Vector3<f64>,
    /// Unit principal bending axis (the joint axis) in the base frame [-].
    pub principal: Vector3<f64>,
    /// Stiffness.
    pub stiffness: FlexureStiffness,
}

/// Masses of one line that move with it, for the kinetic energy (Eq. 12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineMasses {
    /// Pillar mass, moving vertically with x_i [kg].
    pub pillar_kg: f64,
    /// Lever moment of inertia about the pivot axis, rotating by x_i/b [kg·m²].
    pub lever_pivot_kg_m2: f64,
    /// Moving beam segment with the moving half of the APA, translating by (a/b)·x_i [kg].
    pub beam_inner_kg: f64,
}

/// One actuation line.
#[derive(Debug, Clone, PartialEq)]
pub struct LineGeometry {
    /// Line name ("a", "b", "c").
    pub name: String,
    /// Flexures 1…5 (index 0…4).
    pub flexures: [PlacedFlexure; 5],
    /// Centre of the APA between the unions [m].
    pub apa_centre: Vector3<f64>,
    /// Unit APA axis in its extension direction [-].
    pub apa_axis: Vector3<f64>,
    /// APA shell and unions.
    pub apa_mount: ApaMount,
    /// Lever input arm a: moment arm of the beam force about the pivot [m].
    pub a: f64,
    /// Lever output arm b: moment arm of the pillar force about the pivot [m].
    pub b: f64,
    /// ã of Eqs. 21–22 (paper sign, x_l = L3·φ − ã·ψ) [m].
    pub a_tilde: f64,
    /// Beam length P1–P2, L1 [m].
    pub l1: f64,
    /// Pillar length P4–P5, L3 [m].
    pub l3: f64,
    /// Unit longitudinal direction of the line (Fig. 4): the pillar top's motion for a pillar
    /// rotation about the principal axis [-].
    pub longitudinal: Vector3<f64>,
    /// Attachment point P5 relative to the platform centre [m].
    pub attachment: Vector3<f64>,
    /// Masses.
    pub masses: LineMasses,
}

impl LineGeometry {
    /// Radius of the attachment point, r [m].
    pub fn radius(&self) -> f64 {
        (self.attachment.x.powi(2) + self.attachment.y.powi(2)).sqrt()
    }

    /// Transversal direction (Fig. 5): horizontal, perpendicular to the longitudinal one [-].
    pub fn transversal(&self) -> Vector3<f64> {
        Vector3::z().cross(&self.longitudinal).normalize()
    }
}

/// The platform's rigid-body inertia about its centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatformInertia {
    /// Mass m [kg].
    pub mass: f64,
    /// J_x about the x axis through the centre [kg·m²].
    pub jx: f64,
    /// J_y [kg·m²].
    pub jy: f64,
    /// J_z [kg·m²].
    pub jz: f64,
    /// Centre of the platform frame in the base frame [m].
    pub centre: Vector3<f64>,
}

/// The tripod from its URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct TripodGeometry {
    /// Source name (file) for messages.
    pub source_name: String,
    /// Lines a, b, c.
    pub lines: Vec<LineGeometry>,
    /// Platform inertia.
    pub platform: PlatformInertia,
    /// Movable tree joints (the `joint_states` names).
    pub joint_names: Vec<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = include_str!("../../../../urdf/tripod_3axis.urdf");

    #[test]
    fn reads_the_three_lines_with_the_documented_geometry() {
        let g = TripodGeometry::from_urdf(URDF, "tripod_3axis.urdf").unwrap();
        assert_eq!(g.lines.len(), 3);
        for l in &g.lines {
            assert!(
                (l.a - 0.040).abs() < 1e-12 && (l.b - 0.040).abs() < 1e-12,
                "{}",
                l.name
            );
            assert!((l.l3 - 0.040).abs() < 1e-12 && (l.l1 - 0.060).abs() < 1e-12);
            assert!((l.a_tilde - 0.040).abs() < 1e-12, "{}", l.a_tilde);
            assert!((l.radius() - 0.120).abs() < 1e-12);
            assert!(l.attachment.z.abs() < 1e-12);
            assert_eq!(l.flexures[3].stiffness.k_b2, 46032.0);
            // Longitudinal = radially outwards (the line lies in a radial plane).
            let radial = Vector3::new(l.attachment.x, l.attachment.y, 0.0).normalize();
            assert!((l.longitudinal - radial).norm() < 1e-9);
        }
        assert!(g.joint_names.contains(&"platform_z".to_string()));
        assert!(g.joint_names.contains(&"apa_b".to_string()));
    }

    #[test]
    fn a_tilted_pillar_or_missing_stiffness_names_the_place() {
        let bad = URDF.replacen(
            "origin xyz=\"0 0 0.04\"/><axis xyz=\"0 1 0\"/></flexstage:loop_joint>",
            "origin xyz=\"0.01 0 0.04\"/><axis xyz=\"0 1 0\"/></flexstage:loop_joint>",
            1,
        );
        let e = TripodGeometry::from_urdf(&bad, "t.urdf")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t.urdf") && e.contains("flexure_5_a") && e.contains("vertical"),
            "{e}"
        );
        let bad = URDF.replacen(" k_s=\"17000000\"", "", 1);
        let e = TripodGeometry::from_urdf(&bad, "t.urdf")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t.urdf") && e.contains("flexure_1_a") && e.contains("k_s"),
            "{e}"
        );
    }
}
