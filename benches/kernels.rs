//! Criterion benchmarks of the kernels on real-shaped curves (the demo library's, so no data
//! download is needed), at working lengths 128 and 1024, epsilon 0.2, paper cost:
//! each bound, the envelope, the simplifications, the outlier area, and one cDTW.
//! `cargo bench --bench kernels`.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "benchmarks fail loudly"
)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use mocurve::curve::envelope::Envelope;
use mocurve::curve::geometry::outlier_area;
use mocurve::curve::simplify::{lowe, lowe_upper};
use mocurve::search::bounds::{
    SegmentMeans, TimeLevels, lb_keogh, lb_keogh_lowe_full, lb_keogh_lowe_paper, lb_keogh_lowe_seg,
    lb_kim, lb_segment_means, lb_time_aware,
};
use mocurve::search::dtw::cdtw;
use mocurve::search::index::{CurveFeatures, SEGMENT};
use mocurve::search::{CostMode, IndexParams, MotionFeatures, SearchIndex};
use std::hint::black_box;

fn pair(length: usize) -> (CurveFeatures, CurveFeatures, IndexParams) {
    let library = mocurve::library::demo::library();
    let params = IndexParams {
        length,
        ..IndexParams::default()
    };
    // A walk against a run: different enough that bounds are not trivially zero.
    let find = |name: &str| {
        library
            .clips
            .iter()
            .find(|c| c.file_name() == name)
            .unwrap()
            .curves
            .resampled(length)
    };
    let (a, b) = (find("walk_normal_001.bvh"), find("run_normal_001.bvh"));
    (
        CurveFeatures::new(a.curve(3).to_vec(), &params),
        CurveFeatures::new(b.curve(3).to_vec(), &params),
        params,
    )
}

fn kernels(c: &mut Criterion) {
    let cost = CostMode::Paper;
    let mut group = c.benchmark_group("kernels");
    for length in [128, 1024] {
        let (q, v, params) = pair(length);
        let r = params.band();
        let id = |name: &str| BenchmarkId::new(name, length);
        group.bench_function(id("lb_kim"), |b| {
            b.iter(|| lb_kim(black_box(&q.values), black_box(&v.values), cost))
        });
        group.bench_function(id("lb_keogh"), |b| {
            b.iter(|| {
                lb_keogh(
                    black_box(&q.envelope),
                    black_box(&v.values),
                    cost,
                    f64::INFINITY,
                )
            })
        });
        let single = SearchIndex::from_motions(
            params,
            vec!["curve".into()],
            vec![MotionFeatures {
                curves: vec![v.clone()],
            }],
        );
        let pass = single.first_pass();
        let means = SegmentMeans::new(&q.values, &q.envelope, SEGMENT, pass.origin, pass.step);
        group.bench_function(id("lb_segment_means"), |b| {
            b.iter(|| {
                lb_segment_means(
                    black_box(&means),
                    &pass.mean[..pass.segments],
                    &pass.upper[..pass.segments],
                    &pass.lower[..pass.segments],
                    cost,
                )
            })
        });
        let levels = TimeLevels::new(&q.values, r, cost);
        let mut scratch = Vec::new();
        group.bench_function(id("time_levels_bound"), |b| {
            b.iter(|| levels.bound(black_box(&v.values), cost, &mut scratch))
        });
        group.bench_function(id("time_levels_new"), |b| {
            b.iter(|| TimeLevels::new(black_box(&q.values), r, cost))
        });
        group.bench_function(id("lb_time_aware_exact"), |b| {
            b.iter(|| lb_time_aware(black_box(&q.values), &v.values, r, cost, f64::INFINITY))
        });
        group.bench_function(id("lb_keogh_lowe_paper"), |b| {
            b.iter(|| lb_keogh_lowe_paper(black_box(&v.lowe), black_box(&q.lowe)))
        });
        group.bench_function(id("lb_keogh_lowe_full"), |b| {
            b.iter(|| lb_keogh_lowe_full(black_box(&v.values), black_box(&q.lowe), length, cost))
        });
        group.bench_function(id("lb_keogh_lowe_seg"), |b| {
            b.iter(|| lb_keogh_lowe_seg(black_box(&v.lowe), black_box(&q.lowe), length, cost))
        });
        group.bench_function(id("envelope"), |b| {
            b.iter(|| Envelope::new(black_box(&q.values), r))
        });
        group.bench_function(id("lowe_curve"), |b| {
            b.iter(|| lowe(black_box(&q.values), params.sigma_curve))
        });
        group.bench_function(id("lowe_upper_envelope"), |b| {
            b.iter(|| lowe_upper(black_box(&q.envelope.upper), params.sigma_envelope))
        });
        group.bench_function(id("outlier_area"), |b| {
            b.iter(|| outlier_area(black_box(&v.lowe.curve), &q.lowe.upper, &q.lowe.lower))
        });
        group.bench_function(id("features_of_one_curve"), |b| {
            b.iter(|| CurveFeatures::new(black_box(q.values.clone()), &params))
        });
        group.bench_function(id("cdtw"), |b| {
            b.iter(|| cdtw(black_box(&q.values), &v.values, r, cost, f64::INFINITY))
        });
    }
    group.finish();
}

criterion_group!(benches, kernels);
criterion_main!(benches);
