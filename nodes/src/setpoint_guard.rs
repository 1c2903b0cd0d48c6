//! Set-point checks shared by the stages' controllers: a PoseStamped with any non-finite
//! field ([`finite`]), or outside the stage's workspace box on its task axes ([`check`], the
//! hexapod's), is refused with the reason (the stage then holds its previous set-point); the
//! stages' own checks (soft limits, reach) are in `flexstage_core::limits`. [`take_all`]
//! checks every waiting message (none overwritten, each refusal counted).

use flexstage_core::limits::motion::Motion;
use flexstage_core::limits::setpoint::Refusal;
use flexstage_msgs::PoseStamped;
use ros2_client::Subscription;

use crate::pose_axes::{from_pose, Axis};
use crate::refusals::Refusals;
use crate::shell::Shell;

/// Every field of the set-point message finite, else the `non_finite` refusal.
pub fn finite(raw: &PoseStamped) -> Result<(), Refusal> {
    let (p, q) = (&raw.pose.position, &raw.pose.orientation);
    let all = [p.x, p.y, p.z, q.x, q.y, q.z, q.w];
    if all.iter().any(|v| !v.is_finite()) {
        return Err((
            "non_finite",
            format!("set-point rejected: non-finite value in {all:?}; holding"),
        ));
    }
    Ok(())
}

/// Check every waiting set-point with `check`, counting each refusal; the last accepted one
/// becomes `m`'s target (its on-target timer restarts). Returns whether one was accepted.
pub fn take_all(
    sub: &Subscription<PoseStamped>,
    mut check: impl FnMut(&PoseStamped) -> Result<Vec<f64>, Refusal>,
    refusals: &mut Refusals,
    m: &mut Motion,
) -> bool {
    let mut accepted = false;
    while let Ok(Some((raw, _))) = sub.take() {
        match check(&raw) {
            Ok(v) => {
                m.target = v;
                accepted = true;
            }
            Err((kind, why)) => refusals.note(kind, &why),
        }
    }
    if accepted {
        m.on_target.restart();
    }
    accepted
}

/// Task values of `raw` on `axes` if every field is finite and each value lies in
/// [`lo[i]`, `hi[i]`] (m or rad); else the reason, for /diagnostics.
pub fn check(raw: &PoseStamped, axes: &[Axis], lo: &[f64], hi: &[f64]) -> Result<Vec<f64>, String> {
    finite(raw).map_err(|(_, why)| why)?;
    let v = from_pose(axes, &raw.pose);
    for (i, a) in axes.iter().enumerate() {
        if !(lo[i]..=hi[i]).contains(&v[i]) {
            return Err(format!(
                "set-point rejected: {a:?} = {:.4e} is outside the workspace [{:.3e}, {:.3e}]; holding",
                v[i], lo[i], hi[i]
            ));
        }
    }
    Ok(v)
}

/// [`take_all`], and when a set-point is accepted while the divergence guard is tripped,
/// re-arm it with the reference at `home` and say so on /diagnostics (node time `t` [s]).
/// Returns whether it re-armed: the caller then starts its control law afresh.
pub fn take_and_rearm(
    sh: &Shell,
    t: f64,
    sub: &Subscription<PoseStamped>,
    check: impl FnMut(&PoseStamped) -> Result<Vec<f64>, Refusal>,
    refusals: &mut Refusals,
    (m, home): (&mut Motion, &[f64]),
) -> bool {
    if !(take_all(sub, check, refusals, m) && m.guard.tripped().is_some()) {
        return false;
    }
    m.rearm_at(home);
    let msg = "divergence guard re-armed by a new set-point";
    sh.diagnose(t, flexstage_msgs::DiagnosticStatus::OK, msg, &[]);
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose_axes::to_pose;

    #[test]
    fn refuses_nan_and_out_of_box_and_passes_the_rest() {
        let axes = [Axis::Z, Axis::Roll];
        let mut m = PoseStamped::default();
        m.pose = to_pose(&axes, &[1e-5, 2e-4]);
        let v = check(&m, &axes, &[-1e-5, -1e-3], &[8e-5, 1e-3]).unwrap();
        assert!((v[0] - 1e-5).abs() < 1e-18 && (v[1] - 2e-4).abs() < 1e-15);
        assert!(check(&m, &axes, &[-1e-5, -1e-3], &[5e-6, 1e-3])
            .unwrap_err()
            .contains("outside the workspace"));
        m.pose.position.x = f64::NAN;
        assert!(check(&m, &axes, &[-1.0; 2], &[1.0; 2])
            .unwrap_err()
            .contains("non-finite"));
    }
}
