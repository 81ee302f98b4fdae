//! Two anti-diagonals of cDTW (SPEC §3) in one sweep, for the kernels whose cell is one record
//! of lanes ([`super::aligned`]: [`super::cdtw_wide`]'s eight candidates, [`super::cdtw_sum`]'s
//! groups of eight or twelve curves): in place in two buffers, the second anti-diagonal's cell
//! takes its three neighbours from registers, so a sweep loads two stored vectors per two
//! cells where one anti-diagonal at a time loads three per cell. Every cell is
//! c + min(min(diag, up), left), the expression of [`super::cdtw`], so a lane equals it bit for
//! bit.

use super::aligned::Record;
use super::{band_span, fmin, local};

#[cfg(target_arch = "x86_64")]
pub(super) use super::sweep_avx2::Avx2;

/// Stands for the AVX2 kernel's token where there is none: never made.
#[cfg(not(target_arch = "x86_64"))]
#[derive(Clone, Copy, Debug)]
pub(super) enum Avx2 {}

#[cfg(not(target_arch = "x86_64"))]
impl Avx2 {
    /// Never found.
    pub(super) fn detect() -> Option<Self> {
        None
    }

    /// Never called: no value exists.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn pair<const C: u8, R: Record, X: Query<R>, const N: usize>(
        self,
        _: bool,
        _: &[X],
        _: &[R],
        _: &[f64],
        _: (usize, usize),
        _: Floors,
        _: &mut [R],
        _: &mut [R],
    ) -> [R; 2] {
        match self {}
    }
}

/// The AVX2 kernel's token when the caller's target has no 512-bit vectors (with them, the
/// eight-lane code compiles to one vector a cell), and the processor has AVX2.
#[inline(always)]
pub(super) fn avx2_unless(avx512: bool) -> Option<Avx2> {
    if avx512 { None } else { Avx2::detect() }
}

/// Cells whose i is below `i` or whose j is below `j`: what the pruning of
/// [`super::cdtw_sum`] has ruled out of every anti-diagonal still to come (none at (0, 0)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) struct Floors {
    pub(super) i: usize,
    pub(super) j: usize,
}

/// [`band_span`] of anti-diagonal `s` without the cells below `floors`; the caller keeps
/// floors.i + floors.j <= s and each floor within the band, so that the span is not empty.
#[inline(always)]
pub(super) fn live_span(s: usize, m: usize, r: usize, floors: Floors) -> (usize, usize) {
    let (lo, hi) = band_span(s, m, r);
    (lo.max(floors.i), hi.min(s.saturating_sub(floors.j)))
}

/// One vector of the eight lanes.
pub(super) type V = [f64; 8];

/// Every lane infinite.
pub(super) const INF: V = [f64::INFINITY; 8];

/// The first curve's value at a cell of records `R`: the same in every lane (eight candidates'
/// curves against one query curve) or one per lane (a group's curves of one candidate).
pub(super) trait Query<R>: Copy {
    /// The value lane `l` takes.
    fn lane(&self, l: usize) -> f64;
}

impl<R: Record> Query<R> for f64 {
    #[inline(always)]
    fn lane(&self, _: usize) -> f64 {
        *self
    }
}

impl<R: Record> Query<R> for R {
    #[inline(always)]
    fn lane(&self, l: usize) -> f64 {
        self[l]
    }
}

/// The paper cost's time term |x - r| at x = 0..=2r: cell (t, i) has |i - j| = |2i - t| <= r,
/// entry 2i - t + r (what [`pair`] reads when C = 1).
pub(super) fn time_table(r: usize, table: &mut Vec<f64>) {
    table.clear();
    table.extend((0..=2 * r).map(|x| x.abs_diff(r) as f64));
}

/// One cell of each lane: c + min(min(diag, up), left), as [`super::cdtw`] computes it.
#[inline(always)]
pub(super) fn cell<const C: u8, R: Record, X: Query<R>>(
    x: X,
    y: &R,
    time: f64,
    dg: &R,
    up: &R,
    left: &R,
) -> R {
    R::from_fn(|lane| {
        local::<C>(x.lane(lane) - y[lane], time) + fmin(fmin(dg[lane], up[lane]), left[lane])
    })
}

/// Folds a lane's cells into its smallest when `check`.
#[inline(always)]
fn keep<R: Record>(check: bool, min: &mut R, v: &R) {
    if check {
        for lane in 0..R::LANES {
            min[lane] = fmin(min[lane], v[lane]);
        }
    }
}

/// The cells of [`pair`] whose i has both cells in the band: the first curve's values, the
/// second's for (s, i) and for (s + 1, i) (the same stretch a value earlier), and the two
/// anti-diagonals' buffers from index i (d2) and i + 1 (d1).
struct Sweep<'a, R, X> {
    ai: &'a [X],
    bj: &'a [R],
    bj1: &'a [R],
    d2: &'a mut [R],
    d1: &'a mut [R],
}

