//! Loading benchmarks: parse + forward kinematics + bone-angle curves over bandai1, and the
//! same motions read from FBX, GLB and BVH.
//!
//! `cargo bench --bench load` (needs ../shared/mocap or MOCURVE_DATA). Reports the
//! single-thread throughput (MB/s per core) from text already in memory, and the wall time of
//! `Library::load` over the folder with all cores.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "benchmarks fail loudly"
)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mocurve::library::{Clip, Library, LoadOptions};
use mocurve::motion::{parse_binary_motions, parse_bvh_text};
use std::path::{Path, PathBuf};

fn bandai_dir() -> Option<PathBuf> {
    let root = std::env::var_os("MOCURVE_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/mocap"));
    let dir = root.join("bandai1");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: no bandai1 under {}", root.display());
        None
    }
}

fn load(c: &mut Criterion) {
    let Some(dir) = bandai_dir() else { return };
    let mut files: Vec<(PathBuf, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "bvh"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .collect();
    files.sort();
    let bytes: usize = files.iter().map(|(_, t)| t.len()).sum();
    let options = LoadOptions::default();

    let mut group = c.benchmark_group("bandai1");
    group.sample_size(20);
    group.throughput(Throughput::Bytes(bytes as u64));
    group.bench_function("parse_fk_curves_one_thread", |b| {
        b.iter(|| {
            let mut frames = 0;
            for (path, text) in &files {
                let motion = parse_bvh_text(path, text).unwrap();
                let clip = Clip::from_motion(motion, &options).unwrap();
                frames += clip.curves.len();
            }
            frames
        })
    });
    group.bench_function("parse_only_one_thread", |b| {
        b.iter(|| {
            files
                .iter()
                .map(|(path, text)| parse_bvh_text(path, text).unwrap().frame_count())
                .sum::<usize>()
        })
    });
    group.bench_function("library_load_all_cores", |b| {
        b.iter(|| {
            let library = Library::load(Path::new(&dir), &options, &|_| {});
            assert_eq!(library.clips.len(), 174);
            library.clips.len()
        })
    });
    group.finish();
}

/// The 31 motions of fbx/ and gltf/ and their BVH twins, from bytes in memory to clips on one
/// thread: MB/s from the throughput, clips/s as 31 over the time of one iteration.
fn formats(c: &mut Criterion) {
    let Some(dir) = bandai_dir() else { return };
    let root = dir.parent().unwrap().to_path_buf();
    let read = |folder: &str, ext: &str| -> Vec<(PathBuf, Vec<u8>)> {
        let mut files: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(root.join(folder))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == ext))
            .map(|p| {
                let bytes = std::fs::read(&p).unwrap();
                (p, bytes)
            })
            .collect();
        files.sort();
        files
    };
    let fbx = read("fbx", "fbx");
    let glb = read("gltf", "glb");
    let twins: Vec<(PathBuf, Vec<u8>)> = fbx
        .iter()
        .map(|(p, _)| {
            let stem = p.file_stem().unwrap().to_string_lossy().to_string();
            let path = ["bandai1", "odd"]
                .iter()
                .map(|d| root.join(d).join(format!("{stem}.bvh")))
                .find(|p| p.is_file())
                .unwrap();
            let bytes = std::fs::read(&path).unwrap();
            (path, bytes)
        })
        .collect();
    let options = LoadOptions::default();
    let read_options = options.read_options();
    let mut group = c.benchmark_group("formats_31_clips");
    group.sample_size(10);
    for (name, files) in [("fbx", &fbx), ("glb", &glb), ("bvh", &twins)] {
        let bytes: usize = files.iter().map(|(_, b)| b.len()).sum();
        group.throughput(Throughput::Bytes(bytes as u64));
        group.bench_function(format!("{name}_to_clips_one_thread"), |b| {
            b.iter(|| {
                let mut frames = 0;
                for (path, bytes) in files {
                    let motions = if name == "bvh" {
                        let text = std::str::from_utf8(bytes).unwrap();
                        vec![parse_bvh_text(path, text).unwrap()]
                    } else {
                        parse_binary_motions(path, bytes, &read_options).unwrap()
                    };
                    for motion in motions {
                        frames += Clip::from_motion(motion, &options).unwrap().curves.len();
                    }
                }
                frames
            })
        });
    }
    group.finish();
}

criterion_group!(benches, load, formats);
criterion_main!(benches);
