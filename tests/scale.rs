//! Large libraries: `mocurve synth --from DIR --count N` and the `mocurve scale` benchmark, on
//! the committed demo clips (the 100,000-motion figures come from the same command on bandai1).

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::search::{IndexParams, MotionFeatures, NoSink, ScanOptions, SearchIndex, scan};
use mocurve::synth::variants::{VariantParams, variant};
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn demo() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/demo")
        .to_string_lossy()
        .to_string()
}

#[test]
fn synth_from_writes_reproducible_variants_that_knn_reads() {
    let out = tempfile::tempdir().unwrap();
    let path = |name: &str| out.path().join(name).to_string_lossy().to_string();
    let run = |file: &str, seed: &str| {
        let (code, stdout, stderr) = common::mocurve(&[
            "synth",
            &path(file),
            "--from",
            &demo(),
            "--count",
            "200",
            "--length",
            "64",
            "--seed",
            seed,
        ]);
        assert_eq!(code, 0, "{stderr}");
        assert!(stdout.contains(&path(file)), "{stdout}");
        std::fs::read(path(file)).unwrap()
    };
    let (a, b, c) = (run("a.npy", "5"), run("b.npy", "5"), run("c.npy", "6"));
    assert_eq!(a, b, "same seed, same bytes");
    assert_ne!(a, c, "another seed, other variants");
    let set = mocurve::cli::curves_io::read_npy(&out.path().join("a.npy")).unwrap();
    assert_eq!((set.motions(), set.length, set.names.len()), (200, 64, 10));
    assert!(
        set.files[0].starts_with("variant_000000_of_"),
        "{}",
        set.files[0]
    );
    assert!(set.values.iter().all(|v| (0.0..=180.0).contains(v)));
    // Leave-one-out 1-NN over the variants: the cascade equals brute force.
    let knn = |bound: &str| {
        let (code, stdout, stderr) = common::mocurve(&[
            "knn",
            &path("a.npy"),
            "--queries",
            "10",
            "--cost",
            "paper",
            "--bound",
            bound,
        ]);
        assert_eq!(code, 0, "{stderr}");
        serde_json::from_str::<serde_json::Value>(&stdout).unwrap()
    };
    let (cascade, brute) = (knn("cascade"), knn("none"));
    for (x, y) in cascade["answers"]
        .as_array()
        .unwrap()
        .iter()
        .zip(brute["answers"].as_array().unwrap())
    {
        let (dx, dy) = (
            x["distance"].as_f64().unwrap(),
            y["distance"].as_f64().unwrap(),
        );
        assert!((dx - dy).abs() <= 1e-9 * dy.max(1.0), "{x} vs {y}");
    }
    // Without --from, --count is refused.
    let (code, _, stderr) = common::mocurve(&["synth", &path("d"), "--count", "5"]);
    assert_eq!(code, 2, "{stderr}");
}

#[test]
fn a_variant_stays_nearest_to_clips_of_its_own_action() {
    // The variants keep what they came from: searched among the plain clips, most variants
    // find a clip of their source's action first.
    let library = mocurve::library::demo::library();
    let sources: Vec<_> = library.clips.iter().map(|c| c.curves.clone()).collect();
    let action = |i: usize| {
        library.clips[i]
            .file_name()
            .split('_')
            .next()
            .unwrap()
            .to_string()
    };
    let params = IndexParams::default();
    let index = SearchIndex::build(&sources, params).unwrap();
    let variants = VariantParams::default();
    let (mut same_clip, mut same_action) = (0, 0);
    for i in 0..100 {
        let (curves, from) = variant(&sources, i, 3, &variants).unwrap();
        let query = MotionFeatures::from_resampled(&curves, &params);
        let result = scan(
            &index,
            &query,
            &ScanOptions::default(),
            &AtomicBool::new(false),
            &NoSink,
        )
        .unwrap();
        let nearest = result.matches[0].motion;
        same_clip += usize::from(nearest == from);
        same_action += usize::from(action(nearest) == action(from));
    }
    eprintln!("of 100 variants: nearest is the source clip {same_clip}, its action {same_action}");
    assert!(same_action >= 85, "{same_action} of 100");
    assert!(same_clip >= 40, "{same_clip} of 100");
}

