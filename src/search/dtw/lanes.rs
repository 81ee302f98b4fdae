//! cDTW of one curve against `WIDE` candidates at once (SPEC §3), the candidates in the lanes
//! of one vector: anti-diagonal by anti-diagonal, so no cell waits on another of its
//! anti-diagonal, and each cell is one vector of `WIDE` candidates' cells. The query's value
//! and the time term are the same in every lane (one broadcast each); the candidates are
//! stored transposed and reversed, so a cell's eight values are one contiguous load. Two
//! anti-diagonals go in one sweep ([`pair`]), in place in two buffers: the second's cell
//! takes its three neighbours from registers, so a sweep loads two stored vectors per two
//! cells where one anti-diagonal at a time loaded three per cell (brute force at 1024 on the
//! EPYC: 295 to 200 ms a query at the paper cost, 293 to 150 at abs). The paper cost's time
//! term is read from a table (one broadcast load, not an integer-to-float conversion).
//! Run-time dispatch (AVX-512, AVX2, SSE4.2, scalar) by `multiversion`; no `unsafe`.
//!
//! Every lane computes each cell with the expression of [`super::cdtw`]'s anti-diagonal
//! kernel (c + min(min(diag, up), left), the local cost alike), so a finished lane equals
//! [`super::cdtw`] bit for bit. Each lane abandons against its own threshold (SPEC §8's early
//! abandoning): once the smallest D(i, j) + tail on two consecutive anti-diagonals exceeds it,
//! since every path crosses one of any two consecutive anti-diagonals and costs are never
//! negative. The kernel stops as soon as every lane has finished or abandoned.

use super::aligned::Lanes as A;
use super::{band_span, fmin, local};
use crate::search::params::CostMode;

/// Lanes of the wide kernel: one AVX-512 vector of f64.
pub const WIDE: usize = 8;

type V = [f64; WIDE];

const INF: V = [f64::INFINITY; WIDE];

