//! Unit tests of the cDTW kernels against their references, on seeded random walks.

use super::*;
use crate::curve::Envelope;
use crate::rng::SplitMix64;

const COSTS: [CostMode; 3] = [CostMode::Paper, CostMode::Abs, CostMode::Squared];

/// No tails and no budget: a pair that neither abandons nor prunes.
const NO_TAILS: Tails<'static> = Tails {
    rows: &[],
    cols: &[],
    budget: f64::INFINITY,
};

/// A random walk of `m` steps in [-1, 1] times `scale`.
fn walk(rng: &mut SplitMix64, m: usize, scale: f64) -> Vec<f64> {
    let mut x = 0.0;
    (0..m)
        .map(|_| {
            x += (rng.below(2001) as f64 / 1000.0 - 1.0) * scale;
            x
        })
        .collect()
}

/// Pairs of walks of lengths 1..40.
fn pairs(seed: u64) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut rng = SplitMix64::new(seed);
    (0..40)
        .map(|i| {
            let m = 1 + i;
            (walk(&mut rng, m, 3.0), walk(&mut rng, m, 3.0))
        })
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn band_zero_is_the_pointwise_sum_of_costs() {
    for (a, b) in pairs(1) {
        for cost in COSTS {
            let sum: f64 = a.iter().zip(&b).map(|(x, y)| cost.value_cost(x - y)).sum();
            let d = cdtw(&a, &b, 0, cost, f64::INFINITY);
            assert!(close(d, sum), "{cost:?} m={}: {d} vs {sum}", a.len());
        }
    }
}

#[test]
fn a_band_covering_everything_is_full_dtw() {
    for (a, b) in pairs(2) {
        for cost in COSTS {
            let full = naive_dtw(&a, &b, cost);
            for r in [a.len().saturating_sub(1), a.len() + 5] {
                let d = cdtw(&a, &b, r, cost, f64::INFINITY);
                assert!(
                    close(d, full),
                    "{cost:?} m={} r={r}: {d} vs {full}",
                    a.len()
                );
            }
        }
    }
}

#[test]
fn the_anti_diagonal_kernel_matches_the_row_recurrence_and_the_path() {
    for (a, b) in pairs(3) {
        for cost in COSTS {
            for r in [0, 1, 3, a.len() / 4] {
                let d = cdtw(&a, &b, r, cost, f64::INFINITY);
                assert_eq!(d, cdtw_rows(&a, &b, r, cost, f64::INFINITY));
                let path = warping_path(&a, &b, r, cost);
                assert!(close(d, path.distance), "{d} vs {}", path.distance);
                assert_eq!(path.cells.first(), Some(&(0, 0)));
                assert_eq!(path.cells.last(), Some(&(a.len() - 1, a.len() - 1)));
                for w in path.cells.windows(2) {
                    let ((i0, j0), (i1, j1)) = (w[0], w[1]);
                    assert!(i1 - i0 <= 1 && j1 - j0 <= 1 && (i1, j1) != (i0, j0));
                    assert!(i1.abs_diff(j1) <= r);
                }
            }
        }
    }
}

#[test]
fn constrained_dtw_never_exceeds_the_diagonal_and_never_falls_below_full_dtw() {
    for (a, b) in pairs(4) {
        for cost in COSTS {
            let diagonal = cdtw(&a, &b, 0, cost, f64::INFINITY);
            let full = naive_dtw(&a, &b, cost);
            let mut previous = diagonal;
            for r in 1..a.len() {
                let d = cdtw(&a, &b, r, cost, f64::INFINITY);
                assert!(d <= previous + 1e-9, "a wider band never costs more");
                assert!(d >= full - 1e-9);
                previous = d;
            }
        }
    }
}