#[test]
fn the_scale_benchmark_agrees_with_brute_force_and_accounts_its_memory() {
    let (code, stdout, stderr) = common::mocurve(&[
        "scale",
        &demo(),
        "--count",
        "400",
        "--queries",
        "6",
        "--check",
        "6",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let r: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(r["motions"], 400);
    assert_eq!(r["queries"], 6);
    assert_eq!(r["checked"], 6);
    assert_eq!(r["agreed"], 6);
    // Curves plus two envelopes, f64: 400 motions x 10 curves x 128 samples x 3 x 8 bytes.
    assert_eq!(r["curve_envelope_bytes"], 400 * 10 * 128 * 3 * 8);
    let index = r["index_bytes"].as_f64().unwrap();
    let yardstick = r["curve_envelope_bytes"].as_f64().unwrap();
    assert!(
        index > yardstick && index < 1.6 * yardstick,
        "{index} vs {yardstick}"
    );
    if cfg!(target_os = "linux") {
        assert!(r["peak_resident"].as_f64().unwrap() > index);
    }
    let median = r["query_ms"]["median"].as_f64().unwrap();
    assert!(median > 0.0 && median <= r["query_ms"]["max"].as_f64().unwrap());
    let (code, _, stderr) = common::mocurve(&["scale", &demo(), "--count", "0"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--count"), "{stderr}");
}

#[test]
fn the_cascade_equals_brute_force_on_a_library_of_thousands() {
    // 6,000 variants of the demo clips: three blocks of the first pass, with its early exact
    // distances, both levels of segment means and the LB_Kim ends all in play; k nearest and
    // range queries, three costs, weights. Brute force is the oracle.
    use mocurve::search::{BoundMode, CostMode, QueryKind};
    let library = mocurve::library::Library::load(
        Path::new(&demo()),
        &mocurve::library::LoadOptions::default(),
        &|_| {},
    );
    let sources: Vec<_> = library.clips.iter().map(|c| c.curves.clone()).collect();
    let config = mocurve::eval::scale::ScaleConfig {
        count: 6000,
        queries: 6,
        ..Default::default()
    };
    let index = mocurve::eval::scale::build_index(&sources, &config).unwrap();
    let queries = mocurve::eval::scale::query_variants(&sources, &config);
    assert_eq!((index.len(), queries.len()), (6000, 6));
    let never = std::sync::atomic::AtomicBool::new(false);
    let mut pruned = 0;
    for (i, query) in queries.iter().enumerate() {
        let cost = [CostMode::Paper, CostMode::Abs, CostMode::Squared][i % 3];
        let weights = (i % 2 == 1).then(|| (0..10).map(|w| 0.5 + w as f64 * 0.1).collect());
        for kind in [
            QueryKind::Nearest(1),
            QueryKind::Nearest(5),
            QueryKind::Range,
        ] {
            let options = |bound| ScanOptions {
                kind,
                bound,
                cost,
                // A range that holds a few dozen motions at these costs.
                delta: match cost {
                    CostMode::Squared => 60.0,
                    _ => 4.0,
                },
                threads: 2,
                weights: weights.clone(),
                ..ScanOptions::default()
            };
            let fast = scan(&index, query, &options(BoundMode::Cascade), &never, &NoSink).unwrap();
            let brute = scan(&index, query, &options(BoundMode::None), &never, &NoSink).unwrap();
            let ids = |r: &mocurve::search::ScanResult| -> Vec<usize> {
                r.matches.iter().map(|m| m.motion).collect()
            };
            assert_eq!(ids(&fast), ids(&brute), "query {i}, {kind:?}, {cost:?}");
            for (a, b) in fast.matches.iter().zip(&brute.matches) {
                assert!((a.distance - b.distance).abs() <= 1e-9 * b.distance.max(1.0));
                assert!(a.lower_bound <= a.distance * (1.0 + 1e-9));
            }
            // Every match was computed in full, and every outcome's bound is below its
            // brute-force distance.
            for m in &fast.matches {
                assert_eq!(
                    fast.outcomes[m.motion].stage,
                    mocurve::search::Stage::Computed
                );
            }
            for (o, b) in fast.outcomes.iter().zip(&brute.outcomes) {
                let d = b.distance.unwrap();
                assert!(o.lower_bound <= d * (1.0 + 1e-9) + 1e-9, "{o:?} vs {d}");
            }
            pruned += fast.stats.pruned_by_order;
        }
    }
    // The first pass does prune here (else this test would not test it).
    assert!(pruned > 6 * 3 * 3000, "{pruned}");
}
