//! Which stretches of a soak's memory samples are compared.

/// The two stretches of the run whose memory is compared [s, since the sampling started]: the
/// first and the last whole `cycle_s` (the bag's split period) between `from` and `to`, each
/// aligned on the file boundaries, so both cover one whole saw-tooth of the bag writer's
/// index (it grows with the open file and is freed at each split: ±5 MB of heap in use) at
/// the same phase. Two medians at different phases of it differed by 5 % on an hour whose
/// whole-cycle medians differ by less. Fewer than two whole cycles (a short run, or no
/// splits): the first and last tenth.
pub fn memory_windows(
    from: f64,
    to: f64,
    cycle_s: f64,
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    if cycle_s.is_finite() && cycle_s > 0.0 {
        let a = (from / cycle_s).ceil() * cycle_s;
        let b = (to / cycle_s).floor() * cycle_s;
        if b - a >= 2.0 * cycle_s - 1e-9 {
            return (a..a + cycle_s, b - cycle_s..b);
        }
    }
    let w = 0.1 * (to - from);
    (from..from + w + 1e-9, to - w - 1e-9..to + 1e-9)
}

#[cfg(test)]
mod tests {
    use super::memory_windows;

    #[test]
    fn whole_split_cycles_on_the_file_boundaries_first_and_last() {
        // An hour sampled from 300 s (the warm-up) to 3 590 s, files of 300 s: 300–600 s and
        // 3 000–3 300 s (3 300–3 590 s is no whole cycle).
        let (h, t) = memory_windows(300.0, 3590.0, 300.0);
        assert_eq!(
            (h.start, h.end, t.start, t.end),
            (300.0, 600.0, 3000.0, 3300.0)
        );
        // A warm-up off the boundary starts at the next one.
        let (h, _) = memory_windows(310.0, 3590.0, 300.0);
        assert_eq!((h.start, h.end), (600.0, 900.0));
    }

    #[test]
    fn fewer_than_two_whole_cycles_compare_the_first_and_last_tenth() {
        // The tests' 75 s run: 25–75 s with files of 300 s.
        let (h, t) = memory_windows(25.0, 75.0, 300.0);
        assert!(
            (h.start - 25.0).abs() < 1e-6 && (h.end - 30.0).abs() < 1e-6,
            "{h:?}"
        );
        assert!(
            (t.start - 70.0).abs() < 1e-6 && (t.end - 75.0).abs() < 1e-6,
            "{t:?}"
        );
        assert!(h.contains(&25.0) && t.contains(&75.0), "both ends sampled");
        // No splits at all.
        let (h, _) = memory_windows(300.0, 3590.0, f64::INFINITY);
        assert!((h.end - 629.0).abs() < 1e-6, "{h:?}");
    }
}
