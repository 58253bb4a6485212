//! Peak heap use per thread, for the records' `peak_memory_bytes`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};

thread_local! {
    /// Bytes this thread has allocated and not freed since the last reset, and the most seen.
    static USE: Cell<(isize, isize)> = const { Cell::new((0, 0)) };
}

/// Whether the allocator is installed (counts are meaningless otherwise).
static INSTALLED: AtomicBool = AtomicBool::new(false);

/// The system allocator, counting per thread the bytes allocated since [`reset_peak`](Self::reset_peak)
/// and the peak of that count, so that a sweep running jobs on many threads measures each run's
/// peak heap use. Install it in a binary with
/// `#[global_allocator] static ALLOCATOR: PeakAllocator = PeakAllocator;`; without it, records
/// carry no memory figure.
///
/// Memory freed on another thread than the one that allocated it is counted where it is freed;
/// a search allocates and frees on its own thread, so its figure is its own.
#[derive(Debug, Default)]
pub struct PeakAllocator;

impl PeakAllocator {
    /// Starts a new measurement on this thread.
    pub fn reset_peak() {
        let _ = USE.try_with(|c| c.set((0, 0)));
    }

    /// The peak bytes in use on this thread since the last reset, if the allocator is installed.
    pub fn peak() -> Option<u64> {
        if !INSTALLED.load(Ordering::Relaxed) {
            return None;
        }
        USE.try_with(|c| c.get().1.max(0) as u64).ok()
    }

    /// Counts a successful allocation of `size` bytes at `ptr`.
    fn allocated(ptr: *mut u8, size: usize) {
        if ptr.is_null() {
            return;
        }
        // A load first: a store from every allocation would bounce the flag's cache line
        // between threads.
        if !INSTALLED.load(Ordering::Relaxed) {
            INSTALLED.store(true, Ordering::Relaxed);
        }
        Self::count(size.cast_signed());
    }

    fn count(delta: isize) {
        let _ = USE.try_with(|c| {
            let (now, peak) = c.get();
            let now = now + delta;
            c.set((now, peak.max(now)));
        });
    }
}

// SAFETY: every call is forwarded to the system allocator unchanged; the counting touches only
// a const-initialised thread-local without a destructor, which does not allocate on platforms
// with native thread-locals (all the tier-1 ones); `try_with` skips the count where the
// thread-local is unavailable.
unsafe impl GlobalAlloc for PeakAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract for `alloc` is passed on.
        let ptr = unsafe { System.alloc(layout) };
        Self::allocated(ptr, layout.size());
        ptr
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        Self::count(-(layout.size().cast_signed()));
        // SAFETY: `ptr` was allocated by `System` with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`.
        let ptr = unsafe { System.alloc_zeroed(layout) };
        Self::allocated(ptr, layout.size());
        ptr
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: `ptr` was allocated by `System` with `layout`.
        let moved = unsafe { System.realloc(ptr, layout, new_size) };
        if !moved.is_null() {
            Self::count(new_size.cast_signed() - layout.size().cast_signed());
        }
        moved
    }
}
