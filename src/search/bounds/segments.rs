//! LB_Keogh over segment means (beyond the paper; a lower bound by SPEC §4): the first pass's
//! ordering bound, from the first-pass table's means in u16 steps.

use super::level_steps::{outwards, within_reach};
use super::sum8;
use crate::curve::envelope::Envelope;
use crate::search::params::CostMode;

/// A curve and an envelope as means over segments of a few samples, in the steps of a
/// quantised table (value = origin + step * t), for [`lb_segment_means`]: the query's side,
/// built once per query, in f32 rounded outwards (the bound's arithmetic is f32 too: eight
/// terms a vector where f64 took four; see [`lb_segment_means`] for why it stays a bound).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SegmentMeans {
    /// Samples in each segment.
    pub len: Vec<f32>,
    /// The mean, as an interval that holds it whatever the rounding: [low, high].
    pub mean_low: Vec<f32>,
    pub mean_high: Vec<f32>,
    /// The envelope's means, rounded outwards.
    pub upper: Vec<f32>,
    pub lower: Vec<f32>,
    pub step: f64,
}

/// Room above a mean stored rounded down in a table: the table rounds past the rounding
/// error of the mean and of the conversion (under 0.01 of a step at the magnitudes it takes),
/// so the mean lies below stored + 1 + that. 1 + 2^-4, exact in f32 above any u16.
const ABOVE: f32 = 1.0625;

/// What the f32 sums can round up, taken back from a bound: a term's operations (the
/// difference, counted twice when squared, and the product by the segment's samples) and a
/// sum's additions of non-negative numbers (at most 15 on any term's way: eight partial sums,
/// then their sum and the rest's) each round up by a factor of at most 1 + 2^-24, 19 in all,
/// the final f64 products and sums by far less; 1 - 2^-18 takes back more than
/// (1 + 2^-24)^24. The query's values are kept within reach of the table's
/// ([`within_reach`]), so nothing overflows.
const SHRINK: f64 = 1.0 - 1.0 / (1u64 << 18) as f64;

/// How far a mean of values near `x`, computed in f64 and taken to steps above `origin`
/// (`per_step` steps per unit), can be from the exact one, in steps.
pub fn steps_error(x: f64, origin: f64, per_step: f64) -> f64 {
    8.0 * (x.abs() + origin.abs()) * f64::EPSILON * per_step + 1e-9
}

/// The mean of each run of `width` values (the last run may be shorter).
pub fn segment_means(v: &[f64], width: usize) -> Vec<f64> {
    v.chunks(width.max(1))
        .map(|c| c.iter().sum::<f64>() / c.len() as f64)
        .collect()
}

impl SegmentMeans {
    /// Segments every part has (they are equal when built by [`SegmentMeans::new`]).
    fn segments(&self) -> usize {
        self.len
            .len()
            .min(self.mean_low.len())
            .min(self.mean_high.len())
            .min(self.upper.len())
            .min(self.lower.len())
    }

    /// Several curves' segments one curve after the other, for [`lb_segment_means_curves`]
    /// (the step of the first; they share the table's).
    pub fn concat<'a>(parts: impl IntoIterator<Item = &'a SegmentMeans>) -> Self {
        let mut all = Self::default();
        for p in parts {
            all.len.extend(&p.len);
            all.mean_low.extend(&p.mean_low);
            all.mean_high.extend(&p.mean_high);
            all.upper.extend(&p.upper);
            all.lower.extend(&p.lower);
            if all.step == 0.0 {
                all.step = p.step;
            }
        }
        all
    }

    pub fn new(values: &[f64], envelope: &Envelope, width: usize, origin: f64, step: f64) -> Self {
        // In steps, past the rounding error, then to f32 outwards (`up` or down).
        let steps = |means: &[f64], up: bool| -> Vec<f32> {
            means
                .iter()
                .map(|&x| {
                    let e = steps_error(x, origin, 1.0 / step);
                    within_reach(outwards((x - origin) / step, e, up))
                })
                .collect()
        };
        let means = segment_means(values, width);
        Self {
            len: values
                .chunks(width.max(1))
                .map(|c| c.len() as f32)
                .collect(),
            mean_low: steps(&means, false),
            mean_high: steps(&means, true),
            upper: steps(&segment_means(&envelope.upper, width), true),
            lower: steps(&segment_means(&envelope.lower, width), false),
            step,
        }
    }
}

