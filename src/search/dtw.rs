//! Constrained dynamic time warping (SPEC §3, paper §4.2).
//!
//! D(0,0) = c(0,0); D(i,j) = c(i,j) + min(D(i-1,j), D(i,j-1), D(i-1,j-1)) inside the band
//! |i-j| <= r, infinity outside; cDTW = D(m-1, m-1). Rows run over the first curve.

use super::params::CostMode;

/// cDTW of two equal-length curves with band radius `r`, abandoning (returning infinity) as
/// soon as a whole row exceeds `abandon_above`: every path crosses every row and costs are
/// never negative, so the result could only be larger.
///
/// ```
/// use mocurve::search::dtw::cdtw;
/// use mocurve::search::params::CostMode;
/// let a = [0.0, 1.0, 2.0, 3.0];
/// let b = [0.0, 0.0, 1.0, 2.0];
/// // The band lets b lag by one frame: only the last point is left to pay for.
/// assert_eq!(cdtw(&a, &b, 1, CostMode::Abs, f64::INFINITY), 1.0);
/// ```
pub fn cdtw(a: &[f64], b: &[f64], r: usize, cost: CostMode, abandon_above: f64) -> f64 {
    match cost {
        CostMode::Paper => diagonal::<1>(a, b, r, abandon_above),
        CostMode::Abs => diagonal::<0>(a, b, r, abandon_above),
        CostMode::Squared => diagonal::<2>(a, b, r, abandon_above),
    }
}

/// What the rest of a path must still pay (UCR Suite's cumulative bound): `rows[i]` bounds the
/// value cost, time not counted, of rows i.. of a (LB_Keogh terms), `cols[j]` columns j.. of b;
/// m + 1 entries each, the last 0. [`cdtw_sum`] abandons on D(i, j) + max(rows[i+1], cols[j+1]),
/// and prunes the cells where that passes `budget` (a bound on the distance from above).
#[derive(Debug, Clone, Copy)]
pub struct Tails<'a> {
    pub rows: &'a [f64],
    pub cols: &'a [f64],
    pub budget: f64,
}

/// One curve pair of a candidate for [`cdtw_sum`]: the query's curve, the candidate's, the
/// curve's weight and its tails.
pub type Pair<'a> = (&'a [f64], &'a [f64], f64, Tails<'a>);

/// The first and last cells (by row i) of anti-diagonal s = i + j inside an m x m matrix and
/// the band |i - j| <= r: every anti-diagonal kernel walks these.
#[inline(always)]
fn band_span(s: usize, m: usize, r: usize) -> (usize, usize) {
    let lo = s.saturating_sub(m - 1).max(s.saturating_sub(r).div_ceil(2));
    let hi = s.min(m - 1).min((s + r) / 2);
    (lo, hi)
}

