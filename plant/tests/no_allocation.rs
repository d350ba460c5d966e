//! The step path never touches the heap: ABA, CRBA, RNEA, momentum, energy, a plant step and a CSV row
//! into a preallocated buffer, counted by a global allocator (per thread, so the harness does not count).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;

use plant::Plant;
use plant::config::PlantConfig;
use plant::dynamics::{aba, crba, kinetic_energy, momentum, rnea_bias};
use plant::state::State;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards every call to the system allocator unchanged; it only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: same layout contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn the_dynamics_and_the_plant_step_do_not_allocate() {
    let model = common::space_arm();
    let mut rng = common::XorShift::new(11);
    let state: State<6> = common::random_state(&mut rng);
    let force = common::random_force(&mut rng);
    let mut plant = Plant::new(model.clone(), &PlantConfig { substeps: 3, ..PlantConfig::default() }).expect("valid");
    let mut buffer: Vec<u8> = Vec::with_capacity(1 << 20);
    let counted = allocations_during(|| {
        for k in 0..100 {
            black_box(aba(&model, &state, &force));
            black_box(crba(&model, &state.q));
            black_box(rnea_bias(&model, &state));
            black_box(momentum(&model, &state));
            black_box(kinetic_energy(&model, &state));
            let record = plant.step(&[1.0; 6], k as f64 * 1e-3, 1e-3).expect("finite step");
            record.write_csv_row(&mut buffer).expect("writing to a Vec cannot fail");
        }
    });
    assert_eq!(counted, 0, "heap allocations in the step path");
    // The counter works: a Vec allocates.
    assert!(allocations_during(|| drop(black_box(vec![1u8; 16]))) > 0);
}
