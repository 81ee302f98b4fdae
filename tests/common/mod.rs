//! Helpers shared by the integration tests.
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]
#![allow(dead_code)]

use std::path::PathBuf;

pub mod gltf_writer;
#[cfg(feature = "gui")]
pub mod storage;
pub mod takes;
#[cfg(feature = "gui")]
pub mod ui;

/// The real motion-capture folder: `MOCURVE_DATA`, else `../shared/mocap` beside the repo.
/// Returns None (and says why) when it is absent, except under CI, where that is a failure.
pub fn mocap_dir() -> Option<PathBuf> {
    let dir = match std::env::var_os("MOCURVE_DATA") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/mocap"),
    };
    if dir.join("bandai1").is_dir() {
        return Some(dir);
    }
    let message = format!(
        "real motion data not found at {} (set MOCURVE_DATA to the folder holding bandai1/ and odd/)",
        dir.display()
    );
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("{message}; CI needs it");
    }
    eprintln!("skipping: {message}");
    None
}

/// The test data folder of this repository.
pub fn test_data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// The `Frames:` a BVH file declares, read without the parser under test.
pub fn declared_frames(path: &std::path::Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("Frames:"))
        .unwrap();
    line.trim_start()["Frames:".len()..].trim().parse().unwrap()
}

/// Pearson correlation of two equal-length series.
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let ma = a.iter().sum::<f64>() / n;
    let mb = b.iter().sum::<f64>() / n;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

/// Runs the mocurve binary; returns (exit code, stdout, stderr).
pub fn mocurve(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mocurve"))
        .args(args)
        // The feature index of `query` goes under target/, not into the user's cache.
        .env(
            "XDG_CACHE_HOME",
            std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("cache"),
        )
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// Four clips of the embedded demo library, of four actions.
pub const SOME_DEMO: [&str; 4] = [
    "walk_normal_001.bvh",
    "run_fast_001.bvh",
    "bow_slow_001.bvh",
    "kick_big_001.bvh",
];

/// Writes the named files of the embedded demo library into `dir`.
pub fn write_demo_files(dir: &std::path::Path, names: &[&str]) {
    for name in names {
        let text = mocurve::library::demo::FILES
            .iter()
            .find(|(n, _)| n == name)
            .unwrap()
            .1;
        std::fs::write(dir.join(name), text).unwrap();
    }
}

/// Every feature of every method of `evaluate` equal (within 1e-6: degrees for the curves,
/// trunk lengths for the positions).
pub fn assert_same_features(a: &mocurve::library::Clip, b: &mocurve::library::Clip, what: &str) {
    let (ha, hb) = (a.with_heading(), b.with_heading());
    assert_eq!(
        ha.curve_count(),
        14,
        "{what}: the bone angles and the heading curves"
    );
    for k in 0..ha.curve_count() {
        let name = &ha.names()[k];
        for (f, (x, y)) in ha.curve(k).iter().zip(hb.curve(k)).enumerate() {
            assert!((x - y).abs() < 1e-6, "{what} {name} frame {f}: {x} vs {y}");
        }
    }
    let (pa, pb) = (
        mocurve::eval::evaluate::body_frame_positions(a),
        mocurve::eval::evaluate::body_frame_positions(b),
    );
    assert_eq!(pa.len(), 39);
    for (d, (x, y)) in pa.iter().zip(&pb).enumerate() {
        for (f, (p, q)) in x.iter().zip(y).enumerate() {
            assert!(
                (p - q).abs() < 1e-6,
                "{what} position {d} frame {f}: {p} vs {q}"
            );
        }
    }
}
