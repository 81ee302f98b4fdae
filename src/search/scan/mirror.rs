//! The scan with mirror invariance (`--mirror`, beyond the paper): each candidate at the
//! smaller of its distances to the query and to the query's mirror image
//! (`curve::mirror::mirrored`), exact when both scans are.
//!
//! Why two ordinary scans suffice: let c be among the true k nearest by d(c) = min(d₁(c), d₂(c))
//! and say d(c) = d₁(c). Every candidate c' with d₁(c') < d₁(c) has d(c') ≤ d₁(c') < d(c), so it
//! ranks before c by d; there are fewer than k of them, so c is among the k nearest by d₁ (ties
//! aside). The k nearest by d are therefore among the union of the two scans' k nearest, each
//! at its smaller distance. A range query is the same with "within delta" for "among the k
//! nearest".

use super::{Match, QueryKind, ScanOptions, ScanResult, ScanSink, Stage, scan};
use crate::search::index::{MotionFeatures, SearchIndex};
use crate::search::params::SearchError;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// A mirror-invariant scan's answer: the matches, and per match whether the mirror image of the
/// query was the nearer.
#[derive(Debug, Clone, PartialEq)]
pub struct MirroredResult {
    pub result: ScanResult,
    pub mirrored: Vec<bool>,
}

/// Scans for `query` and for `mirror` (the query's mirror image) and keeps each candidate at its
/// smaller distance. The statistics add up both scans' work.
pub fn scan_mirrored(
    index: &SearchIndex,
    query: &MotionFeatures,
    mirror: &MotionFeatures,
    options: &ScanOptions,
    cancel: &AtomicBool,
    sink: &dyn ScanSink,
) -> Result<MirroredResult, SearchError> {
    let started = Instant::now();
    let plain = scan(index, query, options, cancel, sink)?;
    let reflected = scan(index, mirror, options, cancel, sink)?;
    // Per motion: (distance, lower bound, from the mirror image).
    let mut best: Vec<Option<(Match, bool)>> = vec![None; index.len()];
    for (matches, from_mirror) in [(&plain.matches, false), (&reflected.matches, true)] {
        for m in matches {
            let slot = &mut best[m.motion];
            if slot.is_none_or(|(b, _)| m.distance < b.distance) {
                *slot = Some((*m, from_mirror));
            }
        }
    }
    let mut merged: Vec<(Match, bool)> = best.into_iter().flatten().collect();
    merged.sort_by(|(a, _), (b, _)| {
        a.distance
            .total_cmp(&b.distance)
            .then(a.motion.cmp(&b.motion))
    });
    if let QueryKind::Nearest(k) = options.kind {
        merged.truncate(k);
    }
    let mut stats = plain.stats;
    let other = reflected.stats;
    stats.full_dtw += other.full_dtw;
    stats.pruned_by_order += other.pruned_by_order;
    stats.pruned_by_bound += other.pruned_by_bound;
    stats.abandoned += other.abandoned;
    let comparisons = 2 * stats.motions;
    stats.pruning_power = if comparisons == 0 {
        0.0
    } else {
        (comparisons - stats.full_dtw.min(comparisons)) as f64 / comparisons as f64
    };
    stats.elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
    // Per motion, the outcome of the comparison that gave its smaller distance (or bound).
    let outcomes = plain
        .outcomes
        .iter()
        .zip(&reflected.outcomes)
        .map(|(a, b)| match (a.distance, b.distance) {
            (Some(x), Some(y)) if y < x => *b,
            (None, Some(_)) => *b,
            (None, None) if b.stage != Stage::Excluded && b.lower_bound < a.lower_bound => *b,
            _ => *a,
        })
        .collect();
    Ok(MirroredResult {
        mirrored: merged.iter().map(|(_, m)| *m).collect(),
        result: ScanResult {
            matches: merged.into_iter().map(|(m, _)| m).collect(),
            stats,
            outcomes,
            exact: plain.exact && reflected.exact,
            cancelled: plain.cancelled || reflected.cancelled,
        },
    })
}
