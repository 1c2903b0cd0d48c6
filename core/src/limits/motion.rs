//! The loop's supervision beyond its control law, per axis: the slew-limited reference toward
//! the accepted target, the on-target status and the divergence guard, kept together so that a
//! parameter change rebuilds them without losing the reference or a trip. [`Motion::step`] is
//! one control period of every stage in one order — slew, safe state while tripped, guard,
//! the stage's [`Law`], command clamp, saturation guard (when the stage has one), on-target —
//! with what happened returned as data ([`Period`]), so that a node only moves messages.

use super::divergence::DivergenceGuard;
use super::on_target::OnTarget;
use super::saturation::SaturationGuard;
use super::slew::Slew;

/// The per-axis settings of [`Motion`] (units of each axis: m or rad).
#[derive(Debug, Clone, Copy)]
pub struct MotionLimits<'a> {
    /// Slew-rate limit per axis [m/s or rad/s].
    pub slew_rate: &'a [f64],
    /// On-target window per axis [m or rad].
    pub window: &'a [f64],
    /// Time inside the window before an axis is on target [s].
    pub settle_time_s: f64,
    /// Tracking error per axis that counts as diverging [m or rad].
    pub divergence_error: &'a [f64],
    /// Consecutive periods over the bound that trip [-].
    pub divergence_periods: u32,
}

/// A per-axis setting as a slice: a stage with one axis keeps it as a number.
pub trait PerAxis {
    /// The values, one per axis.
    fn per_axis(&self) -> &[f64];
}

impl PerAxis for f64 {
    fn per_axis(&self) -> &[f64] {
        std::slice::from_ref(self)
    }
}

impl PerAxis for Vec<f64> {
    fn per_axis(&self) -> &[f64] {
        self
    }
}

impl<const N: usize> PerAxis for [f64; N] {
    fn per_axis(&self) -> &[f64] {
        self
    }
}

/// The [`MotionLimits`] of a stage's controller params `p`: every stage names the settings
/// `slew_rate`, `on_target_window`, `settle_time_s`, `divergence_error` and
/// `divergence_periods` alike (per axis as a number, a `Vec` or an array).
#[macro_export]
macro_rules! motion_limits {
    ($p:expr) => {{
        use $crate::limits::motion::PerAxis as _;
        let p = $p;
        $crate::limits::motion::MotionLimits {
            slew_rate: p.slew_rate.per_axis(),
            window: p.on_target_window.per_axis(),
            settle_time_s: p.settle_time_s,
            divergence_error: p.divergence_error.per_axis(),
            divergence_periods: p.divergence_periods,
        }
    }};
}

/// A stage's control law as [`Motion::step`] runs it, on task axes (m or rad each).
pub trait Law {
    /// What the law reads each period: the measured pose, or a state estimate holding it.
    type Measured;
    /// What it commands (a task command, a force, a flat output and its derivatives).
    type Command;
    /// The measured pose in `m`, one value per task axis [m or rad].
    fn pose(&self, m: &Self::Measured) -> Vec<f64>;
    /// The reference the loop tracks from the slew-limited one `slewed` [m or rad], period
    /// `dt` [s]; called every period, tripped or not (a smoother keeps running). The default
    /// is `slewed` itself.
    fn reference(&mut self, slewed: &[f64], _dt: f64) -> Vec<f64> {
        slewed.to_vec()
    }
    /// Why the measured pose `y` [m or rad] is outside the stage's hard limits, if it is.
    fn outside(&self, y: &[f64]) -> Option<String>;
    /// The safe state's command, sent while the guard is tripped.
    fn safe(&self) -> Self::Command;
    /// A command that needs no measurement (the set-point passed through, semi-closed loop):
    /// then neither the guard nor the law runs. None (the default): closed loop.
    fn open_loop(&self, _reference: &[f64]) -> Option<Self::Command> {
        None
    }
    /// One period's command on `reference` and the fresh `measured`, period `dt` [s]; an error
    /// holds the last command and is reported.
    fn update(
        &mut self,
        reference: &[f64],
        measured: &Self::Measured,
        dt: f64,
    ) -> Result<Self::Command, String>;
    /// The command while the measurement is stale; None (the default) holds the last one.
    fn stale(&mut self, _reference: &[f64]) -> Option<Self::Command> {
        None
    }
    /// The command limited to what the stage may be sent: Some(limited) if it had to be.
    fn clamp(&mut self, _command: &Self::Command) -> Option<Self::Command> {
        None
    }
    /// Whether a driver downstream of this law reports its output at the end of its range
    /// (a clamp outside the law, seen by the saturation guard as the law's own clamp is).
    /// The default: no such report.
    fn saturated(&self) -> bool {
        false
    }
    /// Start afresh (a trip, a re-arm): integrators and filters at rest.
    fn reset(&mut self) -> Result<(), String>;
}

