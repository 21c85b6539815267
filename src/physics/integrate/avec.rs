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
    len: usize,
}

impl AVec {
    pub fn zeros(len: usize) -> AVec {
        AVec {
            lines: vec![Line::default(); len.div_ceil(8)],
            len,
        }
    }
}

impl Deref for AVec {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        // SAFETY: `Line` is `repr(C)` of 8 f64 with no padding, so `lines` is a contiguous,
        // initialised run of 8·lines.len() ≥ len f64.
        unsafe { std::slice::from_raw_parts(self.lines.as_ptr().cast::<f64>(), self.len) }
    }
}

impl DerefMut for AVec {
    fn deref_mut(&mut self) -> &mut [f64] {
        // SAFETY: as in `deref`, and we hold the only (mutable) borrow of `lines`.
        unsafe { std::slice::from_raw_parts_mut(self.lines.as_mut_ptr().cast::<f64>(), self.len) }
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