#[test]
fn early_abandoning_returns_the_exact_value_or_gives_up_above_the_threshold() {
    let mut abandoned = 0;
    for (a, b) in pairs(5) {
        for cost in COSTS {
            let r = a.len() / 5;
            let exact = cdtw(&a, &b, r, cost, f64::INFINITY);
            for fraction in [0.3, 0.5, 0.9, 1.0, 1.5] {
                let threshold = exact * fraction;
                let d = cdtw(&a, &b, r, cost, threshold);
                if d.is_infinite() {
                    abandoned += 1;
                    assert!(exact > threshold, "abandoned at {threshold} below {exact}");
                } else {
                    assert_eq!(d, exact);
                }
                if fraction >= 1.0 {
                    assert_eq!(d, exact, "never abandons at or above the distance");
                }
            }
        }
    }
    assert!(
        abandoned > 50,
        "the thresholds below the distance abandon: {abandoned}"
    );
}

/// Suffix sums of the LB_Keogh terms of `v` against `envelope` (m + 1 entries).
fn keogh_suffix(v: &[f64], envelope: &Envelope, cost: CostMode) -> Vec<f64> {
    let mut out = vec![0.0; v.len() + 1];
    for i in (0..v.len()).rev() {
        let x = v[i];
        let d = (x - envelope.upper[i]).max(0.0) + (envelope.lower[i] - x).max(0.0);
        out[i] = out[i + 1] + cost.value_cost(d);
    }
    out
}

/// Every record type and sweep of [`cdtw_sum`], whichever this processor's dispatch takes, sums
/// `pairs` to `exact` without a threshold and at it, and abandons at half of it.
fn every_path_sums_to(pairs: &[Pair<'_>], r: usize, cost: CostMode, exact: f64, at: &str) {
    let every = |limit: f64| lockstep::cdtw_sum_every_path(pairs, r, cost, limit);
    for got in every(f64::INFINITY) {
        assert_eq!(got, Some(exact), "{at}");
    }
    for got in every(exact) {
        assert_eq!(got, Some(exact), "{at}, at the threshold");
    }
    for got in every(exact * 0.5) {
        assert_eq!(got, None, "{at}, half the threshold");
    }
}

#[test]
fn the_lockstep_sum_is_the_sum_of_cdtws_or_abandons_above_the_threshold() {
    let mut rng = SplitMix64::new(6);
    let mut abandoned = 0;
    for round in 0..30 {
        let m = 8 + round;
        let r = 1 + m / 6;
        // Curves one by one; ten (a group of eight and two alone, or one group of twelve);
        // seventeen (two groups and one, or a group of twelve and five alone); seven (a group
        // of eight with a lane to spare, or seven alone).
        let count = [3, 10, 17, 7][round % 4];
        let curves: Vec<(Vec<f64>, Vec<f64>)> = (0..count)
            .map(|_| (walk(&mut rng, m, 2.0), walk(&mut rng, m, 2.0)))
            .collect();
        for cost in COSTS {
            let tails: Vec<(Vec<f64>, Vec<f64>)> = curves
                .iter()
                .map(|(q, c)| {
                    let rows = keogh_suffix(q, &Envelope::new(c, r), cost);
                    let cols = keogh_suffix(c, &Envelope::new(q, r), cost);
                    (rows, cols)
                })
                .collect();
            // A weight of 0 too: its lane needs no distance (a group prunes it to anything).
            let weights: Vec<f64> = [1.0, 0.5, 2.0, 0.0]
                .into_iter()
                .cycle()
                .take(count)
                .collect();
            let alone: Vec<f64> = curves
                .iter()
                .map(|(q, c)| cdtw(q, c, r, cost, f64::INFINITY))
                .collect();
            let diagonal: Vec<f64> = curves
                .iter()
                .map(|(q, c)| q.iter().zip(c).map(|(x, y)| cost.value_cost(x - y)).sum())
                .collect();
            let with = |budgets: &[f64]| -> Vec<Pair<'_>> {
                curves
                    .iter()
                    .zip(&tails)
                    .zip(&weights)
                    .zip(budgets)
                    .map(|((((q, c), (rows, cols)), &w), &budget)| {
                        (q.as_slice(), c.as_slice(), w, Tails { rows, cols, budget })
                    })
                    .collect()
            };
            let pairs = with(&vec![f64::INFINITY; count]);
            let mut exact = 0.0;
            for (d, w) in alone.iter().zip(&weights) {
                exact += w * d;
            }
            assert_eq!(cdtw_sum(&pairs, r, cost, f64::INFINITY), Some(exact));
            // Without pruning, pruning by the diagonal paths' costs, and by the distances
            // themselves (the tightest budgets that hold them: every cell of an optimal path
            // must stay).
            for (budgets, name) in [
                (vec![f64::INFINITY; count], "no budget"),
                (diagonal.clone(), "diagonal budgets"),
                (alone.clone(), "exact budgets"),
            ] {
                let at = format!("{count} curves, m {m}, {cost:?}, {name}");
                every_path_sums_to(&with(&budgets), r, cost, exact, &at);
            }
            // Budgets that do not hold every distance prune cells some optimal path crosses:
            // the sum can only grow.
            let short: Vec<f64> = alone
                .iter()
                .map(|d| d * (0.2 + rng.below(100) as f64 / 100.0))
                .collect();
            for got in lockstep::cdtw_sum_every_path(&with(&short), r, cost, f64::INFINITY) {
                assert!(got.is_none_or(|d| d >= exact), "{got:?} below {exact}");
            }
            // Without a threshold it needs no tails.
            let untailed: Vec<_> = pairs
                .iter()
                .map(|&(q, c, w, _)| (q, c, w, NO_TAILS))
                .collect();
            assert_eq!(cdtw_sum(&untailed, r, cost, f64::INFINITY), Some(exact));
            assert_eq!(cdtw_sum(&pairs, r, cost, exact), Some(exact));
            for fraction in [0.5, 0.8, 0.99] {
                match cdtw_sum(&pairs, r, cost, exact * fraction) {
                    None => abandoned += 1,
                    Some(d) => panic!("{d} returned above the threshold {}", exact * fraction),
                }
            }
        }
    }
    assert!(abandoned > 0);
}

