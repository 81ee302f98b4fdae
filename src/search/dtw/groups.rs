//! Eight curve pairs of one candidate in the lanes of one vector, for [`super::cdtw_sum`]
//! (SPEC §3): a cell is one vector holding that cell of the eight curves (transposed), as
//! [`super::cdtw_wide`] holds one cell of eight candidates, so an anti-diagonal is read whole
//! vectors at a time from where it was stored (the single-curve kernel reads its previous
//! anti-diagonal shifted by a cell, which waits on the stores). The query's values differ by
//! lane here (one load where the wide kernel broadcasts); the time term is the same in every
//! lane. Every lane computes each cell with the expression of [`super::diagonal_cells`]
//! (c + min(min(diag, up), left)), so a finished lane equals [`super::cdtw`] bit for bit.

use super::aligned::Lanes as A;
use super::{BandTerms, Pair, band_span, fmin, local};

/// Curves per group: one AVX-512 vector of f64.
pub(super) const GROUP: usize = 8;

type V = [f64; GROUP];

const INF: V = [f64::INFINITY; GROUP];

/// Whether a group's rolling anti-diagonals and stretches of curves, at band radius `r`, stay
/// in the first-level cache (48 KiB on the Xeon, 32 KiB on the EPYC), where the group kernel
/// beats the single-curve one (at length 1024, radius 204, it did not).
pub(super) fn fits(r: usize) -> bool {
    (r + 1) * std::mem::size_of::<V>() * 5 <= 40 * 1024
}

/// [`GROUP`] curve pairs, transposed: `a[i][l]` is curve l's query value at i.
pub(super) struct Group {
    a: Vec<A>,
    /// `rev[m - 1 - j][l]`: curve l's candidate value at j, so b[s - i] runs forward with i.
    rev: Vec<A>,
    /// `rows[i][l]` and `cols_rev[m - j][l]`: the tails (m + 1 entries, when checking).
    rows: Vec<A>,
    cols_rev: Vec<A>,
    pub(super) weights: V,
    d2: Vec<A>,
    d1: Vec<A>,
    d0: Vec<A>,
    /// Each lane's tailed minimum of the anti-diagonal before.
    previous: V,
}

impl Group {
    /// The group of `pairs` ([`GROUP`] of them, each at least `m` long; tails of m + 1
    /// entries when `checking`).
    pub(super) fn new<const C: u8>(pairs: &[Pair<'_>], m: usize, checking: bool) -> Self {
        let a = transposed(pairs, 0..m, |p, i| p.0.get(i));
        let rev = transposed(pairs, (0..m).rev(), |p, j| p.1.get(j));
        let (rows, cols_rev) = if checking {
            (
                transposed(pairs, 0..=m, |p, i| p.3.rows.get(i)),
                transposed(pairs, (0..=m).rev(), |p, j| p.3.cols.get(j)),
            )
        } else {
            (Vec::new(), Vec::new())
        };
        let mut group = Self {
            a,
            rev,
            rows,
            cols_rev,
            weights: std::array::from_fn(|l| pairs.get(l).map_or(0.0, |p| p.2)),
            d2: vec![A::INF; m + 2],
            d1: vec![A::INF; m + 2],
            d0: vec![A::INF; m + 2],
            previous: INF,
        };
        let (a0, b0) = (group.a[0], group.rev[m - 1]);
        group.d1[1] = A(std::array::from_fn(|l| local::<C>(a0[l] - b0[l], 0.0)));
        if checking {
            let (r1, c1) = (group.rows[1], group.cols_rev[m - 1]);
            group.previous = std::array::from_fn(|l| group.d1[1][l] + r1[l].max(c1[l]));
        }
        group
    }

    /// Each lane's distance, once every anti-diagonal is done.
    pub(super) fn distances(&self, m: usize) -> V {
        self.d1[m].0
    }

    /// Anti-diagonal `s` of a slice ending at `end` (inlined into the caller's target
    /// features); returns the weighted sum of the lanes' partial bounds at `end` (each the
    /// smaller of its last two anti-diagonals' tailed minima) when `checking`, 0 otherwise and
    /// before the end.
    #[inline(always)]
    pub(super) fn step<const C: u8>(
        &mut self,
        (m, r): (usize, usize),
        terms: &BandTerms,
        (s, end): (usize, usize),
        checking: bool,
    ) -> f64 {
        let (lo, hi) = band_span(s, m, r);
        let n = hi + 1 - lo;
        cells::<C>(self, m, terms.at(s, lo), s, lo, n);
        let mut result = 0.0;
        if checking && s + 1 >= end {
            let bound = tailed_min(self, m, s, lo, n);
            if s == end {
                result = (0..GROUP)
                    .map(|l| self.weights[l] * fmin(bound[l], self.previous[l]))
                    .sum();
            }
            self.previous = bound;
        }
        self.d0[lo] = A::INF;
        self.d0[hi + 2] = A::INF;
        std::mem::swap(&mut self.d2, &mut self.d1);
        std::mem::swap(&mut self.d1, &mut self.d0);
        result
    }
}

/// One vector per index of `at`: lane l holds what `pick` reads of pair l there (0 for a lane
/// without a pair or a value).
fn transposed<'p>(
    pairs: &'p [Pair<'_>],
    at: impl Iterator<Item = usize>,
    pick: impl Fn(&'p Pair<'_>, usize) -> Option<&'p f64>,
) -> Vec<A> {
    at.map(|i| {
        A(std::array::from_fn(|l| {
            pairs
                .get(l)
                .and_then(|p| pick(p, i))
                .copied()
                .unwrap_or(0.0)
        }))
    })
    .collect()
}

