//! The engine as the explorer drives it: consecutive queries with random parameters (length,
//! epsilon, sigmas, k or range and delta, bound, cost, weights, dependent DTW), the index
//! rebuilt whenever a "slider" moves, and cancellations at random moments from another thread.
//! Every query must return (no panic, no error); finished exact queries are checked against
//! brute force now and then.
//!
//! `cargo test --release --test soak` runs a short soak (60 queries). The full soak, 1,000
//! queries with resident memory sampled after warm-up (every 25 queries, with the parameters
//! back at their defaults) and required stable within 10%:
//! `MOCURVE_SOAK=1000 cargo test --release --test soak -- --ignored --nocapture`.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::curve::BoneAngleCurves;
use mocurve::eval::scale::{ScaleConfig, build_index, memory};
use mocurve::rng::SplitMix64;
use mocurve::search::{
    BoundMode, CostMode, IndexParams, MotionFeatures, NoSink, QueryKind, ScanOptions, SearchIndex,
    scan,
};
use mocurve::synth::variants::{VariantParams, variant};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

const MOTIONS: usize = 1500;
const LENGTHS: [usize; 5] = [32, 64, 128, 128, 256];

fn sources() -> Vec<BoneAngleCurves> {
    // The demo library is always there; the real clips too when present.
    let mut clips: Vec<BoneAngleCurves> = mocurve::library::demo::library()
        .clips
        .into_iter()
        .map(|c| c.curves)
        .collect();
    if let Some(dir) = common::mocap_dir() {
        let library = mocurve::library::Library::load(
            &dir.join("bandai1"),
            &mocurve::library::LoadOptions::default(),
            &|_| {},
        );
        clips = library.clips.into_iter().map(|c| c.curves).collect();
    }
    clips
}

fn unit(rng: &mut SplitMix64) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn random_params(rng: &mut SplitMix64) -> IndexParams {
    IndexParams {
        length: LENGTHS[rng.below(LENGTHS.len())],
        epsilon: 0.02 + 0.48 * unit(rng),
        sigma_envelope: 1.0 + 9.0 * unit(rng),
        sigma_curve: 2.0 + 18.0 * unit(rng),
    }
}

fn build(sources: &[BoneAngleCurves], params: IndexParams, seed: u64) -> SearchIndex {
    let config = ScaleConfig {
        count: MOTIONS,
        seed,
        index: params,
        ..ScaleConfig::default()
    };
    build_index(sources, &config).unwrap()
}

struct Soak {
    completed: usize,
    cancelled: usize,
    checked: usize,
    /// Resident bytes sampled after warm-up.
    resident: Vec<u64>,
}

