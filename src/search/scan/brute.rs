//! Brute force (SPEC §8's reference): every candidate's full distance, `WIDE` candidates at a
//! time through the wide cDTW kernel (one candidate per vector lane), on several threads.

use super::best::Best;
use super::setup::Setup;
use super::{Match, Outcome, ScanSink, Stage, thread_count};
use crate::search::dtw::{WIDE, cdtw_wide};
use crate::search::workers::on_workers;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Every candidate's full distance. Returns whether it was cancelled.
pub(super) fn brute_force(
    setup: &Setup<'_>,
    candidates: &[usize],
    best: &Best,
    outcomes: &mut [Outcome],
    cancel: &AtomicBool,
    sink: &dyn ScanSink,
) -> bool {
    let done = AtomicUsize::new(0);
    let chunks: Vec<&[usize]> = candidates.chunks(WIDE).collect();
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, f64)>> = Mutex::new(Vec::with_capacity(candidates.len()));
    let threads = thread_count(setup.options.threads).min(chunks.len());
    on_workers(threads, || {
        let mut local = Vec::new();
        loop {
            let at = next.fetch_add(1, Ordering::Relaxed);
            let Some(chunk) = chunks.get(at) else { break };
            if cancel.load(Ordering::Relaxed) {
                break;
            }
            let totals = chunk_distances(setup, chunk);
            for (&c, &d) in chunk.iter().zip(&totals) {
                best.offer(Match {
                    motion: c,
                    distance: d,
                    lower_bound: 0.0,
                });
                local.push((c, d));
            }
            let n = done.fetch_add(chunk.len(), Ordering::Relaxed) + chunk.len();
            sink.progress(n, candidates.len());
        }
        if let Ok(mut all) = results.lock() {
            all.extend(local);
        }
    });
    // Whatever no worker reached stays cancelled.
    for &c in candidates {
        if let Some(o) = outcomes.get_mut(c) {
            o.stage = Stage::Cancelled;
        }
    }
    for (c, d) in results.into_inner().unwrap_or_default() {
        if let Some(o) = outcomes.get_mut(c) {
            *o = Outcome {
                stage: Stage::Computed,
                lower_bound: 0.0,
                distance: Some(d),
            };
        }
    }
    cancel.load(Ordering::Relaxed)
}

/// The distances of up to `WIDE` candidates: independent cDTWs through [`cdtw_wide`] curve by
/// curve (a short last chunk fills its spare lanes with its first candidate, whose extra
/// results are dropped), dependent DTW one candidate at a time. [`cdtw_wide`] computes every
/// cell as the single-pair kernel does and the curves are summed in the same order, so the
/// totals do not depend on the kernel.
fn chunk_distances(setup: &Setup<'_>, chunk: &[usize]) -> [f64; WIDE] {
    let motions = &setup.index.motions;
    let mut totals = [0.0; WIDE];
    if setup.options.dependent || chunk.is_empty() {
        for (lane, &c) in chunk.iter().enumerate() {
            if let Some(d) = motions
                .get(c)
                .and_then(|f| setup.distance(c, f, f64::INFINITY, None))
            {
                totals[lane] = d;
            }
        }
        return totals;
    }
    for (curve, q) in setup.query.curves.iter().enumerate() {
        let w = setup.weight(curve);
        let lanes: [&[f64]; WIDE] = std::array::from_fn(|l| {
            chunk
                .get(l)
                .or(chunk.first())
                .and_then(|&c| motions.get(c))
                .and_then(|f| f.curves.get(curve))
                .map_or(&[][..], |cf| cf.values.as_slice())
        });
        let d = cdtw_wide(
            &q.values,
            lanes,
            setup.band,
            setup.options.cost,
            [f64::INFINITY; WIDE],
        );
        for (t, dk) in totals.iter_mut().zip(d) {
            *t += w * dk;
        }
    }
    totals
}