/// The `n` cells of anti-diagonal `s` from its first cell `lo` into `d0`, from `d1` (s - 1)
/// and `d2` (s - 2), cell i at index i + 1; `times` holds the cells' time terms.
#[inline(always)]
fn cells<const C: u8>(group: &mut Group, m: usize, times: &[f64], s: usize, lo: usize, n: usize) {
    let Group {
        a, rev, d2, d1, d0, ..
    } = group;
    let out = &mut d0[lo + 1..lo + 1 + n];
    let up = &d1[lo..lo + n];
    let left = &d1[lo + 1..lo + 1 + n];
    let diag = &d2[lo..lo + n];
    let ai = &a[lo..lo + n];
    let first = m - 1 - (s - lo);
    let bj = &rev[first..first + n];
    let times = &times[..n];
    // Running minima, taken out through an opaque copy at the end: a loop with this reduction
    // is not vectorised across cells (gathering every lane), which the compiler otherwise
    // chose over vectorising across the lanes.
    let mut guard = INF;
    for ((((((o, u), l), dg), x), y), &t) in out
        .iter_mut()
        .zip(up)
        .zip(left)
        .zip(diag)
        .zip(ai)
        .zip(bj)
        .zip(times)
    {
        let mut v = [0.0; GROUP];
        for lane in 0..GROUP {
            v[lane] = local::<C>(x[lane] - y[lane], t) + fmin(fmin(dg[lane], u[lane]), l[lane]);
        }
        for lane in 0..GROUP {
            guard[lane] = fmin(guard[lane], v[lane]);
        }
        *o = A(v);
    }
    std::hint::black_box(guard);
}

/// Each lane's min over anti-diagonal `s`'s `n` cells from `lo` of
/// D(i, j) + max(rows[i + 1], cols[j + 1]), as [`super::tailed_min`] takes it.
#[inline(always)]
fn tailed_min(group: &Group, m: usize, s: usize, lo: usize, n: usize) -> V {
    let out = &group.d0[lo + 1..lo + 1 + n];
    let rows = &group.rows[lo + 1..lo + 1 + n];
    let first = (m - 1 + lo).saturating_sub(s);
    let cols = &group.cols_rev[first..first + n];
    let mut acc = INF;
    for ((o, x), y) in out.iter().zip(rows).zip(cols) {
        for l in 0..GROUP {
            let t = o[l] + if x[l] > y[l] { x[l] } else { y[l] };
            acc[l] = fmin(acc[l], t);
        }
    }
    acc
}
