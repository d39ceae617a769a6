//! Exact leak checks and the resident set: a counting global allocator (per
//! thread), the leak check of one random sequence, and the memory test of
//! many lifecycles ([`Cycle`], [`run_cycle`]: the same variants for every
//! interface), for every interface's driver.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static LIVE_BLOCKS: Cell<i64> = const { Cell::new(0) };
    static LIVE_BYTES: Cell<i64> = const { Cell::new(0) };
}

fn count(blocks: i64, bytes: i64) {
    let _ = LIVE_BLOCKS.try_with(|c| c.set(c.get() + blocks));
    let _ = LIVE_BYTES.try_with(|c| c.set(c.get() + bytes));
}

/// The system allocator, counting the blocks and bytes allocated minus
/// freed *by the calling thread*, so tests running in parallel in the same
/// binary do not disturb each other. Install in a test binary with
/// `#[global_allocator] static A: CountingAlloc = CountingAlloc;`; the FMU's
/// Rust code, linked as an rlib, then allocates through it too.
pub struct CountingAlloc;

unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            count(1, layout.size() as i64);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            count(1, layout.size() as i64);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        unsafe { System.dealloc(p, layout) };
        count(-1, -(layout.size() as i64));
    }
    unsafe fn realloc(&self, p: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let q = unsafe { System.realloc(p, layout, new_size) };
        if !q.is_null() {
            count(0, new_size as i64 - layout.size() as i64);
        }
        q
    }
}

/// (blocks, bytes) allocated and not yet freed by this thread, as counted by
/// [`CountingAlloc`] (always (0, 0) where it is not the global allocator).
pub fn thread_live() -> (i64, i64) {
    (LIVE_BLOCKS.with(|c| c.get()), LIVE_BYTES.with(|c| c.get()))
}

/// Whether [`CountingAlloc`] is this binary's global allocator.
pub fn counting_installed() -> bool {
    let before = thread_live();
    let b = std::hint::black_box(Box::new(0u64));
    let during = thread_live();
    drop(b);
    during != before
}

/// The resident set size of this process (/proc/self/statm).
pub fn rss_bytes() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: usize = statm.split_whitespace().nth(1).and_then(|s| s.parse().ok()).expect("statm format");
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
    pages * page.max(4096) as usize
}
/// Run `body` and fail if it leaves blocks of this thread allocated (exact,
/// with [`CountingAlloc`] installed; `what` names the run in the message).
pub fn leak_checked<T>(what: &str, body: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    let before = thread_live();
    let result = body();
    let after = thread_live();
    let value = result?;
    if after != before {
        return Err(format!(
            "leak: {} blocks ({} bytes) allocated during {what} are still live after freeing every instance and FMU state",
            after.0 - before.0,
            after.1 - before.1
        ));
    }
    Ok(value)
}

/// `FMU_HARDENING_CYCLES` or the default.
pub fn cycles_from_env(default: usize) -> usize {
    std::env::var("FMU_HARDENING_CYCLES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

/// The memory test of one FMU (`model` names it): `cycles` lifecycles
/// (10,000 unless FMU_HARDENING_CYCLES says otherwise), `lifecycle(i)` the
/// i-th. After a warm-up of a tenth of them, the live allocations of this
/// thread must be back at their value after the warm-up after every batch of
/// that size (exact; needs [`CountingAlloc`]), and the resident set may grow
/// by less than `max_rss_growth` bytes (skipped when FMU_HARDENING_SKIP_RSS
/// is set, e.g. under valgrind).
pub fn memory_test(model: &str, max_rss_growth: usize, lifecycle: impl Fn(usize) -> Result<(), String>) {
    assert!(counting_installed(), "install CountingAlloc as the global allocator of this test binary");
    let cycles = cycles_from_env(10_000).max(20);
    let batch = cycles / 10;
    let mut i = 0;
    let run = |i: &mut usize| {
        lifecycle(*i).unwrap_or_else(|e| panic!("{model}: cycle {i}: {e}"));
        *i += 1;
    };
    for _ in 0..batch {
        run(&mut i);
    }
    let base = thread_live();
    let rss0 = rss_bytes();
    while i < cycles {
        for _ in 0..batch.min(cycles - i) {
            run(&mut i);
        }
        let now = thread_live();
        assert_eq!(
            now,
            base,
            "{model}: after {i} cycles {} blocks ({} bytes) more are live than after the warm-up of {batch} cycles",
            now.0 - base.0,
            now.1 - base.1
        );
    }
    let rss1 = rss_bytes();
    let growth = rss1.saturating_sub(rss0);
    eprintln!("{model}: {cycles} cycles; RSS {rss0} -> {rss1} bytes (+{growth}); live blocks constant at {base:?}");
    if std::env::var_os("FMU_HARDENING_SKIP_RSS").is_none() {
        assert!(
            growth < max_rss_growth,
            "{model}: RSS grew by {growth} bytes over {} cycles after the warm-up",
            cycles - batch
        );
    }
}

/// The parts of one lifecycle of an instance through one interface's C
/// API, every status checked (the instance is made before and freed after).
pub trait Cycle {
    /// Debug logging on, a call out of sequence (refused, naming the call), a reset.
    fn illegal_call(&mut self) -> Result<(), String>;
    /// Setup and initialization with good start values, ready to step.
    fn initialize(&mut self) -> Result<(), String>;
    /// Step `k` (a communication step, or an integrator step) with good inputs.
    fn step(&mut self, k: usize) -> Result<(), String>;
    /// An FMU state taken, serialized, deserialized, restored and freed.
    fn state_round_trip(&mut self) -> Result<(), String>;
    /// A bad value refused (naming it), then a reset.
    fn reject_and_reset(&mut self) -> Result<(), String>;
    fn terminate(&mut self) -> Result<(), String>;
}

/// Lifecycle `i` of `steps` steps; `i % 4` selects a variant, so that a run
/// of cycles covers the FMU-state functions, an error with a reset and
/// debug logging as well: 0 plain, 1 with an FMU state round trip half-way,
/// 2 a rejected value, a reset and a second initialization half-way, 3
/// debug logging on and an illegal call first (the instance made for
/// variant 3 has logging on).
pub fn run_cycle(c: &mut impl Cycle, i: usize, steps: usize) -> Result<(), String> {
    let variant = i % 4;
    if variant == 3 {
        c.illegal_call()?;
    }
    c.initialize()?;
    for k in 0..steps {
        c.step(k)?;
        if k == steps / 2 {
            match variant {
                1 => c.state_round_trip()?,
                2 => {
                    c.reject_and_reset()?;
                    c.initialize()?;
                }
                _ => {}
            }
        }
    }
    c.terminate()
}
