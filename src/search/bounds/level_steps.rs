//! The levelled time-aware bound of SPEC §4 ([`super::TimeLevels`]) in the steps of the
//! first-pass table and in f32: the candidate's values are the table's u16 copy (a quarter of
//! the bytes of its f64 curve), the query's level envelopes f32 steps (half the bytes), and a
//! vector holds sixteen rows where it held eight. Every rounding goes the bound's way, so
//! each row's term stays at most the f64 bound's (the argument is at [`LevelSteps::bound`]).

use super::levels::level_starts;
use super::{steps_error, sum8};
use crate::curve::envelope::{Envelope, widen_into};
use crate::search::params::CostMode;

/// Room above a stored value: the table keeps each value in steps rounded down past its
/// rounding error, so the value lies below stored + 1 + (that error, under 0.01 at the
/// magnitudes the table takes). 1 + 2^-4, exact in f32 above any u16.
const ABOVE: f32 = 1.0625;

/// From a row's term in f32 steps to a term in the curve's units that is at most the exact
/// one: each of the term's two f32 operations rounds up by at most a factor 1 + 2^-24, the
/// final f64 product by 1 + 2^-53; 1 - 2^-21 takes back more than both.
const SHRINK: f64 = 1.0 - 1.0 / (1u64 << 21) as f64;

/// A query curve's levels (as [`super::TimeLevels`] groups the offsets) in steps of `step`
/// above `origin`: level l's envelope rounded outwards to f32, and its time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LevelSteps {
    m: usize,
    /// Level l's envelope at `l * m..(l + 1) * m`, in steps: upper rounded up, lower down.
    upper: Vec<f32>,
    lower: Vec<f32>,
    /// Level l's time w_t k_l in steps, rounded down.
    times: Vec<f32>,
    /// `step` times [`SHRINK`].
    scale: f64,
}

/// `x` (in steps, off by at most `e` from the exact value) as an f32 at least the exact value
/// (`up`) or at most it, without a branch (this runs on every sample of the query's curves):
/// moved outwards by |x| 2^-22 + 10^-3 first, more than the conversion to the nearest f32
/// can take back (2^-24 |x| in the normal range, less below it); a NaN goes to the side that
/// bounds nothing (infinity up, minus infinity down), an overflow to the finite limit.
#[inline(always)]
pub(crate) fn outwards(x: f64, e: f64, up: bool) -> f32 {
    let room = e + x.abs() * (1.0 / (1u64 << 22) as f64) + 1e-3;
    // An overflow is kept finite so that it rounds the right way (a value below f32::MIN
    // rounded up is f32::MIN, not minus infinity).
    if up {
        let f = (x + room) as f32;
        if f.is_nan() {
            f32::INFINITY
        } else {
            f.max(f32::MIN)
        }
    } else {
        let f = (x - room) as f32;
        if f.is_nan() {
            f32::NEG_INFINITY
        } else {
            f.min(f32::MAX)
        }
    }
}

/// The query's values in steps are kept within this far outside the table's [0, 65536): a
/// stored value lies in [0, 65536 + 1.0625], so a query value past the limit is on the same
/// side of every stored one as its limit, and moving it to the limit only lowers the terms
/// (`v - q` or `q - v`, each counted when positive): the bound stays a bound, and no f32 term
/// or sum overflows (a term at most about 2^21, squared 2^42, times a segment's samples).
pub(crate) const REACH: f32 = 1_048_576.0;

/// `q` within [`REACH`] of the table's steps (see there).
#[inline(always)]
pub(crate) fn within_reach(q: f32) -> f32 {
    q.clamp(-REACH, 65_536.0 + REACH)
}

