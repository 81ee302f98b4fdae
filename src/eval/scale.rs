//! The large-library benchmark (`mocurve scale`): an index of N variants of real clips
//! ([`crate::synth::variants`]) built straight into the index, one variant at a time, then exact
//! 1-NN queries by fresh variants, timed, with brute force as the oracle for the first few.

use crate::curve::BoneAngleCurves;
use crate::search::{
    BoundMode, CostMode, IndexParams, MotionFeatures, NoSink, QueryKind, ScanOptions, SearchError,
    SearchIndex, scan,
};
use crate::synth::variants::{VariantParams, variant};
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Resident memory of this process, from /proc/self/status (Linux); None elsewhere.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Memory {
    /// VmRSS: resident now.
    pub resident: u64,
    /// VmHWM: the most ever resident.
    pub peak: u64,
}

/// Reads [`Memory`] for this process.
pub fn memory() -> Option<Memory> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| {
        text.lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kb| kb.parse::<u64>().ok())
            .map(|kb| kb * 1024)
    };
    Some(Memory {
        resident: field("VmRSS:")?,
        peak: field("VmHWM:")?,
    })
}

/// What to build and run.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleConfig {
    pub count: usize,
    pub queries: usize,
    /// Queries also answered by brute force, whose answers must agree.
    pub check: usize,
    pub seed: u64,
    pub threads: usize,
    pub index: IndexParams,
    pub variants: VariantParams,
    pub bound: BoundMode,
    pub cost: CostMode,
    /// Where to save the index (`DIR/index.arrow`), right after it is built.
    pub save_index: Option<std::path::PathBuf>,
}

impl ScaleConfig {
    /// The generator's parameters at the index's working length.
    fn variant_params(&self) -> VariantParams {
        VariantParams {
            length: self.index.length,
            ..self.variants
        }
    }
}

/// The command line's defaults: 100,000 motions, 50 queries, 3 checked, 2 threads, the
/// default index and generator, the cascade and the paper's cost.
impl Default for ScaleConfig {
    fn default() -> Self {
        Self {
            count: 100_000,
            queries: 50,
            check: 3,
            seed: 1,
            threads: 2,
            index: IndexParams::default(),
            variants: VariantParams::default(),
            bound: BoundMode::Cascade,
            cost: CostMode::Paper,
            save_index: None,
        }
    }
}

/// Median, 90th percentile and extremes of a sample, in milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Times {
    pub median: f64,
    pub p90: f64,
    pub min: f64,
    pub max: f64,
}

impl Times {
    pub fn of(samples: &[f64]) -> Self {
        let mut s = samples.to_vec();
        s.sort_by(f64::total_cmp);
        let at = |q: f64| {
            s.get(((s.len() as f64 - 1.0) * q).round() as usize)
                .copied()
                .unwrap_or(0.0)
        };
        Self {
            median: at(0.5),
            p90: at(0.9),
            min: s.first().copied().unwrap_or(0.0),
            max: s.last().copied().unwrap_or(0.0),
        }
    }
}

/// The benchmark's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScaleReport {
    pub machine: String,
    pub motions: usize,
    pub curves: usize,
    pub length: usize,
    pub epsilon: f64,
    pub bound: String,
    pub threads: usize,
    /// Generating and indexing every variant, wall time.
    pub build_ms: f64,
    /// Bytes of the curves plus their upper and lower envelopes (the target's yardstick).
    pub curve_envelope_bytes: u64,
    /// Heap bytes of the whole index (simplifications and coarse envelopes too).
    pub index_bytes: u64,
    /// Resident memory before building, after building, and the peak over the whole run.
    pub memory_before: Option<Memory>,
    pub memory_after_build: Option<Memory>,
    pub peak_resident: Option<u64>,
    /// peak_resident / curve_envelope_bytes.
    pub peak_ratio: Option<f64>,
    pub query_ms: Times,
    pub queries: usize,
    pub mean_pruning_power: f64,
    pub mean_full_dtw: f64,
    /// Per query, on average: candidates never visited (their ordering bound reached the
    /// answer), pruned by the cascade's tighter bounds, and abandoned during cDTW.
    pub mean_pruned_by_order: f64,
    pub mean_pruned_by_bound: f64,
    pub mean_abandoned: f64,
    /// Brute-force times and agreement for the checked queries.
    pub brute_force_ms: Times,
    pub checked: usize,
    pub agreed: usize,
    /// With `save_index`: the file written, or why it could not be.
    pub saved_index: Option<super::scale_save::SavedIndex>,
    pub save_error: Option<String>,
}

