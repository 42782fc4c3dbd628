//! The simulation loop allocates nothing once it runs: after the first
//! sample, stepping a scenario (with its metrics recorder, as a campaign
//! run does) makes no heap allocation, counted by a global allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

use auvtrack_sim::runner::scenario_simulation;
use auvtrack_sim::{ControllerKind, MetricsRecorder, Scenario, StepInput};

/// Counts the allocations of the thread that sets its `COUNTING` (the
/// test harness's other threads allocate when they like).
struct Counting;

thread_local! {
    /// Whether this thread's allocations are counted (a `const` cell without
    /// destructor: reading it never allocates).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

/// Whether the calling thread's allocations are counted.
fn counting() -> bool {
    COUNTING.try_with(Cell::get).unwrap_or(false)
}

/// Count this thread's allocations, or stop.
fn count(on: bool) {
    COUNTING.with(|c| c.set(on));
}

// SAFETY: every call is forwarded to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if counting() {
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
        if counting() {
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
    count(true);
    while !sim.is_done() {
        sim.step(StepInput::Controller, &mut [&mut metrics])
            .unwrap();
    }
    count(false);
    let n = ALLOCATIONS.load(Ordering::Relaxed);
    sim.finish(&mut [&mut metrics]).unwrap();
    n
}

#[test]
fn a_run_allocates_nothing_after_its_first_sample() {
    // The counter sees an allocation of this thread when there is one, and
    // none of another thread's.
    count(true);
    let probe: Vec<u8> = Vec::with_capacity(std::hint::black_box(16));
    count(false);
    drop(probe);
    assert!(ALLOCATIONS.swap(0, Ordering::Relaxed) >= 1);
    let both = std::sync::Arc::new(std::sync::Barrier::new(2));
    let other = {
        let both = both.clone();
        std::thread::spawn(move || {
            both.wait();
            drop(Vec::<u8>::with_capacity(std::hint::black_box(32)));
            both.wait();
        })
    };
    count(true);
    both.wait();
    both.wait();
    count(false);
    other.join().unwrap();
    assert_eq!(
        ALLOCATIONS.swap(0, Ordering::Relaxed),
        0,
        "another thread's allocation was counted"
    );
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