impl SegmentMeans {
    /// A curve of `m` samples in segments of `width` from its row of a quantised table (as
    /// [`crate::search::scan::FirstPass`] keeps every index motion's): `mean` its segment
    /// means in steps rounded down (the mean lies within a step above), `upper` and `lower`
    /// its envelope's rounded outwards. For an index motion as the query, without reading its
    /// curves again: each interval holds [`SegmentMeans::new`]'s, at most a step wider.
    pub fn from_steps(
        m: usize,
        width: usize,
        (mean, upper, lower): (&[u16], &[u16], &[u16]),
        step: f64,
    ) -> Self {
        let width = width.max(1);
        let n = m
            .div_ceil(width)
            .min(mean.len())
            .min(upper.len())
            .min(lower.len());
        Self {
            len: (0..n).map(|k| width.min(m - k * width) as f32).collect(),
            mean_low: mean[..n].iter().map(|&t| f32::from(t)).collect(),
            // As the candidate's side reads a stored mean ([`candidate_term`]).
            mean_high: mean[..n].iter().map(|&t| f32::from(t) + ABOVE).collect(),
            upper: upper[..n].iter().map(|&t| f32::from(t)).collect(),
            lower: lower[..n].iter().map(|&t| f32::from(t)).collect(),
            step,
        }
    }
}

/// LB_Keogh over segment means (beyond the paper; a lower bound by SPEC §4): for a segment
/// of n samples, sum_i d(v_i, [L_i, U_i]) >= n d(mean v, [mean L, mean U]), because
/// sum (v_i - U_i)+ >= (sum (v_i - U_i))+ and likewise below (and for the squared cost
/// sum d_i^2 >= (sum d_i)^2 / n). Both ways: the candidate's means (`mean`, in steps rounded
/// down, so the true mean lies within one step above) against the query's envelope, and the
/// query's means against the candidate's envelope means (`upper` rounded up, `lower` down);
/// the larger of the two. Costs about as much as LB_Keogh over m / width samples. In f32:
/// every query value is rounded outwards and every stored one is exact, so each term's
/// operands bound the exact ones; the f32 operations on them round up by less than
/// [`SHRINK`] takes back.
pub fn lb_segment_means(
    query: &SegmentMeans,
    mean: &[u16],
    upper: &[u16],
    lower: &[u16],
    cost: CostMode,
) -> f64 {
    let n = query
        .len
        .len()
        .min(query.mean_low.len())
        .min(query.mean_high.len())
        .min(query.upper.len())
        .min(query.lower.len())
        .min(mean.len())
        .min(upper.len())
        .min(lower.len());
    let (eq, ec) = if cost == CostMode::Squared {
        segment_sums::<true>(query, &mean[..n], &upper[..n], &lower[..n])
    } else {
        segment_sums::<false>(query, &mean[..n], &upper[..n], &lower[..n])
    };
    eq.max(ec) * scale(query.step, cost)
}

/// From a sum in steps to the curve's units, less what the f32 sums may have rounded up
/// ([`SHRINK`]).
fn scale(step: f64, cost: CostMode) -> f64 {
    SHRINK
        * if cost == CostMode::Squared {
            step * step
        } else {
            step
        }
}

/// One segment's distance, in steps, of the candidate's mean (stored rounded down: `down`)
/// from the query's envelope means [`ql`, `qu`].
#[inline(always)]
fn candidate_term(down: f32, qu: f32, ql: f32) -> f32 {
    // Within one step above the stored one, with room for the margins of its rounding.
    let up = down + ABOVE;
    positive(down - qu) + positive(ql - up)
}

/// One segment's distance, in steps, of the query's mean [`low`, `high`] from the
/// candidate's envelope means [`lower`, `upper`].
#[inline(always)]
fn query_term(low: f32, high: f32, upper: f32, lower: f32) -> f32 {
    positive(low - upper) + positive(lower - high)
}

#[inline(always)]
fn positive(x: f32) -> f32 {
    if x > 0.0 { x } else { 0.0 }
}

/// The two sums of [`lb_segment_means`] in steps.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl+avx512bw+avx2+avx+fma",
    "x86_64+avx2+avx",
    "x86_64+sse4.2"
))]
fn segment_sums<const SQUARED: bool>(
    query: &SegmentMeans,
    mean: &[u16],
    upper: &[u16],
    lower: &[u16],
) -> (f64, f64) {
    sums_of::<SQUARED>(query, 0, (mean, upper, lower))
}