impl<R: Record, X: Query<R>> Sweep<'_, R, X> {
    /// Runs the sweep from D(s, i - 1) = `before` and D(s - 1, i - 1) = `up`, with the time
    /// terms of (s, i) and (s + 1, i); returns the last D(s, i) and D(s - 1, i). (The second
    /// curve's value for (s + 1, i) is (s, i - 1)'s, but carried in a register LLVM built it
    /// from scalar pieces: loaded again it is one load.)
    #[inline(always)]
    fn run<const C: u8>(
        self,
        check: bool,
        times: impl Iterator<Item = (f64, f64)>,
        mut before: R,
        mut up: R,
        mins: &mut [R; 2],
    ) -> (R, R) {
        let cells = self
            .ai
            .iter()
            .zip(self.bj)
            .zip(self.bj1)
            .zip(self.d2)
            .zip(self.d1);
        let [mut min0, mut min1] = *mins;
        for (((((&x, y0), y1), o2), o1), (t0, t1)) in cells.zip(times) {
            let (dg, left) = (*o2, *o1);
            let v0 = cell::<C, R, X>(x, y0, t0, &dg, &up, &left);
            *o2 = before;
            let v1 = cell::<C, R, X>(x, y1, t1, &up, &before, &v0);
            *o1 = v1;
            // A branch on a run-time flag: folded in (or the loop split on it), the minima
            // made LLVM split its vectors into 128- and 256-bit pieces.
            if check {
                min0 = R::from_fn(|l| fmin(min0[l], v0[l]));
                min1 = R::from_fn(|l| fmin(min1[l], v1[l]));
            }
            // Emits nothing; keeps LLVM's loop vectoriser, whose cost model misjudges this
            // loop, from vectorising across cells with gathers (each cell is one vector).
            std::sync::atomic::compiler_fence(std::sync::atomic::Ordering::SeqCst);
            (before, up) = (v0, left);
        }
        *mins = [min0, min1];
        (before, up)
    }
}

/// Anti-diagonals s and s + 1 in one sweep over i, in place: `d2` holds s - 2 and is left
/// holding s, `d1` holds s - 1 and is left holding s + 1 (cell i at index i + 1, the ends
/// infinite). Cell (s + 1, i) takes (s - 1, i - 1), (s, i - 1) and (s, i), all in registers
/// by then, so a sweep loads each of its two inputs once for two cells, where one
/// anti-diagonal per sweep loads three vectors per cell. D(s - 2, i - 1) is read from index
/// i before D(s, i - 1) is stored there, and D(s - 1, i) from index i + 1 before D(s + 1, i).
/// Returns each lane's smallest cell of s and of s + 1 when `check` (infinity otherwise).
/// Only the cells of [`live_span`] are computed (with `floors` zero, the band's).
/// `times[x]` is the paper cost's time term |x - r| (read only when C = 1): cell (t, i) has
/// |i - j| = |2i - t| <= r, entry 2i - t + r.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn pair<const C: u8, R: Record, X: Query<R>>(
    check: bool,
    a: &[X],
    rev: &[R],
    times: &[f64],
    (s, r): (usize, usize),
    floors: Floors,
    d2: &mut [R],
    d1: &mut [R],
) -> [R; 2] {
    let m = a.len();
    let (lo0, hi0) = live_span(s, m, r, floors);
    let (lo1, hi1) = live_span(s + 1, m, r, floors);
    let time = |t: usize, i: usize| if C == 1 { times[2 * i + r - t] } else { 0.0 };
    // Lane values of the second curve at j = t - i.
    let y = |t: usize, i: usize| &rev[m - 1 - (t - i)];
    let mut mins = [R::INF, R::INF];
    // D(s, i - 1) and D(s - 1, i - 1) for the next i.
    let mut before = R::INF;
    let mut up = d1[lo0];
    let mut i = lo0;
    if lo1 > lo0 {
        // (s + 1, lo0) is outside the band.
        let (dg, left) = (d2[i], d1[i + 1]);
        let v = cell::<C, R, X>(a[i], y(s, i), time(s, i), &dg, &up, &left);
        keep(check, &mut mins[0], &v);
        d2[i] = before;
        d1[i + 1] = R::INF;
        (before, up) = (v, left);
        i += 1;
    }
    if i <= hi0 {
        // Both cells of every i in i..=hi0 are in the band, so j = s + 1 - i <= m - 1 (the
        // sums are ordered so that no step goes below zero).
        let sweep = Sweep {
            ai: &a[i..=hi0],
            bj: &rev[m + i - 1 - s..=m + hi0 - 1 - s],
            bj1: &rev[m + i - 2 - s..=m + hi0 - 2 - s],
            d2: &mut d2[i..=hi0],
            d1: &mut d1[i + 1..=hi0 + 1],
        };
        (before, up) = if C == 1 {
            // (s, i) takes entry 2i + r - s, (s + 1, i) the one before; the last, 2 hi0 + r - s,
            // is at most 2r since hi0 <= (s + r) / 2, so the pairs never run out before the
            // cells (a zip would stop early, silently).
            debug_assert!(2 * hi0 + r - s < times.len());
            let terms = times[2 * i + r - s - 1..].chunks_exact(2);
            sweep.run::<C>(check, terms.map(|t| (t[1], t[0])), before, up, &mut mins)
        } else {
            sweep.run::<C>(check, std::iter::repeat((0.0, 0.0)), before, up, &mut mins)
        };
    }
    d2[hi0 + 1] = before;
    if hi1 > hi0 {
        // (s, hi0 + 1) is outside the band.
        let i = hi0 + 1;
        let v = cell::<C, R, X>(a[i], y(s + 1, i), time(s + 1, i), &up, &before, &R::INF);
        keep(check, &mut mins[1], &v);
        d1[i + 1] = v;
    }
    d2[lo0] = R::INF;
    d2[hi0 + 2] = R::INF;
    d1[lo1] = R::INF;
    d1[hi1 + 2] = R::INF;
    mins
}