/// min for numbers that are never NaN: one instruction, where f64::min also handles NaN.
#[inline(always)]
fn fmin(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// The local cost for a cost code: 0 abs, 1 paper (abs + time), 2 squared.
#[inline(always)]
fn local<const C: u8>(d: f64, time: f64) -> f64 {
    match C {
        2 => d * d,
        1 => d.abs() + time,
        _ => d.abs(),
    }
}

/// cDTW along anti-diagonals s = i + j: the cells of one anti-diagonal do not depend on each
/// other, so the inner loop has no carried dependency and vectorises, where the row-wise
/// recurrence waits on D(i, j-1) at every cell. Every cell is computed with the same
/// expression as [`cdtw_rows`] (c + min(min(diag, up), left)), so results are identical.
/// A path visits at least one of any two consecutive anti-diagonals, so it abandons once two
/// in a row exceed the threshold.
fn diagonal<const C: u8>(a: &[f64], b: &[f64], r: usize, abandon_above: f64) -> f64 {
    let m = a.len().min(b.len());
    if m == 0 {
        return 0.0;
    }
    let (a, b) = (&a[..m], &b[..m]);
    if r == 0 {
        // Only the diagonal: odd anti-diagonals are empty.
        let mut sum = 0.0;
        for (&x, &y) in a.iter().zip(b) {
            sum += local::<C>(x - y, 0.0);
            if sum > abandon_above {
                return f64::INFINITY;
            }
        }
        return sum;
    }
    // A radius past the last row bands nothing more (and keeps the band terms small).
    let r = r.min(m - 1);
    SCRATCH.with(|cell| {
        let mut scratch = cell.borrow_mut();
        let Scratch {
            padded,
            rev,
            terms,
            d2,
            d1,
            d0,
        } = &mut *scratch;
        if terms.as_ref().is_none_or(|(rc, _)| *rc != (r, C)) {
            *terms = Some(((r, C), BandTerms::new::<C>(r)));
        }
        let Some((_, terms)) = terms.as_ref() else {
            return f64::INFINITY;
        };
        padded.clear();
        padded.extend(a.iter().copied().chain([0.0; PAD]));
        diagonal_in::<C>(padded, b, r, abandon_above, terms, rev, [d2, d1, d0])
    })
}

/// Buffers reused by one thread's successive cDTWs.
#[derive(Default)]
struct Scratch {
    padded: Vec<f64>,
    rev: Vec<f64>,
    /// The band terms of the last (radius, cost code).
    terms: Option<((usize, u8), BandTerms)>,
    d2: Vec<f64>,
    d1: Vec<f64>,
    d0: Vec<f64>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

#[allow(
    clippy::too_many_arguments,
    reason = "the kernel's buffers, passed apart for the borrow checker"
)]
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx2+avx+fma", "x86_64+avx2+avx"))]
fn diagonal_in<const C: u8>(
    a: &[f64],
    b: &[f64],
    r: usize,
    abandon_above: f64,
    terms: &BandTerms,
    rev: &mut Vec<f64>,
    [d2, d1, d0]: [&mut Vec<f64>; 3],
) -> f64 {
    // `a` carries the padding.
    let m = b.len();
    // b reversed, so that b[s - i] runs forward with i, then the padding.
    rev.clear();
    rev.extend(b.iter().rev().copied().chain([f64::INFINITY; PAD]));
    // Three rolling anti-diagonals indexed by i + 1 (index 0 and the ends stay infinite).
    for buffer in [&mut *d2, &mut *d1, &mut *d0] {
        buffer.clear();
        buffer.resize(m + 2 + PAD, f64::INFINITY);
    }
    d1[1] = local::<C>(a[0] - b[0], 0.0);
    let checking = abandon_above.is_finite();
    let mut previous_min = d1[1];
    if previous_min > abandon_above {
        return f64::INFINITY;
    }
    for s in 1..=2 * (m - 1) {
        let (lo, hi) = band_span(s, m, r);
        let n = hi + 1 - lo;
        diagonal_cells::<C>((a, rev, m), terms, s, lo, n, d2, d1, d0);
        let row_min = if checking {
            smallest(&d0[lo + 1..lo + 1 + n])
        } else {
            f64::INFINITY
        };
        d0[lo] = f64::INFINITY;
        d0[hi + 2] = f64::INFINITY;
        if checking && row_min > abandon_above && previous_min > abandon_above {
            return f64::INFINITY;
        }
        previous_min = row_min;
        std::mem::swap(d2, d1);
        std::mem::swap(d1, d0);
    }
    d1[m]
}

/// Cells past an anti-diagonal's last one that the anti-diagonal kernels also compute, so that
/// each anti-diagonal is whole vectors (no scalar remainder), and then set to infinity: the
/// first curve has this many zeros at its end, the reversed second curve this many
/// infinities (so that no cell computed is NaN), and the rolling anti-diagonals as much room.
const PAD: usize = 8;

/// The paper cost's time term |i - j| of every cell, read by [`diagonal_cells`] (one load where
/// the cell computed it from its index: an integer-to-float conversion), infinity outside the
/// band |i - j| <= r; 0 for the other costs. Kept by the parity of c = s - 2 lo, since the k-th
/// cell of anti-diagonal s from cell lo has |i - j| = |2k - c|.
struct BandTerms {
    parity: [Vec<f64>; 2],
    base: usize,
}

