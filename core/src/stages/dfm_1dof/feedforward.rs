//! Model-based feedforward: the inverse of the *identified* plant G(s) = b/(s² + a₁s + a₀)
//! (from the simulated sweep, never the simulator's parameters), F_ff = (r̈ + a₁ṙ + a₀r)/b,
//! evaluated ahead by the known loop delay so the force arrives when the reference needs it.
//!
//! Why it is needed (docs/papers.md §4(g)4): the 5 Hz scan runs above the 3.9 Hz resonance; a ZN
//! PID leaves |S(j2π·5)| ≈ 0.03, i.e. ≈ 90 µm on a 3000 µm scan. With feedforward the
//! feedback only has to correct the model error, e = S·(1 − P/P̂)·r.

use super::identify::SecondOrderFit;
use super::reference::Reference;

/// Inverse-model feedforward with preview.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseModelFeedforward {
    /// The identified plant [m/N].
    pub model: SecondOrderFit,
    /// How far ahead the reference is read [s]: (d + ½)·T_s — d samples of loop delay plus
    /// half a sample of DAC hold.
    pub preview: f64,
}

impl InverseModelFeedforward {
    /// Feedforward for a loop with `delay_samples` of delay at sample time `ts` [s].
    pub fn new(model: SecondOrderFit, delay_samples: usize, ts: f64) -> Self {
        InverseModelFeedforward {
            model,
            preview: (delay_samples as f64 + 0.5) * ts,
        }
    }

    /// Force for the reference at time `t` [s] → [N].
    pub fn force(&self, reference: &dyn Reference, t: f64) -> f64 {
        let tp = t + self.preview;
        let m = &self.model;
        (reference.rdd(tp) + m.a1 * reference.rd(tp) + m.a0 * reference.r(tp)) / m.b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::dfm_1dof::reference::Sine;

    #[test]
    fn inverse_of_the_model_reproduces_the_reference_through_the_model() {
        // Steady state: G(jω)·F_ff(jω) = R(jω) for a sine, i.e. |F| = |R|/|G|.
        let g = SecondOrderFit {
            b: 0.93,
            a1: 2.346,
            a0: 600.7,
        };
        let ff = InverseModelFeedforward {
            model: g,
            preview: 0.0,
        };
        let s = Sine {
            amplitude: 3e-3,
            frequency: 5.0,
        };
        let w = 2.0 * std::f64::consts::PI * 5.0;
        let peak = (0..2000)
            .map(|k| ff.force(&s, k as f64 * 1e-4).abs())
            .fold(0.0, f64::max);
        let expect = 3e-3 / g.eval(w).norm();
        assert!((peak - expect).abs() / expect < 1e-4, "{peak} vs {expect}");
    }
}
