//! A fixed-length f64 array aligned to 64 bytes (a cache line, one AVX-512 vector): the
//! kernels' 512-bit loads and stores then never straddle two cache lines, which with the
//! 16-byte alignment of a plain `Vec<f64>` costs ~1.4x in the Gear sweep.

use std::ops::{Deref, DerefMut};

#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
struct Line([f64; 8]);

/// Zero-initialised, 64-byte aligned, fixed length.
#[derive(Clone, Debug, Default)]
pub struct AVec {
    lines: Vec<Line>,
    /// Lines skipped at the start (see [`AVec::zeros_staggered`]).
    skip: usize,
    len: usize,
}

impl AVec {
    pub fn zeros(len: usize) -> AVec {
        Self::zeros_staggered(len, 0)
    }

    /// Like `zeros`, but starting `slot` × 9 cache lines (576 bytes) into its allocation.
    /// Large allocations come page-aligned from the system, so arrays swept together would
    /// otherwise all start at the same offset modulo 4 KiB, and their loads and stores alias
    /// in the L1 (4K aliasing: loads wait on unrelated stores). Staggered starts avoid it.
    pub fn zeros_staggered(len: usize, slot: usize) -> AVec {
        let skip = (slot * 9) % 64;
        AVec {
            lines: vec![Line::default(); len.div_ceil(8) + skip],
            skip,
            len,
        }
    }
}

impl Deref for AVec {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        // SAFETY: `Line` is `repr(C)` of 8 f64 with no padding, so `lines[skip..]` is a
        // contiguous, initialised run of 8·(lines.len() − skip) ≥ len f64.
        unsafe {
            std::slice::from_raw_parts(self.lines[self.skip..].as_ptr().cast::<f64>(), self.len)
        }
    }
}

impl DerefMut for AVec {
    fn deref_mut(&mut self) -> &mut [f64] {
        // SAFETY: as in `deref`, and we hold the only (mutable) borrow of `lines`.
        unsafe {
            std::slice::from_raw_parts_mut(
                self.lines[self.skip..].as_mut_ptr().cast::<f64>(),
                self.len,
            )
        }
    }
}

impl PartialEq for AVec {
    fn eq(&self, other: &AVec) -> bool {
        **self == **other
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aligned_zeroed_and_sized() {
        let mut a = AVec::zeros(13);
        assert_eq!(a.len(), 13);
        assert_eq!(a.as_ptr() as usize % 64, 0);
        assert!(a.iter().all(|&x| x == 0.0));
        a[12] = 1.0;
        assert_eq!(a[12], 1.0);
    }
}