/// Buffers reused by one thread's successive wide cDTWs.
#[derive(Default)]
struct Scratch {
    rev: Vec<A>,
    d2: Vec<A>,
    d1: Vec<A>,
    times: Vec<f64>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// cDTW of `a` against each of `others` with band radius `r`. Lane l is abandoned (infinity)
/// only if its distance is above `abandon_above[l]`; a lane not abandoned is exact, whatever
/// its threshold. Infinite thresholds never abandon. `m` is the shortest length, and every
/// curve is read up to it.
pub fn cdtw_wide(
    a: &[f64],
    others: [&[f64]; WIDE],
    r: usize,
    cost: CostMode,
    abandon_above: V,
) -> V {
    cdtw_wide_tails(a, others, r, cost, abandon_above, &[])
}

/// [`cdtw_wide`] with the lanes' tails: `tails[i][l]` a lower bound of what a path of lane l
/// still pays in rows i.. and columns i.., non-increasing in i, m + 1 entries (or none). On
/// anti-diagonal s every cell lies in a row and a column at most h = min(m - 1, (s + r) / 2),
/// so a path through it still pays `tails[h + 1]`, which is added to the anti-diagonal's
/// smallest cell before the comparison with the threshold (UCR Suite's cumulative bound).
pub fn cdtw_wide_tails(
    a: &[f64],
    others: [&[f64]; WIDE],
    r: usize,
    cost: CostMode,
    abandon_above: V,
    tails: &[V],
) -> V {
    match cost {
        CostMode::Paper => wide::<1>(a, others, r, abandon_above, tails),
        CostMode::Abs => wide::<0>(a, others, r, abandon_above, tails),
        CostMode::Squared => wide::<2>(a, others, r, abandon_above, tails),
    }
}

/// Prepares the buffers (a thread's, reused) and runs the kernel. The kernel is a separate
/// multiversioned function because a closure (the thread-local's) would be compiled without
/// the caller's target features.
fn wide<const C: u8>(
    a: &[f64],
    others: [&[f64]; WIDE],
    r: usize,
    abandon_above: V,
    tails: &[V],
) -> V {
    let m = others.iter().fold(a.len(), |n, o| n.min(o.len()));
    if m == 0 {
        return [0.0; WIDE];
    }
    SCRATCH.with(|cell| {
        let mut scratch = cell.borrow_mut();
        let Scratch { rev, d2, d1, times } = &mut *scratch;
        // rev[m - 1 - j] holds the lanes' values at j, so b[s - i] runs forward with i.
        rev.clear();
        rev.extend(
            (0..m)
                .rev()
                .map(|j| A(std::array::from_fn(|l| others[l][j]))),
        );
        for buffer in [&mut *d2, &mut *d1] {
            buffer.clear();
            buffer.resize(m + 2, A::INF);
        }
        let tails = if tails.len() > m { tails } else { &[] };
        let r = r.min(m - 1);
        times.clear();
        if C == 1 {
            times.extend((0..=2 * r).map(|x| x.abs_diff(r) as f64));
        }
        wide_in::<C>(&a[..m], rev, times, r, abandon_above, tails, [d2, d1])
    })
}

/// The kernel proper, on prepared buffers (cell i of an anti-diagonal at index i + 1, the
/// ends infinite).
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl+avx512dq+avx2+avx+fma",
    "x86_64+avx2+avx+fma",
    "x86_64+sse4.2"
))]
fn wide_in<const C: u8>(
    a: &[f64],
    rev: &[A],
    times: &[f64],
    r: usize,
    abandon_above: V,
    tails: &[V],
    [d2, d1]: [&mut Vec<A>; 2],
) -> V {
    let m = a.len();
    let checking = abandon_above.iter().any(|t| t.is_finite());
    let mut alive = [true; WIDE];
    let tail = |i: usize| tails.get(i).copied().unwrap_or([0.0; WIDE]);
    d1[1] = A(std::array::from_fn(|l| {
        local::<C>(a[0] - rev[m - 1][l], 0.0)
    }));
    let first_tail = tail(1);
    let mut previous_min: V = std::array::from_fn(|l| d1[1][l] + first_tail[l]);
    if m == 1 {
        return finish(d1[1].0, abandon_above);
    }
    // The 2(m - 1) anti-diagonals after the first, two per sweep: s and s + 1.
    for s in (1..2 * (m - 1)).step_by(2) {
        let mins = if checking {
            pair::<C, true>(a, rev, times, s, r, d2, d1)
        } else {
            pair::<C, false>(a, rev, times, s, r, d2, d1)
        };
        if checking {
            for (t, mut row_min) in [s, s + 1].into_iter().zip(mins) {
                let tail = tail(band_span(t, m, r).1 + 1);
                for l in 0..WIDE {
                    row_min[l] += tail[l];
                }
                let mut any = false;
                for l in 0..WIDE {
                    let dead = row_min[l] > abandon_above[l] && previous_min[l] > abandon_above[l];
                    alive[l] &= !dead;
                    any |= alive[l];
                }
                if !any {
                    return INF;
                }
                previous_min = row_min;
            }
        }
    }
    // d1 holds the last anti-diagonal, 2(m - 1).
    std::array::from_fn(|l| if alive[l] { d1[m][l] } else { f64::INFINITY })
}

/// The result for m = 1: the single cell, or infinity above the threshold.
fn finish(d: V, abandon_above: V) -> V {
    std::array::from_fn(|l| {
        if d[l] > abandon_above[l] {
            f64::INFINITY
        } else {
            d[l]
        }
    })
}

/// One cell of each lane: c + min(min(diag, up), left), as [`super::cdtw`] computes it.
#[inline(always)]
fn cell<const C: u8>(x: f64, y: &A, time: f64, dg: &V, up: &V, left: &V) -> V {
    std::array::from_fn(|lane| {
        local::<C>(x - y[lane], time) + fmin(fmin(dg[lane], up[lane]), left[lane])
    })
}

/// Folds a lane's cells into its smallest when `CHECK`.
#[inline(always)]
fn keep<const CHECK: bool>(min: &mut V, v: &V) {
    if CHECK {
        for lane in 0..WIDE {
            min[lane] = fmin(min[lane], v[lane]);
        }
    }
}

/// The cells of [`pair`] whose i has both cells in the band: the first curve's values, the
/// second's for (s, i), and the two anti-diagonals' buffers from index i (d2) and i + 1 (d1).
struct Sweep<'a> {
    ai: &'a [f64],
    bj: &'a [A],
    d2: &'a mut [A],
    d1: &'a mut [A],
}

