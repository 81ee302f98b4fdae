//! Experiment sets (SPEC §9): a fixed number of motions at one working length, built from a
//! folder's clips with a fixed seed.
//!
//! Motion i starts with clip perm[i mod n] (perm a seeded permutation of the n clips) and
//! appends clips drawn at random until it holds at least m original frames, so that long
//! working lengths are made of several clips rather than one clip stretched; motions past the
//! n-th always hold at least two clips, so no motion repeats another. Each curve of a motion is
//! the concatenation of its clips' curves, resampled linearly to m.

use crate::curve::BoneAngleCurves;
use crate::rng::SplitMix64;

/// One motion of a set: its curves at the working length and the clips it was made of.
#[derive(Debug, Clone, PartialEq)]
pub struct SetMotion {
    pub curves: BoneAngleCurves,
    pub clips: Vec<usize>,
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
