//! No input makes the loader allocate more than a small multiple of its size. One test in its
//! own binary, so the allocation counter sees nothing else.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::library::{LoadOptions, load_clip};
use peak_alloc::PeakAlloc;
use std::io::Write;

#[global_allocator]
static ALLOCATOR: PeakAlloc = PeakAlloc;

/// Peak bytes allocated while loading `path`, above what was allocated before.
fn peak_while_loading(path: &std::path::Path) -> usize {
    let before = ALLOCATOR.current_usage();
    ALLOCATOR.reset_peak_usage();
    let _ = load_clip(path, &LoadOptions::default());
    ALLOCATOR.peak_usage().saturating_sub(before)
}

#[test]
fn loading_allocates_a_small_multiple_of_the_file_size() {
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(common::test_data().join("bad"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    let dir = tempfile::tempdir().unwrap();
    // A 50 MB line of digits, and a valid hierarchy that declares 4,000,000,000 frames.
    let digits = dir.path().join("digits.bvh");
    let mut out = std::io::BufWriter::new(std::fs::File::create(&digits).unwrap());
    for _ in 0..5_000_000 {
        out.write_all(b"1234567890").unwrap();
    }
    drop(out);
    files.push(digits);
    let good = std::fs::read_to_string(common::test_data().join("good/minimal.bvh")).unwrap();
    let huge = dir.path().join("four_billion.bvh");
    std::fs::write(&huge, good.replace("Frames: 3", "Frames: 4000000000")).unwrap();
    files.push(huge);
    files.push(common::test_data().join("good/minimal.bvh"));
    if let Some(data) = common::mocap_dir() {
        files.push(data.join("odd/cmu_131_01.bvh"));
        files.push(data.join("bandai1/dataset-1_dance-short_normal_001.bvh"));
    }
    for path in files {
        let size = std::fs::metadata(&path).unwrap().len() as usize;
        let peak = peak_while_loading(&path);
        // Text in memory (1x), values as f64 (at most 4x: each takes two bytes of text), curves
        // and scratch; plus a fixed allowance for small files.
        let limit = 6 * size + (1 << 20);
        assert!(
            peak <= limit,
            "{}: {peak} bytes allocated for a {size}-byte file",
            path.display()
        );
    }
}
