//! The simulation loop allocates nothing once it runs: after the first
//! sample, stepping a scenario (with its metrics recorder, as a campaign
//! run does) makes no heap allocation, counted by a global allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use auvtrack_sim::runner::scenario_simulation;
use auvtrack_sim::{ControllerKind, MetricsRecorder, Scenario, StepInput};

/// Counts the allocations of the thread that sets `COUNTING`.
struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: every call is forwarded to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: the caller's contract is passed on as it is.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made while stepping `name` with `kind` from its second
/// sample to its end.
fn steady_allocations(name: &str, kind: ControllerKind) -> u64 {
    let scenario = Scenario::load(name).unwrap();
    let mut metrics = MetricsRecorder::for_scenario(&scenario);
    let mut sim = scenario_simulation(&scenario, Some(kind)).unwrap();
    sim.start(&mut [&mut metrics]).unwrap();
    sim.step(StepInput::Controller, &mut [&mut metrics])
        .unwrap();
    ALLOCATIONS.store(0, Ordering::Relaxed);
    COUNTING.store(true, Ordering::Relaxed);
    while !sim.is_done() {
        sim.step(StepInput::Controller, &mut [&mut metrics])
            .unwrap();
    }
    COUNTING.store(false, Ordering::Relaxed);
    let n = ALLOCATIONS.load(Ordering::Relaxed);
    sim.finish(&mut [&mut metrics]).unwrap();
    n
}

#[test]
fn a_run_allocates_nothing_after_its_first_sample() {
    // One test: the counter is global, and tests run in parallel threads.
    // The counter sees an allocation when there is one.
    COUNTING.store(true, Ordering::Relaxed);
    let probe: Vec<u8> = Vec::with_capacity(std::hint::black_box(16));
    COUNTING.store(false, Ordering::Relaxed);
    drop(probe);
    assert!(ALLOCATIONS.swap(0, Ordering::Relaxed) >= 1);
    for (name, kind) in [
        ("paper", ControllerKind::Adrc),
        ("paper", ControllerKind::Smc),
        ("remus100-helix", ControllerKind::Adrc),
        ("sensor-noise", ControllerKind::Adrc),
        ("saturation", ControllerKind::Adrc),
    ] {
        assert_eq!(steady_allocations(name, kind), 0, "{name} {kind:?}");
    }
}
