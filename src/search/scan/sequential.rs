//! The paper's sequential scan (SPEC §7, §8): one thread, library order, as the paper ran it;
//! each candidate's LB_Keogh_Lowe in the paper's form against the best so far, then a full
//! cDTW. The paper's bound is not a lower bound, so this scan can drop true answers: its
//! results are labelled approximate.

use super::best::Best;
use super::setup::Setup;
use super::{Match, Outcome, ScanSink, Stage};
use crate::search::bounds::lb_keogh_lowe_paper;
use crate::search::dtw::cdtw;
use crate::search::index::MotionFeatures;
use std::sync::atomic::{AtomicBool, Ordering};

/// Runs the sequential scan; returns whether it was cancelled.
pub(super) fn sequential_scan(
    setup: &Setup<'_>,
    candidates: &[usize],
    best: &Best,
    outcomes: &mut [Outcome],
    cancel: &AtomicBool,
    sink: &dyn ScanSink,
) -> bool {
    for (n, &c) in candidates.iter().enumerate() {
        let Some(candidate) = setup.index.motions.get(c) else {
            continue;
        };
        if cancel.load(Ordering::Relaxed) {
            for &rest in &candidates[n..] {
                if let Some(o) = outcomes.get_mut(rest) {
                    o.stage = Stage::Cancelled;
                }
            }
            return true;
        }
        let bound: f64 = candidate
            .curves
            .iter()
            .zip(&setup.query.curves)
            .zip(&setup.weights)
            .map(|((cf, qf), w)| w * lb_keogh_lowe_paper(&cf.lowe, &qf.lowe))
            .sum();
        let outcome = if setup.prunes(bound, best.threshold()) {
            Outcome {
                stage: Stage::PrunedByBound,
                lower_bound: bound,
                distance: None,
            }
        } else {
            let d = full_distance(setup, c, candidate);
            best.offer(Match {
                motion: c,
                distance: d,
                lower_bound: bound,
            });
            Outcome {
                stage: Stage::Computed,
                lower_bound: bound,
                distance: Some(d),
            }
        };
        if let Some(o) = outcomes.get_mut(c) {
            *o = outcome;
        }
        sink.progress(n + 1, candidates.len());
    }
    false
}

/// The motion distance without early abandoning, as the paper computed it.
fn full_distance(setup: &Setup<'_>, c: usize, candidate: &MotionFeatures) -> f64 {
    if setup.options.dependent {
        return setup
            .distance(c, candidate, f64::INFINITY, None)
            .unwrap_or(f64::INFINITY);
    }
    candidate
        .curves
        .iter()
        .zip(&setup.query.curves)
        .zip(&setup.weights)
        .map(|((cf, qf), w)| {
            w * cdtw(
                &qf.values,
                &cf.values,
                setup.band,
                setup.options.cost,
                f64::INFINITY,
            )
        })
        .sum()
}
