//! Test support shared by the crates' test suites (enabled by the `proptest-support` feature).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// A global allocator that counts the allocations made by the current thread while
/// [`count_allocations`] runs. Install it in a test binary of its own:
/// `#[global_allocator] static A: CountingAllocator = CountingAllocator;`.
pub struct CountingAllocator;

thread_local! {
    static ACTIVE: Cell<bool> = const { Cell::new(false) };
    // Per thread: with one global counter, a test thread counting across another thread's
    // counted allocation (two tests of one binary run in parallel) saw that one too.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn note_allocation() {
    if ACTIVE.with(Cell::get) {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
    }
}

#[allow(unsafe_code)]
// SAFETY: every call is forwarded unchanged to the system allocator; counting has no effect
// on the memory handed out.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: the caller's layout is passed on as is.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr came from System.alloc with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        // SAFETY: as for dealloc.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// The number of allocations (and reallocations) `f` makes on this thread; meaningful only
/// when [`CountingAllocator`] is the global allocator.
pub fn count_allocations<F: FnOnce()>(f: F) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    ACTIVE.with(|a| a.set(true));
    f();
    ACTIVE.with(|a| a.set(false));
    ALLOCATIONS.with(Cell::get) - before
}

/// Turns counting on or off for the current thread (for probes that cannot wrap the code in
/// one closure, e.g. per-callback counts inside a long run); see [`thread_allocations`].
pub fn set_counting(active: bool) {
    ACTIVE.with(|a| a.set(active));
}

/// The allocations this thread made while counting was on, since it started.
#[must_use]
pub fn thread_allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}