impl BandTerms {
    /// Entry x of parity p is for 2x - p - 2 base = i - j.
    fn new<const C: u8>(r: usize) -> Self {
        let base = r + 2;
        let len = 3 * r + 32;
        let parity = [0i64, 1].map(|p| {
            (0..len as i64)
                .map(|x| {
                    let offset = (2 * x - p - 2 * base as i64).unsigned_abs() as usize;
                    if offset > r {
                        f64::INFINITY
                    } else if C == 1 {
                        offset as f64
                    } else {
                        0.0
                    }
                })
                .collect()
        });
        Self { parity, base }
    }

    /// The terms of cells lo, lo + 1, ... of anti-diagonal s (at least r + 1 + PAD of them).
    fn at(&self, s: usize, lo: usize) -> &[f64] {
        let c = s as i64 - 2 * lo as i64;
        let p = c.rem_euclid(2);
        let first = (self.base as i64 - (c - p) / 2) as usize;
        &self.parity[p as usize][first..]
    }
}

/// Computes the `n` cells of anti-diagonal `s` from its first cell `lo` into `d0`, from the
/// previous anti-diagonal `d1` and the one before, `d2` (cell i at index i + 1), rounded up to
/// whole vectors ([`PAD`]). `a` is the first curve (m values and the padding), `rev` the
/// second reversed (likewise). Shared by every anti-diagonal kernel, so all compute a cell
/// alike: c + min(min(diag, up), left), c the local cost (the value cost plus the time term).
#[allow(
    clippy::too_many_arguments,
    reason = "the kernel's buffers, passed apart for the borrow checker"
)]
#[inline(always)]
fn diagonal_cells<const C: u8>(
    (a, rev, m): (&[f64], &[f64], usize),
    terms: &BandTerms,
    s: usize,
    lo: usize,
    n: usize,
    d2: &[f64],
    d1: &[f64],
    d0: &mut [f64],
) {
    let cells = n;
    let n = n.div_ceil(PAD) * PAD;
    let out = &mut d0[lo + 1..lo + 1 + n];
    let up = &d1[lo..lo + n];
    let left = &d1[lo + 1..lo + 1 + n];
    let diag = &d2[lo..lo + n];
    let ai = &a[lo..lo + n];
    let bj = &rev[m - 1 - (s - lo)..m - 1 - (s - lo) + n];
    if C == 1 {
        let tt = &terms.at(s, lo)[..n];
        for ((((((o, &u), &l), &dg), &x), &y), &t) in out
            .iter_mut()
            .zip(up)
            .zip(left)
            .zip(diag)
            .zip(ai)
            .zip(bj)
            .zip(tt)
        {
            *o = local::<C>(x - y, t) + fmin(fmin(dg, u), l);
        }
    } else {
        for (((((o, &u), &l), &dg), &x), &y) in
            out.iter_mut().zip(up).zip(left).zip(diag).zip(ai).zip(bj)
        {
            *o = local::<C>(x - y, 0.0) + fmin(fmin(dg, u), l);
        }
    }
    // The cells computed past the anti-diagonal's last are outside the band or past the last
    // row: infinite, as every cell not computed.
    out[cells..].fill(f64::INFINITY);
}

/// The smallest of `values`. Eight running minima, one per vector lane, rather than one: a
/// single running minimum waits on the one before at every cell (a chain of dependent
/// instructions as long as the anti-diagonal), which made an abandoning cDTW at length 1024
/// five times slower than one that does not check. The minimum of numbers that are never NaN
/// does not depend on the order it is taken in, so the result is the same.
#[inline(always)]
fn smallest(values: &[f64]) -> f64 {
    let mut acc = [f64::INFINITY; 8];
    let mut chunks = values.chunks_exact(8);
    for chunk in &mut chunks {
        for (a, &v) in acc.iter_mut().zip(chunk) {
            *a = fmin(*a, v);
        }
    }
    for (a, &v) in acc.iter_mut().zip(chunks.remainder()) {
        *a = fmin(*a, v);
    }
    acc.iter().fold(f64::INFINITY, |m, &v| fmin(m, v))
}

