//! The feature index: opening ../shared/mocap (240 clips since FBX and glTF are read: 178 BVH,
//! 31 FBX, 31 GLB; every subfolder) cold (no index: parse every file, build the features,
//! write the index) against warm (index present and current: stat the files, read and check the
//! index). `cargo bench --bench cache`.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "benchmarks fail loudly"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use mocurve::library::cache::FeatureCache;
use mocurve::library::{Library, LoadOptions};
use mocurve::search::{IndexParams, SearchIndex};
use std::path::PathBuf;

fn cache(c: &mut Criterion) {
    let root = std::env::var_os("MOCURVE_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/mocap"));
    if !root.is_dir() {
        eprintln!("skipping: no motion data at {}", root.display());
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let store = FeatureCache::new(dir.path());
    let params = IndexParams::default();
    let options = LoadOptions::default();
    let file = store.file_for(&root);
    let mut group = c.benchmark_group("open_library");
    group.sample_size(20);
    group.bench_function("no_index", |b| {
        b.iter(|| {
            let library = Library::load(&root, &options, &|_| {});
            let curves: Vec<_> = library.clips.iter().map(|c| c.curves.clone()).collect();
            SearchIndex::build(&curves, params).unwrap()
        })
    });
    group.bench_function("cold", |b| {
        b.iter(|| {
            let _ = std::fs::remove_file(&file);
            store.open(&root, &options, params).unwrap()
        })
    });
    store.open(&root, &options, params).unwrap();
    group.bench_function("warm", |b| {
        b.iter(|| {
            let opened = store.open(&root, &options, params).unwrap();
            assert_eq!(opened.report.parsed, 0);
            opened
        })
    });
    group.finish();
    let size = std::fs::metadata(&file).map_or(0, |m| m.len());
    eprintln!("index file: {size} bytes for {}", root.display());
}

criterion_group!(benches, cache);
criterion_main!(benches);
