//! First and second displacement-loss models (paper 000 Eqs. 4–6): the PPCA (k_PPCA), the
//! external preload mechanism (k_pr) and the platform input port (k_k) are three springs in
//! series carrying the same force, δ_k·k_k = (δ_PPCA − δ_k − δ_pr)·k_PPCA = δ_pr·k_pr.

/// Stiffnesses of the three series springs [N/m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesSprings {
    /// PPCA stiffness k_PPCA [N/m].
    pub k_ppca: f64,
    /// External preload mechanism stiffness k_pr [N/m].
    pub k_pr: f64,
    /// Platform input stiffness k_k [N/m].
    pub k_k: f64,
}

impl SeriesSprings {
    fn sum(&self) -> f64 {
        self.k_pr * self.k_k + self.k_ppca * self.k_k + self.k_pr * self.k_ppca
    }

    /// Eq. 5: preload displacement variation δ_pr [m] for a nominal displacement δ_PPCA [m].
    pub fn delta_pr(&self, delta_ppca: f64) -> f64 {
        self.k_k * self.k_ppca * delta_ppca / self.sum()
    }

    /// Eq. 6: actual input displacement of the platform δ_k [m].
    pub fn delta_k(&self, delta_ppca: f64) -> f64 {
        self.k_pr * self.k_ppca * delta_ppca / self.sum()
    }

    /// First DLM, δ_pr/δ_PPCA [fraction].
    pub fn first_dlm(&self) -> f64 {
        self.delta_pr(1.0)
    }

    /// Second DLM, interpretation A of docs/papers.md §1(e): the PPCA's own compression
    /// (δ_PPCA − δ_k − δ_pr)/δ_PPCA [fraction].
    pub fn second_dlm(&self) -> f64 {
        1.0 - self.delta_k(1.0) - self.delta_pr(1.0)
    }

    /// Transmission δ_k/δ_PPCA = 1 − DLM1 − DLM2 [fraction].
    pub fn transmission(&self) -> f64 {
        self.delta_k(1.0)
    }

    /// Series stiffness of PPCA and preload as seen by the port, 1/(1/k_PPCA + 1/k_pr) [N/m].
    pub fn actuator_stiffness(&self) -> f64 {
        1.0 / (1.0 / self.k_ppca + 1.0 / self.k_pr)
    }

    /// The k_pr and k_k that give the first and second DLM `d1`, `d2` [fractions] for this
    /// k_PPCA (the inverse of Eqs. 5–6): d2/d1 = k_pr/k_PPCA, and d1 fixes k_k.
    pub fn from_losses(k_ppca: f64, d1: f64, d2: f64) -> SeriesSprings {
        let k_pr = k_ppca * d2 / d1;
        // d1 = k_k k_P / (k_k (k_pr + k_P) + k_pr k_P)  →  k_k = d1 k_pr k_P / (k_P − d1 (k_pr + k_P))
        let k_k = d1 * k_pr * k_ppca / (k_ppca - d1 * (k_pr + k_ppca));
        SeriesSprings { k_ppca, k_pr, k_k }
    }
}

/// Third DLM of a chain of levers: 1 − Π(1 − r_l,j) [fraction] (Table 5's total).
pub fn total_lever_loss(losses: &[f64]) -> f64 {
    1.0 - losses.iter().map(|r| 1.0 - r).product::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forces_balance_in_the_three_springs() {
        let s = SeriesSprings {
            k_ppca: 19e6,
            k_pr: 43.2e6,
            k_k: 13.47e6,
        };
        let d = 45e-6;
        let (dpr, dk) = (s.delta_pr(d), s.delta_k(d));
        let f1 = dk * s.k_k;
        let f2 = (d - dk - dpr) * s.k_ppca;
        let f3 = dpr * s.k_pr;
        assert!((f1 - f2).abs() < 1e-9 * f1 && (f1 - f3).abs() < 1e-9 * f1);
    }

    #[test]
    fn reference_values_reproduce_table5_calculation() {
        // docs/papers.md §1(f): k_pr 43.2, k_k 13.47 N/µm give 15.43 % and 35.08 % (±0.05 %).
        let s = SeriesSprings {
            k_ppca: 19e6,
            k_pr: 43.2e6,
            k_k: 13.47e6,
        };
        assert!((s.first_dlm() - 0.1543).abs() < 5e-4, "{}", s.first_dlm());
        assert!((s.second_dlm() - 0.3508).abs() < 5e-4, "{}", s.second_dlm());
        let back = SeriesSprings::from_losses(19e6, s.first_dlm(), s.second_dlm());
        assert!((back.k_pr - s.k_pr).abs() < 1.0 && (back.k_k - s.k_k).abs() < 1.0);
    }

    #[test]
    fn table5_third_dlm_totals() {
        // Table 5: 1 − (1 − 20.92 %)(1 − 14.00 %) = 31.99 % (printed 32.00), test 15.87 %.
        assert!((total_lever_loss(&[0.2092, 0.14]) - 0.3199).abs() < 1e-4);
        assert!((total_lever_loss(&[0.0954, 0.07]) - 0.1587).abs() < 1e-4);
    }
}