impl LevelSteps {
    /// The levels of curve `q` for band radius `r` in the table's steps; None unless the cost
    /// is the paper's (a time term, absolute value differences), the steps are positive and
    /// `q` is finite (then [`super::TimeLevels`] serves).
    pub fn new(q: &[f64], r: usize, cost: CostMode, origin: f64, step: f64) -> Option<Self> {
        let finite = q.iter().fold(true, |all, x| all & x.is_finite());
        let per_step = 1.0 / step;
        let steps = step > 0.0 && step.is_finite() && per_step.is_finite();
        if cost != CostMode::Paper || !steps || !finite {
            return None;
        }
        let starts = level_starts(r);
        let m = q.len();
        let levels = starts.len();
        let in_steps = |x: f64, up: bool| {
            let e = steps_error(x, origin, per_step);
            within_reach(outwards((x - origin) * per_step, e, up))
        };
        let (mut upper, mut lower) = (Vec::with_capacity(levels * m), Vec::new());
        upper.extend(q.iter().map(|&x| in_steps(x, true)));
        lower.reserve(levels * m);
        lower.extend(q.iter().map(|&x| in_steps(x, false)));
        let mut previous = 0;
        for l in 1..levels {
            let radius = starts.get(l + 1).map_or(r, |&next| next - 1);
            // Rounding outwards commutes with the max and min of the windows: widening the
            // steps is the same as taking the widened envelope to steps.
            if radius <= 3 * previous + 1 {
                let at = (l - 1) * m..l * m;
                upper.extend_from_within(at.clone());
                lower.extend_from_within(at);
                let (done, rest) = upper.split_at_mut(l * m);
                widen_into::<f32, true>(&done[(l - 1) * m..], radius - previous, rest);
                let (done, rest) = lower.split_at_mut(l * m);
                widen_into::<f32, false>(&done[(l - 1) * m..], radius - previous, rest);
            } else {
                let e = Envelope::new(q, radius);
                upper.extend(e.upper.iter().map(|&x| in_steps(x, true)));
                lower.extend(e.lower.iter().map(|&x| in_steps(x, false)));
            }
            previous = radius;
        }
        let wt = cost.time_weight();
        Some(Self {
            m,
            upper,
            lower,
            times: starts
                .iter()
                // At most REACH: lowering a time only lowers the terms, and keeps them finite.
                .map(|&k| outwards(wt * k as f64 * per_step, 0.0, false).clamp(0.0, REACH))
                .collect(),
            scale: step * SHRINK,
        })
    }

    /// The bound for a candidate curve `v` stored in the table's steps (each value rounded
    /// down), using `scratch` (resized to v's length), which is left holding each row's term
    /// in the curve's units.
    ///
    /// Why it stays below the f64 bound: for a row, x_s (the value in steps) lies in
    /// [v, v + [`ABOVE`]] and level l's envelope within [lo, hi]; so x_s - U >= v - hi and
    /// L - x_s >= lo - (v + ABOVE) (both exact in f32 for v), and the f32 difference rounds
    /// up by at most a factor 1 + 2^-24 when positive; adding the level's time (rounded
    /// down) rounds by as much again; the minimum over the levels is exact; [`SHRINK`] takes
    /// back both factors and the final product's rounding.
    pub fn bound(&self, v: &[u16], scratch: &mut Vec<f64>) -> f64 {
        let m = self.m.min(v.len());
        scratch.clear();
        scratch.resize(m, 0.0);
        step_terms(self, &v[..m], scratch);
        sum8(scratch)
    }
}

/// Each row's term of [`LevelSteps::bound`]: the smallest over the levels of the row's
/// distance in steps outside the level's envelope plus the level's time, sixteen rows at a
/// time with the levels inside (one pass over the rows, vectorised), then in the curve's units.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx2+avx+fma", "x86_64+avx2+avx"))]
fn step_terms(levels: &LevelSteps, v: &[u16], out: &mut [f64]) {
    let (m, upper, lower, times) = (levels.m, &levels.upper, &levels.lower, &levels.times);
    let scale = levels.scale;
    let term = |down: f32, hi: f32, lo: f32, time: f32| {
        // At most one of the two is positive (lo <= hi).
        let (above, below) = (down - hi, lo - (down + ABOVE));
        let d = if above > below { above } else { below };
        (if d > 0.0 { d } else { 0.0 }) + time
    };
    let full = v.len() / 16 * 16;
    for (c, (o, x)) in out[..full]
        .chunks_exact_mut(16)
        .zip(v[..full].chunks_exact(16))
        .enumerate()
    {
        let down: [f32; 16] = std::array::from_fn(|k| f32::from(x[k]));
        let mut acc = [f32::INFINITY; 16];
        for (l, &time) in times.iter().enumerate() {
            let at = l * m + c * 16;
            let (hi, lo) = (&upper[at..at + 16], &lower[at..at + 16]);
            for k in 0..16 {
                let t = term(down[k], hi[k], lo[k], time);
                acc[k] = if t < acc[k] { t } else { acc[k] };
            }
        }
        for (o, a) in o.iter_mut().zip(acc) {
            *o = f64::from(a) * scale;
        }
    }
    for i in full..v.len() {
        let mut acc = f32::INFINITY;
        for (l, &time) in times.iter().enumerate() {
            let t = term(f32::from(v[i]), upper[l * m + i], lower[l * m + i], time);
            acc = if t < acc { t } else { acc };
        }
        out[i] = f64::from(acc) * scale;
    }
}