/// The smallest D(i, j) + max(rows[i + 1], cols[j + 1]) over the cells `out` of anti-diagonal
/// `s` starting at cell `lo`; cols[j + 1] is cols_rev[m - 1 + i - s] (j = s - i <= m - 1, so
/// it never goes below 0; taken as (m - 1 + i) - s, since m - 1 - s is negative past the main
/// anti-diagonal). Eight running minima, as in [`smallest`].
#[inline(always)]
fn tailed_min(out: &[f64], rows: &[f64], cols_rev: &[f64], m: usize, s: usize, lo: usize) -> f64 {
    let n = out.len();
    let rr = &rows[lo + 1..lo + 1 + n];
    let first = (m - 1 + lo).saturating_sub(s);
    let cc = &cols_rev[first..first + n];
    let term = |v: f64, x: f64, y: f64| v + if x > y { x } else { y };
    let mut acc = [f64::INFINITY; 8];
    let full = n / 8 * 8;
    for ((o, x), y) in out[..full]
        .chunks_exact(8)
        .zip(rr[..full].chunks_exact(8))
        .zip(cc[..full].chunks_exact(8))
    {
        for l in 0..8 {
            acc[l] = fmin(acc[l], term(o[l], x[l], y[l]));
        }
    }
    for (l, i) in (full..n).enumerate() {
        acc[l] = fmin(acc[l], term(out[i], rr[i], cc[i]));
    }
    acc.iter().fold(f64::INFINITY, |m, &v| fmin(m, v))
}

