//! The loop's supervision beyond its control law, per axis: the slew-limited reference toward
//! the accepted target, the on-target status and the divergence guard, kept together so that a
//! parameter change rebuilds them without losing the reference or a trip. [`Motion::step`] is
//! one control period of every stage in one order — slew, safe state while tripped, guard,
//! the stage's [`Law`], command clamp, on-target — with what happened returned as data
//! ([`Period`]), so that a node only moves messages.

use super::divergence::DivergenceGuard;
use super::on_target::OnTarget;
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
    /// On-target flag per axis (last update).
    pub flags: Vec<bool>,
    /// Last tracking error per axis (target − measured).
    pub error: Vec<f64>,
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
            flags: vec![false; n],
            error: vec![0.0; n],
        })
    }

    /// Re-arm a tripped guard with the reference restarting at `home` (the safe state's
    /// position), as a new accepted set-point does.
    pub fn rearm_at(&mut self, home: &[f64]) {
        self.guard.rearm();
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
            let _ = g.update(&zero, Some("kept over a parameter change".into()));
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
            match (&tripped, raw) {
                (Some(_), _) => Some(law.safe()),
                (None, raw) => raw.map(|c| match law.clamp(&c) {
                    Some(limited) => {
                        clamped = true;
                        limited
                    }
                    None => c,
                }),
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
        let track: Vec<f64> = reference.iter().zip(&y).map(|(r, y)| r - y).collect();
        if let Some(why) = self.guard.update(&track, law.outside(&y)) {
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
mod tests {
    use super::*;

    /// A proportional force law on one axis: u = kp·(r − y) [N], limited to ±`limit` [N].
    struct Proportional {
        kp: f64,
        limit: f64,
        resets: u32,
    }

    impl Law for Proportional {
        type Measured = f64;
        type Command = f64;
        fn pose(&self, y: &f64) -> Vec<f64> {
            vec![*y]
        }
        fn outside(&self, y: &[f64]) -> Option<String> {
            (y[0].abs() > 1e-3).then(|| format!("|x| = {:.1e} m beyond 1 mm", y[0]))
        }
        fn safe(&self) -> f64 {
            0.0
        }
        fn update(&mut self, r: &[f64], y: &f64, _dt: f64) -> Result<f64, String> {
            Ok(self.kp * (r[0] - y))
        }
        fn clamp(&mut self, c: &f64) -> Option<f64> {
            (c.abs() > self.limit).then(|| c.clamp(-self.limit, self.limit))
        }
        fn reset(&mut self) -> Result<(), String> {
            self.resets += 1;
            Ok(())
        }
    }

    fn one_axis(slew: f64, window: f64, bound: f64) -> (Motion, Proportional) {
        let l = MotionLimits {
            slew_rate: &[slew],
            window: &[window],
            settle_time_s: 0.01,
            divergence_error: &[bound],
            divergence_periods: 3,
        };
        let law = Proportional {
            kp: 1e4,
            limit: 0.055,
            resets: 0,
        };
        (Motion::new(&l).unwrap(), law)
    }

    #[test]
    fn the_reference_slews_at_the_rate_and_the_command_is_clamped() {
        // 1 mm/s at 1 kHz: 1 µm a period toward 10 µm; the stage held at 0.
        let (mut m, mut law) = one_axis(1e-3, 1e-6, 1.0);
        m.target = vec![10e-6];
        let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
        assert!((p.reference[0] - 1e-6).abs() < 1e-15, "{:?}", p.reference);
        // 1e4 N/m × 1 µm = 10 mN, inside the 55 mN limit.
        assert!((p.command.unwrap() - 0.01).abs() < 1e-12 && !p.clamped);
        for _ in 0..4 {
            m.step(&mut law, Some(&0.0), 1e-3).unwrap();
        }
        // Period 6: 6 µm asks 60 mN; sent 55 mN.
        let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
        assert!((p.reference[0] - 6e-6).abs() < 1e-15);
        assert_eq!((p.command, p.clamped), (Some(0.055), true));
        assert!(p.tripped.is_none() && p.on_target == vec![false]);
        // A stale period: the reference goes on, the law holds.
        let p = m.step(&mut law, None, 1e-3).unwrap();
        assert!((p.reference[0] - 7e-6).abs() < 1e-15 && p.command.is_none());
    }

    #[test]
    fn a_persistent_error_trips_to_the_safe_command_once_and_a_rearm_resumes() {
        // No slew limit: the reference is at 10 µm at once, 5 µm above the 5 µm bound.
        let (mut m, mut law) = one_axis(f64::INFINITY, 1e-6, 5e-6);
        m.target = vec![10e-6];
        for _ in 0..2 {
            let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
            assert!((p.command.unwrap() - 0.055).abs() < 1e-15 && p.tripped.is_none());
        }
        let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
        let why = p.tripped.unwrap();
        assert!(why.contains("3 periods"), "{why}");
        assert_eq!((p.command, p.clamped, law.resets), (Some(0.0), false, 1));
        // Tripped: the safe command every period, with or without a pose; no second event.
        for y in [Some(&0.0), None] {
            let p = m.step(&mut law, y, 1e-3).unwrap();
            assert_eq!(
                (p.command, p.tripped, p.on_target),
                (Some(0.0), None, vec![false])
            );
        }
        assert_eq!(law.resets, 1);
        m.rearm_at(&[0.0]);
        m.target = vec![2e-6];
        let p = m.step(&mut law, Some(&0.0), 1e-3).unwrap();
        assert!((p.command.unwrap() - 0.02).abs() < 1e-15 && p.tripped.is_none());
        // Outside the hard limits trips at once.
        let p = m.step(&mut law, Some(&1.5e-3), 1e-3).unwrap();
        assert!(p.tripped.unwrap().contains("beyond 1 mm"));
        assert_eq!(law.resets, 2);
    }

    #[test]
    fn on_target_after_the_settle_time_counted_from_the_references_arrival() {
        // 1 µm window, 10 ms settle at 1 kHz; the stage sits 0.5 µm off the 10 µm target.
        let (mut m, mut law) = one_axis(f64::INFINITY, 1e-6, 1.0);
        m.target = vec![10e-6];
        for k in 1..=10 {
            let p = m.step(&mut law, Some(&10.5e-6), 1e-3).unwrap();
            assert_eq!(p.on_target, vec![k == 10], "period {k}");
        }
        assert!((m.error[0] + 0.5e-6).abs() < 1e-18);
        // One stale period breaks it; ten fresh ones again.
        assert_eq!(m.step(&mut law, None, 1e-3).unwrap().on_target, vec![false]);
        for k in 1..=10 {
            let p = m.step(&mut law, Some(&10.5e-6), 1e-3).unwrap();
            assert_eq!(p.on_target, vec![k == 10], "period {k} after the break");
        }
        // Slewed at 1 mm/s from 0 to 10 µm: the clock starts when the reference arrives.
        let (mut m, mut law) = one_axis(1e-3, 1e-6, 1.0);
        m.target = vec![10e-6];
        let (mut arrived, mut first_on) = (None, None);
        for k in 1..=40 {
            let p = m.step(&mut law, Some(&10e-6), 1e-3).unwrap();
            if arrived.is_none() && m.slew.arrived(&m.target) {
                arrived = Some(k);
            }
            if first_on.is_none() && p.on_target[0] {
                first_on = Some(k);
            }
        }
        let a = arrived.unwrap();
        assert!((10..=11).contains(&a), "arrived in period {a}");
        assert_eq!(first_on, Some(a + 9));
    }

    #[test]
    fn motion_limits_maps_a_number_or_an_array_per_axis() {
        struct One {
            slew_rate: f64,
            on_target_window: f64,
            settle_time_s: f64,
            divergence_error: f64,
            divergence_periods: u32,
        }
        let p = One {
            slew_rate: 2e-3,
            on_target_window: 1e-6,
            settle_time_s: 0.02,
            divergence_error: 50e-6,
            divergence_periods: 4,
        };
        let l = crate::motion_limits!(&p);
        assert_eq!((l.slew_rate, l.window), (&[2e-3][..], &[1e-6][..]));
        assert_eq!(
            (l.divergence_error, l.divergence_periods),
            (&[50e-6][..], 4)
        );
    }

    #[test]
    fn a_retune_keeps_the_reference_and_the_trip() {
        let l = MotionLimits {
            slew_rate: &[1e-3, 1e-3, 0.05],
            window: &[0.2e-6, 0.2e-6, 10e-6],
            settle_time_s: 0.02,
            divergence_error: &[30e-6, 30e-6, 1e-3],
            divergence_periods: 2,
        };
        let mut m = Motion::new(&l).unwrap();
        m.target = vec![10e-6, 0.0, 0.0];
        let r = m.slew.step(&m.target, 1e-3).to_vec();
        // 1 mm/s for 1 ms: 1 µm of the 10 µm.
        assert!((r[0] - 1e-6).abs() < 1e-15, "{r:?}");
        for _ in 0..3 {
            let _ = m.guard.update(&[1e-3, 0.0, 0.0], None);
        }
        assert!(m.guard.tripped().is_some());
        m.retune(&MotionLimits {
            settle_time_s: 0.05,
            ..l
        })
        .unwrap();
        assert_eq!(m.slew.reference()[0], r[0]);
        assert!(m.guard.tripped().is_some());
    }
}
