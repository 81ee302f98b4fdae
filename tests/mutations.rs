//! Real files, mutated (truncated, bytes flipped, lines deleted or duplicated), go through the
//! whole loader: it returns a clip or a typed error naming the file, and never panics.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::library::{LoadOptions, load_clip};
use proptest::prelude::*;
use std::path::PathBuf;

#[derive(Debug, Clone)]
enum Mutation {
    Truncate(f64),
    Flip(Vec<(f64, u8)>),
    DeleteLine(f64),
    DuplicateLine(f64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0.0..1.0f64).prop_map(Mutation::Truncate),
        proptest::collection::vec((0.0..1.0f64, any::<u8>()), 1..8).prop_map(Mutation::Flip),
        (0.0..1.0f64).prop_map(Mutation::DeleteLine),
        (0.0..1.0f64).prop_map(Mutation::DuplicateLine),
    ]
}

fn apply(bytes: &[u8], m: &Mutation) -> Vec<u8> {
    let at = |f: f64, n: usize| ((f * n as f64) as usize).min(n.saturating_sub(1));
    match m {
        Mutation::Truncate(f) => bytes[..at(*f, bytes.len())].to_vec(),
        Mutation::Flip(flips) => {
            let mut out = bytes.to_vec();
            for (f, x) in flips {
                let i = at(*f, out.len());
                out[i] ^= x | 1;
            }
            out
        }
        Mutation::DeleteLine(f) | Mutation::DuplicateLine(f) => {
            let mut lines: Vec<&[u8]> = bytes.split_inclusive(|&b| b == b'\n').collect();
            let i = at(*f, lines.len());
            if matches!(m, Mutation::DeleteLine(_)) {
                lines.remove(i);
            } else {
                lines.insert(i, lines[i]);
            }
            lines.concat()
        }
    }
}

/// A few real files of each convention, cut to their first 400 lines to keep cases fast.
fn seeds() -> Vec<(String, Vec<u8>)> {
    let Some(dir) = common::mocap_dir() else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("odd"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "bvh"))
        .collect();
    files.sort();
    files.push(dir.join("bandai1/dataset-1_walk_normal_001.bvh"));
    files
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            let cut: Vec<u8> = bytes
                .split_inclusive(|&b| b == b'\n')
                .take(400)
                .flatten()
                .copied()
                .collect();
            (p.file_name().unwrap().to_string_lossy().to_string(), cut)
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn mutated_real_files_load_or_fail_with_a_typed_error(
        which in 0usize..16,
        m in mutation(),
    ) {
        let seeds = seeds();
        if seeds.is_empty() {
            return Ok(());
        }
        let (name, bytes) = &seeds[which % seeds.len()];
        let mutated = apply(bytes, &m);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        std::fs::write(&path, &mutated).unwrap();
        match load_clip(&path, &LoadOptions::default()) {
            Ok(clip) => {
                prop_assert_eq!(clip.curves.curve_count(), 10);
                prop_assert!(!clip.curves.is_empty());
            }
            Err(error) => {
                prop_assert_eq!(&error.path, &path);
                prop_assert!(error.to_string().contains(name.as_str()), "{}", error);
            }
        }
    }
}