/// The row-wise recurrence (reference for the anti-diagonal kernel).
#[allow(clippy::needless_range_loop, reason = "i is a row as well as an index")]
pub fn cdtw_rows(a: &[f64], b: &[f64], r: usize, cost: CostMode, abandon_above: f64) -> f64 {
    let m = a.len().min(b.len());
    if m == 0 {
        return 0.0;
    }
    let wt = cost.time_weight();
    // Column j lives at index j + 1; index 0 is a permanent infinity.
    let mut prev = vec![f64::INFINITY; m + 1];
    let mut cur = vec![f64::INFINITY; m + 1];
    // Row 0: only moves along j.
    let hi0 = r.min(m - 1);
    let mut acc = 0.0;
    let mut row_min = f64::INFINITY;
    for j in 0..=hi0 {
        acc += cost.value_cost(a[0] - b[j]) + wt * j as f64;
        prev[j + 1] = acc;
        row_min = row_min.min(acc);
    }
    if row_min > abandon_above {
        return f64::INFINITY;
    }
    for i in 1..m {
        let lo = i.saturating_sub(r);
        let hi = (i + r).min(m - 1);
        let ai = a[i];
        cur[lo] = f64::INFINITY;
        let mut left = f64::INFINITY;
        let mut row_min = f64::INFINITY;
        let cells = &mut cur[lo + 1..=hi + 1];
        let diag = &prev[lo..=hi];
        let up = &prev[lo + 1..=hi + 1];
        let bs = &b[lo..=hi];
        for (k, (((out, &d), &u), &bj)) in cells.iter_mut().zip(diag).zip(up).zip(bs).enumerate() {
            let j = lo + k;
            let c = cost.value_cost(ai - bj) + wt * i.abs_diff(j) as f64;
            let best = fmin(fmin(d, u), left);
            let v = c + best;
            *out = v;
            left = v;
            row_min = row_min.min(v);
        }
        if row_min > abandon_above {
            return f64::INFINITY;
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[m]
}

/// Lanes of the batched kernel.
pub const LANES: usize = 4;

/// cDTW of one curve against `LANES` others at once, without abandoning: the brute-force
/// kernel. Each lane is computed exactly as [`cdtw`] computes it, so results are identical;
/// the lanes are independent chains, which the processor overlaps (and the compiler may
/// vectorise).
#[multiversion::multiversion(targets("x86_64+avx2+avx", "x86_64+sse4.2"))]
#[allow(clippy::needless_range_loop, reason = "i is a row as well as an index")]
pub fn cdtw_lanes(a: &[f64], others: [&[f64]; LANES], r: usize, cost: CostMode) -> [f64; LANES] {
    let m = others.iter().fold(a.len(), |n, o| n.min(o.len()));
    if m == 0 {
        return [0.0; LANES];
    }
    let wt = cost.time_weight();
    // Transposed candidates: b[j] holds the lanes' values at j.
    let b: Vec<[f64; LANES]> = (0..m)
        .map(|j| std::array::from_fn(|l| others[l][j]))
        .collect();
    let inf = [f64::INFINITY; LANES];
    let mut prev = vec![inf; m + 1];
    let mut cur = vec![inf; m + 1];
    let hi0 = r.min(m - 1);
    let mut acc = [0.0; LANES];
    for j in 0..=hi0 {
        for l in 0..LANES {
            acc[l] += cost.value_cost(a[0] - b[j][l]) + wt * j as f64;
        }
        prev[j + 1] = acc;
    }
    for i in 1..m {
        let lo = i.saturating_sub(r);
        let hi = (i + r).min(m - 1);
        let ai = a[i];
        cur[lo] = inf;
        let mut left = inf;
        let cells = &mut cur[lo + 1..=hi + 1];
        let diag = &prev[lo..=hi];
        let up = &prev[lo + 1..=hi + 1];
        let bs = &b[lo..=hi];
        for (k, (((out, d), u), bj)) in cells.iter_mut().zip(diag).zip(up).zip(bs).enumerate() {
            let time = wt * i.abs_diff(lo + k) as f64;
            let mut v = [0.0; LANES];
            for l in 0..LANES {
                let c = cost.value_cost(ai - bj[l]) + time;
                v[l] = c + fmin(fmin(d[l], u[l]), left[l]);
            }
            *out = v;
            left = v;
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[m]
}

/// A warping path from (0,0) to (m-1,m-1) with its cost.
#[derive(Debug, Clone, PartialEq)]
pub struct WarpingPath {
    pub distance: f64,
    /// (i, j) cells, first to last.
    pub cells: Vec<(usize, usize)>,
}

/// cDTW with its optimal warping path (for the explorer's alignment view). O(m * (2r+1))
/// memory.
pub fn warping_path(a: &[f64], b: &[f64], r: usize, cost: CostMode) -> WarpingPath {
    let m = a.len().min(b.len());
    if m == 0 {
        return WarpingPath {
            distance: 0.0,
            cells: Vec::new(),
        };
    }
    let wt = cost.time_weight();
    let width = 2 * r + 1;
    let mut d = vec![f64::INFINITY; m * width];
    // D(i, j) inside the band, infinity outside (or off the matrix).
    let get = |d: &[f64], i: Option<usize>, j: Option<usize>| -> f64 {
        match (i, j) {
            (Some(i), Some(j)) if i.abs_diff(j) <= r && i < m && j < m => d[i * width + j + r - i],
            _ => f64::INFINITY,
        }
    };
    for i in 0..m {
        for j in i.saturating_sub(r)..=(i + r).min(m - 1) {
            let c = cost.value_cost(a[i] - b[j]) + wt * i.abs_diff(j) as f64;
            let best = if i == 0 && j == 0 {
                0.0
            } else {
                let (pi, pj) = (i.checked_sub(1), j.checked_sub(1));
                get(&d, pi, Some(j))
                    .min(get(&d, Some(i), pj))
                    .min(get(&d, pi, pj))
            };
            d[i * width + j + r - i] = c + best;
        }
    }
    let mut cells = vec![(m - 1, m - 1)];
    let (mut i, mut j) = (m - 1, m - 1);
    while i > 0 || j > 0 {
        let (pi, pj) = (i.checked_sub(1), j.checked_sub(1));
        let options = [(pi, pj), (pi, Some(j)), (Some(i), pj)];
        let Some((ni, nj)) =
            options
                .iter()
                .filter_map(|&(x, y)| Some((x?, y?)))
                .min_by(|&(x1, y1), &(x2, y2)| {
                    get(&d, Some(x1), Some(y1)).total_cmp(&get(&d, Some(x2), Some(y2)))
                })
        else {
            break;
        };
        i = ni;
        j = nj;
        cells.push((i, j));
    }
    cells.reverse();
    WarpingPath {
        distance: get(&d, Some(m - 1), Some(m - 1)),
        cells,
    }
}

/// Full DTW by the textbook O(m^2) recurrence, with no band: the reference for epsilon = 1.
pub fn naive_dtw(a: &[f64], b: &[f64], cost: CostMode) -> f64 {
    let (n, m) = (a.len(), b.len());
    if n == 0 || m == 0 {
        return 0.0;
    }
    let wt = cost.time_weight();
    let mut d = vec![vec![f64::INFINITY; m]; n];
    for i in 0..n {
        for j in 0..m {
            let c = cost.value_cost(a[i] - b[j]) + wt * i.abs_diff(j) as f64;
            let best = if i == 0 && j == 0 {
                0.0
            } else {
                let mut best = f64::INFINITY;
                if i > 0 {
                    best = best.min(d[i - 1][j]);
                }
                if j > 0 {
                    best = best.min(d[i][j - 1]);
                }
                if i > 0 && j > 0 {
                    best = best.min(d[i - 1][j - 1]);
                }
                best
            };
            d[i][j] = c + best;
        }
    }
    d[n - 1][m - 1]
}

/// Dependent (multi-dimensional) cDTW: one warping path shared by all curves; the cost of a
/// cell is the weighted sum of the curves' value costs plus one time term (SPEC §3).
pub fn dependent_cdtw(
    a: &[&[f64]],
    b: &[&[f64]],
    weights: &[f64],
    r: usize,
    cost: CostMode,
    abandon_above: f64,
) -> f64 {
    let m = a.iter().chain(b.iter()).map(|c| c.len()).min().unwrap_or(0);
    if m == 0 {
        return 0.0;
    }
    let wt = cost.time_weight();
    let cell = |i: usize, j: usize| -> f64 {
        let mut c = wt * i.abs_diff(j) as f64;
        for (k, (ca, cb)) in a.iter().zip(b).enumerate() {
            c += weights.get(k).copied().unwrap_or(1.0) * cost.value_cost(ca[i] - cb[j]);
        }
        c
    };
    let mut prev = vec![f64::INFINITY; m + 1];
    let mut cur = vec![f64::INFINITY; m + 1];
    let mut acc = 0.0;
    let mut row_min = f64::INFINITY;
    for j in 0..=r.min(m - 1) {
        acc += cell(0, j);
        prev[j + 1] = acc;
        row_min = row_min.min(acc);
    }
    if row_min > abandon_above {
        return f64::INFINITY;
    }
    for i in 1..m {
        let lo = i.saturating_sub(r);
        let hi = (i + r).min(m - 1);
        cur[lo] = f64::INFINITY;
        let mut left = f64::INFINITY;
        let mut row_min = f64::INFINITY;
        for j in lo..=hi {
            let v = cell(i, j) + prev[j].min(prev[j + 1]).min(left);
            cur[j + 1] = v;
            left = v;
            row_min = row_min.min(v);
        }
        if row_min > abandon_above {
            return f64::INFINITY;
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[m]
}

mod aligned;
mod groups;
mod lockstep;
mod sweep;
#[cfg(target_arch = "x86_64")]
mod sweep_avx2;
pub use lockstep::cdtw_sum;
mod lanes;
pub use lanes::{WIDE, cdtw_wide, cdtw_wide_tails};

#[cfg(test)]
mod tests;
