//! The weighted sum of independent cDTWs advanced in lockstep with early abandoning on the
//! sum (SPEC §3, §8): the exact scans' single-candidate cDTW. The first curves go in groups,
//! in the lanes of a record ([`super::groups`]: eight, or twelve with the AVX2 kernel, so the
//! ten bone-angle curves take one sweep), the rest one by one. (Groups were kept
//! to radii whose three rolling anti-diagonals stayed in the first-level cache, which at
//! length 1024 left all ten curves alone; with two anti-diagonals a sweep in two buffers the
//! groups won there too: clip set 1024, knn 30 queries on one thread on the EPYC, paper 2.50
//! to 1.76 ms, abs 2.66 to 1.92 ms.)

use super::aligned::{Lanes, Lanes12, Record};
use super::groups::Group;
use super::sweep::{Avx2, avx2_unless, time_table};
use super::{BandTerms, PAD, Pair, band_span, cdtw, diagonal_cells, fmin, local, tailed_min};
use crate::search::params::CostMode;
use multiversion::target::target_cfg_f;

/// The weighted sum of independent cDTWs over several curve pairs, all advanced anti-diagonal
/// by anti-diagonal in lockstep, abandoning (None) once the sum of the curves' partial lower
/// bounds passes `abandon_above` (checked every [`CHECK_EVERY`] anti-diagonals). Curve k's
/// partial bound after anti-diagonal s is the smaller of anti-diagonals s - 1 and s's min of
/// D(i,j) + max(rows[i+1], cols[j+1]), since its path crosses one of them. Abandoning on the
/// sum, rather than curve after curve, stops a candidate as soon as its total is known to lose.
/// Cells are computed as [`cdtw`] does, and the curves summed in order: a completed result
/// equals the sum of [`cdtw`]s.
pub fn cdtw_sum(pairs: &[Pair<'_>], r: usize, cost: CostMode, abandon_above: f64) -> Option<f64> {
    match cost {
        CostMode::Paper => lockstep::<1>(pairs, r, abandon_above),
        CostMode::Abs => lockstep::<0>(pairs, r, abandon_above),
        CostMode::Squared => lockstep::<2>(pairs, r, abandon_above),
    }
}

/// [`lockstep`] advances each curve this many anti-diagonals at a time and checks the partial
/// bounds at the end of each such slice.
const CHECK_EVERY: usize = 16;

/// [`lockstep`]'s curves take turns at every anti-diagonal while their rolling anti-diagonals
/// and curves' stretches take at most this many bytes.
const INTERLEAVE_BYTES: usize = 32 * 1024;

/// The state of one curve pair in [`lockstep`].
struct Lane<'a> {
    /// The first curve and the padding of [`diagonal_cells`].
    a: Vec<f64>,
    rev: Vec<f64>,
    rows: &'a [f64],
    cols_rev: Vec<f64>,
    weight: f64,
    d2: Vec<f64>,
    d1: Vec<f64>,
    d0: Vec<f64>,
    previous_bound: f64,
}

impl<'a> Lane<'a> {
    /// The lane of `pair`, both curves at least `m` long (tails of m + 1 entries when
    /// `checking`).
    fn new<const C: u8>(&(a, b, weight, tails): &Pair<'a>, m: usize, checking: bool) -> Self {
        let mut lane = Lane {
            a: a[..m].iter().copied().chain([0.0; PAD]).collect(),
            rev: b[..m]
                .iter()
                .rev()
                .copied()
                .chain([f64::INFINITY; PAD])
                .collect(),
            rows: tails.rows,
            cols_rev: match tails.cols.get(..=m) {
                Some(cols) if checking => cols.iter().rev().copied().collect(),
                _ => Vec::new(),
            },
            weight,
            d2: vec![f64::INFINITY; m + 2 + PAD],
            d1: vec![f64::INFINITY; m + 2 + PAD],
            d0: vec![f64::INFINITY; m + 2 + PAD],
            previous_bound: 0.0,
        };
        lane.d1[1] = local::<C>(a[0] - b[0], 0.0);
        if checking {
            lane.previous_bound = lane.d1[1] + tails.rows[1].max(tails.cols[1]);
        }
        lane
    }
}

