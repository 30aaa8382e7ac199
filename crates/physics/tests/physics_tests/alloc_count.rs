//! The test binary's one global allocator, shared by `no_allocation` (how many allocations a
//! hot path makes) and `dwm_memory` (how many heap bytes a farm holds): it counts only on
//! threads that opted in, so the harness's threads and the tests running beside them in this
//! process don't interfere.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static TRACK: Cell<bool> = const { Cell::new(false) };
    /// Allocations (and reallocations) while tracking.
    static COUNT: Cell<usize> = const { Cell::new(0) };
    /// Live bytes: allocated minus freed while tracking.
    static LIVE: Cell<i64> = const { Cell::new(0) };
}

fn record(calls: usize, bytes: i64) {
    if TRACK.with(Cell::get) {
        COUNT.with(|c| c.set(c.get() + calls));
        LIVE.with(|c| c.set(c.get() + bytes));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        record(1, layout.size() as i64);
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        record(0, -(layout.size() as i64));
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        record(1, new_size as i64 - layout.size() as i64);
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Start counting on this thread from zero.
pub fn start() {
    COUNT.with(|c| c.set(0));
    LIVE.with(|c| c.set(0));
    TRACK.with(|t| t.set(true));
}

/// Stop counting on this thread.
pub fn stop() {
    TRACK.with(|t| t.set(false));
}

/// Allocations on this thread since [`start`].
pub fn count() -> usize {
    COUNT.with(Cell::get)
}

/// Heap bytes allocated and not freed on this thread since [`start`].
pub fn live() -> i64 {
    LIVE.with(Cell::get)
}
