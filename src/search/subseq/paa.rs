//! The piecewise-aggregate LB_Keogh of [`super::pruned`], both ways, on blocks of [`PAA`]
//! frames: per block, PAA times the cost of a mean outside the widest envelope over the block.
//! The cost of a value outside an interval is convex in the value, so by Jensen's inequality a
//! block's PAA · cost(mean outside) is at most the sum of its frames' LB_Keogh terms (against
//! the block's widest envelope, which holds each frame's): a lower bound of LB_Keogh, at a
//! PAA-th of its cost.
//!
//! Eight consecutive windows are computed together, one per lane: block b of window s + l
//! starts at frame s + l + PAA · b, so the take's values for the eight lanes are eight
//! consecutive numbers, and the query's side is the same in every lane.

use super::PAA;

// The lanes of the eight windows are the frames of one block.
const _: () = assert!(PAA == 8);
use crate::search::params::CostMode;

/// What the aggregate bound reads, per curve: the take's sums of frames i..i + PAA, the query's
/// block envelope (largest U, smallest L per block), the query's block means, and the take's
/// block envelope (largest U and smallest L of frames i..i + PAA).
pub(super) struct Sides<'a> {
    pub sums: &'a [Vec<f64>],
    pub query_blocks: &'a [(Vec<f64>, Vec<f64>)],
    pub query_means: &'a [Vec<f64>],
    pub take_upper: &'a [Vec<f64>],
    pub take_lower: &'a [Vec<f64>],
}

/// The aggregate bound of the windows first..first + out.len() of `n` frames: per curve the
/// larger of the two ways, summed over the curves.
pub(super) fn aggregates(
    sides: &Sides<'_>,
    n: usize,
    first: usize,
    cost: CostMode,
    out: &mut [f64],
) {
    if cost == CostMode::Squared {
        aggregates_in::<true>(sides, n / PAA, first, out)
    } else {
        aggregates_in::<false>(sides, n / PAA, first, out)
    }
}

#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx2+avx+fma", "x86_64+avx2+avx"))]
fn aggregates_in<const SQUARED: bool>(
    sides: &Sides<'_>,
    blocks: usize,
    first: usize,
    out: &mut [f64],
) {
    let scale = 1.0 / PAA as f64;
    let whole = out.len() / 8 * 8;
    for (g, slots) in out[..whole].chunks_exact_mut(8).enumerate() {
        let s = first + 8 * g;
        let mut total = [0.0f64; 8];
        for curve in 0..sides.sums.len() {
            let (upper, lower) = &sides.query_blocks[curve];
            let means = &sides.query_means[curve];
            let (sums, hi, lo) = (
                &sides.sums[curve],
                &sides.take_upper[curve],
                &sides.take_lower[curve],
            );
            let (mut columns, mut rows) = ([0.0f64; 8], [0.0f64; 8]);
            // Block b of the eight windows is frames s + 8b .. s + 8b + 8 (PAA = 8 lanes).
            let span = s..s + PAA * blocks;
            let take_blocks = sums[span.clone()]
                .chunks_exact(8)
                .zip(hi[span.clone()].chunks_exact(8))
                .zip(lo[span].chunks_exact(8));
            let query_blocks = upper.iter().zip(lower).zip(means);
            for (((x, h), w), ((&up, &down), &mean)) in take_blocks.zip(query_blocks) {
                for l in 0..8 {
                    columns[l] += term::<SQUARED>(x[l] * scale, up, down);
                    rows[l] += term::<SQUARED>(mean, h[l], w[l]);
                }
            }
            for l in 0..8 {
                total[l] += PAA as f64 * columns[l].max(rows[l]);
            }
        }
        slots.copy_from_slice(&total);
    }
    for (i, slot) in out.iter_mut().enumerate().skip(whole) {
        let s = first + i;
        let mut total = 0.0;
        for curve in 0..sides.sums.len() {
            let (upper, lower) = &sides.query_blocks[curve];
            let means = &sides.query_means[curve];
            let (mut columns, mut rows) = (0.0, 0.0);
            for b in 0..blocks {
                let at = s + PAA * b;
                columns += term::<SQUARED>(sides.sums[curve][at] * scale, upper[b], lower[b]);
                let (h, w) = (sides.take_upper[curve][at], sides.take_lower[curve][at]);
                rows += term::<SQUARED>(means[b], h, w);
            }
            total += PAA as f64 * f64::max(columns, rows);
        }
        *slot = total;
    }
}

/// The cost of `v` outside [lo, hi].
#[inline(always)]
fn term<const SQUARED: bool>(v: f64, hi: f64, lo: f64) -> f64 {
    let d = positive(v - hi) + positive(lo - v);
    if SQUARED { d * d } else { d }
}

#[inline(always)]
fn positive(x: f64) -> f64 {
    if x > 0.0 { x } else { 0.0 }
}