/// What one period of [`Motion::step`] gives and what happened in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Period<C> {
    /// The command to send; None holds the last one (stale measurement, a law error).
    pub command: Option<C>,
    /// The reference the law tracked [m or rad].
    pub reference: Vec<f64>,
    /// The law's command was limited by its clamp.
    pub clamped: bool,
    /// The guard tripped in this period, and why (once, at the trip; the law was reset).
    pub tripped: Option<String>,
    /// The law could not give a command, and why.
    pub fault: Option<String>,
    /// On-target flag per axis.
    pub on_target: Vec<bool>,
}

/// Target, slew-limited reference, on-target flags, last tracking error and the guard.
#[derive(Debug, Clone)]
pub struct Motion {
    /// Accepted target per axis.
    pub target: Vec<f64>,
    /// Slew-limited reference toward the target.
    pub slew: Slew,
    /// On-target status.
    pub on_target: OnTarget,
    /// Divergence guard.
    pub guard: DivergenceGuard,
    /// Following error while saturated (None: the stage has no such guard); a trip is the
    /// divergence guard's.
    pub saturation: Option<SaturationGuard>,
    /// On-target flag per axis (last update).
    pub flags: Vec<bool>,
    /// Last tracking error per axis (target − measured).
    pub error: Vec<f64>,
    /// Last error per axis against the reference the law tracks (reference − measured).
    pub track: Vec<f64>,
}

impl Motion {
    /// At rest at zero on every axis; errors name the bad setting.
    pub fn new(l: &MotionLimits) -> Result<Self, String> {
        let n = l.slew_rate.len();
        Ok(Motion {
            target: vec![0.0; n],
            slew: Slew::new(l.slew_rate, &vec![0.0; n])?,
            on_target: OnTarget::new(l.window, l.settle_time_s)?,
            guard: DivergenceGuard::new(l.divergence_error, l.divergence_periods)?,
            saturation: None,
            flags: vec![false; n],
            error: vec![0.0; n],
            track: vec![0.0; n],
        })
    }

    /// Add (or renew) the saturation guard: a trip after `periods` consecutive periods of a
    /// limited command with an axis' tracking error above its `error` [m or rad].
    pub fn guard_saturation(&mut self, error: &[f64], periods: u32) -> Result<(), String> {
        self.saturation = Some(SaturationGuard::new(error, periods)?);
        Ok(())
    }

    /// Re-arm a tripped guard with the reference restarting at `home` (the safe state's
    /// position), as a new accepted set-point does.
    pub fn rearm_at(&mut self, home: &[f64]) {
        self.guard.rearm();
        if let Some(s) = &mut self.saturation {
            s.reset();
        }
        self.slew.reset(home);
    }

