//! One actuation line as "an elastic element and a force actuator working in parallel" —
//! paper 001 Eqs. 1–9 and Appendix B; Eq. 18 (the beam force), Eq. 42 (single-line
//! stiffness identification) and the stroke-loss sizing rule.
//!
//! Generalised coordinates of line i (Eqs. 1–2 with α1 ≈ α5 ≈ 0, α2 = α3 = α4 = δ1/a):
//! the beam deformation δ1 and the pillar compression δ3, with x = (b/a)·δ1 − δ3 (Eq. 1).
//! The energy (Eq. 5)
//!
//! ```text
//!   U = ½k_e1(δ1 − δp)² + ½k_e3·δ3² + ½K_b·(δ1/a)²,     K_b = k_b,2 + k_b,3 + k_b,4
//! ```
//!
//! loaded by a downward force F on the pillar top is stationary at F = k_e3·δ3 (Eq. 6) and
//! F·b/a = k_e1(δp − δ1) − K_b·δ1/a² (Eq. 7), which give (Eq. 9)
//!
//! ```text
//!   x = A1·δp − A2·F,   A1 = k_e1·a·b/(k_e1a² + K_b),   A2 = 1/k_e3 + b²/(k_e1a² + K_b)
//!   F1 = k_e1(δp − δ1) = B1·F + B2·x,   B1 = b/a + K_b/(a·b·k_e3),   B2 = K_b/(a·b)   (Eq. 18)
//! ```
//!
//! with k_e1 = (1/k_a,1 + 1/k_a,2 + 1/k_p)⁻¹ (beam: flexure 1, APA, flexure 2 in series) and
//! k_e3 = (1/k_a,4 + 1/k_a,5)⁻¹ (pillar). k_p is the APA stiffness the model is given: in the
//! paper's construction the stiffness at constant charge, δp being the actuator's free
//! displacement α_pzt·q.

use super::geometry::LineGeometry;

/// The reduced model of one actuation line (all quantities of Appendix B).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuationLine {
    /// Lever input arm a [m].
    pub a: f64,
    /// Lever output arm b [m].
    pub b: f64,
    /// APA axial stiffness k_p used in k_e1 [N/m].
    pub k_p: f64,
    /// Equivalent axial stiffness of the beam k_e1 [N/m].
    pub k_e1: f64,
    /// Equivalent axial stiffness of the pillar k_e3 [N/m].
    pub k_e3: f64,
    /// K_b = k_b,2 + k_b,3 + k_b,4, the bending stiffness the lever rotation meets [N·m/rad].
    pub k_bsum: f64,
    /// A1: variation of x with δp [-].
    pub a1: f64,
    /// A2: variation of x with F (line compliance) [m/N].
    pub a2: f64,
    /// B1: variation of F1 with F [-].
    pub b1: f64,
    /// B2: variation of F1 with x [N/m].
    pub b2: f64,
    /// Axial stiffness k_a,1, k_a,2 (beam) and k_a,4, k_a,5 (pillar) [N/m].
    pub k_a: [f64; 4],
    /// Bending stiffness k_b,2, k_b,3, k_b,4 [N·m/rad].
    pub k_b234: [f64; 3],
}

impl ActuationLine {
    /// From the lever arms, the axial stiffness k_a,1, k_a,2, k_a,4, k_a,5 [N/m], the bending
    /// stiffness k_b,2, k_b,3, k_b,4 [N·m/rad] and the APA stiffness `k_p` [N/m].
    pub fn from_parts(a: f64, b: f64, k_a: [f64; 4], k_b234: [f64; 3], k_p: f64) -> Self {
        let k_e1 = 1.0 / (1.0 / k_a[0] + 1.0 / k_a[1] + 1.0 / k_p);
        let k_e3 = 1.0 / (1.0 / k_a[2] + 1.0 / k_a[3]);
        let k_bsum: f64 = k_b234.iter().sum();
        let den = k_e1 * a * a + k_bsum;
        ActuationLine {
            a,
            b,
            k_p,
            k_e1,
            k_e3,
            k_bsum,
            a1: k_e1 * a * b / den,
            a2: 1.0 / k_e3 + b * b / den,
            b1: b / a + k_bsum / (a * b * k_e3),
            b2: k_bsum / (a * b),
            k_a,
            k_b234,
        }
    }

    /// The line of `geometry` with APA stiffness `k_p` [N/m].
    pub fn from_geometry(geometry: &LineGeometry, k_p: f64) -> Self {
        let f = &geometry.flexures;
        ActuationLine::from_parts(
            geometry.a,
            geometry.b,
            [
                f[0].stiffness.k_a,
                f[1].stiffness.k_a,
                f[3].stiffness.k_a,
                f[4].stiffness.k_a,
            ],
            [f[1].stiffness.k_b, f[2].stiffness.k_b, f[3].stiffness.k_b],
            k_p,
        )
    }

    /// The same line with APA stiffness `k_p` [N/m].
    pub fn with_apa_stiffness(&self, k_p: f64) -> Self {
        ActuationLine::from_parts(self.a, self.b, self.k_a, self.k_b234, k_p)
    }

    /// Vertical displacement of the pillar top x = A1·δp − A2·F (Eq. 9) [m] for a free
    /// actuator displacement `delta_p` [m] and a downward load `force` [N].
    pub fn displacement(&self, delta_p: f64, force: f64) -> f64 {
        self.a1 * delta_p - self.a2 * force
    }

    /// Beam (actuator) force F1 = B1·F + B2·x (Eq. 18) [N], compressive positive.
    pub fn beam_force(&self, force: f64, x: f64) -> f64 {
        self.b1 * force + self.b2 * x
    }