impl Sweep<'_> {
    /// Runs the sweep from D(s, i - 1) = `before`, D(s - 1, i - 1) = `up` and the second
    /// curve's values for (s + 1, i) = `y1`, with the time terms of (s, i) and (s + 1, i);
    /// returns the last D(s, i) and D(s - 1, i).
    #[inline(always)]
    fn run<const C: u8, const CHECK: bool>(
        self,
        times: impl Iterator<Item = (f64, f64)>,
        mut before: V,
        mut up: V,
        mut y1: A,
        mins: &mut [V; 2],
    ) -> (V, V) {
        let cells = self.ai.iter().zip(self.bj).zip(self.d2).zip(self.d1);
        for ((((&x, y0), o2), o1), (t0, t1)) in cells.zip(times) {
            let (dg, left) = (o2.0, o1.0);
            let v0 = cell::<C>(x, y0, t0, &dg, &up, &left);
            *o2 = A(before);
            let v1 = cell::<C>(x, &y1, t1, &up, &before, &v0);
            *o1 = A(v1);
            keep::<CHECK>(&mut mins[0], &v0);
            keep::<CHECK>(&mut mins[1], &v1);
            // Emits nothing; keeps LLVM's loop vectoriser, whose cost model misjudges this
            // loop, from vectorising across cells with gathers (each cell is one vector).
            std::sync::atomic::compiler_fence(std::sync::atomic::Ordering::SeqCst);
            (before, up, y1) = (v0, left, *y0);
        }
        (before, up)
    }
}

/// Anti-diagonals s and s + 1 in one sweep over i, in place: `d2` holds s - 2 and is left
/// holding s, `d1` holds s - 1 and is left holding s + 1 (cell i at index i + 1, the ends
/// infinite). Cell (s + 1, i) takes (s - 1, i - 1), (s, i - 1) and (s, i), all in registers
/// by then, so a sweep loads each of its two inputs once for two cells, where one
/// anti-diagonal per sweep loads three vectors per cell. D(s - 2, i - 1) is read from index
/// i before D(s, i - 1) is stored there, and D(s - 1, i) from index i + 1 before D(s + 1, i).
/// Returns each lane's smallest cell of s and of s + 1 when `CHECK` (infinity otherwise).
/// `times[x]` is the paper cost's time term |x - r| (read only when C = 1): cell (t, i) has
/// |i - j| = |2i - t| <= r, entry 2i - t + r.
#[inline(always)]
fn pair<const C: u8, const CHECK: bool>(
    a: &[f64],
    rev: &[A],
    times: &[f64],
    s: usize,
    r: usize,
    d2: &mut [A],
    d1: &mut [A],
) -> [V; 2] {
    let m = a.len();
    let (lo0, hi0) = band_span(s, m, r);
    let (lo1, hi1) = band_span(s + 1, m, r);
    let time = |t: usize, i: usize| if C == 1 { times[2 * i + r - t] } else { 0.0 };
    // Lane values of the second curve at j = t - i.
    let y = |t: usize, i: usize| &rev[m - 1 - (t - i)];
    let mut mins = [INF, INF];
    // D(s, i - 1) and D(s - 1, i - 1) for the next i.
    let mut before = INF;
    let mut up = d1[lo0].0;
    let mut i = lo0;
    if lo1 > lo0 {
        // (s + 1, lo0) is outside the band.
        let (dg, left) = (d2[i], d1[i + 1]);
        let v = cell::<C>(a[i], y(s, i), time(s, i), &dg.0, &up, &left.0);
        keep::<CHECK>(&mut mins[0], &v);
        d2[i] = A(before);
        d1[i + 1] = A::INF;
        (before, up) = (v, left.0);
        i += 1;
    }
    if i <= hi0 {
        // Both cells of every i in i..=hi0 are in the band.
        let y1 = rev[m - 2 - s + i];
        let sweep = Sweep {
            ai: &a[i..=hi0],
            bj: &rev[m - 1 - s + i..=m - 1 - s + hi0],
            d2: &mut d2[i..=hi0],
            d1: &mut d1[i + 1..=hi0 + 1],
        };
        (before, up) = if C == 1 {
            // (s, i) takes entry 2i + r - s, (s + 1, i) the one before.
            let terms = times[2 * i + r - s - 1..].chunks_exact(2);
            sweep.run::<C, CHECK>(terms.map(|t| (t[1], t[0])), before, up, y1, &mut mins)
        } else {
            sweep.run::<C, CHECK>(std::iter::repeat((0.0, 0.0)), before, up, y1, &mut mins)
        };
    }
    d2[hi0 + 1] = A(before);
    if hi1 > hi0 {
        // (s, hi0 + 1) is outside the band.
        let i = hi0 + 1;
        let v = cell::<C>(a[i], y(s + 1, i), time(s + 1, i), &up, &before, &INF);
        keep::<CHECK>(&mut mins[1], &v);
        d1[i + 1] = A(v);
    }
    d2[lo0] = A::INF;
    d2[hi0 + 2] = A::INF;
    d1[lo1] = A::INF;
    d1[hi1 + 2] = A::INF;
    mins
}
