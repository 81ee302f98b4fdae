//! The time-aware bound of SPEC §4 for costs with a time term, exact
//! ([`lb_time_aware`]) and levelled ([`TimeLevels`]).

use super::{outside, positive, sum8};
use crate::curve::envelope::Envelope;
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
    /// (k_l, envelope of radius k_{l+1} - 1) for each level.
    levels: Vec<(usize, Envelope)>,
    time_weight: f64,
}

impl TimeLevels {
    /// The levels of curve `q` for band radius `r`.
    pub fn new(q: &[f64], r: usize, cost: CostMode) -> Self {
        let mut starts = vec![0usize];
        let mut k = 1;
        while k <= r {
            starts.push(k);
            k *= 2;
        }
        // Each level's radius is at most 2R + 1 of the one before (R = 0, 1, 3, 7, ..., then
        // r < 2^(levels)), so each envelope widens the one before it.
        let mut levels: Vec<(usize, Envelope)> = Vec::with_capacity(starts.len());
        for (l, &start) in starts.iter().enumerate() {
            let radius = starts.get(l + 1).map_or(r, |&next| next - 1);
            let envelope = levels
                .last()
                .and_then(|(_, e)| e.widened(radius))
                .unwrap_or_else(|| Envelope::new(q, radius));
            levels.push((start, envelope));
        }
        Self {
            levels,
            time_weight: cost.time_weight(),
        }
    }

    /// The bound for rows `v`, using `scratch` (resized to v's length), which is left holding
    /// each row's term.
    pub fn bound(&self, v: &[f64], cost: CostMode, scratch: &mut Vec<f64>) -> f64 {
        scratch.clear();
        scratch.resize(v.len(), f64::INFINITY);
        let squared = cost == CostMode::Squared;
        let m = self
            .levels
            .iter()
            .map(|(_, e)| e.upper.len().min(e.lower.len()))
            .min()
            .unwrap_or(0)
            .min(v.len());
        level_terms(
            &self.levels,
            self.time_weight,
            &v[..m],
            squared,
            &mut scratch[..m],
        );
        sum8(scratch)
    }
}

/// Each row's term of [`TimeLevels::bound`]: the smallest over the levels of the row's cost
/// outside the level's envelope plus the level's time, eight rows at a time with the levels
/// inside (one pass over the rows, vectorised).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx2+avx+fma", "x86_64+avx2+avx"))]
fn level_terms(
    levels: &[(usize, Envelope)],
    time_weight: f64,
    v: &[f64],
    squared: bool,
    out: &mut [f64],
) {
    let term = |x: f64, hi: f64, lo: f64, time: f64| {
        let d = positive(x - hi) + positive(lo - x);
        (if squared { d * d } else { d }) + time
    };
    let full = v.len() / 8 * 8;
    for (c, (o, x)) in out[..full]
        .chunks_exact_mut(8)
        .zip(v[..full].chunks_exact(8))
        .enumerate()
    {
        let mut acc = [f64::INFINITY; 8];
        for (start, envelope) in levels {
            let time = time_weight * *start as f64;
            let hi = &envelope.upper[c * 8..c * 8 + 8];
            let lo = &envelope.lower[c * 8..c * 8 + 8];
            for l in 0..8 {
                let t = term(x[l], hi[l], lo[l], time);
                acc[l] = if t < acc[l] { t } else { acc[l] };
            }
        }
        o.copy_from_slice(&acc);
    }
    for i in full..v.len() {
        let mut acc = f64::INFINITY;
        for (start, envelope) in levels {
            let t = term(
                v[i],
                envelope.upper[i],
                envelope.lower[i],
                time_weight * *start as f64,
            );
            acc = if t < acc { t } else { acc };
        }
        out[i] = acc;
    }
}
