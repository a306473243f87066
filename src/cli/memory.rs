//! Allocator settings for programs that build large diagrams (speed only). It is process-wide,
//! so it belongs to the program and not to the library: `slvd` calls it, and so do the
//! construction benches.

/// Serve large allocations from the heap, where the next allocation reuses a freed block,
/// instead of mapping fresh memory for each one (glibc's default for blocks above 128 KiB to
/// 32 MiB). A construction at 10^6 caps frees and allocates hundreds of megabytes stage after
/// stage, and fresh memory costs a page fault per 4 KiB on first touch.
/// Freed memory is kept for reuse rather than returned to the system, so the resident size
/// stays at its peak. Best called once the input is read, so that the reader's freed buffers
/// leave no holes in the heap. Does nothing except with glibc on Linux.
pub fn reuse_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets allocator parameters, which it accepts at any time.
    unsafe {
        libc::mallopt(libc::M_MMAP_MAX, 0);
        libc::mallopt(libc::M_TRIM_THRESHOLD, i32::MAX);
    }
}
