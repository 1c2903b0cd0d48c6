//! A Preisach relay plane, the truth form of stack hysteresis: relays with switching-up
//! threshold α and switching-down threshold β ≤ α on a grid over the input range, density
//! exp(−r/r₀)·exp(−(c − c̄)²/2s²) in half-width r = (α − β)/2 and centre c = (α + β)/2,
//! normalised so the relay outputs (±1) sum to at most ±h_max. A density that depends on the
//! relay centre is what no Prandtl–Ishlinskii operator (the library's fitted form) can
//! represent. The loop is written as a bounded deviation from the straight line through its
//! ends, so the major loop's end-to-end slope stays the nominal gain: the stack's datasheet
//! stroke per volt is measured on that loop.

/// Relay plane with its state.
#[derive(Debug, Clone)]
pub struct Preisach {
    alpha: Vec<f64>,
    beta: Vec<f64>,
    mu: Vec<f64>,
    up: Vec<bool>,
    /// Slope of the major loop's chord 2·h_max/(hi − lo) [-].
    chord: f64,
    mid: f64,
    /// Deviation at the state of the first sample (removed: the record starts at rest) [m].
    zero: f64,
}

impl Preisach {
    /// A plane over the input range [lo, hi] [m], `grid` thresholds per axis; total weight
    /// h_max [m], density scales r₀ and s [m]; piezo sense (on a rising input the output lags).
    pub fn new(lo: f64, hi: f64, h_max: f64, r0: f64, spread: f64, grid: usize) -> Self {
        let c_bar = 0.5 * (lo + hi);
        let step = (hi - lo) / grid.max(1) as f64;
        let (mut alpha, mut beta, mut mu) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..=grid {
            for j in 0..=i {
                let (a, b) = (lo + i as f64 * step, lo + j as f64 * step);
                let (r, c) = (0.5 * (a - b), 0.5 * (a + b));
                alpha.push(a);
                beta.push(b);
                mu.push((-r / r0).exp() * (-(c - c_bar).powi(2) / (2.0 * spread * spread)).exp());
            }
        }
        let total: f64 = mu.iter().sum::<f64>().max(1e-300);
        mu.iter_mut().for_each(|m| *m *= h_max / total);
        let n = mu.len();
        Preisach {
            alpha,
            beta,
            mu,
            up: vec![false; n],
            chord: 2.0 * h_max / (hi - lo).max(1e-300),
            mid: c_bar,
            zero: 0.0,
        }
    }

    /// Put the plane on the ascending branch at `x0` (the input rose from below to its first
    /// value) and take that state's deviation as zero.
    pub fn start(&mut self, x0: f64) {
        for (u, &a) in self.up.iter_mut().zip(&self.alpha) {
            *u = a <= x0;
        }
        self.zero = 0.0;
        self.zero = self.deviation(x0);
    }

    fn deviation(&self, x: f64) -> f64 {
        let h: f64 = self
            .mu
            .iter()
            .zip(&self.up)
            .map(|(m, &u)| if u { *m } else { -*m })
            .sum();
        h - self.chord * (x - self.mid) - self.zero
    }

    /// Feed input `x` [m]; returns the hysteretic deviation added to the displacement [m].
    pub fn update(&mut self, x: f64) -> f64 {
        for ((u, &a), &b) in self.up.iter_mut().zip(&self.alpha).zip(&self.beta) {
            if x >= a {
                *u = true;
            } else if x <= b {
                *u = false;
            }
        }
        self.deviation(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_lags_on_rising_input_and_returns_to_its_points() {
        let mut p = Preisach::new(0.0, 10e-6, 0.5e-6, 2e-6, 10e-6, 30);
        p.start(0.0);
        let up = p.update(5e-6);
        p.update(10e-6);
        let down = p.update(5e-6);
        assert!(down - up > 0.1e-6, "rising below falling: {up} {down}");
        // Return-point memory: back to 10 µm, the deviation of the first visit.
        let top1 = p.update(10e-6);
        p.update(7e-6);
        let top2 = p.update(10e-6);
        assert!((top1 - top2).abs() < 1e-15);
    }
}