    /// Take new settings; the reference and a trip are kept (a trip until the next accepted
    /// set-point re-arms it).
    pub fn retune(&mut self, l: &MotionLimits) -> Result<(), String> {
        let (reference, tripped) = (
            self.slew.reference().to_vec(),
            self.guard.tripped().is_some(),
        );
        self.slew = Slew::new(l.slew_rate, &reference)?;
        self.on_target = OnTarget::new(l.window, l.settle_time_s)?;
        let mut g = DivergenceGuard::new(l.divergence_error, l.divergence_periods)?;
        if tripped {
            let zero = vec![0.0; self.target.len()];
            let _ = g.update(&zero, &zero, Some("kept over a parameter change".into()));
        }
        self.guard = g;
        Ok(())
    }

    /// One period `dt` [s] of `law` on the fresh (not stale) measurement `measured`, if any.
    /// The error is the law's own reset failing at a trip.
    pub fn step<L: Law>(
        &mut self,
        law: &mut L,
        measured: Option<&L::Measured>,
        dt: f64,
    ) -> Result<Period<L::Command>, String> {
        let slewed = self.slew.step(&self.target, dt).to_vec();
        let reference = law.reference(&slewed, dt);
        let (mut tripped, mut fault, mut clamped) = (None, None, false);
        let command = if self.guard.tripped().is_some() {
            Some(law.safe())
        } else if let Some(c) = law.open_loop(&reference) {
            Some(c)
        } else {
            let raw = match measured {
                Some(m) => self.closed(law, &reference, m, dt, (&mut tripped, &mut fault))?,
                None => law.stale(&reference),
            };
            let limited = match (&tripped, raw) {
                (Some(_), _) => Some(law.safe()),
                (None, raw) => raw.map(|c| match law.clamp(&c) {
                    Some(limited) => {
                        clamped = true;
                        limited
                    }
                    None => c,
                }),
            };
            let saturation = match measured.is_some() && tripped.is_none() {
                true => self.saturation_trip(law, clamped)?,
                false => None,
            };
            match saturation {
                Some(why) => {
                    (tripped, clamped) = (Some(why), false);
                    Some(law.safe())
                }
                None => limited,
            }
        };
        self.flags = match measured.is_some() && self.guard.tripped().is_none() {
            true => {
                let arrived = self.slew.arrived(&self.target);
                self.on_target.update(&self.error, arrived, dt)
            }
            false => self.on_target.update(&[], false, dt),
        };
        Ok(Period {
            command,
            reference,
            clamped,
            tripped,
            fault,
            on_target: self.flags.clone(),
        })
    }

    /// The saturation guard's period after the law and its clamp (`clamped`): on a trip the
    /// divergence guard holds it and the law is reset; the reason, at the trip.
    fn saturation_trip<L: Law>(
        &mut self,
        law: &mut L,
        clamped: bool,
    ) -> Result<Option<String>, String> {
        let saturated = clamped || law.saturated();
        let Some(why) = self
            .saturation
            .as_mut()
            .and_then(|s| s.update(saturated, &self.track))
        else {
            return Ok(None);
        };
        self.guard.trip(&why);
        law.reset()?;
        Ok(Some(why))
    }

    /// The closed loop's period on measurement `m`: the error, the guard (a trip resets the
    /// law and gives the safe command, not clamped), then the law.
    fn closed<L: Law>(
        &mut self,
        law: &mut L,
        reference: &[f64],
        m: &L::Measured,
        dt: f64,
        (tripped, fault): (&mut Option<String>, &mut Option<String>),
    ) -> Result<Option<L::Command>, String> {
        let y = law.pose(m);
        for (i, e) in self.error.iter_mut().enumerate() {
            *e = self.target[i] - y[i];
        }
        self.track = reference.iter().zip(&y).map(|(r, y)| r - y).collect();
        if let Some(why) = self.guard.update(&self.track, &y, law.outside(&y)) {
            law.reset()?;
            *tripped = Some(why);
            return Ok(None);
        }
        match law.update(reference, m, dt) {
            Ok(c) => Ok(Some(c)),
            Err(e) => {
                *fault = Some(e);
                Ok(None)
            }
        }
    }
}

#[cfg(test)]
#[path = "motion_tests.rs"]
mod tests;