#[test]
fn the_lanes_kernel_matches_cdtw_lane_by_lane() {
    let mut rng = SplitMix64::new(7);
    for m in [1, 2, 9, 33] {
        let a = walk(&mut rng, m, 4.0);
        let others: Vec<Vec<f64>> = (0..LANES).map(|_| walk(&mut rng, m, 4.0)).collect();
        for cost in COSTS {
            for r in [0, 2, m] {
                let lanes = cdtw_lanes(&a, std::array::from_fn(|l| others[l].as_slice()), r, cost);
                for (lane, other) in lanes.iter().zip(&others) {
                    assert_eq!(*lane, cdtw(&a, other, r, cost, f64::INFINITY));
                }
            }
        }
    }
}

#[test]
fn dependent_dtw_of_one_curve_is_its_cdtw_and_of_several_at_least_their_sum() {
    for (a, b) in pairs(8) {
        for cost in COSTS {
            let r = a.len() / 3;
            let one = dependent_cdtw(&[&a], &[&b], &[1.0], r, cost, f64::INFINITY);
            assert!(close(one, cdtw(&a, &b, r, cost, f64::INFINITY)));
            // One shared path costs at least the two independent optima; with a time term
            // the shared path pays it once, so compare value costs only.
            if cost != CostMode::Paper {
                let two = dependent_cdtw(&[&a, &b], &[&b, &a], &[1.0, 1.0], r, cost, f64::INFINITY);
                let apart =
                    cdtw(&a, &b, r, cost, f64::INFINITY) + cdtw(&b, &a, r, cost, f64::INFINITY);
                assert!(two >= apart - 1e-9, "{two} < {apart}");
            }
        }
    }
}
