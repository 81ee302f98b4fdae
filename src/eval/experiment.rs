//! The paper's experiments (SPEC §9, paper §6): on sets of motions at several working lengths,
//! P1 of the simplifications for several sigma (figure 13 a/b/c), P2 of every bound (figure 14),
//! query times with and without bounds (figure 15), the false dismissals of the paper's
//! LB_Keogh_Lowe against brute force, and how tight the bounds are (LB / cDTW).

use crate::curve::BoneAngleCurves;
use crate::curve::simplify::{lowe, lowe_lower, lowe_upper};
use crate::eval::dataset::build_set;
use crate::rng::SplitMix64;
use crate::search::bounds::{
    TimeLevels, lb_keogh, lb_keogh_lowe_full, lb_keogh_lowe_paper, lb_keogh_lowe_seg,
};
use crate::search::{
    BoundMode, CostMode, IndexParams, MotionFeatures, NoSink, QueryKind, ScanOptions, ScanResult,
    SearchError, SearchIndex, scan,
};
use serde::Serialize;
use std::sync::atomic::AtomicBool;

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentConfig {
    pub motions: usize,
    pub queries: usize,
    pub seed: u64,
    pub lengths: Vec<usize>,
    pub sigmas: Vec<f64>,
    /// Threads of the parallel scans (the paper's sequential scan always runs on one).
    pub threads: usize,
    pub epsilon: f64,
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        Self {
            motions: 270,
            queries: 50,
            seed: 1,
            lengths: vec![32, 64, 128, 256, 512, 1024],
            sigmas: vec![1.0, 2.0, 5.0, 10.0, 15.0, 20.0],
            threads: 2,
            epsilon: 0.2,
        }
    }
}

/// The modes each query runs with, brute force first (the oracle).
pub const MODES: [BoundMode; 7] = [
    BoundMode::None,
    BoundMode::Kim,
    BoundMode::Keogh,
    BoundMode::Lowe,
    BoundMode::LoweSeg,
    BoundMode::Cascade,
    BoundMode::LowePaper,
];

/// P1 at one length and sigma (percent of points kept).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct P1Row {
    pub length: usize,
    pub sigma: f64,
    pub curve_pct: f64,
    pub upper_pct: f64,
    pub lower_pct: f64,
}

/// One query under one mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QueryRow {
    pub length: usize,
    pub query: usize,
    pub mode: &'static str,
    pub exact: bool,
    pub threads: usize,
    pub answer: usize,
    pub distance: f64,
    pub brute_answer: usize,
    pub brute_distance: f64,
    /// The answer is worse than brute force's (a false dismissal of the true nearest).
    pub dismissed: bool,
    pub p2: f64,
    /// Candidates a bound pruned before any cDTW (abandoned cDTWs not counted).
    pub bound_pruned: f64,
    pub full_dtw: usize,
    pub elapsed_ms: f64,
}

/// A mode at one length, over all queries.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeRow {
    pub length: usize,
    pub mode: &'static str,
    pub exact: bool,
    pub threads: usize,
    pub queries: usize,
    pub p2_mean: f64,
    pub bound_pruned_mean: f64,
    pub full_dtw_mean: f64,
    pub time_mean_ms: f64,
    pub time_median_ms: f64,
    pub dismissals: usize,
}

/// How tight the bounds are at one length: mean of LB / cDTW over every (query, candidate).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TightnessRow {
    pub length: usize,
    pub band: usize,
    pub keogh: f64,
    pub time_levels: f64,
    /// The paper's LB_Keogh_Lowe (not a guaranteed bound: it can exceed cDTW).
    pub lowe_paper: f64,
    /// The exact LB_Keogh_Lowe, SPEC §7 form (a): S(V, Û, L̂).
    pub lowe_full: f64,
    /// The exact LB_Keogh_Lowe, SPEC §7 form (b): S(V̄, Û, L̂) less the per-segment correction.
    pub lowe_seg: f64,
    /// Mean of bound / LB_Keogh over the pairs with LB_Keogh > 0: paper form, (a), (b).
    pub paper_over_keogh: f64,
    pub full_over_keogh: f64,
    pub seg_over_keogh: f64,
    /// Mean nearest-neighbour distance over the mean distance: how far the nearest stands out.
    pub nearest_over_mean: f64,
}

/// Everything the experiment measured.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct ExperimentResults {
    pub p1: Vec<P1Row>,
    pub queries: Vec<QueryRow>,
    pub modes: Vec<ModeRow>,
    pub tightness: Vec<TightnessRow>,
    /// Clips the sets were made of, and how many clips each motion holds on average, per length.
    pub clips: usize,
    pub clips_per_motion: Vec<(usize, f64)>,
}

/// Progress of a run: `step` of `total` steps done, and what is running.
pub trait Progress {
    fn start(&self, _total: usize) {}
    fn step(&self, _what: &str) {}
}

/// No progress report.
pub struct Quiet;

impl Progress for Quiet {}

fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

