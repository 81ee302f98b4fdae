//! Property tests of the search kernels and bounds, on random walks and on real curves.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    reason = "tests fail loudly; indices are times"
)]

mod common;

use mocurve::curve::envelope::Envelope;
use mocurve::curve::geometry::{Polyline, outlier_area, outlier_area_direct};
use mocurve::curve::simplify::{lowe, lowe_lower, lowe_upper, segment_errors};
use mocurve::search::bounds::{
    LoweShape, TimeLevels, lb_keogh, lb_keogh_lowe_full, lb_keogh_lowe_paper, lb_keogh_lowe_seg,
    lb_kim, lb_time_aware,
};
use mocurve::search::dtw::{Tails, cdtw, cdtw_lanes, cdtw_rows, cdtw_sum, naive_dtw, warping_path};
use mocurve::search::params::band_radius;
use mocurve::search::{CostMode, IndexParams, MotionFeatures};
use proptest::prelude::*;

const COSTS: [CostMode; 3] = [CostMode::Paper, CostMode::Abs, CostMode::Squared];

/// A random walk in degrees, clamped to [0, 180] like a bone angle.
fn walk(len: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = Vec<f64>> {
    (len, any::<u64>()).prop_map(|(n, seed)| {
        let mut rng = mocurve::rng::SplitMix64::new(seed);
        let mut v = 20.0 + (rng.next_u64() % 140) as f64;
        (0..n)
            .map(|_| {
                let step = (rng.next_u64() % 2001) as f64 / 100.0 - 10.0;
                v = (v + step).clamp(0.0, 180.0);
                v
            })
            .collect()
    })
}

fn pair(len: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (len, any::<u64>(), any::<u64>()).prop_flat_map(|(n, _, _)| (walk(n..=n), walk(n..=n)))
}

fn shape(values: &[f64], r: usize, sigma_e: f64, sigma_c: f64) -> LoweShape {
    let env = Envelope::new(values, r);
    let c = lowe(values, sigma_c);
    let u = lowe_upper(&env.upper, sigma_e);
    let l = lowe_lower(&env.lower, sigma_e);
    LoweShape {
        curve: Polyline::from_indices(&c.indices, values),
        segment_errors: segment_errors(values, &c.indices),
        upper: Polyline::from_indices(&u.indices, &env.upper),
        lower: Polyline::from_indices(&l.indices, &env.lower),
    }
}

/// Checks every exact bound against cDTW for one pair, each cost and the given epsilon.
fn check_bounds(a: &[f64], b: &[f64], epsilon: f64) -> Result<(), TestCaseError> {
    let m = a.len();
    let r = band_radius(epsilon, m);
    for cost in COSTS {
        let d = cdtw(a, b, r, cost, f64::INFINITY);
        let tol = 1e-9 * d.max(1.0);
        let ea = Envelope::new(a, r);
        let eb = Envelope::new(b, r);
        let keogh =
            lb_keogh(&ea, b, cost, f64::INFINITY).max(lb_keogh(&eb, a, cost, f64::INFINITY));
        prop_assert!(
            lb_kim(a, b, cost) <= d + tol,
            "kim {} > {d}",
            lb_kim(a, b, cost)
        );
        prop_assert!(keogh <= d + tol, "keogh {keogh} > {d} ({})", cost.name());
        let timed = lb_time_aware(a, b, r, cost, f64::INFINITY);
        prop_assert!(timed <= d + tol, "time-aware {timed} > {d}");
        prop_assert!(
            timed + tol >= lb_keogh(&ea, b, cost, f64::INFINITY),
            "time-aware below keogh"
        );
        let levels = TimeLevels::new(a, r, cost).bound(b, cost, &mut Vec::new());
        prop_assert!(
            levels <= timed + tol,
            "levels {levels} > time-aware {timed}"
        );
        prop_assert!(
            levels + tol >= lb_keogh(&ea, b, cost, f64::INFINITY),
            "levels below keogh"
        );
        check_lowe_forms(a, b, r, cost, d)?;
        // Symmetry, and the kernels agree to the bit.
        prop_assert_eq!(d, cdtw(b, a, r, cost, f64::INFINITY));
        prop_assert_eq!(d, cdtw_rows(a, b, r, cost, f64::INFINITY));
        prop_assert_eq!(d, cdtw_lanes(a, [b, b, b, b], r, cost)[2]);
        prop_assert!((warping_path(a, b, r, cost).distance - d).abs() <= tol);
        // Early abandoning never changes a result it returns.
        let cut = cdtw(a, b, r, cost, d * 0.5);
        prop_assert!(cut == d || cut.is_infinite());
        prop_assert_eq!(cdtw(a, b, r, cost, d), d);
    }
    Ok(())
}

/// ∫ max(f, 0) over [t0, t1] for f linear, by bisection wherever f changes sign (40 levels,
/// then the trapezoid): a numerical integral that does not use the crossing formula.
fn positive_integral(t0: f64, f0: f64, t1: f64, f1: f64, depth: u32) -> f64 {
    if (f0 >= 0.0) == (f1 >= 0.0) || depth == 0 {
        return (t1 - t0) * (f0.max(0.0) + f1.max(0.0)) / 2.0;
    }
    let (tm, fm) = ((t0 + t1) / 2.0, (f0 + f1) / 2.0);
    positive_integral(t0, f0, tm, fm, depth - 1) + positive_integral(tm, fm, t1, f1, depth - 1)
}

/// The outlier area of the full curve `v` against `upper`, `lower`, integrated numerically over
/// 16 subintervals per unit interval.
fn dense_outlier_area(v: &[f64], upper: &Polyline, lower: &Polyline) -> f64 {
    let at = |t: f64| {
        let i = (t.floor() as usize).min(v.len().saturating_sub(2));
        let x = t - i as f64;
        let c = v[i] + (v[(i + 1).min(v.len() - 1)] - v[i]) * x;
        (c - upper.value_at(t), lower.value_at(t) - c)
    };
    let steps = 16 * (v.len() - 1);
    let h = 1.0 / 16.0;
    (0..steps)
        .map(|s| {
            let (t0, t1) = (s as f64 * h, (s + 1) as f64 * h);
            let (a, b) = (at(t0), at(t1));
            positive_integral(t0, a.0, t1, b.0, 40) + positive_integral(t0, a.1, t1, b.1, 40)
        })
        .sum()
}

/// The exact LB_Keogh_Lowe forms of SPEC §7 for curve `b` against the envelope of `a`: (b) ≤ (a)
/// ≤ LB_Keogh ≤ cDTW, (b) at or above the global-correction form, and (a) equal to a numerical
/// integral.
fn check_lowe_forms(
    a: &[f64],
    b: &[f64],
    r: usize,
    cost: CostMode,
    d: f64,
) -> Result<(), TestCaseError> {
    let m = a.len();
    let tol = 1e-9 * d.max(1.0);
    let keogh = lb_keogh(&Envelope::new(a, r), b, cost, f64::INFINITY);
    prop_assert!(keogh <= d + tol, "keogh {keogh} > {d}");
    for (sigma_e, sigma_c) in [(5.0, 10.0), (1.0, 2.0), (15.0, 20.0)] {
        let (sa, sb) = (shape(a, r, sigma_e, sigma_c), shape(b, r, sigma_e, sigma_c));
        let full = lb_keogh_lowe_full(b, &sa, m, cost);
        let seg = lb_keogh_lowe_seg(&sb, &sa, m, cost);
        let what = format!("m {m} r {r} {cost:?} sigmas {sigma_e}/{sigma_c}");
        prop_assert!(full >= 0.0 && seg >= 0.0, "{what}");
        prop_assert!(full <= keogh + tol, "{what}: (a) {full} > LB_Keogh {keogh}");
        prop_assert!(seg <= full + tol, "{what}: (b) {seg} > (a) {full}");
        let span = (m - 1) as f64;
        let error = sb.segment_errors.iter().copied().fold(0.0, f64::max);
        let global = (lb_keogh_lowe_paper(&sb, &sa) - error * span).max(0.0);
        let global = if cost == CostMode::Squared {
            global * global / m as f64
        } else {
            global
        };
        prop_assert!(
            seg + tol >= global,
            "{what}: (b) {seg} < global form {global}"
        );
        if cost == CostMode::Abs {
            let dense = dense_outlier_area(b, &sa.upper, &sa.lower);
            prop_assert!(
                (full - dense).abs() <= 1e-9 * dense.max(1.0),
                "{what}: merge walk {full} vs numerical {dense}"
            );
            let direct = outlier_area_direct(&Polyline::from_samples(b), &sa.upper, &sa.lower);
            prop_assert!(
                (full - direct).abs() <= 1e-9 * direct.max(1.0),
                "{what}: {full} vs {direct}"
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn the_exact_lb_keogh_lowe_forms_hold_at_lengths_32_to_1024((a, b) in pair(32..=1024), epsilon in prop_oneof![Just(0.05), Just(0.2), 0.0..0.5f64]) {
        let r = band_radius(epsilon, a.len());
        for cost in COSTS {
            check_lowe_forms(&a, &b, r, cost, cdtw(&a, &b, r, cost, f64::INFINITY))?;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(150))]

    #[test]
    fn bounds_never_exceed_cdtw((a, b) in pair(2..=70), epsilon in prop_oneof![Just(0.0), Just(0.05), Just(0.2), Just(0.5), Just(1.0), 0.0..1.0f64]) {
        check_bounds(&a, &b, epsilon)?;
    }

    #[test]
    fn the_first_pass_table_bounds_stay_below_lb_keogh((a, b) in pair(2..=90), epsilon in 0.0..0.6f64, scale in prop_oneof![Just(1.0), Just(1e-7), Just(1e7)], shift in prop_oneof![Just(0.0), Just(-1e3), Just(5e6)]) {
        // The segment means are stored as u16 steps rounded outwards: at any magnitude and
        // offset, the bound over them at both levels stays at or below the larger LB_Keogh
        // (and so below cDTW).
        let (a, b): (Vec<f64>, Vec<f64>) = (a.iter().map(|x| x * scale + 0.1 + shift).collect(), b.iter().map(|x| x * scale + shift).collect());
        let params = IndexParams { length: a.len(), epsilon, ..IndexParams::default() };
        let candidate = MotionFeatures { curves: vec![mocurve::search::index::CurveFeatures::new(b.clone(), &params)] };
        let index = mocurve::search::SearchIndex::from_motions(params, vec!["c".into()], vec![candidate]);
        let pass = index.first_pass();
        prop_assert_eq!(pass.ends.as_slice(), &[b[0], b[b.len() - 1]][..]);
        prop_assert!(pass.step > 0.0);
        let (env_a, env_b) = (Envelope::new(&a, params.band()), Envelope::new(&b, params.band()));
        let levels = [
            (mocurve::search::index::SEGMENT, pass.segments, &pass.mean, &pass.upper, &pass.lower),
            (mocurve::search::index::SUMMARY, pass.summary_segments, &pass.summary_mean, &pass.summary_upper, &pass.summary_lower),
        ];
        for cost in COSTS {
            let keogh = lb_keogh(&env_b, &a, cost, f64::INFINITY).max(lb_keogh(&env_a, &b, cost, f64::INFINITY));
            let d = cdtw(&a, &b, params.band(), cost, f64::INFINITY);
            let mut bounds = Vec::new();
            for &(width, n, mean, upper, lower) in &levels {
                let means = mocurve::search::bounds::SegmentMeans::new(&a, &env_a, width, pass.origin, pass.step);
                let bound = mocurve::search::bounds::lb_segment_means(&means, &mean[..n], &upper[..n], &lower[..n], cost);
                prop_assert!(bound <= keogh * (1.0 + 1e-12) + 1e-300, "width {width}: {bound} > {keogh}");
                prop_assert!(bound <= d * (1.0 + 1e-12) + 1e-300, "width {width}: {bound} > cDTW {d}");
                bounds.push(bound);
            }
            // The candidate's values in steps against the query's envelope: below LB_Keogh
            // with the envelope on the query.
            let steps = mocurve::search::bounds::EnvelopeSteps::new(&env_a, pass.origin, pass.step);
            let on_query = mocurve::search::bounds::lb_keogh_steps(&pass.values, &steps, cost);
            let exact = lb_keogh(&env_a, &b, cost, f64::INFINITY);
            prop_assert!(on_query <= exact * (1.0 + 1e-12) + 1e-300, "{on_query} > {exact}");
            prop_assert!(on_query + 2.0 * pass.step * a.len() as f64 * if cost == CostMode::Squared { 1.0 + exact.sqrt() * 2.0 } else { 1.0 } >= exact, "{on_query} << {exact}");
            // Finer segments bound at least as tightly, up to the steps' rounding (which a
            // squared cost multiplies by twice the distance) and the f32 sums' (relative:
            // what their rounding allowance takes back, 2^-18, and what they round, less).
            let rounding = 2.0 * pass.step * a.len() as f64;
            let slack = 1e-5 * bounds[1] + if cost == CostMode::Squared { rounding * (1.0 + 2.0 * bounds[1].sqrt()) } else { rounding };
            prop_assert!(bounds[0] + slack >= bounds[1], "{bounds:?}");
        }
    }

    #[test]
    fn epsilon_one_is_full_dtw((a, b) in pair(1..=40)) {
        for cost in COSTS {
            let d = cdtw(&a, &b, band_radius(1.0, a.len()), cost, f64::INFINITY);
            let n = naive_dtw(&a, &b, cost);
            prop_assert!((d - n).abs() <= 1e-9 * n.max(1.0), "{d} vs {n}");
        }
    }

    #[test]
    fn simplified_envelopes_bracket_the_envelope(a in walk(2..=300), r in 0usize..30, sigma in 0.1..20.0f64) {
        let env = Envelope::new(&a, r);
        let upper = lowe_upper(&env.upper, sigma);
        let lower = lowe_lower(&env.lower, sigma);
        let up = Polyline::from_indices(&upper.indices, &env.upper);
        let lo = Polyline::from_indices(&lower.indices, &env.lower);
        for i in 0..a.len() {
            let (u, l) = (up.value_at(i as f64), lo.value_at(i as f64));
            prop_assert!(u >= env.upper[i] - 1e-9 && u < env.upper[i] + sigma, "U^ at {i}");
            prop_assert!(l <= env.lower[i] + 1e-9 && l > env.lower[i] - sigma, "L^ at {i}");
            prop_assert!(env.upper[i] >= a[i] && a[i] >= env.lower[i]);
        }
        let curve = lowe(&a, sigma);
        prop_assert!(curve.max_error < sigma);
        prop_assert_eq!(curve.indices.first(), Some(&0));
        prop_assert_eq!(curve.indices.last(), Some(&(a.len() - 1)));
    }

    #[test]
    fn formula_4_equals_the_direct_integral(a in walk(2..=200), r in 0usize..20, sc in 0.5..15.0f64, se in 0.5..15.0f64, other in walk(2..=200)) {
        let m = a.len().min(other.len());
        let (a, b) = (&a[..m], &other[..m]);
        let env = Envelope::new(a, r);
        let u = lowe_upper(&env.upper, se);
        let l = lowe_lower(&env.lower, se);
        let c = lowe(b, sc);
        let (up, lo, cv) = (
            Polyline::from_indices(&u.indices, &env.upper),
            Polyline::from_indices(&l.indices, &env.lower),
            Polyline::from_indices(&c.indices, b),
        );
        let f4 = outlier_area(&cv, &up, &lo);
        let direct = outlier_area_direct(&cv, &up, &lo);
        prop_assert!((f4 - direct).abs() <= 1e-9 * direct.max(1.0), "{f4} vs {direct}");
    }

    #[test]
    fn the_lockstep_sum_equals_the_sum_of_cdtws(curves in proptest::collection::vec(pair(8..=8), 1..4), len in 2usize..60, seed in any::<u64>()) {
        // Same length for every pair: rebuild from the seed.
        let mut rng = mocurve::rng::SplitMix64::new(seed);
        let mut make = || (0..len).map(|_| (rng.next_u64() % 18000) as f64 / 100.0).collect::<Vec<f64>>();
        let pairs: Vec<(Vec<f64>, Vec<f64>)> = curves.iter().map(|_| (make(), make())).collect();
        let r = band_radius(0.2, len);
        for cost in COSTS {
            let tails: Vec<(Vec<f64>, Vec<f64>)> = pairs.iter().map(|(a, b)| {
                let (ea, eb) = (Envelope::new(a, r), Envelope::new(b, r));
                let suffix = |v: &[f64], e: &Envelope| {
                    let mut out = vec![0.0; v.len() + 1];
                    for i in (0..v.len()).rev() {
                        let d = if v[i] > e.upper[i] { v[i] - e.upper[i] } else if v[i] < e.lower[i] { e.lower[i] - v[i] } else { 0.0 };
                        out[i] = out[i + 1] + cost.value_cost(d);
                    }
                    out
                };
                (suffix(a, &eb), suffix(b, &ea))
            }).collect();
            let mut expected = 0.0;
            for (a, b) in &pairs {
                expected += cdtw(a, b, r, cost, f64::INFINITY);
            }
            // Without a budget, and pruned by each pair's diagonal path cost (an upper bound
            // of its cDTW: the sum must not move by a bit).
            for diagonal in [false, true] {
                let input: Vec<(&[f64], &[f64], f64, Tails<'_>)> = pairs.iter().zip(&tails)
                    .map(|((a, b), (rows, cols))| {
                        let budget = if diagonal {
                            a.iter().zip(b).map(|(x, y)| cost.value_cost(x - y)).sum()
                        } else {
                            f64::INFINITY
                        };
                        (a.as_slice(), b.as_slice(), 1.0, Tails { rows, cols, budget })
                    })
                    .collect();
                prop_assert_eq!(cdtw_sum(&input, r, cost, f64::INFINITY), Some(expected));
                prop_assert_eq!(cdtw_sum(&input, r, cost, expected), Some(expected));
                prop_assert!(cdtw_sum(&input, r, cost, expected * 0.9 - 1e-6).is_none());
            }
        }
    }
}

#[test]
fn bounds_hold_on_real_curves() {
    let Some(dir) = common::mocap_dir() else {
        return;
    };
    let files = [
        "bandai1/dataset-1_walk_normal_001.bvh",
        "bandai1/dataset-1_run_happy_001.bvh",
        "bandai1/dataset-1_bow_proud_001.bvh",
        "bandai1/dataset-1_kick_normal_001.bvh",
        "odd/cmu_131_01.bvh",
        "odd/test_freebvh.bvh",
    ];
    let clips: Vec<_> = files
        .iter()
        .map(|f| mocurve::library::load_clip(&dir.join(f), &Default::default()).unwrap())
        .collect();
    for m in [32, 128, 256, 1024] {
        let params = IndexParams {
            length: m,
            ..IndexParams::default()
        };
        let features: Vec<MotionFeatures> = clips
            .iter()
            .map(|c| MotionFeatures::new(&c.curves, &params))
            .collect();
        for (x, fa) in features.iter().enumerate() {
            for fb in &features[x + 1..] {
                for k in 0..10 {
                    let epsilons: &[f64] = if m < 1024 { &[0.05, 0.2, 0.6] } else { &[0.2] };
                    for &epsilon in epsilons {
                        check_bounds(&fa.curves[k].values, &fb.curves[k].values, epsilon).unwrap();
                    }
                }
            }
        }
    }
}
