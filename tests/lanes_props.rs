//! Property tests of the wide cDTW kernel (SPEC §3, §8's early abandoning) against the
//! references: the row-wise recurrence for any band, the textbook DTW for a full band, with
//! abandoning thresholds drawn at random around the true distances.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

use mocurve::curve::Envelope;
use mocurve::search::CostMode;
use mocurve::search::bounds::TimeLevels;
use mocurve::search::dtw::{WIDE, cdtw, cdtw_rows, cdtw_wide, cdtw_wide_tails, naive_dtw};
use proptest::prelude::*;

fn cost_of(code: u8) -> CostMode {
    match code % 3 {
        0 => CostMode::Abs,
        1 => CostMode::Paper,
        _ => CostMode::Squared,
    }
}

fn close(x: f64, y: f64) -> bool {
    (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0)
}

/// A query and WIDE candidates of one length, a band radius, a cost and per-lane threshold
/// factors (a factor above 2 means no threshold).
fn case() -> impl Strategy<Value = (Vec<f64>, Vec<Vec<f64>>, usize, u8, Vec<f64>)> {
    (1usize..48).prop_flat_map(|m| {
        (
            prop::collection::vec(-90.0f64..90.0, m),
            prop::collection::vec(prop::collection::vec(-90.0f64..90.0, m), WIDE),
            0..m + 2,
            0u8..3,
            prop::collection::vec(0.0f64..2.5, WIDE),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// An abandoned lane's true distance is above its threshold; a finished lane equals the
    /// single-pair kernel bit for bit and the row-wise reference (and, with a full band, the
    /// textbook DTW) to 1e-9 relative.
    #[test]
    fn wide_lanes_match_the_references((q, others, r, code, factors) in case()) {
        let cost = cost_of(code);
        let m = q.len();
        let truth: Vec<f64> = others.iter().map(|o| cdtw_rows(&q, o, r, cost, f64::INFINITY)).collect();
        let thresholds: [f64; WIDE] = std::array::from_fn(|l| {
            if factors[l] > 2.0 { f64::INFINITY } else { truth[l] * factors[l] }
        });
        let lanes: [&[f64]; WIDE] = std::array::from_fn(|l| others[l].as_slice());
        let got = cdtw_wide(&q, lanes, r, cost, thresholds);
        for l in 0..WIDE {
            if got[l].is_infinite() {
                prop_assert!(truth[l] > thresholds[l], "lane {l} abandoned at {} but is {}", thresholds[l], truth[l]);
            } else {
                prop_assert!(close(got[l], truth[l]), "lane {l}: {} vs {}", got[l], truth[l]);
                let single = cdtw(&q, &others[l], r, cost, f64::INFINITY);
                prop_assert_eq!(got[l].to_bits(), single.to_bits());
                if r + 1 >= m {
                    prop_assert!(close(got[l], naive_dtw(&q, &others[l], cost)));
                }
            }
        }
    }

    /// With tails (the suffix sums of each lane's column terms against the query: LB_Keogh's
    /// against the query's envelope, or the levelled time-aware terms for the paper cost, as
    /// the subsequence search builds them), an abandoned lane's true distance is still above
    /// its threshold, and a finished lane equals the single-pair kernel bit for bit.
    #[test]
    fn tails_never_hide_a_distance_below_its_threshold((q, others, r, code, factors) in case()) {
        let cost = cost_of(code);
        let m = q.len();
        let rr = r.min(m - 1);
        let truth: Vec<f64> = others.iter().map(|o| cdtw_rows(&q, o, r, cost, f64::INFINITY)).collect();
        let thresholds: [f64; WIDE] = std::array::from_fn(|l| {
            if factors[l] > 2.0 { f64::INFINITY } else { truth[l] * factors[l] }
        });
        let envelope = Envelope::new(&q, rr);
        let levels = TimeLevels::new(&q, rr, cost);
        let mut tails = vec![[0.0; WIDE]; m + 1];
        for (l, o) in others.iter().enumerate() {
            let terms: Vec<f64> = if cost.time_weight() > 0.0 {
                let mut t = Vec::new();
                levels.bound(o, cost, &mut t);
                t
            } else {
                o.iter()
                    .zip(&envelope.upper)
                    .zip(&envelope.lower)
                    .map(|((&w, &hi), &lo)| cost.value_cost((w - hi).max(0.0) + (lo - w).max(0.0)))
                    .collect()
            };
            let mut sum = 0.0;
            for i in (0..m).rev() {
                sum += terms[i];
                tails[i][l] = sum * (1.0 - 1e-12);
            }
        }
        let lanes: [&[f64]; WIDE] = std::array::from_fn(|l| others[l].as_slice());
        let got = cdtw_wide_tails(&q, lanes, r, cost, thresholds, &tails);
        for l in 0..WIDE {
            if got[l].is_infinite() {
                prop_assert!(truth[l] > thresholds[l], "lane {l} abandoned at {} but is {}", thresholds[l], truth[l]);
            } else {
                let single = cdtw(&q, &others[l], r, cost, f64::INFINITY);
                prop_assert_eq!(got[l].to_bits(), single.to_bits());
            }
        }
    }

    /// Without thresholds no lane abandons.
    #[test]
    fn wide_lanes_without_thresholds_finish((q, others, r, code, _f) in case()) {
        let cost = cost_of(code);
        let lanes: [&[f64]; WIDE] = std::array::from_fn(|l| others[l].as_slice());
        let got = cdtw_wide(&q, lanes, r, cost, [f64::INFINITY; WIDE]);
        for l in 0..WIDE {
            prop_assert_eq!(got[l].to_bits(), cdtw(&q, &others[l], r, cost, f64::INFINITY).to_bits());
        }
    }
}
