//! Lower bounds of cDTW (SPEC §4, §7): LB_Kim, LB_Keogh, the time-aware bound for the paper's
//! cost, and LB_Keogh_Lowe in the paper's (approximate) and the two exact forms.

use super::params::CostMode;
use crate::curve::envelope::Envelope;

mod level_steps;
mod levels;
mod lowe;
mod segments;
pub use level_steps::LevelSteps;
pub use levels::{TimeLevels, lb_time_aware};
pub use lowe::{
    LoweShape, lb_keogh_lowe_full, lb_keogh_lowe_paper, lb_keogh_lowe_seg, segment_correction,
};
pub use segments::{
    SegmentMeans, lb_segment_means, lb_segment_means_curves, segment_means, steps_error,
};

/// LB_Kim with first and last points: every warping path holds (0,0) and (m-1,m-1), where
/// the time term is zero.
pub fn lb_kim(a: &[f64], b: &[f64], cost: CostMode) -> f64 {
    let (Some(a0), Some(b0), Some(an), Some(bn)) = (a.first(), b.first(), a.last(), b.last())
    else {
        return 0.0;
    };
    let first = cost.value_cost(a0 - b0);
    if a.len() < 2 {
        return first;
    }
    first + cost.value_cost(an - bn)
}

/// The distance from `v` to the interval [lo, hi].
#[inline(always)]
pub(crate) fn outside(v: f64, lo: f64, hi: f64) -> f64 {
    if v > hi {
        v - hi
    } else if v < lo {
        lo - v
    } else {
        0.0
    }
}

/// LB_Keogh(C, V) = sum_i dist(v_i, [L_i, U_i]) (SPEC §4), with the squared cost summing squared
/// distances. Checks `abandon_above` once per block of samples, so the inner loop stays
/// branch-free (and vectorises); a result above it may be partial.
pub fn lb_keogh(envelope: &Envelope, v: &[f64], cost: CostMode, abandon_above: f64) -> f64 {
    const BLOCK: usize = 64;
    let squared = cost == CostMode::Squared;
    let n = v.len().min(envelope.upper.len()).min(envelope.lower.len());
    let mut sum = 0.0;
    let mut start = 0;
    while start < n {
        let end = (start + BLOCK).min(n);
        sum += if squared {
            outside_sum::<true>(
                &v[start..end],
                &envelope.upper[start..end],
                &envelope.lower[start..end],
            )
        } else {
            outside_sum::<false>(
                &v[start..end],
                &envelope.upper[start..end],
                &envelope.lower[start..end],
            )
        };
        if sum > abandon_above {
            return sum;
        }
        start = end;
    }
    sum
}

/// LB_Keogh's sum of `v` against `hi`/`lo` in the cost's terms (squared distances for the
/// squared cost), with no abandoning: [`outside_sum`] for the inner loops of other searches.
pub(crate) fn outside_cost(v: &[f64], hi: &[f64], lo: &[f64], cost: CostMode) -> f64 {
    if cost == CostMode::Squared {
        outside_sum::<true>(v, hi, lo)
    } else {
        outside_sum::<false>(v, hi, lo)
    }
}

/// Sum of the (squared) distances of v outside [lo, hi], in eight partial sums so that the
/// additions do not wait on each other (and vectorise).
#[multiversion::multiversion(targets("x86_64+avx2+avx", "x86_64+sse4.2"))]
fn outside_sum<const SQUARED: bool>(v: &[f64], hi: &[f64], lo: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let chunks = v.len() / 8;
    for c in 0..chunks {
        let (vs, hs, ls) = (
            &v[c * 8..c * 8 + 8],
            &hi[c * 8..c * 8 + 8],
            &lo[c * 8..c * 8 + 8],
        );
        for l in 0..8 {
            // U >= L, so at most one of the two is positive.
            let d = positive(vs[l] - hs[l]) + positive(ls[l] - vs[l]);
            acc[l] += if SQUARED { d * d } else { d };
        }
    }
    let mut sum: f64 = acc.iter().sum();
    for i in chunks * 8..v.len() {
        let d = positive(v[i] - hi[i]) + positive(lo[i] - v[i]);
        sum += if SQUARED { d * d } else { d };
    }
    sum
}

/// [`outside_cost`] that also leaves each sample's term in `terms` (resized to v's length).
/// Compiled for the wider vector units too (the cascade's LB_Keogh on the candidate keeps its
/// terms for the cDTW's tails).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx2+avx", "x86_64+avx2+avx"))]
pub(crate) fn outside_terms(
    v: &[f64],
    hi: &[f64],
    lo: &[f64],
    cost: CostMode,
    terms: &mut Vec<f64>,
) -> f64 {
    terms.clear();
    terms.extend(v.iter().zip(hi).zip(lo).map(|((&x, &h), &l)| {
        let d = positive(x - h) + positive(l - x);
        if cost == CostMode::Squared { d * d } else { d }
    }));
    sum8(terms)
}

