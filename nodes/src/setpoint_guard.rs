//! Set-point checks shared by the tripod and hexapod controllers: a PoseStamped with any
//! non-finite field, or outside the stage's workspace box on its task axes, is refused with the
//! reason (the stage then holds its previous set-point).

use flexstage_msgs::PoseStamped;

use crate::pose_axes::{from_pose, Axis};

/// Task values of `raw` on `axes` if every field is finite and each value lies in
/// [`lo[i]`, `hi[i]`] (m or rad); else the reason, for /diagnostics.
pub fn check(raw: &PoseStamped, axes: &[Axis], lo: &[f64], hi: &[f64]) -> Result<Vec<f64>, String> {
    let (p, q) = (&raw.pose.position, &raw.pose.orientation);
    let all = [p.x, p.y, p.z, q.x, q.y, q.z, q.w];
    if all.iter().any(|v| !v.is_finite()) {
        return Err(format!(
            "set-point rejected: non-finite value in {all:?}; holding"
        ));
    }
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
