//! Curve pairs of one candidate in the lanes of a record, for [`super::cdtw_sum`] (SPEC §3):
//! eight (one AVX-512 vector) or, with the AVX2 kernel, twelve (three AVX2 vectors, so that
//! the ten bone-angle curves go in one sweep: at 256, 94–98 µs where a group of eight and two
//! lone curves took 100–107). A cell is one record holding that cell of the group's curves (transposed), as
//! [`super::cdtw_wide`] holds one cell of eight candidates, so an anti-diagonal is read whole
//! vectors at a time from where it was stored (the single-curve kernel reads its previous
//! anti-diagonal shifted by a cell, which waits on the stores). The query's values differ by
//! lane here (one load where the wide kernel broadcasts); the time term is the same in every
//! lane. Every lane computes each cell with the expression of [`super::diagonal_cells`]
//! (c + min(min(diag, up), left)), so a finished lane equals [`super::cdtw`] bit for bit.

use super::aligned::Record;
use super::sweep::{Avx2, pair};
use super::{Pair, band_span, fmin, local};

/// `R::LANES` curve pairs, transposed: `a[i][l]` is curve l's query value at i.
pub(super) struct Group<R> {
    a: Vec<R>,
    /// `rev[m - 1 - j][l]`: curve l's candidate value at j, so b[s - i] runs forward with i.
    rev: Vec<R>,
    /// `rows[i][l]` and `cols_rev[m - j][l]`: the tails (m + 1 entries, when checking).
    rows: Vec<R>,
    cols_rev: Vec<R>,
    /// Each lane's weight (0 for a lane without a pair).
    pub(super) weights: R,
    d2: Vec<R>,
    d1: Vec<R>,
}

impl<R: Record> Group<R> {
    /// The group of `pairs` (at most `R::LANES` of them, each at least `m` long; tails of
    /// m + 1 entries when `checking`).
    pub(super) fn new<const C: u8>(pairs: &[Pair<'_>], m: usize, checking: bool) -> Self {
        let a = transposed(pairs, m, false, |p| p.0);
        let rev = transposed(pairs, m, true, |p| p.1);
        let (rows, cols_rev) = if checking {
            (
                transposed(pairs, m + 1, false, |p| p.3.rows),
                transposed(pairs, m + 1, true, |p| p.3.cols),
            )
        } else {
            (Vec::new(), Vec::new())
        };
        let mut group = Self {
            a,
            rev,
            rows,
            cols_rev,
            weights: R::from_fn(|l| pairs.get(l).map_or(0.0, |p| p.2)),
            d2: vec![R::INF; m + 2],
            d1: vec![R::INF; m + 2],
        };
        let (a0, b0) = (group.a[0], group.rev[m - 1]);
        group.d1[1] = R::from_fn(|l| local::<C>(a0[l] - b0[l], 0.0));
        group
    }

    /// Each lane's distance, once every anti-diagonal is done.
    pub(super) fn distances(&self, m: usize) -> R {
        self.d1[m]
    }

    /// Anti-diagonals `s` and s + 1 (s odd) of a slice ending at `end` (inlined into the
    /// caller's target features); returns the weighted sum of the lanes' partial bounds at
    /// `end` (each the smaller of its last two anti-diagonals' tailed minima) when `checking`
    /// and s + 1 = `end`, 0 otherwise. `times` is [`super::sweep::time_table`]'s; with
    /// `avx2` the cells go through the AVX2 kernel (`N` vectors a record).
    #[inline(always)]
    pub(super) fn pair_step<const C: u8, const N: usize>(
        &mut self,
        (m, r): (usize, usize),
        times: &[f64],
        (s, end): (usize, usize),
        (checking, avx2): (bool, Option<Avx2>),
    ) -> f64 {
        let (a, rev, d2, d1) = (&self.a, &self.rev, &mut self.d2, &mut self.d1);
        match avx2 {
            Some(avx2) => avx2.pair::<C, R, R, N>(false, a, rev, times, (s, r), d2, d1),
            None => pair::<C, R, R>(false, a, rev, times, (s, r), d2, d1),
        };
        if !(checking && s + 1 == end) {
            return 0.0;
        }
        // d2 holds anti-diagonal s now, d1 holds s + 1.
        let first = tailed_min(self, &self.d2, m, s, r);
        let last = tailed_min(self, &self.d1, m, s + 1, r);
        (0..R::LANES)
            .map(|l| self.weights[l] * fmin(last[l], first[l]))
            .sum()
    }
}

/// `n` records: lane l of record i holds entry i of what `pick` reads of pair l (its first n
/// entries, backwards when `reversed`), 0 for a lane without a pair or past a short slice.
/// Lane by lane, one strided pass each (a record built lane by lane from every pair was a
/// chain of lookups per value).
fn transposed<'p, R: Record>(
    pairs: &'p [Pair<'_>],
    n: usize,
    reversed: bool,
    pick: impl Fn(&'p Pair<'_>) -> &'p [f64],
) -> Vec<R> {
    let mut out = vec![R::from_fn(|_| 0.0); n];
    for (l, pair) in pairs.iter().enumerate().take(R::LANES) {
        let values = pick(pair);
        let values = &values[..n.min(values.len())];
        if reversed {
            // Record i holds entry n - 1 - i.
            let skip = n - values.len();
            for (record, &x) in out[skip..].iter_mut().zip(values.iter().rev()) {
                record[l] = x;
            }
        } else {
            for (record, &x) in out.iter_mut().zip(values) {
                record[l] = x;
            }
        }
    }
    out
}

/// Each lane's min over anti-diagonal `s` (held in `d`, cell i at index i + 1) of
/// D(i, j) + max(rows[i + 1], cols[j + 1]), as [`super::tailed_min`] takes it.
#[inline(always)]
fn tailed_min<R: Record>(group: &Group<R>, d: &[R], m: usize, s: usize, r: usize) -> R {
    let (lo, hi) = band_span(s, m, r);
    let n = hi + 1 - lo;
    let out = &d[lo + 1..lo + 1 + n];
    let rows = &group.rows[lo + 1..lo + 1 + n];
    let first = (m - 1 + lo).saturating_sub(s);
    let cols = &group.cols_rev[first..first + n];
    let mut acc = R::INF;
    for ((o, x), y) in out.iter().zip(rows).zip(cols) {
        for l in 0..R::LANES {
            let t = o[l] + if x[l] > y[l] { x[l] } else { y[l] };
            acc[l] = fmin(acc[l], t);
        }
    }
    acc
}
