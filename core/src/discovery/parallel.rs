//! Candidates of a selection round are independent fits: spread them over the machine's
//! cores. Results come back in input order, so a run is the same whatever the thread count.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;

/// `f` applied to every item on up to `std::thread::available_parallelism()` threads, in
/// input order; `progress(done)` is called on the caller's thread as items finish.
pub(super) fn map_ordered<T, R, F>(items: Vec<T>, f: F, progress: &mut dyn FnMut(usize)) -> Vec<R>
where
    T: Send,
    R: Send,
    F: Fn(T) -> R + Sync,
{
    let n = items.len();
    let workers = std::thread::available_parallelism()
        .map_or(1, |p| p.get())
        .min(n);
    if workers <= 1 {
        return items
            .into_iter()
            .enumerate()
            .map(|(k, t)| {
                let r = f(t);
                progress(k + 1);
                r
            })
            .collect();
    }
    // Each slot is taken by exactly one worker (the shared counter hands out indices).
    let slots: Vec<std::sync::Mutex<Option<T>>> = items
        .into_iter()
        .map(|t| std::sync::Mutex::new(Some(t)))
        .collect();
    let next = AtomicUsize::new(0);
    let mut out: Vec<Option<R>> = (0..n).map(|_| None).collect();
    std::thread::scope(|scope| {
        let (tx, rx) = mpsc::channel::<(usize, R)>();
        for _ in 0..workers {
            let tx = tx.clone();
            let (slots, next, f) = (&slots, &next, &f);
            scope.spawn(move || loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= n {
                    break;
                }
                let item = slots[k].lock().ok().and_then(|mut s| s.take());
                if let Some(item) = item {
                    if tx.send((k, f(item))).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for (done, (k, r)) in rx.iter().enumerate() {
            out[k] = Some(r);
            progress(done + 1);
        }
    });
    out.into_iter().flatten().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_input_order_and_reports_every_item() {
        let mut seen = 0;
        let out = map_ordered(
            (0..100u64).collect(),
            |x| {
                // Uneven work, so workers finish out of order.
                (0..(x % 7) * 1000).fold(x, |a, _| a.wrapping_mul(1)) * 2
            },
            &mut |d| seen = d,
        );
        assert_eq!(out, (0..100u64).map(|x| 2 * x).collect::<Vec<_>>());
        assert_eq!(seen, 100);
    }
}
