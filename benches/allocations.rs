//! Heap allocations in the simulation loop: how many a control step makes once a run is
//! under way, counted by a global allocator over control steps 200 to 300.
//!
//! `cargo bench --bench allocations`
//!
//! A measurement, printed, not a pass/fail check: `mode2.ron` at its step (one physics
//! step a control step), the same at a 10 ms step, and `mode2_cutting.ron` (rock and
//! cutting loads on).

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use dacr::scenario::Scenario;
use dacr::sim::model::Model;

/// The system allocator, counting its allocations.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is passed on to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The control steps counted over.
const COUNTED: std::ops::Range<usize> = 200..300;

fn main() {
    let runs: [(&str, &[&str]); 3] =
        [("mode2.ron", &[]), ("mode2.ron", &["physics_step=0.01"]), ("mode2_cutting.ron", &[])];
    println!("allocations (and reallocations) a control step, over control steps {COUNTED:?}:");
    for (file, set) in runs {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        let source = Scenario::load(&Path::new("scenarios").join(file), &set).expect("a shipped scenario");
        let model = Model::build(&source).expect("a valid scenario");
        let mut at = [0; 2];
        dacr::sim::run(&model, &mut |k| {
            if k == COUNTED.start {
                at[0] = ALLOCATIONS.load(Ordering::Relaxed);
            } else if k == COUNTED.end {
                at[1] = ALLOCATIONS.load(Ordering::Relaxed);
            }
        });
        let per_step = (at[1] - at[0]) as f64 / COUNTED.len() as f64;
        let substeps = (model.control_period / model.physics_step).round();
        println!("  {file} {set:?}: {per_step:.1}, physics steps a control step: {substeps}");
    }
}
