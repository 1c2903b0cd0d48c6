//! glibc malloc settings for the node processes, applied once at start-up.
//!
//! A node set runs ~40 threads (DDS receive and event loops, node loops, the recorder's
//! writer). glibc gives threads their own arenas (up to 8 per core) and returns an arena's
//! free memory to the system only from its top, and it raises its mmap threshold each time a
//! large mmapped block is freed, so the bag writer's chunk buffers and MCAP indexes (hundreds of
//! kB to MB, freed at every split) end up inside arenas. Measured in the 1.24 kHz soak
//! (docs/soak.md): heap in use flat at 44–58 MB, while the resident set stood at 90 MB and
//! crept up by ~2 MB per hour. One arena per core (no more threads allocate at once) and a
//! fixed 128 KiB mmap threshold (large blocks always mmapped, so they go back to the system
//! when freed) keep it at ~58 MB on 2 cores.

/// Blocks at least this large are mmapped and unmapped on free [bytes] (glibc's default is
/// 128 KiB but adapts upwards to 32 MiB; setting it fixes it).
const MMAP_THRESHOLD_BYTES: i32 = 128 * 1024;

/// Apply the settings (before threads start); nothing is set when the user gives
/// `GLIBC_TUNABLES` (theirs rule). Returns whether both were set.
pub fn configure() -> bool {
    if std::env::var_os("GLIBC_TUNABLES").is_some() {
        return false;
    }
    let arenas = std::thread::available_parallelism().map_or(2, |n| n.get().min(64)) as i32;
    // SAFETY: mallopt only sets allocator parameters; called before other threads exist.
    unsafe {
        libc::mallopt(libc::M_ARENA_MAX, arenas) == 1
            && libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES) == 1
    }
}
