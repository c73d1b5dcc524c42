//! The step loop allocates nothing: a counting global allocator sees no
//! allocation while a set-up simulation runs (sampled and continuous
//! control, logging into a preallocated recorder or into nothing, and a
//! capture with its metrics probe).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::{continuous, generic, scenario};
use spacearm_runtime::scenario::CaptureRun;
use spacearm_runtime::scenario::Scenario;
use spacearm_runtime::sim::Recorder;

/// Counts the allocations of the threads that ask for it (not the test
/// harness's own threads, which print concurrently).
struct Counting;

thread_local! {
    static COUNT_HERE: Cell<bool> = const { Cell::new(false) };
    /// This thread's counted allocations (per thread, so that tests running
    /// in parallel do not see each other's).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    if COUNT_HERE.try_with(Cell::get).unwrap_or(false) {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made while running `s` for 0.2 s after its set-up.
fn allocations_while_running(mut s: Scenario, record: bool) -> usize {
    s.duration = 0.2;
    let mut sim = s.simulation(generic(&s)).unwrap();
    let mut rec = Recorder::new(sim.layout(), s.robot.arms.len(), s.steps() + 1);
    let before = ALLOCATIONS.get();
    COUNT_HERE.set(true);
    let result = if record { sim.run(&mut rec) } else { sim.run(&mut ()) };
    COUNT_HERE.set(false);
    let count = ALLOCATIONS.get() - before;
    result.unwrap();
    assert!(!record || rec.len() == s.steps() / s.decimation + 1);
    count
}

#[test]
fn the_step_loop_does_not_allocate() {
    // The counter sees an allocation of this thread.
    let before = ALLOCATIONS.get();
    COUNT_HERE.set(true);
    let v = std::hint::black_box(vec![1u8; 16]);
    COUNT_HERE.set(false);
    assert!(ALLOCATIONS.get() > before && v.len() == 16);

    assert_eq!(
        allocations_while_running(scenario("static_load"), true),
        0,
        "sampled, recorded"
    );
    assert_eq!(
        allocations_while_running(continuous(scenario("static_load_tumbling")), false),
        0,
        "continuous"
    );
    assert_eq!(allocations_while_running(scenario("free_drift"), true), 0, "open loop");
}

/// A capture run (target, grasp, noisy filtered sensors, jets, metrics
/// probe): a study's capture step loop.
#[test]
fn the_capture_loop_does_not_allocate() {
    let mut s = scenario("capture");
    s.duration = 3.0;
    let sensors = &mut s.capture.as_mut().expect("a target").sensors;
    (sensors.force_noise_std, sensors.torque_noise_std) = (0.05, 0.005);
    let mut run = CaptureRun::new(&s, generic(&s)).unwrap();
    let before = ALLOCATIONS.get();
    COUNT_HERE.set(true);
    let report = run.run(&mut ());
    COUNT_HERE.set(false);
    let count = ALLOCATIONS.get() - before;
    // (A failed run's report holds its reason: a string.)
    assert!(report.success, "{report:?}");
    assert_eq!(count, 0);
}