fn soak(queries: usize, seed: u64) -> Soak {
    let sources = sources();
    let mut rng = SplitMix64::new(seed);
    // Warm-up, part one: the largest state the soak reaches, once, before memory is first
    // read: two indexes of the longest length alive at once (a rebuild while the old one still
    // serves), queried by every bound on two threads. Freed heap is kept for reuse rather than
    // returned, so that first high-water mark raises the resident size once; a leak would
    // raise it again and again.
    {
        let longest = IndexParams {
            length: 256,
            epsilon: 0.5,
            ..IndexParams::default()
        };
        let first = build(&sources, longest, seed);
        let second = build(&sources, longest, seed);
        let query = first.motions[0].clone();
        for bound in BoundMode::ALL {
            for index in [&first, &second] {
                let options = ScanOptions {
                    kind: QueryKind::Range,
                    bound,
                    delta: 20.0,
                    threads: 2,
                    ..ScanOptions::default()
                };
                scan(index, &query, &options, &AtomicBool::new(false), &NoSink).unwrap();
            }
        }
    }
    let mut params = random_params(&mut rng);
    let mut index = build(&sources, params, seed);
    let mut report = Soak {
        completed: 0,
        cancelled: 0,
        checked: 0,
        resident: Vec::new(),
    };
    let warm_up = queries / 10;
    for q in 0..queries {
        // A slider moved: the explorer rebuilds the index (same motions, new features).
        if rng.below(20) == 0 {
            params = random_params(&mut rng);
            index = build(&sources, params, seed);
        }
        let query_curves = if rng.below(2) == 0 {
            // A fresh variant.
            let variants = VariantParams {
                length: params.length,
                ..VariantParams::default()
            };
            variant(&sources, rng.next_u64(), !seed, &variants)
                .unwrap()
                .0
        } else {
            // A frame range of a real clip, resampled to the working length.
            let clip = &sources[rng.below(sources.len())];
            let n = clip.len();
            let a = rng.below(n / 2);
            let b = (a + 2 + rng.below(n - a - 1)).min(n);
            clip.slice(a..b).resampled(params.length)
        };
        let query = MotionFeatures::from_resampled(&query_curves, &params);
        let curves = index.curve_names.len();
        let options = ScanOptions {
            kind: if rng.below(4) == 0 {
                QueryKind::Range
            } else {
                QueryKind::Nearest(1 + rng.below(10))
            },
            bound: BoundMode::ALL[rng.below(BoundMode::ALL.len())],
            cost: [CostMode::Paper, CostMode::Abs, CostMode::Squared][rng.below(3)],
            delta: 2.0 + 18.0 * unit(&mut rng),
            threads: 1 + rng.below(2),
            exclude: (0..rng.below(3)).map(|_| rng.below(MOTIONS)).collect(),
            weights: (rng.below(4) == 0)
                .then(|| (0..curves).map(|_| unit(&mut rng) * 2.0).collect()),
            dependent: rng.below(10) == 0,
        };
        let cancel = Arc::new(AtomicBool::new(false));
        let canceller = (rng.below(5) == 0).then(|| {
            let cancel = Arc::clone(&cancel);
            let after = Duration::from_micros(rng.below(20_000) as u64);
            std::thread::spawn(move || {
                std::thread::sleep(after);
                cancel.store(true, Ordering::Relaxed);
            })
        });
        let result = scan(&index, &query, &options, &cancel, &NoSink)
            .unwrap_or_else(|e| panic!("query {q}: {e} ({options:?}, {params:?})"));
        if let Some(handle) = canceller {
            handle.join().unwrap();
        }
        if result.cancelled {
            report.cancelled += 1;
        } else {
            report.completed += 1;
            // Brute force as the oracle, every few finished exact queries.
            if result.exact && q % 7 == 0 {
                let truth = scan(
                    &index,
                    &query,
                    &ScanOptions {
                        bound: BoundMode::None,
                        ..options.clone()
                    },
                    &AtomicBool::new(false),
                    &NoSink,
                )
                .unwrap();
                let d = |r: &mocurve::search::ScanResult| -> Vec<f64> {
                    r.matches.iter().map(|m| m.distance).collect()
                };
                let (got, want) = (d(&result), d(&truth));
                assert_eq!(got.len(), want.len(), "query {q}: {options:?}, {params:?}");
                for (g, w) in got.iter().zip(&want) {
                    assert!(
                        (g - w).abs() <= 1e-9 * w.abs().max(1.0),
                        "query {q}: {g} vs {w}, {options:?}, {params:?}"
                    );
                }
                report.checked += 1;
            }
        }
        // Memory is compared in one state: every 25 queries the "sliders" go back to the
        // defaults (the index then has the same motions and parameters each time), and the
        // resident size is read there. Between, indexes of other lengths are up to 8x larger.
        if q % 25 == 24 {
            params = IndexParams::default();
            index = build(&sources, params, seed);
            if q >= warm_up
                && let Some(m) = memory()
            {
                report.resident.push(m.resident);
            }
        }
    }
    report
}

#[test]
fn a_short_soak_of_random_queries_and_cancellations_returns_right_answers() {
    let report = soak(60, 7);
    eprintln!(
        "60 queries: {} completed, {} cancelled, {} checked against brute force",
        report.completed, report.cancelled, report.checked
    );
    assert_eq!(report.completed + report.cancelled, 60);
    assert!(report.checked >= 3, "{} checked", report.checked);
}

#[test]
#[ignore = "the full soak takes minutes: MOCURVE_SOAK=1000 cargo test --release --test soak -- --ignored --nocapture"]
fn a_thousand_queries_keep_resident_memory_stable() {
    let queries = std::env::var("MOCURVE_SOAK")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    let started = std::time::Instant::now();
    let report = soak(queries, 11);
    eprintln!(
        "resident (MiB) every 25 queries: {:?}",
        report
            .resident
            .iter()
            .map(|&b| (b as f64 / 1048576.0).round())
            .collect::<Vec<_>>()
    );
    let min = report.resident.iter().copied().min().unwrap_or(0) as f64;
    let max = report.resident.iter().copied().max().unwrap_or(0) as f64;
    let mib = |b: f64| b / (1024.0 * 1024.0);
    eprintln!(
        "{queries} queries in {:.0} s: {} completed, {} cancelled, {} checked against brute force; \
         resident after warm-up {:.1} .. {:.1} MiB over {} samples ({:+.1}%)",
        started.elapsed().as_secs_f64(),
        report.completed,
        report.cancelled,
        report.checked,
        mib(min),
        mib(max),
        report.resident.len(),
        100.0 * (max / min.max(1.0) - 1.0)
    );
    assert_eq!(report.completed + report.cancelled, queries);
    assert!(
        max <= 1.10 * min,
        "resident memory grew from {min} to {max} bytes"
    );
}
