//! The hot paths allocate nothing after construction, counted with a tracking allocator: the
//! steady-state farm evaluation and a whole serial-refine optimisation (`optimize_into`), and
//! sampling turbulence (a frozen Mann box and white noise).

use physics::steady::{Inflow, SerialRefine, SteadyWakeModel};
use physics::{Layout, Turbine};
use std::alloc::{GlobalAlloc, Layout as AllocLayout, System};
use std::cell::Cell;
use std::sync::Arc;
use turbulence::{generate_mann, FrozenField, MannParams, RandomTurbulence};

/// Counts allocations made on threads that opted in, so the test harness's own threads don't
/// interfere.
struct Counting;

thread_local! {
    static TRACK: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: AllocLayout) -> *mut u8 {
        if TRACK.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: AllocLayout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: AllocLayout, new_size: usize) -> *mut u8 {
        if TRACK.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    TRACK.with(|t| t.set(true));
    f();
    TRACK.with(|t| t.set(false));
    COUNT.with(Cell::get)
}

#[test]
fn evaluation_and_optimisation_do_not_allocate() {
    let model = SteadyWakeModel::pywake_default(Turbine::v80());
    let mut farm = model.farm(Layout::grid(4, 4, 560.0, 400.0).unwrap());
    let yaw = [10.0; 16];
    let mut setpoints = [0.0; 16];
    let opt = SerialRefine::default();
    let n = allocations_in(|| {
        for wd in [270.0, 273.5, 10.0] {
            let inflow = Inflow::new(8.0, wd);
            farm.evaluate(&inflow, &yaw).unwrap();
            opt.optimize_into(&mut farm, &inflow, &mut setpoints)
                .unwrap();
        }
    });
    assert_eq!(n, 0, "{n} allocations in the hot path");
    // The counter works: an owned result does allocate.
    assert!(allocations_in(|| drop(farm.result())) > 0);
}

#[test]
fn sampling_does_not_allocate() {
    let p = MannParams {
        n: [64, 8, 8],
        spacing: [2.0, 4.0, 4.0],
        ..MannParams::default()
    };
    let field = FrozenField::new(Arc::new(generate_mann(&p).unwrap()), 8.0, [0.0; 3]).unwrap();
    let mut noise = RandomTurbulence::new(0.1, 8.0, 3).unwrap();
    let mut out = [[0.0; 3]; 7];
    let mut acc = 0.0;
    let n = allocations_in(|| {
        for i in 0..1000 {
            let x = i as f64 * 3.7 - 500.0;
            acc += field.velocity(x, -0.3 * x, 0.1 * x, i as f64)[0];
            acc += field.boxed().sample(x, x, x)[1];
            acc += noise.next_velocity()[2];
            noise.fill(&mut out);
        }
    });
    assert!(acc.is_finite());
    assert_eq!(n, 0, "allocations while sampling");
}
