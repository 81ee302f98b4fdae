//! Unit tests of the first-pass table and its bounds.

use super::*;
use crate::rng::SplitMix64;
use crate::search::bounds::{EnvelopeSteps, SegmentMeans, lb_keogh, lb_keogh_steps};
use crate::search::dtw::cdtw;
use crate::search::index::{CurveFeatures, SearchIndex};
use crate::search::params::{BoundMode, CostMode, IndexParams};
use crate::search::scan::ScanOptions;

const COSTS: [CostMode; 3] = [CostMode::Paper, CostMode::Abs, CostMode::Squared];

fn walk(rng: &mut SplitMix64, m: usize, scale: f64, shift: f64) -> Vec<f64> {
    let mut x = shift;
    (0..m)
        .map(|_| {
            x += (rng.below(2001) as f64 / 1000.0 - 1.0) * scale;
            x
        })
        .collect()
}

/// An index of `n` motions of three curves, and a query, at magnitudes `scale` and `shift`.
fn index(seed: u64, m: usize, scale: f64, shift: f64) -> (SearchIndex, MotionFeatures) {
    let params = IndexParams {
        length: m,
        ..IndexParams::default()
    };
    let mut rng = SplitMix64::new(seed);
    let motion = |rng: &mut SplitMix64| MotionFeatures {
        curves: (0..3)
            .map(|_| CurveFeatures::new(walk(rng, m, scale, shift), &params))
            .collect(),
    };
    let query = motion(&mut rng);
    let motions = (0..40).map(|_| motion(&mut rng)).collect();
    let names = vec!["a".into(), "b".into(), "c".into()];
    (SearchIndex::from_motions(params, names, motions), query)
}

/// Room for rounding, relative to the larger side.
fn below(bound: f64, of: f64) -> bool {
    bound <= of + 1e-9 * of.abs().max(1.0)
}