/// The sum of `terms` in eight partial sums (the additions do not wait on each other).
#[inline(always)]
pub(crate) fn sum8<T>(terms: &[T]) -> T
where
    T: Copy + Default + std::ops::AddAssign + std::ops::Add<Output = T> + std::iter::Sum,
{
    let mut partial = [T::default(); 8];
    let chunks = terms.chunks_exact(8);
    let rest: T = chunks.remainder().iter().copied().sum();
    for chunk in chunks {
        for (p, &x) in partial.iter_mut().zip(chunk) {
            *p += x;
        }
    }
    partial.iter().copied().sum::<T>() + rest
}

#[inline(always)]
pub(crate) fn positive(x: f64) -> f64 {
    if x > 0.0 { x } else { 0.0 }
}

/// An envelope in the steps of a quantised table, rounded outwards past the rounding error,
/// for [`lb_keogh_steps`]: the query's side, built once per query.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EnvelopeSteps {
    pub upper: Vec<f64>,
    pub lower: Vec<f64>,
    pub step: f64,
}

impl EnvelopeSteps {
    pub fn new(envelope: &Envelope, origin: f64, step: f64) -> Self {
        let steps = |v: &[f64], side: f64| -> Vec<f64> {
            v.iter()
                .map(|&x| (x - origin) / step + side * steps_error(x, origin, 1.0 / step))
                .collect()
        };
        Self {
            upper: steps(&envelope.upper, 1.0),
            lower: steps(&envelope.lower, -1.0),
            step,
        }
    }
}

