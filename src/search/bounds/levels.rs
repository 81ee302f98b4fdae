//! The time-aware bound of SPEC §4 for costs with a time term, exact
//! ([`lb_time_aware`]) and levelled ([`TimeLevels`]).

use super::{outside, positive, sum8};
use crate::curve::envelope::{Envelope, widen_into};
use crate::search::params::CostMode;

/// The time-aware bound for costs with a time term (SPEC §4): each row i of a path pays at least
/// min over k of dist(v_i, [L^k_i, U^k_i]) + w_t * k, with U^k, L^k the envelopes of `q` of
/// radius k <= r grown one step at a time. Never below LB_Keogh; equals it when w_t = 0.
pub fn lb_time_aware(q: &[f64], v: &[f64], r: usize, cost: CostMode, abandon_above: f64) -> f64 {
    let wt = cost.time_weight();
    let m = q.len().min(v.len());
    let mut sum = 0.0;
    for i in 0..m {
        let x = v[i];
        let (mut lo, mut hi) = (q[i], q[i]);
        let mut best = cost.value_cost(outside(x, lo, hi));
        let mut k = 1;
        while k <= r && wt * (k as f64) < best {
            if let Some(&p) = i.checked_sub(k).and_then(|j| q.get(j)) {
                lo = lo.min(p);
                hi = hi.max(p);
            }
            if let Some(&p) = q.get(i + k) {
                lo = lo.min(p);
                hi = hi.max(p);
            }
            best = best.min(cost.value_cost(outside(x, lo, hi)) + wt * k as f64);
            k += 1;
        }
        sum += best;
        if sum > abandon_above {
            return sum;
        }
    }
    sum
}

/// A relaxation of the time-aware bound that costs O(m log r) per candidate instead of
/// O(m r): offsets k are grouped in levels [k_l, k_{l+1}) (0, 1, 2, 4, 8, ...); a cell at an
/// offset in level l costs at least dist(v_i, envelope of radius k_{l+1} - 1) + w_t * k_l, so
/// each row pays at least the minimum of that over the levels. Below the exact time-aware bound,
/// never below LB_Keogh (the last level is the full band at the largest offset... plus its time).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimeLevels {
    /// k_l for each level.
    starts: Vec<usize>,
    /// Samples per level.
    m: usize,
    /// Level l's envelope of radius k_{l+1} - 1 at `l * m..(l + 1) * m`: one buffer for every
    /// level (built once per query curve, where fourteen vectors each cost an allocation).
    upper: Vec<f64>,
    lower: Vec<f64>,
    time_weight: f64,
}

/// The first offset k_l of each level for band radius `r`: 0, 1, 2, 4, ... up to `r`.
pub(super) fn level_starts(r: usize) -> Vec<usize> {
    let mut starts = vec![0usize];
    let mut k = 1;
    while k <= r {
        starts.push(k);
        k *= 2;
    }
    starts
}

impl TimeLevels {
    /// The levels of curve `q` for band radius `r`.
    pub fn new(q: &[f64], r: usize, cost: CostMode) -> Self {
        let starts = level_starts(r);
        let m = q.len();
        let levels = starts.len();
        let (mut upper, mut lower) = (vec![0.0; levels * m], vec![0.0; levels * m]);
        let finite = !q.iter().fold(false, |seen, x| seen | x.is_nan());
        let mut previous = None;
        for l in 0..levels {
            let radius = starts.get(l + 1).map_or(r, |&next| next - 1);
            let at = l * m..(l + 1) * m;
            match previous {
                // Each level's radius is at most 3R + 1 of the one before (R = 0, 1, 3, 7, ...,
                // then r < 2^(levels)), so its envelope widens the one before (the union of
                // three windows of radius R, Envelope::widened), unless the curve has a NaN.
                Some(p) if finite && radius <= 3 * p + 1 => {
                    let (done, rest) = upper.split_at_mut(at.start);
                    widen_into::<f64, true>(&done[at.start - m..], radius - p, &mut rest[..m]);
                    let (done, rest) = lower.split_at_mut(at.start);
                    widen_into::<f64, false>(&done[at.start - m..], radius - p, &mut rest[..m]);
                }
                _ => {
                    let e = Envelope::new(q, radius);
                    upper[at.clone()].copy_from_slice(&e.upper);
                    lower[at].copy_from_slice(&e.lower);
                }
            }
            previous = Some(radius);
        }
        Self {
            starts,
            m,
            upper,
            lower,
            time_weight: cost.time_weight(),
        }
    }

    /// The bound for rows `v`, using `scratch` (resized to v's length), which is left holding
    /// each row's term.
    pub fn bound(&self, v: &[f64], cost: CostMode, scratch: &mut Vec<f64>) -> f64 {
        scratch.clear();
        scratch.resize(v.len(), f64::INFINITY);
        let squared = cost == CostMode::Squared;
        let m = self.m.min(v.len());
        let levels = Levels {
            starts: &self.starts,
            stride: self.m,
            upper: &self.upper,
            lower: &self.lower,
        };
        level_terms(
            levels,
            self.time_weight,
            &v[..m],
            squared,
            &mut scratch[..m],
        );
        sum8(scratch)
    }
}

/// The levels' envelopes as [`level_terms`] reads them: level l's at `l * stride`.
#[derive(Clone, Copy)]
struct Levels<'a> {
    starts: &'a [usize],
    stride: usize,
    upper: &'a [f64],
    lower: &'a [f64],
}

/// Each row's term of [`TimeLevels::bound`]: the smallest over the levels of the row's cost
/// outside the level's envelope plus the level's time, eight rows at a time with the levels
/// inside (one pass over the rows, vectorised).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx2+avx+fma", "x86_64+avx2+avx"))]
fn level_terms<'a>(
    levels: Levels<'a>,
    time_weight: f64,
    v: &[f64],
    squared: bool,
    out: &mut [f64],
) {
    let term = |x: f64, hi: f64, lo: f64, time: f64| {
        // At most one of x - hi and lo - x is positive (lo <= hi): the larger, if positive, is
        // their positive parts' sum, one operation fewer.
        let (above, below) = (x - hi, lo - x);
        let d = positive(if above > below { above } else { below });
        (if squared { d * d } else { d }) + time
    };
    let Levels {
        starts,
        stride,
        upper,
        lower,
    } = levels;
    let level = |l: usize| {
        let at = l * stride..(l + 1) * stride;
        (&upper[at.clone()], &lower[at])
    };
    let full = v.len() / 8 * 8;
    for (c, (o, x)) in out[..full]
        .chunks_exact_mut(8)
        .zip(v[..full].chunks_exact(8))
        .enumerate()
    {
        let mut acc = [f64::INFINITY; 8];
        for (l, start) in starts.iter().enumerate() {
            let time = time_weight * *start as f64;
            let (upper, lower) = level(l);
            let hi = &upper[c * 8..c * 8 + 8];
            let lo = &lower[c * 8..c * 8 + 8];
            for l in 0..8 {
                let t = term(x[l], hi[l], lo[l], time);
                acc[l] = if t < acc[l] { t } else { acc[l] };
            }
        }
        o.copy_from_slice(&acc);
    }
    for i in full..v.len() {
        let mut acc = f64::INFINITY;
        for (l, start) in starts.iter().enumerate() {
            let (upper, lower) = level(l);
            let t = term(v[i], upper[i], lower[i], time_weight * *start as f64);
            acc = if t < acc { t } else { acc };
        }
        out[i] = acc;
    }
}
