//! A counting global allocator for the allocation tests (`tests/*_alloc.rs` include it with
//! `#[path = "support/counting_alloc.rs"] mod counting_alloc;`): per thread, since tests
//! run on several threads, it counts allocations and tracks live and peak bytes.
#![allow(dead_code)] // each test uses only some of the counters

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

/// Forwards to the system allocator and counts.
pub struct Counting;

fn grow(bytes: isize) {
    LIVE.with(|l| {
        let now = l.get() + bytes;
        l.set(now);
        PEAK.with(|p| p.set(p.get().max(now)));
    });
}

// SAFETY: forwards to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        grow(layout.size() as isize);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        grow(-(layout.size() as isize));
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        grow(new_size as isize - layout.size() as isize);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations (and reallocations) made by this thread so far.
pub fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

/// Bytes this thread has allocated and not freed (relative to its start).
pub fn live() -> isize {
    LIVE.with(Cell::get)
}

/// Restarts the peak at the current live bytes.
pub fn reset_peak() {
    PEAK.with(|p| p.set(live()));
}

/// Highest live bytes since the last [`reset_peak`].
pub fn peak() -> isize {
    PEAK.with(Cell::get)
}