/// Builds the index of `config.count` variants of `sources`, in parallel, each variant dropped
/// as soon as its features are built.
pub fn build_index(
    sources: &[BoneAngleCurves],
    config: &ScaleConfig,
) -> Result<SearchIndex, SearchError> {
    config.index.validate()?;
    let names = sources
        .first()
        .map(|c| c.names().to_vec())
        .ok_or(SearchError::EmptyLibrary)?;
    let variants = config.variant_params();
    let motions: Vec<MotionFeatures> = (0..config.count as u64)
        .into_par_iter()
        .filter_map(|i| variant(sources, i, config.seed, &variants))
        .map(|(curves, _)| MotionFeatures::from_resampled(&curves, &config.index))
        .collect();
    let index = SearchIndex::from_motions(config.index, names, motions);
    // The first-pass table is part of the build (else the first query would pay for it).
    index.first_pass();
    Ok(index)
}

/// The query variants: the same generator on another stream, so no query is in the index.
pub fn query_variants(sources: &[BoneAngleCurves], config: &ScaleConfig) -> Vec<MotionFeatures> {
    let variants = config.variant_params();
    (0..config.queries as u64)
        .filter_map(|i| variant(sources, i, !config.seed, &variants))
        .map(|(curves, _)| MotionFeatures::from_resampled(&curves, &config.index))
        .collect()
}

/// Runs the benchmark. `progress` hears each phase's name.
pub fn run(
    sources: &[BoneAngleCurves],
    config: &ScaleConfig,
    progress: &dyn Fn(&str),
) -> Result<ScaleReport, SearchError> {
    let memory_before = memory();
    progress("building the index");
    let started = Instant::now();
    let index = build_index(sources, config)?;
    let build_ms = started.elapsed().as_secs_f64() * 1e3;
    let memory_after_build = memory();
    let (mut saved_index, mut save_error) = (None, None);
    if let Some(dir) = &config.save_index {
        progress("saving the index");
        match super::scale_save::save(&index, dir) {
            Ok(saved) => saved_index = Some(saved),
            Err(e) => save_error = Some(format!("{}: {e}", dir.display())),
        }
    }
    let mut curve_envelope_bytes = 0u64;
    let mut index_bytes = (std::mem::size_of::<MotionFeatures>() * index.motions.capacity()
        + index.first_pass().heap_bytes()) as u64;
    for motion in &index.motions {
        index_bytes += motion.heap_bytes() as u64;
        for curve in &motion.curves {
            curve_envelope_bytes += curve.curve_envelope_bytes() as u64;
        }
    }
    let queries = query_variants(sources, config);
    let options = |bound: BoundMode| ScanOptions {
        kind: QueryKind::Nearest(1),
        bound,
        cost: config.cost,
        threads: config.threads,
        ..ScanOptions::default()
    };
    progress("querying");
    let cancel = AtomicBool::new(false);
    let (mut times, mut p2, mut full) = (Vec::new(), 0.0, 0.0);
    let (mut by_order, mut by_bound, mut abandoned) = (0.0, 0.0, 0.0);
    let mut answers = Vec::new();
    for query in &queries {
        let t = Instant::now();
        let result = scan(&index, query, &options(config.bound), &cancel, &NoSink)?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
        p2 += result.stats.pruning_power;
        full += result.stats.full_dtw as f64;
        by_order += result.stats.pruned_by_order as f64;
        by_bound += result.stats.pruned_by_bound as f64;
        abandoned += result.stats.abandoned as f64;
        answers.push(result.matches.first().map(|m| (m.motion, m.distance)));
    }
    progress("checking against brute force");
    let (mut brute, mut agreed) = (Vec::new(), 0);
    let checked = config.check.min(queries.len());
    for (query, answer) in queries.iter().zip(&answers).take(checked) {
        let t = Instant::now();
        let result = scan(&index, query, &options(BoundMode::None), &cancel, &NoSink)?;
        brute.push(t.elapsed().as_secs_f64() * 1e3);
        let truth = result.matches.first().map(|m| (m.motion, m.distance));
        let same = match (answer, truth) {
            (Some((a, da)), Some((b, db))) => {
                *a == b || (da - db).abs() <= 1e-9 * db.abs().max(1.0)
            }
            (None, None) => true,
            _ => false,
        };
        agreed += usize::from(same);
    }
    let peak_resident = memory().map(|m| m.peak);
    let n = queries.len().max(1) as f64;
    Ok(ScaleReport {
        machine: super::report::machine_line(),
        motions: index.len(),
        curves: index.curve_names.len(),
        length: config.index.length,
        epsilon: config.index.epsilon,
        bound: config.bound.name().to_string(),
        threads: config.threads,
        build_ms,
        curve_envelope_bytes,
        index_bytes,
        memory_before,
        memory_after_build,
        peak_resident,
        peak_ratio: peak_resident.map(|p| p as f64 / curve_envelope_bytes.max(1) as f64),
        query_ms: Times::of(&times),
        queries: queries.len(),
        mean_pruning_power: p2 / n,
        mean_full_dtw: full / n,
        mean_pruned_by_order: by_order / n,
        mean_pruned_by_bound: by_bound / n,
        mean_abandoned: abandoned / n,
        brute_force_ms: Times::of(&brute),
        checked,
        agreed,
        saved_index,
        save_error,
    })
}