/// [`cdtw_sum`] for shapes [`lockstep`] does not take: the weighted sum of [`cdtw`]s.
fn curve_by_curve<const C: u8>(pairs: &[Pair<'_>], r: usize, abandon_above: f64) -> Option<f64> {
    let cost = match C {
        1 => CostMode::Paper,
        2 => CostMode::Squared,
        _ => CostMode::Abs,
    };
    let mut total = 0.0;
    for (a, b, w, _) in pairs {
        total += w * cdtw(a, b, r, cost, f64::INFINITY);
    }
    (total <= abandon_above).then_some(total)
}

#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx2+avx+fma", "x86_64+avx2+avx"))]
fn lockstep<const C: u8>(pairs: &[Pair<'_>], r: usize, abandon_above: f64) -> Option<f64> {
    let Some(shape) = shape(pairs, r, abandon_above) else {
        return curve_by_curve::<C>(pairs, r, abandon_above);
    };
    // With AVX2 (and no AVX-512) groups of twelve in three vectors, else of eight.
    match avx2_unless(target_cfg_f!(target_feature = "avx512f")) {
        Some(avx2) => in_lockstep::<C, Lanes12, 3>(pairs, shape, abandon_above, Some(avx2)),
        None => in_lockstep::<C, Lanes, 2>(pairs, shape, abandon_above, None),
    }
}

/// The length and radius [`in_lockstep`] takes `pairs` at (the shortest curve's length and
/// the radius below it), or None for the shapes it does not take: no length, no radius, or
/// (with a threshold) tails shorter than m + 1. Without a threshold nothing abandons, and no
/// tails are needed.
#[inline(always)]
fn shape(pairs: &[Pair<'_>], r: usize, abandon_above: f64) -> Option<(usize, usize)> {
    let m = pairs
        .iter()
        .map(|(a, b, _, _)| a.len().min(b.len()))
        .min()
        .unwrap_or(0);
    if m == 0 || r == 0 || abandon_above.is_finite() && !pairs.iter().all(|p| tailed(p, m)) {
        return None;
    }
    Some((m, r.min(m - 1)))
}

/// Whether [`in_lockstep`]'s groups prune: every pair has its tails (m + 1 entries; checking
/// needs them too) and some pair a budget to prune by.
#[inline(always)]
fn prunes(pairs: &[Pair<'_>], m: usize) -> bool {
    pairs.iter().all(|p| tailed(p, m)) && pairs.iter().any(|(_, _, _, t)| t.budget.is_finite())
}

/// Whether `pair` has tails of m + 1 entries.
#[inline(always)]
fn tailed((_, _, _, t): &Pair<'_>, m: usize) -> bool {
    t.rows.len() > m && t.cols.len() > m
}

/// [`cdtw_sum`] through each of [`in_lockstep`]'s record types and sweeps, for the tests: groups
/// of eight and of twelve, with the lane code and (where the processor has it) the AVX2
/// kernel, whatever path this processor's dispatch would take.
#[cfg(test)]
pub(super) fn cdtw_sum_every_path(
    pairs: &[Pair<'_>],
    r: usize,
    cost: CostMode,
    abandon_above: f64,
) -> Vec<Option<f64>> {
    fn run<const C: u8>(pairs: &[Pair<'_>], r: usize, abandon_above: f64) -> Vec<Option<f64>> {
        let Some(shape) = shape(pairs, r, abandon_above) else {
            return vec![curve_by_curve::<C>(pairs, r, abandon_above)];
        };
        let mut out = vec![
            in_lockstep::<C, Lanes, 2>(pairs, shape, abandon_above, None),
            in_lockstep::<C, Lanes12, 3>(pairs, shape, abandon_above, None),
        ];
        if let Some(avx2) = Avx2::detect() {
            out.push(in_lockstep::<C, Lanes, 2>(
                pairs,
                shape,
                abandon_above,
                Some(avx2),
            ));
            out.push(in_lockstep::<C, Lanes12, 3>(
                pairs,
                shape,
                abandon_above,
                Some(avx2),
            ));
        }
        out
    }
    match cost {
        CostMode::Paper => run::<1>(pairs, r, abandon_above),
        CostMode::Abs => run::<0>(pairs, r, abandon_above),
        CostMode::Squared => run::<2>(pairs, r, abandon_above),
    }
}

/// [`lockstep`]'s work on curves of length `m` (at least 2) with radius `r` (below m): the
/// first curves in groups of `R::LANES` (with `avx2`, `N` vectors a record), the rest one by
/// one.
#[inline(always)]
fn in_lockstep<const C: u8, R: Record, const N: usize>(
    pairs: &[Pair<'_>],
    (m, r): (usize, usize),
    abandon_above: f64,
    avx2: Option<Avx2>,
) -> Option<f64> {
    let checking = abandon_above.is_finite();
    let pruning = prunes(pairs, m);
    // Partial bounds and the final sum round differently: never abandon on rounding alone.
    let abandon_bound = abandon_above + 1e-9 * abandon_above.abs().max(1.0);
    let terms = BandTerms::new::<C>(r);
    let mut times = Vec::new();
    time_table(r, &mut times);
    // A group takes the first curves when it would fill at least two thirds of its lanes (ten
    // curves of twelve); the rest go one by one.
    let grouped = if pairs.len() % R::LANES * 3 >= 2 * R::LANES {
        pairs.len()
    } else {
        pairs.len() / R::LANES * R::LANES
    };
    let (in_groups, alone) = pairs.split_at(grouped);
    let mut groups: Vec<Group<R>> = in_groups
        .chunks(R::LANES)
        .map(|chunk| Group::new::<C>(chunk, m, checking, pruning))
        .collect();
    let mut lanes: Vec<Lane<'_>> = alone
        .iter()
        .map(|pair| Lane::new::<C>(pair, m, checking))
        .collect();
    // The anti-diagonals go in slices of CHECK_EVERY: each curve's partial bound is taken on a
    // slice's last two, and the candidate abandons once their weighted sum passes the
    // threshold (at most a slice later than on every anti-diagonal, with the tails' minima
    // computed on two anti-diagonals in a slice). Within a slice the curves take turns
    // anti-diagonal by anti-diagonal while all their rolling anti-diagonals fit in the
    // first-level cache (an anti-diagonal then reads the one before from the cache, where
    // reading it right after its stores, shifted by a cell, waits on them); past that (ten
    // curves' at length 1024) each curve advances the whole slice in turn.
    let last = 2 * (m - 1);
    let bytes = lanes.len() * (r + 1 + PAD) * 5 * std::mem::size_of::<f64>();
    let interleave = bytes <= INTERLEAVE_BYTES;
    // Slices start at odd anti-diagonals and end at even ones (CHECK_EVERY and the last, 2(m -
    // 1), are even), so the groups take them two at a time.
    let mut start = 1;
    while start <= last {
        let end = if checking {
            (start + CHECK_EVERY - 1).min(last)
        } else {
            last
        };
        let mut total_bound = 0.0;
        let step = (checking, avx2);
        if interleave {
            for s in (start..end).step_by(2) {
                // The groups' two anti-diagonals between two of a curve's: the curve's reads
                // find its last stores done.
                for lane in lanes.iter_mut() {
                    total_bound += advance::<C>(lane, &terms, (m, r), s, end, checking);
                }
                for group in groups.iter_mut() {
                    total_bound += group.pair_step::<C, N>((m, r), &times, (s, end), step);
                }
                for lane in lanes.iter_mut() {
                    total_bound += advance::<C>(lane, &terms, (m, r), s + 1, end, checking);
                }
            }
        } else {
            for group in groups.iter_mut() {
                for s in (start..end).step_by(2) {
                    total_bound += group.pair_step::<C, N>((m, r), &times, (s, end), step);
                }
            }
            for lane in lanes.iter_mut() {
                for s in start..=end {
                    total_bound += advance::<C>(lane, &terms, (m, r), s, end, checking);
                }
            }
        }
        if total_bound > abandon_bound {
            return None;
        }
        if pruning {
            groups
                .iter_mut()
                .for_each(|g| g.share_threshold(abandon_bound, total_bound));
        }
        start = end + 1;
    }
    let total = total(&groups, &lanes, m);
    (total <= abandon_above).then_some(total)
}

/// The weighted sum of the finished curves' distances, in order.
#[inline(always)]
fn total<R: Record>(groups: &[Group<R>], lanes: &[Lane<'_>], m: usize) -> f64 {
    let mut total = 0.0;
    for group in groups {
        let d = group.distances(m);
        // A lane without a pair, or of weight 0, adds nothing (pruning may have left it
        // infinite).
        for l in 0..R::LANES {
            if group.weights[l] != 0.0 {
                total += group.weights[l] * d[l];
            }
        }
    }
    for lane in lanes {
        total += lane.weight * lane.d1[m];
    }
    total
}

/// One curve's anti-diagonal `s` of a slice ending at `end`; returns its weighted partial
/// bound at the slice's end when `checking` (0 otherwise and before the end).
#[inline(always)]
fn advance<const C: u8>(
    lane: &mut Lane<'_>,
    terms: &BandTerms,
    (m, r): (usize, usize),
    s: usize,
    end: usize,
    checking: bool,
) -> f64 {
    let Lane {
        a,
        rev,
        rows,
        cols_rev,
        weight,
        d2,
        d1,
        d0,
        previous_bound,
    } = lane;
    let (lo, hi) = band_span(s, m, r);
    let n = hi + 1 - lo;
    diagonal_cells::<C>((a, rev, m), terms, s, lo, n, d2, d1, d0);
    let mut weighted = 0.0;
    if checking && s + 1 >= end {
        let bound = tailed_min(&d0[lo + 1..lo + 1 + n], rows, cols_rev, m, s, lo);
        if s == end {
            weighted = *weight * fmin(bound, *previous_bound);
        }
        *previous_bound = bound;
    }
    d0[lo] = f64::INFINITY;
    d0[hi + 2] = f64::INFINITY;
    std::mem::swap(d2, d1);
    std::mem::swap(d1, d0);
    weighted
}
