//! Allocator settings for programs that build large diagrams (speed and memory only). They are
//! process-wide, so they belong to the program and not to the library: `slvd` sets them, and
//! so do the construction benches.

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

/// Serve every thread from one heap (glibc's main arena) rather than one arena per thread.
/// With an arena per thread, a block that a worker thread frees can only be reused by an
/// allocation on that thread, so the stages of a parallel construction (tiles on two threads,
/// then the builder's tables) stack up in the resident size. The large allocations are few,
/// so sharing the lock did not slow the construction measurably (two cores; see the README).
/// Takes effect for threads that have not yet allocated: call it before any work runs in
/// parallel. A user's own arena limit (`MALLOC_ARENA_MAX`, or `arena_max` in
/// `GLIBC_TUNABLES`) is left alone. Does nothing except with glibc on Linux.
pub fn one_heap_for_all_threads() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        let user_limit = std::env::var_os("MALLOC_ARENA_MAX").is_some()
            || std::env::var("GLIBC_TUNABLES").is_ok_and(|t| t.contains("arena_max"));
        if !user_limit {
            // SAFETY: mallopt only sets allocator parameters, which it accepts at any time.
            unsafe {
                libc::mallopt(libc::M_ARENA_MAX, 1);
            }
        }
    }
}