/// [`lb_segment_means`] of several curves at once, each `per_curve` segments: `query` holds
/// the query's curves' segments one curve after the other (as [`SegmentMeans::concat`] makes
/// them), `mean`, `upper` and `lower` the candidate's likewise (a motion's row of the
/// first-pass table); curve k's bound into `out[k]`. One call for a candidate's curves, where
/// a call per curve spent more on the call than on its few segments.
pub fn lb_segment_means_curves(
    query: &SegmentMeans,
    (mean, upper, lower): (&[u16], &[u16], &[u16]),
    per_curve: usize,
    cost: CostMode,
    out: &mut [f64],
) {
    let scale = scale(query.step, cost);
    let mut run = |terms: &mut [[f32; TERMS]; 2]| {
        if cost == CostMode::Squared {
            curves_sums::<true>(query, (mean, upper, lower), per_curve, scale, out, terms);
        } else {
            curves_sums::<false>(query, (mean, upper, lower), per_curve, scale, out, terms);
        }
    };
    // The term buffers are the thread's, reused: two fresh ones were 4 KiB zeroed for every
    // candidate (about 1% of a query's instructions at length 256).
    TERMS_BUFFERS.with(|cell| match cell.try_borrow_mut() {
        Ok(mut terms) => run(&mut terms),
        Err(_) => run(&mut [[0.0; TERMS]; 2]),
    });
}

/// Terms [`curves_sums`] buffers at a time.
const TERMS: usize = 256;

thread_local! {
    static TERMS_BUFFERS: std::cell::RefCell<[[f32; TERMS]; 2]> =
        const { std::cell::RefCell::new([[0.0; TERMS]; 2]) };
}

#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl+avx512bw+avx2+avx+fma",
    "x86_64+avx2+avx",
    "x86_64+sse4.2"
))]
fn curves_sums<const SQUARED: bool>(
    query: &SegmentMeans,
    (mean, upper, lower): (&[u16], &[u16], &[u16]),
    per_curve: usize,
    scale: f64,
    out: &mut [f64],
    [ta, tb]: &mut [[f32; TERMS]; 2],
) {
    // Curves a few at a time: every term of theirs into a buffer by element-wise loops, then
    // each curve's sums as `sums_of` takes them (so the bounds are the same bit for bit).
    let per_curve = per_curve.max(1);
    let n = mean
        .len()
        .min(upper.len())
        .min(lower.len())
        .min(query.segments())
        .min(out.len().saturating_mul(per_curve));
    let curves = n / per_curve;
    // Past sums_of's chunk of 64 terms it adds them otherwise: leave those to it.
    if per_curve > 64 {
        for (k, o) in out.iter_mut().enumerate().take(curves) {
            let at = k * per_curve..(k + 1) * per_curve;
            let (eq, ec) = sums_of::<SQUARED>(
                query,
                at.start,
                (&mean[at.clone()], &upper[at.clone()], &lower[at]),
            );
            *o = eq.max(ec) * scale;
        }
        return;
    }
    let group = TERMS / per_curve;
    for first in (0..curves).step_by(group) {
        let count = group.min(curves - first);
        let at = first * per_curve..(first + count) * per_curve;
        let (ta, tb) = (&mut ta[..at.len()], &mut tb[..at.len()]);
        let w = &query.len[at.clone()];
        for (((t, &w), (&qu, &ql)), &down) in ta
            .iter_mut()
            .zip(w)
            .zip(query.upper[at.clone()].iter().zip(&query.lower[at.clone()]))
            .zip(&mean[at.clone()])
        {
            let a = candidate_term(f32::from(down), qu, ql);
            *t = w * if SQUARED { a * a } else { a };
        }
        for (((t, &w), (&low, &high)), (&upper, &lower)) in tb
            .iter_mut()
            .zip(w)
            .zip(
                query.mean_low[at.clone()]
                    .iter()
                    .zip(&query.mean_high[at.clone()]),
            )
            .zip(upper[at.clone()].iter().zip(&lower[at]))
        {
            let b = query_term(low, high, f32::from(upper), f32::from(lower));
            *t = w * if SQUARED { b * b } else { b };
        }
        for ((o, a), b) in out[first..first + count]
            .iter_mut()
            .zip(ta.chunks_exact(per_curve))
            .zip(tb.chunks_exact(per_curve))
        {
            // As sums_of adds its chunk of at most 64 terms.
            let (eq, ec) = (sum8(a), sum8(b));
            *o = f64::from(if eq > ec { eq } else { ec }) * scale;
        }
    }
}

