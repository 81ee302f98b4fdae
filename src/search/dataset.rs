//! Experiment sets (SPEC §9): a fixed number of motions at one working length, built from a
//! folder's clips with a fixed seed.
//!
//! Motion i starts with clip perm[i mod n] (perm a seeded permutation of the n clips) and
//! appends clips drawn at random until it holds at least m original frames, so that long
//! working lengths are made of several clips rather than one clip stretched; motions past the
//! n-th always hold at least two clips, so no motion repeats another. Each curve of a motion is
//! the concatenation of its clips' curves, resampled linearly to m.

use crate::curve::BoneAngleCurves;

/// One motion of a set: its curves at the working length and the clips it was made of.
#[derive(Debug, Clone, PartialEq)]
pub struct SetMotion {
    pub curves: BoneAngleCurves,
    pub clips: Vec<usize>,
}

/// A small, seedable generator (SplitMix64): the same seed gives the same set everywhere.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A number in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    /// A seeded permutation of 0..n.
    pub fn permutation(&mut self, n: usize) -> Vec<usize> {
        let mut p: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            p.swap(i, self.below(i + 1));
        }
        p
    }
}

/// Builds `count` motions at length `m` from `clips` (see the module doc).
pub fn build_set(clips: &[BoneAngleCurves], count: usize, m: usize, seed: u64) -> Vec<SetMotion> {
    let n = clips.len();
    if n == 0 {
        return Vec::new();
    }
    let mut rng = SplitMix64::new(seed);
    let perm = rng.permutation(n);
    (0..count)
        .map(|i| {
            let mut chosen = vec![perm[i % n]];
            let mut frames = clips[chosen[0]].len();
            while frames < m || (i >= n && chosen.len() < 2) {
                let next = rng.below(n);
                frames += clips[next].len();
                chosen.push(next);
            }
            let k = clips[chosen[0]].curve_count();
            let joined: Vec<Vec<f64>> = (0..k)
                .map(|c| {
                    chosen
                        .iter()
                        .flat_map(|&clip| clips[clip].curve(c).iter().copied())
                        .collect()
                })
                .collect();
            let names = clips[chosen[0]].names().to_vec();
            let curves = BoneAngleCurves::from_curves(names, &joined)
                .map(|c| c.resampled(m))
                .unwrap_or_else(|| clips[chosen[0]].resampled(m));
            SetMotion {
                curves,
                clips: chosen,
            }
        })
        .collect()
}