    /// Beam deformation δ1 = δp − F1/k_e1 (Eq. 8) [m].
    pub fn beam_deformation(&self, delta_p: f64, beam_force: f64) -> f64 {
        delta_p - beam_force / self.k_e1
    }

    /// Pillar compression δ3 = F/k_e3 (Eq. 6) [m].
    pub fn pillar_compression(&self, force: f64) -> f64 {
        force / self.k_e3
    }

    /// Elongation of the APA itself δp − F1/k_p [m] (what its strain gauge sees).
    pub fn apa_elongation(&self, delta_p: f64, beam_force: f64) -> f64 {
        delta_p - beam_force / self.k_p
    }

    /// Stroke reduction due to the system stiffness at zero external load, 1 − x/((b/a)·δp)
    /// = K_b/(k_e1a² + K_b) [-] (sizing rule 2: below 20 %).
    pub fn stroke_loss(&self) -> f64 {
        1.0 - self.a1 * self.a / self.b
    }

    /// δ1/δp at zero external load, k_e1a²/(k_e1a² + K_b) (Eq. 42) [-].
    pub fn eq42_ratio(&self) -> f64 {
        let k = self.k_e1 * self.a * self.a;
        k / (k + self.k_bsum)
    }

    /// K_b/(k_e1·a²) recovered from a measured Eq. 42 ratio `r` = δ1/δp [-].
    pub fn bending_to_axial_from_eq42(r: f64) -> f64 {
        1.0 / r - 1.0
    }

    /// Exact static map from the strain-gauge elongation to the line displacement:
    /// x = g_sg·δ_sg − g_F·F, from δ_sg = δp − F1/k_p with Eqs. 9 and 18.
    /// Returns (g_sg [-], g_F [m/N]).
    pub fn sg_position_gains(&self) -> (f64, f64) {
        let den = 1.0 / self.a1 - self.b2 / self.k_p;
        (1.0 / den, (self.a2 / self.a1 - self.b1 / self.k_p) / den)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 2 with a = b = 40 mm and k_p = 2 N/µm.
    fn line() -> ActuationLine {
        ActuationLine::from_parts(
            0.04,
            0.04,
            [1.7e7, 1.8e7, 2.5e7, 2.5e7],
            [104.7, 209.4, 110.7],
            2.0e6,
        )
    }

    #[test]
    fn appendix_b_values_for_table_2() {
        let l = line();
        // docs/papers.md §2(c) [D]: K_b = 424.8 N·m/rad, k_e3 = 1.25e7 N/m; §2(f): A1 = 0.86,
        // A2 = 6.08e-7 m/N for a = b = 40 mm.
        assert!((l.k_bsum - 424.8).abs() < 1e-9);
        assert!((l.k_e3 - 1.25e7).abs() < 1e-3);
        assert!((l.a1 - 0.86).abs() < 0.005, "{}", l.a1);
        assert!((l.a2 / 6.08e-7 - 1.0).abs() < 0.002, "{}", l.a2);
        assert!((l.k_e1 - 1.0 / (1.0 / 1.7e7 + 1.0 / 1.8e7 + 1.0 / 2.0e6)).abs() < 1e-6);
    }

    #[test]
    fn eq9_and_eq18_are_the_stationary_point_of_the_eq5_energy() {
        let l = line();
        let (dp, f) = (30e-6, 12.0);
        // Minimise U + F·x over (δ1, δ3) by solving the 2×2 gradient system directly.
        let ka = l.k_e1 + l.k_bsum / (l.a * l.a);
        let d1 = (l.k_e1 * dp - f * l.b / l.a) / ka;
        let d3 = f / l.k_e3;
        let x = l.b / l.a * d1 - d3;
        assert!((x - l.displacement(dp, f)).abs() < 1e-15);
        // Beam force from the actuator side equals Eq. 18 from the load side.
        let f1 = l.k_e1 * (dp - d1);
        assert!((f1 - l.beam_force(f, x)).abs() < 1e-9 * f1.abs());
        assert!((l.beam_deformation(dp, f1) - d1).abs() < 1e-18);
        // Lever moment balance (Eq. 3): F1·a = F·b + K_b·δ1/a.
        assert!((f1 * l.a - f * l.b - l.k_bsum * d1 / l.a).abs() < 1e-12);
    }

    #[test]
    fn stroke_loss_is_below_twenty_percent_and_eq42_inverts() {
        let l = line();
        assert!(l.stroke_loss() < 0.20, "{}", l.stroke_loss());
        assert!((l.stroke_loss() + l.eq42_ratio() - 1.0).abs() < 1e-12);
        let kb_over = ActuationLine::bending_to_axial_from_eq42(l.eq42_ratio());
        assert!((kb_over - l.k_bsum / (l.k_e1 * l.a * l.a)).abs() < 1e-12);
    }

    #[test]
    fn strain_gauge_map_inverts_the_line_model() {
        let l = line();
        let (g, gf) = l.sg_position_gains();
        for &(dp, f) in &[(10e-6, 0.0), (50e-6, -3.0), (-5e-6, 20.0)] {
            let x = l.displacement(dp, f);
            let sg = l.apa_elongation(dp, l.beam_force(f, x));
            assert!((g * sg - gf * f - x).abs() < 1e-16, "{dp} {f}");
        }
        // The paper's b/a alone is a few percent off (flexure and pillar compression).
        assert!((g / (l.b / l.a) - 1.0).abs() > 0.01);
    }
}
