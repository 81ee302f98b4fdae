//! Eight f64 lanes on a 64-byte boundary: the element of the vector kernels' buffers
//! ([`super::cdtw_wide`]'s and the groups of [`super::cdtw_sum`]), so that no load or store of
//! a whole vector splits a cache line (a plain `[f64; 8]` is 8-byte aligned: in a `Vec` nearly
//! every one of them did).

use std::ops::{Index, IndexMut};

/// One vector of eight lanes, aligned to its size.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub(super) struct Lanes(pub(super) [f64; 8]);

impl Lanes {
    /// Every lane infinite.
    pub(super) const INF: Self = Self([f64::INFINITY; 8]);
}

impl Index<usize> for Lanes {
    type Output = f64;
    #[inline(always)]
    fn index(&self, lane: usize) -> &f64 {
        &self.0[lane]
    }
}

impl IndexMut<usize> for Lanes {
    #[inline(always)]
    fn index_mut(&mut self, lane: usize) -> &mut f64 {
        &mut self.0[lane]
    }
}
