//! Set-point checks shared by the stages' controllers: a PoseStamped with any non-finite
//! field ([`finite`]) is refused with the reason (the stage then holds its previous
//! set-point); the stages' own checks (workspace, soft limits, reach) are in
//! `flexstage_core::limits`. [`take_all`] checks every waiting message (none overwritten, each
//! refusal counted).

use flexstage_core::limits::motion::Motion;
use flexstage_core::limits::setpoint::Refusal;
use flexstage_msgs::PoseStamped;
use ros2_client::Subscription;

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
