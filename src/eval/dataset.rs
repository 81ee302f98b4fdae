//! Experiment sets (SPEC §9): a fixed number of motions at one working length, built from a
//! folder's clips with a fixed seed, in two ways: the clip set (every clip, then pairs of
//! clips; real neighbours exist) and the §9 set (described below; the hard case).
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

/// The two sets of SPEC §9.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetKind {
    /// Every clip resampled, then concatenations of two distinct clips up to the count.
    Clip,
    /// Each motion at least `m` original frames (several clips at long lengths).
    Spec9,
}

impl SetKind {
    pub fn name(self) -> &'static str {
        match self {
            SetKind::Clip => "clip",
            SetKind::Spec9 => "spec9",
        }
    }
}

/// Builds `count` motions at length `m` from `clips`, as the set `kind` of SPEC §9.
pub fn build(
    kind: SetKind,
    clips: &[BoneAngleCurves],
    count: usize,
    m: usize,
    seed: u64,
) -> Vec<SetMotion> {
    match kind {
        SetKind::Clip => build_clip_set(clips, count, m, seed),
        SetKind::Spec9 => build_set(clips, count, m, seed),
    }
}

/// The clips `chosen`, concatenated curve by curve and resampled to `m`.
fn joined(clips: &[BoneAngleCurves], chosen: Vec<usize>, m: usize) -> SetMotion {
    let first = &clips[chosen[0]];
    let all: Vec<Vec<f64>> = (0..first.curve_count())
        .map(|c| {
            chosen
                .iter()
                .flat_map(|&clip| clips[clip].curve(c).iter().copied())
                .collect()
        })
        .collect();
    let curves = BoneAngleCurves::from_curves(first.names().to_vec(), &all)
        .map(|c| c.resampled(m))
        .unwrap_or_else(|| first.resampled(m));
    SetMotion {
        curves,
        clips: chosen,
    }
}

/// The clip set of SPEC §9: the first `count` clips resampled to `m`, in order, then (when
/// `count` is larger) concatenations of two distinct clips, pairs drawn with `seed`, each
/// pair at most once.
pub fn build_clip_set(
    clips: &[BoneAngleCurves],
    count: usize,
    m: usize,
    seed: u64,
) -> Vec<SetMotion> {
    let n = clips.len();
    let mut set: Vec<SetMotion> = (0..n.min(count))
        .map(|i| joined(clips, vec![i], m))
        .collect();
    if n < 2 {
        return set;
    }
    let mut rng = SplitMix64::new(seed);
    let mut used = std::collections::HashSet::new();
    let pairs = n * (n - 1);
    while set.len() < count && used.len() < pairs {
        let (a, b) = (rng.below(n), rng.below(n));
        if a != b && used.insert((a, b)) {
            set.push(joined(clips, vec![a, b], m));
        }
    }
    set
}

/// The §9 set: `count` motions at length `m` from `clips` (see the module doc).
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
            joined(clips, chosen, m)
        })
        .collect()
}
