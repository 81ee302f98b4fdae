//! Eight curve pairs of one candidate in the lanes of one vector, for [`super::cdtw_sum`]
//! (SPEC §3): a cell is one vector holding that cell of the eight curves (transposed), as
//! [`super::cdtw_wide`] holds one cell of eight candidates, so an anti-diagonal is read whole
//! vectors at a time from where it was stored (the single-curve kernel reads its previous
//! anti-diagonal shifted by a cell, which waits on the stores). The query's values differ by
//! lane here (one load where the wide kernel broadcasts); the time term is the same in every
//! lane. Every lane computes each cell with the expression of [`super::diagonal_cells`]
//! (c + min(min(diag, up), left)), so a finished lane equals [`super::cdtw`] bit for bit.

use super::aligned::Lanes as A;
use super::sweep::{Avx2, INF, V, pair};
use super::{Pair, band_span, fmin, local};

/// Curves per group: one AVX-512 vector of f64.
pub(super) const GROUP: usize = 8;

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
        };
        let (a0, b0) = (group.a[0], group.rev[m - 1]);
        group.d1[1] = A(std::array::from_fn(|l| local::<C>(a0[l] - b0[l], 0.0)));
        group
    }

    /// Each lane's distance, once every anti-diagonal is done.
    pub(super) fn distances(&self, m: usize) -> V {
        self.d1[m].0
    }

    /// Anti-diagonals `s` and s + 1 (s odd) of a slice ending at `end` (inlined into the
    /// caller's target features); returns the weighted sum of the lanes' partial bounds at
    /// `end` (each the smaller of its last two anti-diagonals' tailed minima) when `checking`
    /// and s + 1 = `end`, 0 otherwise. `times` is [`super::sweep::time_table`]'s; with
    /// `avx2` the cells go through the AVX2 kernel.
    #[inline(always)]
    pub(super) fn pair_step<const C: u8>(
        &mut self,
        (m, r): (usize, usize),
        times: &[f64],
        (s, end): (usize, usize),
        (checking, avx2): (bool, Option<Avx2>),
    ) -> f64 {
        let (a, rev, d2, d1) = (&self.a, &self.rev, &mut self.d2, &mut self.d1);
        match avx2 {
            Some(avx2) => avx2.pair::<C, A>(false, a, rev, times, (s, r), d2, d1),
            None => pair::<C, A>(false, a, rev, times, (s, r), d2, d1),
        };
        if !(checking && s + 1 == end) {
            return 0.0;
        }
        // d2 holds anti-diagonal s now, d1 holds s + 1.
        let first = tailed_min(self, &self.d2, m, s, r);
        let last = tailed_min(self, &self.d1, m, s + 1, r);
        (0..GROUP)
            .map(|l| self.weights[l] * fmin(last[l], first[l]))
            .sum()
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

/// Each lane's min over anti-diagonal `s` (held in `d`, cell i at index i + 1) of
/// D(i, j) + max(rows[i + 1], cols[j + 1]), as [`super::tailed_min`] takes it.
#[inline(always)]
fn tailed_min(group: &Group, d: &[A], m: usize, s: usize, r: usize) -> V {
    let (lo, hi) = band_span(s, m, r);
    let n = hi + 1 - lo;
    let out = &d[lo + 1..lo + 1 + n];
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