#[test]
fn the_tables_bounds_stay_below_exact_lb_keogh() {
    for (seed, m, scale, shift) in [(1, 64, 3.0, 0.0), (2, 37, 1e-6, 5e6), (3, 100, 1e5, -1e3)] {
        let (index, query) = index(seed, m, scale, shift);
        let pass = index.first_pass();
        assert!(pass.step > 0.0);
        for c in 0..index.len() {
            for (k, (q, cf)) in query
                .curves
                .iter()
                .zip(&index.motions[c].curves)
                .enumerate()
            {
                let at = c * pass.curves + k;
                assert_eq!(pass.ends[2 * at], cf.values[0]);
                assert_eq!(pass.ends[2 * at + 1], cf.values[m - 1]);
                for cost in COSTS {
                    let on_query = lb_keogh(&q.envelope, &cf.values, cost, f64::INFINITY);
                    let on_candidate = lb_keogh(&cf.envelope, &q.values, cost, f64::INFINITY);
                    let steps = EnvelopeSteps::new(&q.envelope, pass.origin, pass.step);
                    let values = &pass.values[at * m..(at + 1) * m];
                    let from_steps = lb_keogh_steps(values, &steps, cost);
                    assert!(below(from_steps, on_query), "{from_steps} > {on_query}");
                    let parts = [
                        (SEGMENT, pass.segments, &pass.mean, &pass.upper, &pass.lower),
                        (
                            SUMMARY,
                            pass.summary_segments,
                            &pass.summary_mean,
                            &pass.summary_upper,
                            &pass.summary_lower,
                        ),
                    ];
                    for (width, n, mean, upper, lower) in parts {
                        let means = SegmentMeans::new(
                            &q.values,
                            &q.envelope,
                            width,
                            pass.origin,
                            pass.step,
                        );
                        let span = at * n..(at + 1) * n;
                        let b = lb_segment_means(
                            &means,
                            &mean[span.clone()],
                            &upper[span.clone()],
                            &lower[span],
                            cost,
                        );
                        assert!(
                            below(b, on_query.max(on_candidate)),
                            "{cost:?} width {width}: {b}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn the_first_pass_bounds_stay_below_each_curves_cdtw_and_stop_early() {
    let (index, query) = index(4, 48, 5.0, 0.0);
    for cost in COSTS {
        for bound in [BoundMode::Cascade, BoundMode::Kim] {
            let options = ScanOptions {
                bound,
                cost,
                ..ScanOptions::default()
            };
            let setup = Setup::new(&index, &query, &options, vec![1.0; 3]);
            let pass = index.first_pass();
            for c in 0..index.len() {
                let mut full = vec![0.0; 3];
                setup.first_pass_bounds(pass, c, &mut full, f64::INFINITY);
                for (k, b) in full.iter().enumerate() {
                    let d = cdtw(
                        &query.curves[k].values,
                        &index.motions[c].curves[k].values,
                        index.params.band(),
                        cost,
                        f64::INFINITY,
                    );
                    assert!(below(*b, d), "{bound:?} {cost:?}: {b} > {d}");
                }
                let total: f64 = full.iter().sum();
                let mut partial = vec![0.0; 3];
                setup.first_pass_bounds(pass, c, &mut partial, total / 2.0);
                assert!(partial.iter().zip(&full).all(|(p, f)| p <= f));
                assert!(
                    partial.iter().sum::<f64>() >= total / 2.0,
                    "stops only once it prunes"
                );
            }
        }
    }
}

#[test]
fn values_that_do_not_fit_keep_only_lb_kims_ends() {
    let (index, _) = index(5, 16, 1.0, 0.0);
    let mut motions = index.motions.to_vec();
    motions[3].curves[1].values[4] = f64::INFINITY;
    let index = SearchIndex::from_motions(index.params, index.curve_names.clone(), motions);
    let pass = index.first_pass();
    assert_eq!(pass.step, 0.0);
    assert_eq!(
        pass.ends[2 * 3 * 3 + 2],
        index.motions[3].curves[1].values[0]
    );
    assert!(pass.upper.iter().all(|&u| u == u16::MAX) && pass.lower.iter().all(|&l| l == 0));
}

#[test]
fn the_tails_from_the_visit_bounds_terms_equal_the_tails_computed_afresh() {
    let (index, query) = index(4, 48, 5.0, 0.0);
    let options = ScanOptions::default();
    assert!(
        options.cost.time_weight() > 0.0,
        "the time-aware bound runs"
    );
    let setup = Setup::new(&index, &query, &options, vec![1.0; 3]);
    let mut kept = crate::search::scan::setup::VisitTerms::default();
    for c in 0..index.len() {
        let candidate = &index.motions[c];
        let mut own = vec![0.0; 3];
        assert!(setup.tighten(c, candidate, &mut own, f64::INFINITY, &mut kept));
        assert!(
            (0..3).all(|k| kept.of(k).is_some()),
            "every curve's terms kept"
        );
        assert_eq!(
            setup.tails(c, candidate, Some(&kept)),
            setup.tails(c, candidate, None)
        );
    }
}

#[test]
fn the_diagonal_cost_is_the_diagonal_paths_sum_and_bounds_the_distance_from_above() {
    let (index, query) = index(5, 45, 3.0, 1.0);
    for cost in COSTS {
        let options = ScanOptions {
            cost,
            ..ScanOptions::default()
        };
        let setup = Setup::new(&index, &query, &options, vec![1.0, 0.5, 2.0]);
        for candidate in index.motions.iter() {
            let mut naive = 0.0;
            let mut distance = 0.0;
            for (k, w) in [1.0, 0.5, 2.0].into_iter().enumerate() {
                let (q, c) = (&query.curves[k].values, &candidate.curves[k].values);
                let sum: f64 = q.iter().zip(c).map(|(x, y)| cost.value_cost(x - y)).sum();
                naive += w * sum;
                distance += w * cdtw(q, c, index.params.band(), cost, f64::INFINITY);
            }
            let upper = setup.diagonal_cost(candidate);
            assert!(
                (upper - naive).abs() <= 1e-6 * naive.max(1.0),
                "{cost:?}: {upper} vs {naive}"
            );
            assert!(upper >= distance, "{cost:?}: {upper} < {distance}");
        }
    }
}

#[test]
fn the_rough_diagonals_are_the_diagonal_costs_within_a_step_a_sample() {
    let (index, outside) = index(8, 45, 3.0, -20.0);
    let weights = [1.0, 0.5, 2.0];
    let pass = index.first_pass();
    let candidates: Vec<usize> = (0..index.len()).collect();
    let slots = [0, 7, 3, 39];
    // A query from outside the index, and one of its motions (its values read from the table).
    for (query, exclude) in [(&outside, vec![]), (&index.motions[5], vec![5])] {
        let options = ScanOptions {
            exclude,
            ..ScanOptions::default()
        };
        let setup = Setup::new(&index, query, &options, weights.to_vec());
        let rough = setup
            .rough_diagonals(pass, &candidates, &slots)
            .unwrap_or_default();
        assert_eq!(rough.len(), slots.len());
        // Each sample's |q - c| in steps is off by less than a step (both rounded down).
        let room = weights.iter().sum::<f64>() * 45.0 * pass.step;
        for (&slot, r) in slots.iter().zip(rough) {
            let exact = setup.diagonal_cost(&index.motions[slot]);
            assert!((r - exact).abs() <= room, "{slot}: {r} vs {exact}");
            assert!(exact > 100.0 * room, "{slot}: a test that could not tell");
        }
    }
}

#[test]
fn the_time_aware_bound_in_steps_stays_below_the_f64_one_row_by_row_within_a_step() {
    use crate::search::bounds::{LevelSteps, TimeLevels};
    let cost = CostMode::Paper;
    for (seed, scale, shift) in [(11, 5.0, 0.0), (12, 3.0, -20.0), (13, 40.0, 900.0)] {
        let (index, query) = index(seed, 70, scale, shift);
        let pass = index.first_pass();
        assert!(pass.step > 0.0);
        let (m, r) = (index.params.length, index.params.band());
        let (mut exact_rows, mut step_rows) = (Vec::new(), Vec::new());
        let mut loss = 0.0f64;
        for (k, q) in query.curves.iter().enumerate() {
            let levels = TimeLevels::new(&q.values, r, cost);
            let steps = LevelSteps::new(&q.values, r, cost, pass.origin, pass.step);
            let Some(steps) = steps else {
                panic!("finite curves with steps have levels in steps");
            };
            for c in 0..index.len() {
                let at = (c * 3 + k) * m;
                let exact = levels.bound(&index.motions[c].curves[k].values, cost, &mut exact_rows);
                let below = steps.bound(&pass.values[at..at + m], &mut step_rows);
                assert!(below <= exact, "{seed} {k} {c}: {below} > {exact}");
                for (i, (&s, &e)) in step_rows.iter().zip(&exact_rows).enumerate() {
                    // Below the exact row term, by at most about a step.
                    assert!(s <= e, "{seed} {k} {c} row {i}: {s} > {e}");
                    assert!(
                        e - s <= 1.1 * pass.step + 1e-6 * e,
                        "{seed} {k} {c} row {i}"
                    );
                }
                loss = loss.max(exact - below);
            }
        }
        assert!(loss > 0.0, "{seed}: the rounding costs something");
    }
    // A query far past the table's steps: finite, and below the f64 bound of the values the
    // steps stand for.
    let step = 1.0 / 1024.0;
    let far = [1e30; 10];
    let Some(steps) = LevelSteps::new(&far, 2, cost, 0.0, step) else {
        panic!("a finite far query has levels in steps");
    };
    let stored: Vec<u16> = (0..10).map(|i| i * 100).collect();
    let values: Vec<f64> = stored.iter().map(|&t| f64::from(t) * step).collect();
    let exact = TimeLevels::new(&far, 2, cost).bound(&values, cost, &mut Vec::new());
    let b = steps.bound(&stored, &mut Vec::new());
    assert!(
        b.is_finite() && b > 0.0 && b <= exact,
        "{b} against {exact}"
    );
    // Without the paper's cost, or without steps, there are none.
    let q = [1.0, 2.0, 3.0];
    assert!(LevelSteps::new(&q, 1, CostMode::Abs, 0.0, 0.25).is_none());
    assert!(LevelSteps::new(&q, 1, cost, 0.0, 0.0).is_none());
    assert!(LevelSteps::new(&q, 1, cost, 0.0, f64::MIN_POSITIVE / 4.0).is_none());
    assert!(LevelSteps::new(&[1.0, f64::NAN], 1, cost, 0.0, 0.25).is_none());
}
