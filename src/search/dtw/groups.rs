//! Curve pairs of one candidate in the lanes of a record, for [`super::cdtw_sum`] (SPEC §3):
//! eight (one AVX-512 vector) or, with the AVX2 kernel, twelve (three AVX2 vectors, so that
//! the ten bone-angle curves go in one sweep: at 256, 94–98 µs where a group of eight and two
//! lone curves took 100–107). A cell is one record holding that cell of the group's curves
//! (transposed), as
//! [`super::cdtw_wide`] holds one cell of eight candidates, so an anti-diagonal is read whole
//! vectors at a time from where it was stored (the single-curve kernel reads its previous
//! anti-diagonal shifted by a cell, which waits on the stores). The query's values differ by
//! lane here (one load where the wide kernel broadcasts); the time term is the same in every
//! lane. Every lane computes each cell with the expression of [`super::diagonal_cells`]
//! (c + min(min(diag, up), left)), so a finished lane equals [`super::cdtw`] bit for bit.

use super::aligned::Record;
use super::sweep::{Avx2, Floors, live_span, pair};
use super::{Pair, band_span, fmin, local};

/// `R::LANES` curve pairs, transposed: `a[i][l]` is curve l's query value at i.
pub(super) struct Group<R> {
    a: Vec<R>,
    /// `rev[m - 1 - j][l]`: curve l's candidate value at j, so b[s - i] runs forward with i.
    rev: Vec<R>,
    /// `rows[i][l]` and `cols_rev[m - j][l]`: the tails (m + 1 entries, when checking or
    /// pruning).
    rows: Vec<R>,
    cols_rev: Vec<R>,
    /// Each lane's weight (0 for a lane without a pair).
    pub(super) weights: R,
    /// Each lane's budget with room for rounding (minus infinity for a lane whose distance is
    /// not needed: none, or weight 0), when pruning.
    limits: R,
    pruning: bool,
    /// Each lane's partial bound at the last check (when checking).
    partials: R,
    /// What pruning has ruled out of the anti-diagonals still to come.
    floors: Floors,
    d2: Vec<R>,
    d1: Vec<R>,
}

