//! The long-take benchmark of the subsequence search: takes made in memory of variants of real
//! clips ([`crate::synth::variants`]: cropped, time-warped, mixed, noised; each 2 to 8 seconds
//! at the working rate) one after the other, queries made of fresh variants, then exact k-NN
//! over every window timed against brute force over the same windows.

use super::scale::{Memory, Times, memory};
use crate::curve::BoneAngleCurves;
use crate::rng::SplitMix64;
use crate::search::subseq::{self, FindOptions, Take};
use crate::search::{CostMode, NoSink, QueryKind, SearchError};
use crate::synth::variants::{VariantParams, variant};
use serde::Serialize;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// What to build and measure.
#[derive(Debug, Clone, PartialEq)]
pub struct TakesConfig {
    pub takes: usize,
    /// Minutes of each take at `fps`.
    pub minutes: f64,
    pub fps: f64,
    pub queries: usize,
    /// Query length in seconds.
    pub query_secs: f64,
    /// Queries also answered by brute force (which must agree).
    pub check: usize,
    pub k: usize,
    pub epsilon: f64,
    pub cost: CostMode,
    pub threads: usize,
    pub seed: u64,
}

impl Default for TakesConfig {
    fn default() -> Self {
        Self {
            takes: 10,
            minutes: 60.0,
            fps: 30.0,
            queries: 20,
            query_secs: 4.0,
            check: 1,
            k: 1,
            epsilon: 0.2,
            cost: CostMode::Paper,
            threads: 2,
            seed: 1,
        }
    }
}

/// What the benchmark measured.
#[derive(Debug, Clone, Serialize)]
pub struct TakesReport {
    pub takes: usize,
    pub frames: usize,
    pub windows: usize,
    pub curves: usize,
    pub query_frames: usize,
    pub band: usize,
    pub build_ms: f64,
    /// Bytes of the takes' curves (f64).
    pub curve_bytes: u64,
    pub memory_after_build: Option<Memory>,
    pub find_ms: Times,
    /// Each query's time, in order.
    pub find_ms_each: Vec<f64>,
    pub brute_force_ms: Times,
    pub mean_pruned_by_bound: f64,
    pub mean_abandoned: f64,
    pub mean_full_dtw: f64,
    pub checked: usize,
    pub agreed: usize,
}

/// A variant's parameters at a length drawn in [2 s, 8 s] at `fps`.
fn params_at(rng: &mut SplitMix64, fps: f64) -> VariantParams {
    let shortest = (2.0 * fps) as usize;
    VariantParams {
        length: shortest + rng.below(3 * shortest + 1),
        ..VariantParams::default()
    }
}

/// `config.takes` takes of `config.minutes` each, of variants of `sources` one after another.
pub fn build_takes(sources: &[BoneAngleCurves], config: &TakesConfig) -> Vec<Take> {
    let frames = (config.minutes * 60.0 * config.fps).round() as usize;
    let curves = sources.first().map_or(0, BoneAngleCurves::curve_count);
    let mut rng = SplitMix64::new(config.seed);
    let mut index = 0u64;
    (0..config.takes)
        .filter_map(|_| {
            let mut take: Vec<Vec<f64>> = (0..curves).map(|_| Vec::with_capacity(frames)).collect();
            while take.first().is_some_and(|c| c.len() < frames) {
                let params = params_at(&mut rng, config.fps);
                index += 1;
                let Some((v, _)) = variant(sources, index, config.seed, &params) else {
                    break;
                };
                for (c, k) in take.iter_mut().zip(0..) {
                    let room = frames - c.len();
                    c.extend(v.curve(k).iter().take(room));
                }
            }
            Take::new(take)
        })
        .collect()
}

/// Runs the benchmark; brute force must agree on the checked queries.
pub fn run(sources: &[BoneAngleCurves], config: &TakesConfig) -> Result<TakesReport, SearchError> {
    let started = Instant::now();
    let takes = build_takes(sources, config);
    let build_ms = started.elapsed().as_secs_f64() * 1e3;
    let memory_after_build = memory();
    let n = (config.query_secs * config.fps).round() as usize;
    let query_params = VariantParams {
        length: n,
        ..VariantParams::default()
    };
    let queries: Vec<Vec<Vec<f64>>> = (0..config.queries as u64)
        .filter_map(|i| variant(sources, i, config.seed ^ 0xABCD, &query_params))
        .map(|(v, _)| (0..v.curve_count()).map(|k| v.curve(k).to_vec()).collect())
        .collect();
    let options = FindOptions {
        kind: QueryKind::Nearest(config.k),
        epsilon: config.epsilon,
        cost: config.cost,
        threads: config.threads,
        ..FindOptions::default()
    };
    let cancel = AtomicBool::new(false);
    let (mut find_ms, mut brute_ms) = (Vec::new(), Vec::new());
    let (mut pruned, mut abandoned, mut full) = (0.0, 0.0, 0.0);
    let (mut checked, mut agreed) = (0, 0);
    let mut windows = 0;
    for (i, query) in queries.iter().enumerate() {
        let found = subseq::find(query, &takes, &options, &cancel, &NoSink)?;
        find_ms.push(found.stats.elapsed_ms);
        windows = found.stats.windows;
        pruned += found.stats.pruned_by_bound as f64;
        abandoned += found.stats.abandoned as f64;
        full += found.stats.full_dtw as f64;
        if i < config.check {
            let brute = subseq::brute(query, &takes, &options, &cancel)?;
            brute_ms.push(brute.stats.elapsed_ms);
            checked += 1;
            let places = |r: &subseq::FindResult| {
                r.matches
                    .iter()
                    .map(|m| (m.take, m.start, m.distance))
                    .collect::<Vec<_>>()
            };
            agreed += usize::from(places(&found) == places(&brute));
        }
    }
    let q = queries.len().max(1) as f64;
    let frames: usize = takes.iter().map(Take::len).sum();
    let curves = takes.first().map_or(0, |t| t.curves.len());
    Ok(TakesReport {
        takes: takes.len(),
        frames,
        windows,
        curves,
        query_frames: n,
        band: crate::search::params::band_radius(config.epsilon, n),
        build_ms,
        curve_bytes: (frames * curves * 8) as u64,
        memory_after_build,
        find_ms: Times::of(&find_ms),
        find_ms_each: find_ms.clone(),
        brute_force_ms: Times::of(&brute_ms),
        mean_pruned_by_bound: pruned / q,
        mean_abandoned: abandoned / q,
        mean_full_dtw: full / q,
        checked,
        agreed,
    })
}
