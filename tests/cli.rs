//! `mocurve inspect` as a user runs it: JSON shape and exit codes.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use common::mocurve;

#[test]
fn inspect_json_describes_each_file_and_the_exit_code_counts_failures() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        common::test_data().join("good/minimal.bvh"),
        dir.path().join("ok.bvh"),
    )
    .unwrap();
    std::fs::copy(
        common::test_data().join("bad/too_few_values.bvh"),
        dir.path().join("bad.bvh"),
    )
    .unwrap();
    let folder = dir.path().to_str().unwrap();
    let (code, stdout, _) = mocurve(&["inspect", "--json", folder]);
    assert_eq!(code, 1);
    let records: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let records = records.as_array().unwrap();
    assert_eq!(records.len(), 2);
    let bad = &records[0];
    assert!(bad["file"].as_str().unwrap().ends_with("bad.bvh"));
    assert!(bad["error"].as_str().unwrap().contains("bad.bvh:92:"));
    let ok = &records[1];
    assert_eq!(ok["error"], serde_json::Value::Null);
    assert_eq!(ok["format"], "bvh");
    assert_eq!(ok["frames"], 3);
    assert_eq!(ok["frame_time_secs"], 0.0333333);
    assert_eq!(ok["joints"], 14);
    assert_eq!(ok["up_axis"], "+y");
    assert_eq!(ok["mapping"]["l_knee"], "LeftKnee");
    assert_eq!(ok["mapping"]["root"], "midpoint(LeftHip, RightHip)");
    let curves = ok["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 10);
    assert_eq!(curves[0]["bone"], "l_girdle");
    for c in curves {
        let (lo, mean, hi) = (
            c["min_deg"].as_f64().unwrap(),
            c["mean_deg"].as_f64().unwrap(),
            c["max_deg"].as_f64().unwrap(),
        );
        assert!(0.0 <= lo && lo <= mean && mean <= hi && hi <= 180.0);
    }

    let ok_file = dir.path().join("ok.bvh");
    let (code, stdout, _) = mocurve(&["inspect", ok_file.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("l_thigh") && stdout.contains("3 frames"),
        "{stdout}"
    );
}

#[test]
fn usage_errors_exit_with_2() {
    assert_eq!(mocurve(&["inspect"]).0, 2);
    assert_eq!(mocurve(&["frobnicate"]).0, 2);
    let ok = common::test_data().join("good/minimal.bvh");
    let (code, _, stderr) = mocurve(&[
        "inspect",
        "--mapping",
        "/nonexistent.toml",
        ok.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("nonexistent.toml"), "{stderr}");
    let (code, _, _) = mocurve(&["inspect", "--fps", "-3", ok.to_str().unwrap()]);
    assert_eq!(code, 2);
}

#[test]
fn a_missing_path_is_a_failed_file_not_a_crash() {
    let (code, stdout, _) = mocurve(&["inspect", "--json", "/no/such/take.bvh"]);
    assert_eq!(code, 1);
    let records: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(
        records[0]["error"]
            .as_str()
            .unwrap()
            .contains("/no/such/take.bvh")
    );
}

#[test]
fn a_file_that_cannot_be_written_exits_3_naming_it_and_its_cause() {
    let dir = common::test_data().join("good");
    let out = "/nonexistent-dir/curves.npy";
    let (code, _, stderr) = mocurve(&["export-curves", dir.to_str().unwrap(), "--out", out]);
    assert_eq!(code, 3, "{stderr}");
    assert!(
        stderr.starts_with("mocurve: cannot write /nonexistent-dir/curves.npy: "),
        "{stderr}"
    );
    assert_eq!(
        stderr.lines().count(),
        1,
        "the chain is printed once: {stderr}"
    );
}

#[cfg(feature = "gui")]
#[test]
fn a_screenshot_without_a_display_fails_clearly_with_exit_2() {
    let out_dir = tempfile::tempdir().unwrap();
    let png = out_dir.path().join("shot.png");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mocurve"))
        .args(["--query", "walk_normal_001.bvh", "--screenshot"])
        .arg(&png)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(stderr.contains("cannot open the window"), "{stderr}");
    assert!(!png.exists());
    // Frames need a query.
    let (code, _, stderr) = mocurve(&["gui", "--query-frames", "0..10"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--query"), "{stderr}");
}