fn p1_rows(index: &SearchIndex, length: usize, sigmas: &[f64]) -> Vec<P1Row> {
    sigmas
        .iter()
        .map(|&sigma| {
            let (mut kept, mut total) = ([0usize; 3], 0usize);
            for motion in &index.motions {
                for curve in &motion.curves {
                    total += curve.values.len();
                    kept[0] += lowe(&curve.values, sigma).indices.len();
                    kept[1] += lowe_upper(&curve.envelope.upper, sigma).indices.len();
                    kept[2] += lowe_lower(&curve.envelope.lower, sigma).indices.len();
                }
            }
            let pct = |k: usize| 100.0 * k as f64 / total.max(1) as f64;
            P1Row {
                length,
                sigma,
                curve_pct: pct(kept[0]),
                upper_pct: pct(kept[1]),
                lower_pct: pct(kept[2]),
            }
        })
        .collect()
}

/// Runs the experiment on `clips` (each clip's curves at its own length).
pub fn run(
    clips: &[BoneAngleCurves],
    config: &ExperimentConfig,
    progress: &dyn Progress,
) -> Result<ExperimentResults, SearchError> {
    if clips.is_empty() || config.motions < 2 {
        return Err(SearchError::EmptyLibrary);
    }
    let queries = config.queries.clamp(1, config.motions);
    progress.start(config.lengths.len() * (queries + 1));
    let mut results = ExperimentResults {
        clips: clips.len(),
        ..ExperimentResults::default()
    };
    let cancel = AtomicBool::new(false);
    for &length in &config.lengths {
        run_length(
            clips,
            config,
            length,
            queries,
            &cancel,
            progress,
            &mut results,
        )?;
    }
    Ok(results)
}

/// One working length: the set and its P1, `queries` queries under every mode, then the
/// tightness and the per-mode summary of that length.
fn run_length(
    clips: &[BoneAngleCurves],
    config: &ExperimentConfig,
    length: usize,
    queries: usize,
    cancel: &AtomicBool,
    progress: &dyn Progress,
    results: &mut ExperimentResults,
) -> Result<(), SearchError> {
    let params = IndexParams {
        length,
        epsilon: config.epsilon,
        ..IndexParams::default()
    };
    params.validate()?;
    let set = build_set(clips, config.motions, length, config.seed);
    let per_motion = set.iter().map(|m| m.clips.len()).sum::<usize>() as f64 / set.len() as f64;
    results.clips_per_motion.push((length, per_motion));
    let curves: Vec<BoneAngleCurves> = set.into_iter().map(|m| m.curves).collect();
    let index = SearchIndex::build(&curves, params)?;
    results.p1.extend(p1_rows(&index, length, &config.sigmas));
    progress.step(&format!("length {length}: set and P1"));
    let mut rng = SplitMix64::new(config.seed ^ length as u64);
    let chosen: Vec<usize> = rng
        .permutation(index.len())
        .into_iter()
        .take(queries)
        .collect();
    let run = LengthRun {
        index: &index,
        length,
        band: params.band(),
        threads: config.threads,
        cancel,
    };
    let mut sums = TightnessSums::default();
    for &q in &chosen {
        run.query(q, &mut sums, &mut results.queries)?;
        progress.step(&format!("length {length}: query {q}"));
    }
    results
        .tightness
        .push(sums.row(length, run.band, chosen.len()));
    for mode in MODES {
        let row = mode_summary(&results.queries, length, mode, config.threads);
        results.modes.push(row);
    }
    Ok(())
}

/// What every query at one length shares.
struct LengthRun<'a> {
    index: &'a SearchIndex,
    length: usize,
    band: usize,
    /// Threads of the parallel scans.
    threads: usize,
    cancel: &'a AtomicBool,
}

impl LengthRun<'_> {
    /// Query `q` (left out of its own search) under every mode, brute force first: one row per
    /// mode that found an answer, and brute force's distances into the tightness sums.
    fn query(
        &self,
        q: usize,
        sums: &mut TightnessSums,
        rows: &mut Vec<QueryRow>,
    ) -> Result<(), SearchError> {
        let query = &self.index.motions[q];
        let mut brute = None;
        for mode in MODES {
            let threads = if mode == BoundMode::LowePaper {
                1
            } else {
                self.threads
            };
            let options = ScanOptions {
                kind: QueryKind::Nearest(1),
                bound: mode,
                cost: CostMode::Paper,
                threads,
                exclude: vec![q],
                ..ScanOptions::default()
            };
            let r = scan(self.index, query, &options, self.cancel, &NoSink)?;
            let Some(best) = r.matches.first().copied() else {
                continue;
            };
            if mode == BoundMode::None {
                sums.add(self.index, query, &r, best.distance, self.band);
                brute = Some(best);
            }
            let Some(oracle) = brute else {
                continue;
            };
            let dismissed = best.distance > oracle.distance * (1.0 + 1e-9) + 1e-9;
            rows.push(QueryRow {
                length: self.length,
                query: q,
                mode: mode.name(),
                exact: r.exact,
                threads,
                answer: best.motion,
                distance: best.distance,
                brute_answer: oracle.motion,
                brute_distance: oracle.distance,
                dismissed,
                p2: r.stats.pruning_power,
                bound_pruned: (r.stats.pruned_by_order + r.stats.pruned_by_bound) as f64
                    / r.stats.motions.max(1) as f64,
                full_dtw: r.stats.full_dtw,
                elapsed_ms: r.stats.elapsed_ms,
            });
        }
        Ok(())
    }
}