/// The two sums over the candidate's segments `mean`, `upper`, `lower` against the query's
/// from segment `from` on, 64 segments at a time: each sum's terms into a buffer by an
/// element-wise loop (the loads, the u16 conversions and the arithmetic vectorise along the
/// segments; one loop computing both sums, or accumulating in place, was compiled to two-lane
/// vectors), then added eight partial sums at a time. Inlined into its callers' target
/// features.
#[inline(always)]
fn sums_of<const SQUARED: bool>(
    query: &SegmentMeans,
    from: usize,
    (mean, upper, lower): (&[u16], &[u16], &[u16]),
) -> (f64, f64) {
    const CHUNK: usize = 64;
    let n = mean
        .len()
        .min(upper.len())
        .min(lower.len())
        .min(query.segments().saturating_sub(from));
    let at = from..from + n;
    let (len, qu, ql) = (
        &query.len[at.clone()],
        &query.upper[at.clone()],
        &query.lower[at.clone()],
    );
    let (low, high) = (&query.mean_low[at.clone()], &query.mean_high[at]);
    let (mut eq, mut ec) = (0.0f64, 0.0f64);
    let mut terms = [0.0f32; CHUNK];
    for start in (0..n).step_by(CHUNK) {
        let at = start..(start + CHUNK).min(n);
        let t = &mut terms[..at.len()];
        let w = &len[at.clone()];
        for (((t, &w), (&qu, &ql)), &down) in t
            .iter_mut()
            .zip(w)
            .zip(qu[at.clone()].iter().zip(&ql[at.clone()]))
            .zip(&mean[at.clone()])
        {
            let a = candidate_term(f32::from(down), qu, ql);
            *t = w * if SQUARED { a * a } else { a };
        }
        eq += f64::from(sum8(t));
        for (((t, &w), (&low, &high)), (&upper, &lower)) in t
            .iter_mut()
            .zip(w)
            .zip(low[at.clone()].iter().zip(&high[at.clone()]))
            .zip(upper[at.clone()].iter().zip(&lower[at]))
        {
            let b = query_term(low, high, f32::from(upper), f32::from(lower));
            *t = w * if SQUARED { b * b } else { b };
        }
        ec += f64::from(sum8(t));
    }
    (eq, ec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    const COSTS: [CostMode; 3] = [CostMode::Paper, CostMode::Abs, CostMode::Squared];

    /// A query's means and a candidate's table row of `segments` segments, drawn at random.
    fn draw(rng: &mut SplitMix64, segments: usize) -> (SegmentMeans, [Vec<u16>; 3]) {
        let values = |rng: &mut SplitMix64| -> Vec<f32> {
            (0..segments)
                .map(|_| rng.below(60_000) as f32 / 7.0)
                .collect()
        };
        let (mean_low, upper, lower) = (values(rng), values(rng), values(rng));
        let query = SegmentMeans {
            len: (0..segments).map(|s| (1 + s % 4) as f32).collect(),
            mean_high: mean_low.iter().map(|x| x + 0.5).collect(),
            mean_low,
            upper: upper.iter().zip(&lower).map(|(u, l)| u.max(*l)).collect(),
            lower: upper.iter().zip(&lower).map(|(u, l)| u.min(*l)).collect(),
            step: 0.25,
        };
        let table = |rng: &mut SplitMix64| -> Vec<u16> {
            (0..segments).map(|_| rng.below(9_000) as u16).collect()
        };
        let (mean, t_upper, t_lower) = (table(rng), table(rng), table(rng));
        let (t_upper, t_lower): (Vec<u16>, Vec<u16>) = t_upper
            .iter()
            .zip(&t_lower)
            .map(|(u, l)| (*u.max(l), *u.min(l)))
            .unzip();
        (query, [mean, t_upper, t_lower])
    }

    #[test]
    fn lb_segment_means_is_its_sum_over_segments_in_chunks_and_tails() {
        // The vectorised f32 sums against the formula in f64, segment by segment: never above
        // it, and within its rounding allowance below; counts of segments below, at and past
        // the chunks of eight and of sixty-four.
        let mut rng = SplitMix64::new(11);
        for segments in [1, 7, 8, 9, 63, 64, 65, 130] {
            let (query, [mean, t_upper, t_lower]) = draw(&mut rng, segments);
            for cost in COSTS {
                let (mut eq, mut ec) = (0.0, 0.0);
                for s in 0..segments {
                    let down = f64::from(mean[s]);
                    let q = |v: &[f32]| f64::from(v[s]);
                    let a = (down - q(&query.upper)).max(0.0)
                        + (q(&query.lower) - (down + 1.0625)).max(0.0);
                    let b = (q(&query.mean_low) - f64::from(t_upper[s])).max(0.0)
                        + (f64::from(t_lower[s]) - q(&query.mean_high)).max(0.0);
                    let (a, b) = if cost == CostMode::Squared {
                        (a * a, b * b)
                    } else {
                        (a, b)
                    };
                    eq += f64::from(query.len[s]) * a;
                    ec += f64::from(query.len[s]) * b;
                }
                let scale = if cost == CostMode::Squared {
                    0.0625
                } else {
                    0.25
                };
                let expected = eq.max(ec) * scale;
                let got = lb_segment_means(&query, &mean, &t_upper, &t_lower, cost);
                assert!(
                    got <= expected && got >= expected * (1.0 - 1e-5),
                    "{segments} segments, {cost:?}: {got} against {expected}"
                );
                assert!(expected > 0.0, "the draw bounds something");
            }
        }
    }

    #[test]
    fn a_nan_or_a_far_query_bounds_nothing_above_the_exact_value() {
        // A NaN's intervals bound nothing (once they were inverted: an infinite bound).
        let nan = [f64::NAN; 8];
        let means = SegmentMeans::new(&nan, &Envelope::new(&nan, 1), 4, 0.0, 1.0);
        let row = (
            [5u16, 7].as_slice(),
            [9u16, 9].as_slice(),
            [1u16, 2].as_slice(),
        );
        for cost in COSTS {
            assert_eq!(lb_segment_means(&means, row.0, row.1, row.2, cost), 0.0);
        }
        // A query far past the table's steps: finite (f32 would overflow), and below the
        // exact terms, which here are each sample's distance to the far value.
        let far = [1e30; 8];
        let means = SegmentMeans::new(&far, &Envelope::new(&far, 1), 4, 0.0, 1.0 / 1024.0);
        for cost in COSTS {
            let b = lb_segment_means(&means, row.0, row.1, row.2, cost);
            let exact = 8.0 * cost.value_cost(1e30);
            assert!(b.is_finite() && b > 0.0 && b <= exact, "{cost:?}: {b}");
        }
        assert_eq!(super::outwards(f64::NAN, 0.0, true), f32::INFINITY);
        assert_eq!(super::outwards(f64::NAN, 0.0, false), f32::NEG_INFINITY);
        assert!(f64::from(super::outwards(-1e300, 0.0, true)) >= -1e300);
        assert!(f64::from(super::outwards(1e300, 0.0, false)) <= 1e300);
    }

    #[test]
    fn a_query_with_parts_of_unequal_lengths_bounds_what_every_part_covers() {
        let mut rng = SplitMix64::new(13);
        let (mut query, [mean, upper, lower]) = draw(&mut rng, 20);
        query.upper.truncate(13);
        let mut out = vec![f64::NAN; 4];
        lb_segment_means_curves(&query, (&mean, &upper, &lower), 5, CostMode::Abs, &mut out);
        // Curves 0 and 1 lie within the 13 segments every part has; 2 and 3 are left alone.
        assert!(out[..2].iter().all(|b| b.is_finite()), "{out:?}");
        assert!(out[2..].iter().all(|b| b.is_nan()), "{out:?}");
        // A count of segments per curve past any length reads nothing (and does not overflow).
        let mut untouched = vec![f64::NAN; 2];
        lb_segment_means_curves(
            &query,
            (&mean, &upper, &lower),
            usize::MAX,
            CostMode::Abs,
            &mut untouched,
        );
        assert!(untouched.iter().all(|b| b.is_nan()));
    }

    #[test]
    fn the_curves_at_once_equal_curve_by_curve_bit_for_bit() {
        let mut rng = SplitMix64::new(12);
        for per_curve in [1, 4, 8, 32, 70] {
            let parts: Vec<(SegmentMeans, [Vec<u16>; 3])> =
                (0..10).map(|_| draw(&mut rng, per_curve)).collect();
            let query = SegmentMeans::concat(parts.iter().map(|(q, _)| q));
            let row = |i: usize| -> Vec<u16> {
                parts
                    .iter()
                    .flat_map(|(_, t)| t[i].iter().copied())
                    .collect()
            };
            let (mean, upper, lower) = (row(0), row(1), row(2));
            for cost in COSTS {
                let mut out = vec![f64::NAN; parts.len()];
                lb_segment_means_curves(&query, (&mean, &upper, &lower), per_curve, cost, &mut out);
                for (k, (q, [m, u, l])) in parts.iter().enumerate() {
                    let alone = lb_segment_means(q, m, u, l, cost);
                    assert_eq!(
                        out[k].to_bits(),
                        alone.to_bits(),
                        "curve {k} of {per_curve}"
                    );
                }
            }
        }
    }
}
