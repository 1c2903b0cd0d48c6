//! Reachability of a set-point: the actuator displacements the stage's inverse kinematics
//! asks for must lie inside each actuator's stroke, less a control margin (the closed loop
//! needs headroom to correct model error and drift about the set-point).

/// Check actuator displacements `q` [m] against strokes [`lo[i]` + margin, `hi[i]` − margin];
/// `names[i]` names actuator i in the reason.
pub fn within_strokes(
    q: &[f64],
    lo: &[f64],
    hi: &[f64],
    margin: f64,
    names: &[&str],
) -> Result<(), String> {
    if q.len() != lo.len() || q.len() != hi.len() {
        return Err(format!(
            "{} actuator values for {} strokes",
            q.len(),
            lo.len().min(hi.len())
        ));
    }
    for i in 0..q.len() {
        let (a, b) = (lo[i] + margin, hi[i] - margin);
        if !(q[i].is_finite() && q[i] >= a && q[i] <= b) {
            let name = names.get(i).copied().unwrap_or("actuator");
            return Err(format!(
                "unreachable: {name} would need {:.3e} m, outside its usable stroke [{a:.3e}, {b:.3e}] m",
                q[i]
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_passes_edge_and_nan_are_refused_naming_the_actuator() {
        let (lo, hi) = ([0.0; 3], [45e-6; 3]);
        let names = ["ppca_1", "ppca_2", "ppca_3"];
        assert!(within_strokes(&[1e-6, 22e-6, 44e-6], &lo, &hi, 0.5e-6, &names).is_ok());
        let e = within_strokes(&[1e-6, 44.8e-6, 2e-6], &lo, &hi, 0.5e-6, &names).unwrap_err();
        assert!(e.contains("ppca_2") && e.contains("4.480e-5"), "{e}");
        assert!(within_strokes(&[f64::NAN, 1e-6, 1e-6], &lo, &hi, 0.0, &names).is_err());
        assert!(within_strokes(&[1e-6], &lo, &hi, 0.0, &names).is_err());
    }
}
