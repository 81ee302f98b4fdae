//! Criterion benchmarks of the cDTW kernels on the demo library's curves at working lengths 256
//! and 1024, epsilon 0.2, paper and abs cost: one pair ([`cdtw`]), four candidates in lanes
//! ([`cdtw_lanes`]), eight in the lanes of one vector ([`cdtw_wide`]) and the ten curves of one
//! candidate checking a finite threshold as a visit does ([`cdtw_sum`]). Throughput is in band
//! cells, so criterion's "Gelem/s" is cells per ns. `cargo bench --bench lanes`.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "benchmarks fail loudly"
)]

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mocurve::search::dtw::{LANES, Tails, WIDE, cdtw, cdtw_lanes, cdtw_sum, cdtw_wide};
use mocurve::search::{CostMode, IndexParams};
use std::hint::black_box;

/// Cells inside the band |i - j| <= r of an m x m matrix.
fn band_cells(m: usize, r: usize) -> u64 {
    (0..m)
        .map(|i| (i + r).min(m - 1) - i.saturating_sub(r) + 1)
        .sum::<usize>() as u64
}

fn lanes(c: &mut Criterion) {
    let library = mocurve::library::demo::library();
    let mut group = c.benchmark_group("lanes");
    group.sample_size(20);
    for length in [256, 1024] {
        let params = IndexParams {
            length,
            ..IndexParams::default()
        };
        let r = params.band();
        // Curve 3 of the first clips: a query and WIDE different candidates.
        let curves: Vec<Vec<f64>> = library
            .clips
            .iter()
            .take(WIDE + 1)
            .map(|clip| clip.curves.resampled(length).curve(3).to_vec())
            .collect();
        let q = &curves[0];
        let others: [&[f64]; WIDE] = std::array::from_fn(|l| curves[1 + l].as_slice());
        let four: [&[f64]; LANES] = std::array::from_fn(|l| others[l]);
        let cells = band_cells(length, r);
        // The ten curves of two clips, for the single-candidate kernel: zero tails (so that
        // nothing abandons) and a finite threshold (so that it checks as a scan's visit does).
        let pair: Vec<(Vec<f64>, Vec<f64>)> = (0..10)
            .map(|k| {
                let of = |c: usize| library.clips[c].curves.resampled(length).curve(k).to_vec();
                (of(0), of(1))
            })
            .collect();
        let zeros = vec![0.0; length + 1];
        let pairs: Vec<(&[f64], &[f64], f64, Tails<'_>)> = pair
            .iter()
            .map(|(q, c)| {
                let tails = Tails {
                    rows: &zeros,
                    cols: &zeros,
                    budget: f64::INFINITY,
                };
                (q.as_slice(), c.as_slice(), 1.0, tails)
            })
            .collect();
        for (name, cost) in [("paper", CostMode::Paper), ("abs", CostMode::Abs)] {
            let id = |kernel: &str| BenchmarkId::new(format!("{kernel}/{name}"), length);
            group.throughput(Throughput::Elements(cells));
            group.bench_function(id("cdtw"), |b| {
                b.iter(|| cdtw(black_box(q), others[0], r, cost, f64::INFINITY))
            });
            group.throughput(Throughput::Elements(cells * pairs.len() as u64));
            group.bench_function(id("cdtw_sum"), |b| {
                b.iter(|| cdtw_sum(black_box(&pairs), r, cost, f64::MAX))
            });
            group.throughput(Throughput::Elements(cells * LANES as u64));
            group.bench_function(id("cdtw_lanes"), |b| {
                b.iter(|| cdtw_lanes(black_box(q), four, r, cost))
            });
            group.throughput(Throughput::Elements(cells * WIDE as u64));
            group.bench_function(id("cdtw_wide"), |b| {
                b.iter(|| cdtw_wide(black_box(q), others, r, cost, [f64::INFINITY; WIDE]))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, lanes);
criterion_main!(benches);
