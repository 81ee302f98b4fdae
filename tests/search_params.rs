//! Bad search parameters give clear errors, never panics; and the CLI's query answers.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::curve::BoneAngleCurves;
use mocurve::library::{LoadOptions, load_clip};
use mocurve::search::{
    IndexParams, MotionFeatures, NoSink, QueryKind, ScanOptions, SearchError, SearchIndex, scan,
};
use std::sync::atomic::AtomicBool;

fn minimal_curves() -> BoneAngleCurves {
    load_clip(
        &common::test_data().join("good/minimal.bvh"),
        &LoadOptions::default(),
    )
    .unwrap()
    .curves
}

#[test]
fn bad_index_parameters_are_refused() {
    let curves = vec![minimal_curves(); 3];
    let bad = [
        IndexParams {
            epsilon: -0.1,
            ..IndexParams::default()
        },
        IndexParams {
            epsilon: 1.5,
            ..IndexParams::default()
        },
        IndexParams {
            epsilon: f64::NAN,
            ..IndexParams::default()
        },
        IndexParams {
            length: 1,
            ..IndexParams::default()
        },
        IndexParams {
            length: 0,
            ..IndexParams::default()
        },
        IndexParams {
            sigma_envelope: 0.0,
            ..IndexParams::default()
        },
        IndexParams {
            sigma_curve: -2.0,
            ..IndexParams::default()
        },
    ];
    for params in bad {
        let error = SearchIndex::build(&curves, params).unwrap_err();
        assert!(
            matches!(error, SearchError::Parameter(_)),
            "{params:?}: {error}"
        );
        assert!(!error.to_string().is_empty());
    }
}

#[test]
fn bad_scan_options_and_an_empty_library_are_refused() {
    let curves = vec![minimal_curves(); 2];
    let params = IndexParams {
        length: 16,
        ..IndexParams::default()
    };
    let index = SearchIndex::build(&curves, params).unwrap();
    let query = MotionFeatures::new(&curves[0], &params);
    let no = AtomicBool::new(false);
    let k0 = ScanOptions {
        kind: QueryKind::Nearest(0),
        ..ScanOptions::default()
    };
    assert!(matches!(
        scan(&index, &query, &k0, &no, &NoSink),
        Err(SearchError::Parameter(_))
    ));
    let delta = ScanOptions {
        delta: f64::NAN,
        ..ScanOptions::default()
    };
    assert!(matches!(
        scan(&index, &query, &delta, &no, &NoSink),
        Err(SearchError::Parameter(_))
    ));
    let weights = ScanOptions {
        weights: Some(vec![1.0; 3]),
        ..ScanOptions::default()
    };
    assert!(matches!(
        scan(&index, &query, &weights, &no, &NoSink),
        Err(SearchError::Parameter(_))
    ));
    let everyone = ScanOptions {
        exclude: vec![0, 1],
        ..ScanOptions::default()
    };
    assert_eq!(
        scan(&index, &query, &everyone, &no, &NoSink),
        Err(SearchError::EmptyLibrary)
    );
    let empty = SearchIndex::build(&[], params).unwrap();
    assert_eq!(
        scan(&empty, &query, &ScanOptions::default(), &no, &NoSink),
        Err(SearchError::EmptyLibrary)
    );
    let wrong_length = MotionFeatures::new(
        &curves[0],
        &IndexParams {
            length: 20,
            ..params
        },
    );
    assert!(scan(&index, &wrong_length, &ScanOptions::default(), &no, &NoSink).is_err());
    // A cancelled scan says so and returns.
    let result = scan(
        &index,
        &query,
        &ScanOptions::default(),
        &AtomicBool::new(true),
        &NoSink,
    )
    .unwrap();
    assert!(result.cancelled);
}

use common::mocurve;

#[test]
fn the_cli_refuses_bad_parameters_with_exit_code_2() {
    let good = common::test_data().join("good");
    let file = good.join("minimal.bvh");
    let (lib, q) = (good.to_str().unwrap(), file.to_str().unwrap());
    for extra in [
        &["--epsilon", "1.5"][..],
        &["--epsilon=-1"],
        &["--length", "1"],
        &["--sigma-curve", "0"],
        &["--sigma-envelope=-3"],
        &["-k", "0"],
        &["--query-frames", "2..1"],
        &["--query-frames", "0..1"],
        &["--query-frames", "0..99"],
        &["--query-frames", "nonsense"],
        &["--bound", "magic"],
        &["--cost", "cubic"],
    ] {
        let mut args = vec!["query", "--library", lib, "--query", q];
        args.extend_from_slice(extra);
        let (code, _, stderr) = mocurve(&args);
        assert_eq!(code, 2, "{extra:?}: {stderr}");
        assert!(stderr.starts_with("mocurve: "), "{extra:?}: {stderr}");
    }
    let empty = tempfile::tempdir().unwrap();
    let (code, _, stderr) = mocurve(&[
        "query",
        "--library",
        empty.path().to_str().unwrap(),
        "--query",
        q,
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("empty"), "{stderr}");
}

fn query_json(dir: &std::path::Path, query: &str, k: &str) -> serde_json::Value {
    let lib = dir.join("bandai1");
    let q = lib.join(query);
    let (code, stdout, stderr) = mocurve(&[
        "query",
        "--library",
        lib.to_str().unwrap(),
        "--query",
        q.to_str().unwrap(),
        "-k",
        k,
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    serde_json::from_str(&stdout).unwrap()
}

#[test]
fn a_walk_finds_locomotion_and_a_bow_finds_a_bow() {
    let Some(dir) = common::mocap_dir() else {
        return;
    };
    let walk = query_json(&dir, "dataset-1_walk_normal_001.bvh", "5");
    let matches = walk["matches"].as_array().unwrap();
    assert_eq!(matches.len(), 5);
    let locomotion = [
        "walk",
        "walk-back",
        "walk-left",
        "walk-right",
        "run",
        "dash",
    ];
    for m in matches {
        let label = m["label"].as_str().unwrap();
        assert!(
            locomotion.contains(&label),
            "{label} in the top 5 of a walk: {m}"
        );
        assert!(
            !m["file"].as_str().unwrap().ends_with("walk_normal_001.bvh"),
            "the query itself is left out"
        );
        assert!(m["lower_bound"].as_f64().unwrap() <= m["distance"].as_f64().unwrap());
    }
    assert_eq!(walk["stats"]["exact"], true);
    assert_eq!(walk["stats"]["motions"], 173);
    assert_eq!(walk["params"]["length"], 128);
    assert_eq!(walk["params"]["bound"], "cascade");
    assert_eq!(walk["query"]["frames"], serde_json::json!([0, 195]));
    let p2 = walk["stats"]["pruning_power"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&p2));
    let bow = query_json(&dir, "dataset-1_bow_normal_001.bvh", "1");
    assert_eq!(bow["matches"][0]["label"], "bow", "{bow}");
}