impl<R: Record> Group<R> {
    /// The group of `pairs` (at most `R::LANES` of them, each at least `m` long; tails of
    /// m + 1 entries when `checking` or `pruning`). With `pruning` (SPEC §3, the EAPruned idea
    /// of Herrmann & Webb), cells that no path within its lane's budget crosses in any lane
    /// are left out of the anti-diagonals still to come, from either end ([`Group::prune`]).
    pub(super) fn new<const C: u8>(
        pairs: &[Pair<'_>],
        m: usize,
        checking: bool,
        pruning: bool,
    ) -> Self {
        let a = transposed(pairs, m, false, |p| p.0);
        let rev = transposed(pairs, m, true, |p| p.1);
        let (rows, cols_rev) = if checking || pruning {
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
            limits: R::from_fn(|l| match pairs.get(l) {
                // The tails and D(i, j) are sums of the same kind as the budget's, of at most
                // 2m terms each: their rounding is far below 1e-9 of them.
                Some(&(_, _, w, t)) if w != 0.0 => t.budget + 1e-9 * t.budget.abs().max(1.0),
                _ => f64::NEG_INFINITY,
            }),
            pruning,
            partials: R::from_fn(|_| 0.0),
            floors: Floors::default(),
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
        let floors = self.floors;
        let (a, rev, d2, d1) = (&self.a, &self.rev, &mut self.d2, &mut self.d1);
        match avx2 {
            Some(avx2) => avx2.pair::<C, R, R, N>(false, a, rev, times, (s, r), floors, d2, d1),
            None => pair::<C, R, R>(false, a, rev, times, (s, r), floors, d2, d1),
        };
        let mut weighted = 0.0;
        if checking && s + 1 == end {
            // d2 holds anti-diagonal s now, d1 holds s + 1.
            let first = tailed_min(self, &self.d2, m, s, r);
            let last = tailed_min(self, &self.d1, m, s + 1, r);
            for l in 0..R::LANES {
                // A lane of weight 0 may have been pruned to infinity: it adds nothing.
                if self.weights[l] != 0.0 {
                    self.partials[l] = fmin(last[l], first[l]);
                    weighted += self.weights[l] * self.partials[l];
                }
            }
        }
        // Every other sweep: the floors' checks cost about what the cells they save did when
        // taken after every one.
        if self.pruning && s % 4 == 3 {
            self.prune::<C>(m, r, s);
        }
        weighted
    }

    /// After a check whose partial bounds summed to `total` (every group's and lone curve's,
    /// weighted) without passing `threshold`: each lane's budget becomes at most what the
    /// threshold leaves it once the other lanes' partial bounds are paid,
    /// (threshold - (total - w p)) / w. A candidate whose distance is within the threshold has
    /// every lane within that (each lane's distance is at least its partial bound); one whose
    /// distance is not may lose cells and only grow, and is abandoned all the same. For groups
    /// that prune.
    pub(super) fn share_threshold(&mut self, threshold: f64, total: f64) {
        if !threshold.is_finite() {
            return;
        }
        for l in 0..R::LANES {
            let w = self.weights[l];
            if w != 0.0 && self.limits[l] > f64::NEG_INFINITY {
                let left = (threshold - (total - w * self.partials[l])) / w;
                let limit = left + 1e-9 * left.abs().max(1.0);
                if limit < self.limits[l] {
                    self.limits[l] = limit;
                }
            }
        }
    }

    /// Whether cell i of anti-diagonal t (held in `d`, as [`super::sweep::pair`] leaves it)
    /// lies outside the span the last sweep computed, or is such that in every lane
    /// D(i, j) + max(rows[i + 1], cols[j + 1]) passes the lane's limit: then no path within
    /// the budgets crosses it, since the tails bound what the rest of a path pays.
    /// With the paper cost (C = 1) the rows' tail counts the time the rest of the path pays
    /// too: from |i - j| = k back to the last cell's 0 it steps through offsets k - 1, ..., 1,
    /// 0 (each step changes the offset by at most one), k (k - 1) / 2 in all, on top of
    /// the rows' value terms (each a bound of its row's cheapest value part; so `rows` must
    /// not count time, as [`super::Tails`] says).
    #[inline(always)]
    fn dead<const C: u8>(&self, d: &[R], (m, r): (usize, usize), t: usize, i: usize) -> bool {
        let (lo, hi) = live_span(t, m, r, self.floors);
        if i < lo || i > hi {
            return true;
        }
        let k = i.abs_diff(t - i) as f64;
        let time = if C == 1 {
            k * (k - 1.0).max(0.0) / 2.0
        } else {
            0.0
        };
        let (v, x, y) = (
            &d[i + 1],
            &self.rows[i + 1],
            &self.cols_rev[m - 1 - (t - i)],
        );
        let (v, x, y, limits) = (v.lanes(), x.lanes(), y.lanes(), self.limits.lanes());
        // Every lane, not stopping at the first live one (so that it vectorises); a NaN lives.
        let mut alive = false;
        for l in 0..R::LANES {
            let x = x[l] + time;
            let dead = v[l] + if x > y[l] { x } else { y[l] } > limits[l];
            alive |= !dead;
        }
        !alive
    }

    /// After anti-diagonals s and s + 1: raises the floors past the cells at either end of both
    /// that are dead ([`Group::dead`]). A cell of a later anti-diagonal below the new floors is
    /// reached only through cells of s or s + 1 below them (a path crosses one of any two
    /// consecutive anti-diagonals, i and j never decreasing), so no path within the budgets
    /// crosses it: the sweeps leave it out (the cells they read beyond their span hold values
    /// of these two anti-diagonals, or infinity). The floors stay within the next
    /// anti-diagonal's band and their sum at most its index, so that no span is ever empty:
    /// every lane's distance is reached, and equals [`super::cdtw`]'s when its budget holds it
    /// (every cell of a path within the budget keeps its value). Inlined into the caller's
    /// target features.
    #[inline(always)]
    fn prune<const C: u8>(&mut self, m: usize, r: usize, s: usize) {
        let next = s + 2;
        if next > 2 * (m - 1) {
            return;
        }
        let (lo, hi) = band_span(next, m, r);
        let (mut i, mut j) = (self.floors.i, self.floors.j);
        while i < hi && i + 1 + j <= next {
            let alive = !self.dead::<C>(&self.d2, (m, r), s, i)
                || !self.dead::<C>(&self.d1, (m, r), s + 1, i);
            if alive {
                break;
            }
            i += 1;
        }
        while j < next - lo && i + j < next {
            let at = |t: usize| t.checked_sub(j);
            let alive = at(s).is_some_and(|c| !self.dead::<C>(&self.d2, (m, r), s, c))
                || at(s + 1).is_some_and(|c| !self.dead::<C>(&self.d1, (m, r), s + 1, c));
            if alive {
                break;
            }
            j += 1;
        }
        self.floors = Floors { i, j };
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
    let (lo, hi) = live_span(s, m, r, group.floors);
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
