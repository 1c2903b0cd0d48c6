//! A mutation fuzzer on stable Rust: real files as seeds, stacked byte- and token-level
//! mutations from a seeded ChaCha stream (so a run is reproducible from its seed and count),
//! inputs whose outcome class is new kept in the corpus (outcome-guided, not coverage-guided:
//! coverage needs the nightly toolchain). A panic is caught and recorded with its input; an
//! oversized allocation is refused by [`CappedAlloc`] and aborts, naming the iteration.

use std::alloc::{GlobalAlloc, Layout, System};
use std::collections::BTreeSet;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Largest single allocation a target may make [bytes].
pub const ALLOC_LIMIT: usize = 256 << 20;

static BIGGEST: AtomicUsize = AtomicUsize::new(0);
static ITERATION: AtomicU64 = AtomicU64::new(0);

/// The system allocator, refusing any single allocation above [`ALLOC_LIMIT`] (the process
/// then aborts with Rust's "memory allocation of N bytes failed", after this names the
/// iteration to replay).
pub struct CappedAlloc;

fn refuse(size: usize) {
    let mut buf = *b"fuzz: allocation over the cap at iteration                     \n";
    let mut n = ITERATION.load(Ordering::Relaxed);
    let mut i = buf.len() - 2;
    loop {
        buf[i] = b'0' + (n % 10) as u8;
        n /= 10;
        i -= 1;
        if n == 0 {
            break;
        }
    }
    let _ = size;
    let _ = std::io::Write::write_all(&mut std::io::stderr(), &buf);
}

unsafe impl GlobalAlloc for CappedAlloc {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if l.size() > ALLOC_LIMIT {
            refuse(l.size());
            return std::ptr::null_mut();
        }
        BIGGEST.fetch_max(l.size(), Ordering::Relaxed);
        System.alloc(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        if new > ALLOC_LIMIT {
            refuse(new);
            return std::ptr::null_mut();
        }
        BIGGEST.fetch_max(new, Ordering::Relaxed);
        System.realloc(p, l, new)
    }
}

/// A fuzz target: seeds, tokens worth inserting, and the function under test, which returns
/// a short class of its outcome (e.g. the error kind) for the corpus guidance.
pub struct Target {
    pub name: &'static str,
    pub seeds: fn() -> Vec<Vec<u8>>,
    pub tokens: &'static [&'static str],
    pub run: fn(&[u8]) -> String,
}

/// What a run found.
#[derive(Debug, Default)]
pub struct Stats {
    pub execs: u64,
    pub seconds: f64,
    pub slowest_ms: f64,
    pub corpus: usize,
    pub biggest_alloc: usize,
    /// (iteration, panic message).
    pub panics: Vec<(u64, String)>,
}

const INTERESTING: [u64; 10] = [
    0,
    1,
    0x7f,
    0xff,
    0x7fff_ffff,
    0xffff_ffff,
    0x8000_0000_0000_0000,
    u64::MAX,
    1 << 40,
    65_536,
];

fn mutate(
    input: &mut Vec<u8>,
    corpus: &[Vec<u8>],
    tokens: &[&str],
    rng: &mut ChaCha8Rng,
    max: usize,
) {
    for _ in 0..rng.gen_range(1..=6) {
        let n = input.len();
        let at = if n == 0 { 0 } else { rng.gen_range(0..n) };
        match rng.gen_range(0..10) {
            0 | 1 if n > 0 => input[at] ^= 1 << rng.gen_range(0..8),
            2 if n > 0 => input[at] = rng.gen(),
            3 if n >= 8 => {
                // An integer field overwritten (lengths, counts, ids).
                let v = INTERESTING[rng.gen_range(0..INTERESTING.len())];
                let w = [1usize, 2, 4, 8][rng.gen_range(0..4)];
                let at = at.min(n - w);
                input[at..at + w].copy_from_slice(&v.to_le_bytes()[..w]);
            }
            4 if n > 1 => {
                let len = rng.gen_range(1..=(n - at).min(64));
                input.drain(at..at + len);
            }
            5 if n > 1 => {
                let len = rng.gen_range(1..=(n - at).min(256));
                let chunk = input[at..at + len].to_vec();
                let to = rng.gen_range(0..=n);
                input.splice(to..to, chunk);
            }
            6 if !tokens.is_empty() => {
                let t = tokens[rng.gen_range(0..tokens.len())].as_bytes();
                input.splice(at..at, t.iter().copied());
            }
            7 if !corpus.is_empty() => {
                let other = &corpus[rng.gen_range(0..corpus.len())];
                if !other.is_empty() {
                    let from = rng.gen_range(0..other.len());
                    let len = rng.gen_range(1..=(other.len() - from).min(512));
                    input.splice(at..at, other[from..from + len].iter().copied());
                }
            }
            8 if n > 0 => input.truncate(at),
            _ => {
                let len = rng.gen_range(1..=16);
                input.splice(at..at, (0..len).map(|_| rng.gen::<u8>()));
            }
        }
    }
    input.truncate(max);
}

/// Run `t` for `iters` executions from `seed`.
pub fn fuzz(t: &Target, seed: u64, iters: u64, mut progress: impl FnMut(&Stats)) -> Stats {
    let seeds = (t.seeds)();
    assert!(!seeds.is_empty(), "{}: no seeds", t.name);
    let max = (seeds.iter().map(|s| s.len()).max().unwrap_or(0) * 2).clamp(4096, 8 << 20);
    let mut corpus = seeds.clone();
    let mut classes = BTreeSet::new();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut st = Stats::default();
    let prev_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let t0 = Instant::now();
    BIGGEST.store(0, Ordering::Relaxed);
    for i in 0..iters {
        ITERATION.store(i, Ordering::Relaxed);
        let mut input = if i < seeds.len() as u64 {
            seeds[i as usize].clone()
        } else {
            corpus[rng.gen_range(0..corpus.len())].clone()
        };
        if i >= seeds.len() as u64 {
            mutate(&mut input, &corpus, t.tokens, &mut rng, max);
        }
        let e0 = Instant::now();
        let r = std::panic::catch_unwind(|| (t.run)(&input));
        st.slowest_ms = st.slowest_ms.max(e0.elapsed().as_secs_f64() * 1e3);
        match r {
            Ok(class) => {
                if classes.insert(class) && corpus.len() < 2000 {
                    corpus.push(input);
                }
            }
            Err(p) => {
                let msg = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                let path = std::env::temp_dir().join(format!("fuzz-{}-{i}.bin", t.name));
                let _ = std::fs::write(&path, &input);
                st.panics
                    .push((i, format!("{msg} (input {})", path.display())));
            }
        }
        st.execs = i + 1;
        if (i + 1) % 100_000 == 0 {
            st.seconds = t0.elapsed().as_secs_f64();
            progress(&st);
        }
    }
    std::panic::set_hook(prev_hook);
    st.seconds = t0.elapsed().as_secs_f64();
    st.corpus = corpus.len();
    st.biggest_alloc = BIGGEST.load(Ordering::Relaxed);
    st
}
