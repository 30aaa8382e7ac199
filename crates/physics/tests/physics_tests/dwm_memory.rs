//! `DwmFarm::estimated_bytes` against the heap a farm really holds, counted with a tracking
//! allocator: the estimate callers use to refuse a farm too large for memory must be close.

use physics::dwm::{DwmConfig, DwmFarm};
use physics::{Layout, Turbine};
use std::alloc::{GlobalAlloc, Layout as AllocLayout, System};
use std::cell::Cell;

/// Live heap bytes allocated on threads that opted in.
struct Counting;

thread_local! {
    static TRACK: Cell<bool> = const { Cell::new(false) };
    static LIVE: Cell<i64> = const { Cell::new(0) };
}

fn add(d: i64) {
    if TRACK.with(Cell::get) {
        LIVE.with(|c| c.set(c.get() + d));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: AllocLayout) -> *mut u8 {
        add(layout.size() as i64);
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: AllocLayout) {
        add(-(layout.size() as i64));
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: AllocLayout, new_size: usize) -> *mut u8 {
        add(new_size as i64 - layout.size() as i64);
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn estimate_matches_the_heap_of_a_built_and_stepped_farm() {
    for (nx, ny, wd) in [(2, 1, 270.0), (4, 3, 270.0), (6, 6, 250.0)] {
        let turbine = Turbine::v80();
        let layout = Layout::grid(nx, ny, 560.0, 400.0).unwrap();
        let cfg = DwmConfig::default();
        let estimate = DwmFarm::estimated_bytes(&turbine, &layout, wd, &cfg).unwrap() as f64;
        LIVE.with(|c| c.set(0));
        TRACK.with(|t| t.set(true));
        let mut farm = DwmFarm::new(turbine, layout, 6.5, wd, cfg).unwrap();
        for _ in 0..40 {
            farm.step();
        }
        let live = LIVE.with(Cell::get) as f64 + std::mem::size_of::<DwmFarm>() as f64;
        TRACK.with(|t| t.set(false));
        let ratio = live / estimate;
        eprintln!("{nx}x{ny} at {wd}°: {live} B held, {estimate} B estimated ({ratio:.3})");
        assert!(
            (0.95..1.1).contains(&ratio),
            "{nx}x{ny}: farm holds {live} B, estimate {estimate} B (ratio {ratio:.3})"
        );
        drop(farm);
    }
}
