//! Lanes of f64 on a vector boundary: the elements of the vector kernels' buffers
//! ([`super::cdtw_wide`]'s and the groups of [`super::cdtw_sum`]), so that no load or store of
//! a whole vector splits a cache line (a plain `[f64; 8]` is 8-byte aligned: in a `Vec` nearly
//! every one of them did). Eight lanes are one AVX-512 vector (or two AVX2 ones) on a 64-byte
//! boundary; twelve are three AVX2 vectors on a 32-byte one (96 bytes a record, not 128).

use std::ops::{Index, IndexMut};

/// A record of `LANES` f64 lanes, what the lane kernels are generic over.
pub(super) trait Record: Copy + Index<usize, Output = f64> + IndexMut<usize> {
    /// Lanes in a record.
    const LANES: usize;
    /// Every lane infinite.
    const INF: Self;
    /// The record whose lane l is `f(l)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// The lanes.
    fn lanes(&self) -> &[f64];
    /// The lanes, to write.
    fn lanes_mut(&mut self) -> &mut [f64];
}

macro_rules! lanes {
    ($(#[$doc:meta])* $name:ident, $lanes:literal, $align:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[repr(C, align($align))]
        pub(super) struct $name(pub(super) [f64; $lanes]);

        impl Record for $name {
            const LANES: usize = $lanes;
            const INF: Self = Self([f64::INFINITY; $lanes]);
            #[inline(always)]
            fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
                Self(std::array::from_fn(f))
            }
            #[inline(always)]
            fn lanes(&self) -> &[f64] {
                &self.0
            }
            #[inline(always)]
            fn lanes_mut(&mut self) -> &mut [f64] {
                &mut self.0
            }
        }

        impl Index<usize> for $name {
            type Output = f64;
            #[inline(always)]
            fn index(&self, lane: usize) -> &f64 {
                &self.0[lane]
            }
        }

        impl IndexMut<usize> for $name {
            #[inline(always)]
            fn index_mut(&mut self, lane: usize) -> &mut f64 {
                &mut self.0[lane]
            }
        }
    };
}

lanes!(
    /// Eight lanes, aligned to their size.
    Lanes,
    8,
    64
);

lanes!(
    /// Twelve lanes (three AVX2 vectors), aligned to one vector.
    Lanes12,
    12,
    32
);
