//! A counting global allocator for memory tests: the system allocator, reporting every change of the
//! bytes it holds to a function the test binary chooses (per thread, or for the whole process). A test
//! binary installs it with `#[global_allocator] static A: CountingAlloc = CountingAlloc::new(count);`.
//! Memory is counted, never timed.

use std::alloc::{GlobalAlloc, Layout, System};

/// The system allocator, calling `count(delta)` with the bytes each allocation adds (positive) or
/// frees (negative). `count` runs inside the allocator: it must not allocate.
pub struct CountingAlloc {
    count: fn(isize),
}

impl CountingAlloc {
    pub const fn new(count: fn(isize)) -> CountingAlloc {
        CountingAlloc { count }
    }
}

// SAFETY: every call is forwarded to `System` unchanged; the counting only reads the layouts.
unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            (self.count)(layout.size() as isize);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            (self.count)(layout.size() as isize);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        (self.count)(-(layout.size() as isize));
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            (self.count)(new_size as isize - layout.size() as isize);
        }
        p
    }
}
