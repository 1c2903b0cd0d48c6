//! The DFM's law on the [`Motion`](crate::limits::motion::Motion) step: the PID on the encoder
//! pose (gains from [`DfmLimits::gains`]: the file's, the start-up Ziegler–Nichols ones or a
//! live change), force on x [N]; the safe state is force zero (the coil current off, the
//! flexures return the head home) with the PID reset.

use crate::limits::dfm::DfmLimits;
use crate::limits::motion::Law;
use crate::stages::dfm_1dof::controller::{DfmController, Step};
use crate::stages::dfm_1dof::params::ControllerParams;
use crate::stages::dfm_1dof::DfmSetup;

/// The DFM controller's law: params, the chain's limits and the PID state.
#[derive(Debug, Clone)]
pub struct DfmLaw<'a> {
    limits: &'a DfmLimits,
    p: ControllerParams,
    /// Period [s].
    ts: f64,
    /// Largest force the amplifier chain gives [N].
    max_force: f64,
    /// The head's travel [m].
    travel: f64,
    ctrl: DfmController,
}

impl<'a> DfmLaw<'a> {
    /// A fresh law of `s` with `limits` and params `p` (period 1/`rate_hz`).
    pub fn new(limits: &'a DfmLimits, s: &DfmSetup, p: &ControllerParams) -> Self {
        let (ts, max_force, travel) = (1.0 / p.rate_hz, s.chain().max_force(), s.model.travel);
        DfmLaw {
            limits,
            p: p.clone(),
            ts,
            max_force,
            travel,
            ctrl: DfmController::pid(limits.gains(p), ts, max_force, travel),
        }
    }

    /// Take `np` live: its gains, with the PID started afresh.
    pub fn retune(&mut self, np: &ControllerParams) {
        self.p = np.clone();
        self.restart();
    }

    /// Period [s].
    pub fn period_s(&self) -> f64 {
        self.ts
    }

    fn restart(&mut self) {
        let g = self.limits.gains(&self.p);
        self.ctrl = DfmController::pid(g, self.ts, self.max_force, self.travel);
    }
}

impl Law for DfmLaw<'_> {
    type Measured = f64;
    type Command = f64;

    fn pose(&self, y: &f64) -> Vec<f64> {
        vec![*y]
    }

    fn outside(&self, y: &[f64]) -> Option<String> {
        DfmLimits::outside(&self.p, y[0])
    }

    fn safe(&self) -> f64 {
        0.0
    }

    fn update(&mut self, reference: &[f64], y: &f64, _dt: f64) -> Result<f64, String> {
        // A step reference is constant: its value at any time.
        Ok(self.ctrl.update(0.0, &Step(reference[0]), *y))
    }

    fn reset(&mut self) -> Result<(), String> {
        self.restart();
        Ok(())
    }
}