/// Running sums of LB / cDTW over (query, candidate) pairs, and of nearest / mean distance
/// over queries, at one length.
#[derive(Default)]
struct TightnessSums {
    keogh: f64,
    levels: f64,
    /// Paper form, (a), (b): sums of bound / cDTW.
    lowe: [f64; 3],
    /// The same over LB_Keogh, and the pairs where LB_Keogh > 0.
    over_keogh: [f64; 3],
    keogh_pairs: usize,
    pairs: usize,
    nearest_over_mean: f64,
    scratch: Vec<f64>,
}

impl TightnessSums {
    /// Adds one query's brute-force scan `r` (its full distances; `nearest` the best).
    fn add(
        &mut self,
        index: &SearchIndex,
        query: &MotionFeatures,
        r: &ScanResult,
        nearest: f64,
        band: usize,
    ) {
        let levels: Vec<TimeLevels> = query
            .curves
            .iter()
            .map(|c| TimeLevels::new(&c.values, band, CostMode::Paper))
            .collect();
        let (mut sum, mut n) = (0.0, 0usize);
        for (c, outcome) in r.outcomes.iter().enumerate() {
            let Some(d) = outcome.distance.filter(|d| *d > 0.0) else {
                continue;
            };
            let candidate = &index.motions[c];
            let m = index.params.length;
            let (mut k, mut t, mut l) = (0.0, 0.0, [0.0; 3]);
            for ((qc, cc), lv) in query.curves.iter().zip(&candidate.curves).zip(&levels) {
                k += lb_keogh(&qc.envelope, &cc.values, CostMode::Paper, f64::INFINITY);
                t += lv.bound(&cc.values, CostMode::Paper, &mut self.scratch);
                l[0] += lb_keogh_lowe_paper(&cc.lowe, &qc.lowe);
                l[1] += lb_keogh_lowe_full(&cc.values, &qc.lowe, m, CostMode::Paper);
                l[2] += lb_keogh_lowe_seg(&cc.lowe, &qc.lowe, m, CostMode::Paper);
            }
            self.keogh += k / d;
            for ((sum, over), bound) in self.lowe.iter_mut().zip(&mut self.over_keogh).zip(l) {
                *sum += bound / d;
                if k > 0.0 {
                    *over += bound / k;
                }
            }
            self.keogh_pairs += usize::from(k > 0.0);
            self.levels += t / d;
            self.pairs += 1;
            sum += d;
            n += 1;
        }
        if n > 0 && sum > 0.0 {
            self.nearest_over_mean += nearest / (sum / n as f64);
        }
    }

    /// The means, over the pairs and over the `queries` queries.
    fn row(&self, length: usize, band: usize, queries: usize) -> TightnessRow {
        TightnessRow {
            length,
            band,
            keogh: self.keogh / self.pairs.max(1) as f64,
            time_levels: self.levels / self.pairs.max(1) as f64,
            lowe_paper: self.lowe[0] / self.pairs.max(1) as f64,
            lowe_full: self.lowe[1] / self.pairs.max(1) as f64,
            lowe_seg: self.lowe[2] / self.pairs.max(1) as f64,
            paper_over_keogh: self.over_keogh[0] / self.keogh_pairs.max(1) as f64,
            full_over_keogh: self.over_keogh[1] / self.keogh_pairs.max(1) as f64,
            seg_over_keogh: self.over_keogh[2] / self.keogh_pairs.max(1) as f64,
            nearest_over_mean: self.nearest_over_mean / queries.max(1) as f64,
        }
    }
}

/// A mode at one length, over the query rows so far (`threads` when it has none).
fn mode_summary(queries: &[QueryRow], length: usize, mode: BoundMode, threads: usize) -> ModeRow {
    let rows: Vec<&QueryRow> = queries
        .iter()
        .filter(|r| r.length == length && r.mode == mode.name())
        .collect();
    let n = rows.len().max(1) as f64;
    let mut times: Vec<f64> = rows.iter().map(|r| r.elapsed_ms).collect();
    ModeRow {
        length,
        mode: mode.name(),
        exact: mode.is_exact(),
        threads: rows.first().map_or(threads, |r| r.threads),
        queries: rows.len(),
        p2_mean: rows.iter().map(|r| r.p2).sum::<f64>() / n,
        bound_pruned_mean: rows.iter().map(|r| r.bound_pruned).sum::<f64>() / n,
        full_dtw_mean: rows.iter().map(|r| r.full_dtw as f64).sum::<f64>() / n,
        time_mean_ms: times.iter().sum::<f64>() / n,
        time_median_ms: median(&mut times),
        dismissals: rows.iter().filter(|r| r.dismissed).count(),
    }
}
