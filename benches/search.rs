//! Search benchmarks on the SPEC §9 set: 270 motions x 10 curves built from bandai1 (seed 1),
//! epsilon 0.2, exact 1-NN, each query one of the set's first 50 motions left out of its own
//! search. `cargo bench --bench search`. Before timing, it prints the pruning power of every
//! bound at every length, and the cDTW kernels' nanoseconds per cell.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "benchmarks fail loudly"
)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use mocurve::curve::BoneAngleCurves;
use mocurve::eval::dataset::build_set;
use mocurve::library::{Library, LoadOptions};
use mocurve::search::dtw::{cdtw, cdtw_lanes};
use mocurve::search::{
    BoundMode, CostMode, IndexParams, NoSink, QueryKind, ScanOptions, SearchIndex, scan,
};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

const MOTIONS: usize = 270;
const QUERIES: usize = 50;

fn clips() -> Option<Vec<BoneAngleCurves>> {
    let root = std::env::var_os("MOCURVE_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/mocap"));
    let dir = root.join("bandai1");
    if !dir.is_dir() {
        eprintln!("skipping: no bandai1 under {}", root.display());
        return None;
    }
    let library = Library::load(&dir, &LoadOptions::default(), &|_| {});
    Some(library.clips.into_iter().map(|c| c.curves).collect())
}

fn index_at(clips: &[BoneAngleCurves], length: usize) -> SearchIndex {
    let set: Vec<BoneAngleCurves> = build_set(clips, MOTIONS, length, 1)
        .into_iter()
        .map(|m| m.curves)
        .collect();
    SearchIndex::build(
        &set,
        IndexParams {
            length,
            ..IndexParams::default()
        },
    )
    .unwrap()
}

fn options(q: usize, bound: BoundMode) -> ScanOptions {
    ScanOptions {
        kind: QueryKind::Nearest(1),
        bound,
        cost: CostMode::Paper,
        threads: 2,
        exclude: vec![q],
        ..ScanOptions::default()
    }
}

fn report_pruning(clips: &[BoneAngleCurves]) {
    for length in [32, 64, 128, 256, 512, 1024] {
        let index = index_at(clips, length);
        let mut line = format!("length {length:>4}: P2");
        for bound in BoundMode::ALL {
            if bound == BoundMode::None {
                continue;
            }
            let (mut p2, mut times) = (0.0, Vec::new());
            for q in 0..QUERIES {
                let t = Instant::now();
                let r = scan(
                    &index,
                    &index.motions[q],
                    &options(q, bound),
                    &AtomicBool::new(false),
                    &NoSink,
                )
                .unwrap();
                times.push(t.elapsed().as_secs_f64() * 1e3);
                p2 += r.stats.pruning_power;
            }
            times.sort_by(f64::total_cmp);
            line += &format!(
                "  {} {:.1}% ({:.2} ms)",
                bound.name(),
                100.0 * p2 / QUERIES as f64,
                times[QUERIES / 2]
            );
        }
        eprintln!("{line}");
    }
}

fn kernels(c: &mut Criterion, clips: &[BoneAngleCurves]) {
    let mut group = c.benchmark_group("cdtw_kernel");
    for length in [256, 1024] {
        let index = index_at(clips, length);
        let r = index.params.band();
        let cells: usize = (0..length)
            .map(|i| (i + r).min(length - 1) + 1 - i.saturating_sub(r))
            .sum();
        let a = index.motions[0].curves[0].values.clone();
        let b: Vec<Vec<f64>> = (1..5)
            .map(|i| index.motions[i].curves[0].values.clone())
            .collect();
        eprintln!("length {length}: {cells} cells per cDTW");
        group.bench_function(BenchmarkId::new("anti_diagonal", length), |bench| {
            bench.iter(|| cdtw(&a, &b[0], r, CostMode::Paper, f64::INFINITY))
        });
        group.bench_function(BenchmarkId::new("four_lanes", length), |bench| {
            bench.iter(|| cdtw_lanes(&a, [&b[0], &b[1], &b[2], &b[3]], r, CostMode::Paper))
        });
    }
    group.finish();
}

fn queries(c: &mut Criterion, clips: &[BoneAngleCurves]) {
    let mut group = c.benchmark_group("exact_1nn_270_motions");
    group.sample_size(50);
    for length in [256, 1024] {
        let index = index_at(clips, length);
        for bound in [BoundMode::Cascade, BoundMode::None] {
            let mut q = 0;
            group.bench_function(BenchmarkId::new(bound.name(), length), |bench| {
                bench.iter(|| {
                    q = (q + 1) % QUERIES;
                    scan(
                        &index,
                        &index.motions[q],
                        &options(q, bound),
                        &AtomicBool::new(false),
                        &NoSink,
                    )
                    .unwrap()
                    .matches[0]
                        .motion
                })
            });
        }
    }
    group.finish();
}

fn all(c: &mut Criterion) {
    let Some(clips) = clips() else { return };
    report_pruning(&clips);
    kernels(c, &clips);
    queries(c, &clips);
}

criterion_group!(benches, all);
criterion_main!(benches);
