//! cDTW of one curve against `WIDE` candidates at once (SPEC §3), the candidates in the lanes
//! of one vector: anti-diagonal by anti-diagonal, so no cell waits on another of its
//! anti-diagonal, and each cell is one vector of `WIDE` candidates' cells. The query's value
//! and the time term are the same in every lane (one broadcast each); the candidates are
//! stored transposed and reversed, so a cell's eight values are one contiguous load. Two
//! anti-diagonals go in one sweep ([`super::sweep`]; brute force at 1024 on the EPYC: 295 to
//! 200 ms a query at the paper cost, 293 to 150 at abs, against one anti-diagonal a sweep).
//! The paper cost's time term is read from a table (one broadcast load, not an
//! integer-to-float conversion).
//! Run-time dispatch (AVX-512, AVX2, SSE4.2, scalar) by `multiversion`; without AVX-512 the
//! sweep is [`super::sweep_avx2`]'s, chosen when the processor has AVX2.
//!
//! Every lane computes each cell with the expression of [`super::cdtw`]'s anti-diagonal
//! kernel (c + min(min(diag, up), left), the local cost alike), so a finished lane equals
//! [`super::cdtw`] bit for bit. Each lane abandons against its own threshold (SPEC §8's early
//! abandoning): once the smallest D(i, j) + tail on two consecutive anti-diagonals exceeds it,
//! since every path crosses one of any two consecutive anti-diagonals and costs are never
//! negative. The kernel stops as soon as every lane has finished or abandoned.

use super::aligned::{Lanes as A, Record};
use super::sweep::{Floors, INF, avx2_unless, pair, time_table};
use super::{band_span, local};
use crate::search::params::CostMode;
use multiversion::target::target_cfg_f;

/// Lanes of the wide kernel: one AVX-512 vector of f64.
pub const WIDE: usize = 8;

type V = super::sweep::V;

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
        // Every cost: the AVX2 sweep reads the table's pairs (using them when C = 1).
        time_table(r, times);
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
    let avx2 = avx2_unless(target_cfg_f!(target_feature = "avx512f"));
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
        let mins = match avx2 {
            Some(avx2) => avx2.pair::<C, A, f64, 2>(
                checking,
                a,
                rev,
                times,
                (s, r),
                Floors::default(),
                d2,
                d1,
            ),
            None => pair::<C, A, f64>(checking, a, rev, times, (s, r), Floors::default(), d2, d1),
        }
        .map(|v| v.0);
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
