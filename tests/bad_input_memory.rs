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
    fbx_and_gltf_loading_allocates_within_the_value_budget();
}

/// (Part of the one test above, which calls it last.) FBX and glTF: real files, truncated and byte-flipped copies, and a GLB whose keys claim a
/// billion seconds allocate at most their value budget (8 channel values, 64 bytes, an input
/// byte, at least 8 MiB; `motion::sampled::value_budget`) over a small multiple of their size.
/// (ufbx's own allocations are C's, which this counter does not see; `LoadOpts` caps them at
/// 64 times the file plus 256 MiB.)
fn fbx_and_gltf_loading_allocates_within_the_value_budget() {
    let dir = tempfile::tempdir().unwrap();
    let mut files =
        vec![common::test_data().join("exporters/maya_kenney_character_7700_binary.fbx")];
    let bvh = common::mocap_dir()
        .map(|d| d.join("bandai1/dataset-1_byebye_angry_001.bvh"))
        .unwrap_or_else(|| common::test_data().join("good/minimal.bvh"));
    let motion = load_clip(&bvh, &LoadOptions::default()).unwrap().motion;
    let clip = [common::gltf_writer::Clip {
        name: "take",
        frames: 0..motion.frame_count(),
        interpolation: "LINEAR",
    }];
    let (doc, mut bin) = common::gltf_writer::document(&motion, &clip);
    let glb = dir.path().join("take.glb");
    std::fs::write(&glb, common::gltf_writer::glb(&doc, &bin)).unwrap();
    // The first accessor is the key times, from byte 0: the last key a billion seconds on.
    let last = (motion.frame_count() - 1) * 4;
    bin[last..last + 4].copy_from_slice(&1e9f32.to_le_bytes());
    let absurd = dir.path().join("billion.glb");
    std::fs::write(&absurd, common::gltf_writer::glb(&doc, &bin)).unwrap();
    files.extend([glb.clone(), absurd]);
    if let Some(data) = common::mocap_dir() {
        files.push(data.join("fbx/cmu_131_03.fbx"));
        files.push(data.join("gltf/cmu_131_03.glb"));
    }
    let originals = files.clone();
    for (n, original) in originals.iter().enumerate() {
        let bytes = std::fs::read(original).unwrap();
        let ext = original.extension().unwrap().to_string_lossy().to_string();
        for i in 1..=4 {
            let cut = dir.path().join(format!("cut{n}_{i}.{ext}"));
            std::fs::write(&cut, &bytes[..bytes.len() * i / 5]).unwrap();
            let mut flipped = bytes.clone();
            let at = bytes.len() * (2 * i + 1) / 10;
            flipped[at] ^= 0x5a;
            let flip = dir.path().join(format!("flip{n}_{i}.{ext}"));
            std::fs::write(&flip, &flipped).unwrap();
            files.extend([cut, flip]);
        }
    }
    for path in files {
        let size = std::fs::metadata(&path).unwrap().len() as usize;
        let peak = peak_while_loading(&path);
        let limit = 6 * size + 64 * 8 * size / 8 + (12 << 20);
        assert!(
            peak <= limit,
            "{}: {peak} bytes allocated for a {size}-byte file",
            path.display()
        );
    }
    match load_clip(&dir.path().join("billion.glb"), &LoadOptions::default()) {
        Err(error) => assert!(
            matches!(error.kind, mocurve::motion::LoadErrorKind::TooLong { .. }),
            "{error}"
        ),
        Ok(clip) => panic!(
            "a billion seconds loaded: {} frames",
            clip.motion.frame_count()
        ),
    }
}
