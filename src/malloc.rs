//! glibc malloc settings for the training loop (docs/performance.md, change 3).
//!
//! A training step allocates and frees tensors of up to a few MiB (the
//! (B·K) × (T·D) canvas and its gradients). With glibc's defaults, blocks
//! above the mmap threshold are mapped and unmapped on every use, and the
//! freed top of the heap is trimmed back to the kernel, so each step pays
//! page faults and zeroing of fresh pages again. Raising both limits keeps
//! the memory in the process for reuse; the peak RSS stays what the step needs.

/// Largest block served from the heap instead of its own mapping (glibc's cap is 32 MiB).
const MMAP_THRESHOLD: i32 = 32 << 20;
/// Free memory at the heap top kept instead of returned to the kernel.
const TRIM_THRESHOLD: i32 = 1 << 30;

/// Applies the settings; a no-op where the C library is not glibc.
pub fn tune() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        extern "C" {
            fn mallopt(param: i32, value: i32) -> i32;
        }
        // M_TRIM_THRESHOLD = -1, M_MMAP_THRESHOLD = -3 (malloc.h).
        // SAFETY: mallopt only changes allocator parameters; it is safe to call at any time.
        unsafe {
            mallopt(-1, TRIM_THRESHOLD);
            mallopt(-3, MMAP_THRESHOLD);
        }
    }
}