/// LB_Keogh (SPEC §4) with the envelope on the query, of a candidate's values stored in steps
/// rounded down (each value lies within one step above its stored one): every term is at most
/// the exact one, so this stays below LB_Keogh and cDTW.
#[multiversion::multiversion(targets("x86_64+avx2+avx", "x86_64+sse4.2"))]
pub fn lb_keogh_steps(values: &[u16], envelope: &EnvelopeSteps, cost: CostMode) -> f64 {
    let squared = cost == CostMode::Squared;
    let n = values
        .len()
        .min(envelope.upper.len())
        .min(envelope.lower.len());
    let (v, hi, lo) = (&values[..n], &envelope.upper[..n], &envelope.lower[..n]);
    let mut acc = [0.0f64; 8];
    let term = |x: u16, hi: f64, lo: f64| {
        let down = f64::from(x);
        // Room above a stored value as the table's rounding needs (see `level_steps::ABOVE`).
        let d = positive(down - hi) + positive(lo - (down + 1.0625));
        if squared { d * d } else { d }
    };
    let (vc, hc, lc) = (v.chunks_exact(8), hi.chunks_exact(8), lo.chunks_exact(8));
    let mut rest = 0.0;
    for ((&x, &h), &l) in vc
        .remainder()
        .iter()
        .zip(hc.remainder())
        .zip(lc.remainder())
    {
        rest += term(x, h, l);
    }
    for ((xs, hs), ls) in vc.zip(hc).zip(lc) {
        for (a, ((&x, &h), &l)) in acc.iter_mut().zip(xs.iter().zip(hs).zip(ls)) {
            *a += term(x, h, l);
        }
    }
    let sum = acc.iter().sum::<f64>() + rest;
    if squared {
        sum * envelope.step * envelope.step
    } else {
        sum * envelope.step
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;
    use crate::search::dtw::cdtw;
    use crate::search::index::CurveFeatures;
    use crate::search::params::IndexParams;

    const COSTS: [CostMode; 3] = [CostMode::Paper, CostMode::Abs, CostMode::Squared];

    fn walk(rng: &mut SplitMix64, m: usize, scale: f64) -> Vec<f64> {
        let mut x = 0.0;
        (0..m)
            .map(|_| {
                x += (rng.below(2001) as f64 / 1000.0 - 1.0) * scale;
                x
            })
            .collect()
    }

    /// (query, candidate, band) triples of lengths 1..60 and bands 0..m/2.
    fn cases(seed: u64) -> Vec<(Vec<f64>, Vec<f64>, usize)> {
        let mut rng = SplitMix64::new(seed);
        (0..60)
            .map(|i| {
                let m = 1 + i;
                let r = rng.below(m / 2 + 1);
                (walk(&mut rng, m, 4.0), walk(&mut rng, m, 4.0), r)
            })
            .collect()
    }

    /// Room for the different summation orders of a bound and cDTW.
    fn below(bound: f64, of: f64) -> bool {
        bound <= of + 1e-9 * of.abs().max(1.0)
    }

    #[test]
    fn lb_kim_is_below_cdtw() {
        for (q, c, r) in cases(11) {
            for cost in COSTS {
                let d = cdtw(&q, &c, r, cost, f64::INFINITY);
                assert!(below(lb_kim(&q, &c, cost), d), "{cost:?} m={}", q.len());
            }
        }
        assert_eq!(
            lb_kim(&[1.0], &[4.0], CostMode::Abs),
            3.0,
            "one point counted once"
        );
        assert_eq!(lb_kim(&[], &[4.0], CostMode::Abs), 0.0);
    }

    #[test]
    fn lb_keogh_both_ways_is_below_cdtw() {
        let mut some_positive = false;
        for (q, c, r) in cases(12) {
            for cost in COSTS {
                let d = cdtw(&q, &c, r, cost, f64::INFINITY);
                let on_query = lb_keogh(&Envelope::new(&q, r), &c, cost, f64::INFINITY);
                let on_candidate = lb_keogh(&Envelope::new(&c, r), &q, cost, f64::INFINITY);
                assert!(
                    below(on_query, d),
                    "{cost:?} m={} r={r}: {on_query} > {d}",
                    q.len()
                );
                assert!(below(on_candidate, d), "{cost:?}: {on_candidate} > {d}");
                some_positive |= on_query > 0.0;
            }
        }
        assert!(some_positive, "the bound is not trivially zero");
    }

    #[test]
    fn lb_keogh_with_band_zero_is_the_pointwise_sum() {
        for (q, c, _) in cases(13) {
            for cost in COSTS {
                let sum: f64 = q.iter().zip(&c).map(|(x, y)| cost.value_cost(x - y)).sum();
                let b = lb_keogh(&Envelope::new(&q, 0), &c, cost, f64::INFINITY);
                assert!((b - sum).abs() <= 1e-9 * sum.max(1.0), "{b} vs {sum}");
            }
        }
    }

    #[test]
    fn lb_keogh_abandons_only_above_the_threshold() {
        let mut rng = SplitMix64::new(14);
        for _ in 0..20 {
            let (q, c) = (walk(&mut rng, 300, 3.0), walk(&mut rng, 300, 3.0));
            let envelope = Envelope::new(&q, 10);
            let full = lb_keogh(&envelope, &c, CostMode::Abs, f64::INFINITY);
            for threshold in [0.1 * full, 0.5 * full, full, 2.0 * full] {
                let b = lb_keogh(&envelope, &c, CostMode::Abs, threshold);
                if full > threshold {
                    assert!(b > threshold && b <= full, "{b} for {threshold} of {full}");
                } else {
                    assert_eq!(b, full);
                }
            }
        }
    }

    #[test]
    fn the_time_aware_bounds_lie_between_lb_keogh_and_cdtw() {
        for (q, c, r) in cases(15) {
            for cost in COSTS {
                let keogh = lb_keogh(&Envelope::new(&q, r), &c, cost, f64::INFINITY);
                let exact = lb_time_aware(&q, &c, r, cost, f64::INFINITY);
                let levelled = TimeLevels::new(&q, r, cost).bound(&c, cost, &mut Vec::new());
                let d = cdtw(&q, &c, r, cost, f64::INFINITY);
                assert!(
                    below(keogh, levelled),
                    "{cost:?}: keogh {keogh} > levels {levelled}"
                );
                assert!(
                    below(levelled, exact),
                    "{cost:?}: levels {levelled} > exact {exact}"
                );
                assert!(below(exact, d), "{cost:?}: time-aware {exact} > cDTW {d}");
                if cost.time_weight() == 0.0 {
                    assert!((exact - keogh).abs() <= 1e-9 * keogh.max(1.0));
                }
            }
        }
    }

    #[test]
    fn the_exact_lb_keogh_lowe_forms_are_below_lb_keogh_and_ordered() {
        let mut rng = SplitMix64::new(16);
        for m in [8, 32, 100] {
            for (sigma_envelope, sigma_curve) in [(0.5, 1.0), (5.0, 10.0)] {
                let params = IndexParams {
                    length: m,
                    sigma_envelope,
                    sigma_curve,
                    ..IndexParams::default()
                };
                for _ in 0..10 {
                    let q = CurveFeatures::new(walk(&mut rng, m, 6.0), &params);
                    let c = CurveFeatures::new(walk(&mut rng, m, 6.0), &params);
                    for cost in COSTS {
                        let full = lb_keogh_lowe_full(&c.values, &q.lowe, m, cost);
                        let seg = lb_keogh_lowe_seg(&c.lowe, &q.lowe, m, cost);
                        let keogh = lb_keogh(&q.envelope, &c.values, cost, f64::INFINITY);
                        assert!(seg >= 0.0);
                        assert!(below(full, keogh), "{cost:?} m={m}: {full} > {keogh}");
                        assert!(below(seg, full), "{cost:?} m={m}: {seg} > {full}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_paper_lb_keogh_lowe_is_the_outlier_area() {
        let params = IndexParams {
            length: 16,
            ..IndexParams::default()
        };
        let flat = CurveFeatures::new(vec![5.0; 16], &params);
        assert_eq!(lb_keogh_lowe_paper(&flat.lowe, &flat.lowe), 0.0);
        // 100 degrees above the envelope over 15 frames.
        let above = CurveFeatures::new(vec![105.0; 16], &params);
        let area = lb_keogh_lowe_paper(&above.lowe, &flat.lowe);
        assert!((area - 1500.0).abs() < 1e-9, "{area}");
        // A flat curve is its own simplification (no correction), and its full polyline has
        // the same area.
        assert_eq!(
            lb_keogh_lowe_seg(&above.lowe, &flat.lowe, 16, CostMode::Abs),
            area
        );
        let full = lb_keogh_lowe_full(&above.values, &flat.lowe, 16, CostMode::Abs);
        assert!((full - area).abs() < 1e-9, "{full}");
    }
}
