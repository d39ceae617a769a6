//! do_step allocates nothing once the controller is initialized, in either
//! structure (a counting global allocator counts every allocation call, so
//! an allocation freed within the step counts too). Release builds only:
//! in debug builds do_step checks its cached evaluation against a fresh one,
//! which allocates.

use fmi_export::FmuModel;
use fmu_controller::{NnDepthController, DEPTH, PITCH_CASCADE};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Per thread: the test harness's own threads (output capture, the
    // "running for over 60 seconds" notice) may allocate meanwhile. A const
    // Cell needs no lazy initialisation, so counting allocates nothing.
    static CALLS: Cell<usize> = const { Cell::new(0) };
}

fn calls() -> usize {
    CALLS.with(Cell::get)
}

fn count() {
    CALLS.with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        unsafe { System.dealloc(p, layout) }
    }
    unsafe fn realloc(&self, p: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, layout, size) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

#[test]
fn do_step_and_output_updates_do_not_allocate() {
    if cfg!(debug_assertions) {
        eprintln!("skipped: debug builds check each step against a fresh (allocating) evaluation");
        return;
    }
    for structure in [PITCH_CASCADE, DEPTH] {
        let mut c = NnDepthController::default();
        c.structure = structure;
        c.update_initial_unknowns();
        c.exit_initialization(0.0).unwrap();
        c.update_outputs();
        let before = calls();
        let mut t = 0.0;
        for i in 0..2000 {
            c.sensors.y_e = 0.01 * i as f64;
            c.sensors.theta = 0.1 * (0.01 * i as f64).sin();
            c.update_outputs();
            let h = [0.001, 0.01, 0.05][i % 3];
            c.do_step(t, h).unwrap();
            t += h;
        }
        assert_eq!(calls() - before, 0, "structure {structure}: do_step allocated");
        assert!(c.adaptive.network.norms().1 > 0.0, "the network must have adapted");
    }
}
