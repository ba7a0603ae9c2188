//! Hints that bring memory into the cache ahead of its use, so that the batch can ask for the
//! next environment's state while it steps this one (see [`crate::batch`]).
//!
//! A hint changes no value, only when memory arrives: on x86-64 it is the `prefetcht0`
//! instruction, elsewhere nothing. Each environment's state lies in a few dozen small heap
//! buffers (its ships, records, probes) that the hardware's own prefetchers, which follow
//! strides, cannot find.

/// Bytes of one cache line.
const LINE: usize = 64;

/// Most lines one buffer is hinted for: the first lines of a long buffer are the ones a step
/// reads (a buffer's capacity can be far beyond its length).
const MOST_LINES: usize = 16;

/// Asks for the cache line holding `p`.
#[inline(always)]
fn line(p: *const u8) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        // SAFETY: `prefetcht0` needs SSE, which every x86-64 processor has (it is in the
        // target's baseline), and a prefetch of any address reads nothing and cannot fault.
        unsafe { _mm_prefetch::<_MM_HINT_T0>(p.cast()) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// Asks for `bytes` bytes from `start`, a line at a time (the last line of a range that does
/// not start on a line's boundary may be left out: a hint need not be complete).
#[inline(always)]
fn bytes(start: *const u8, bytes: usize) {
    let mut off = 0;
    while off < bytes {
        line(start.wrapping_add(off));
        off += LINE;
    }
}

/// Asks for the first line of `items` (a short buffer's whole), if it has any.
#[inline(always)]
pub(crate) fn first<T>(items: &[T]) {
    if !items.is_empty() {
        line(items.as_ptr().cast());
    }
}

/// Asks for the elements of `items`, up to [`MOST_LINES`] lines of them.
#[inline(always)]
pub(crate) fn slice<T>(items: &[T]) {
    let size = size_of_val(items).min(MOST_LINES * LINE);
    if size > 0 {
        bytes(items.as_ptr().cast(), size);
    }
}

/// Asks for the room of a buffer about to be filled (its capacity, not its length), up to
/// [`MOST_LINES`] lines.
#[inline(always)]
pub(crate) fn room<T>(buffer: &Vec<T>) {
    let size = (buffer.capacity() * size_of::<T>()).min(MOST_LINES * LINE);
    if size > 0 {
        bytes(buffer.as_ptr().cast(), size);
    }
}
