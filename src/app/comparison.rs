//! The comparison of the query with one match, computed once per (query, match, parameters) on
//! the thread `mocurve-compare` and kept: every curve's features at the working length, its
//! bounds and cDTW, the outlier regions, the warping path, and the points the plots draw. The
//! comparison view only paints what is here.

use super::QuerySpec;
use super::jobs::Job;
use crate::curve::BoneAngleCurves;
use crate::curve::geometry::Polyline;
use crate::search::bounds::{lb_keogh, lb_keogh_lowe_full, lb_keogh_lowe_paper, lb_keogh_lowe_seg};
use crate::search::dtw::{WarpingPath, cdtw, warping_path};
use crate::search::index::CurveFeatures;
use crate::search::{CostMode, IndexParams};
use egui_plot::PlotPoint;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// What a comparison depends on.
#[derive(Clone)]
pub struct ComparisonKey {
    /// The library's curves the search sees (a new set when the heading curves are toggled).
    pub curves: Arc<Vec<BoneAngleCurves>>,
    pub query: QuerySpec,
    pub candidate: usize,
    /// The candidate's frames compared (end exclusive): a window of a take found by the
    /// takes view; None for the whole motion.
    pub candidate_frames: Option<(usize, usize)>,
    pub params: IndexParams,
    pub cost: CostMode,
}

impl ComparisonKey {
    /// The candidate's frames compared, of a motion of `frames` frames (end exclusive).
    pub fn candidate_range(&self, frames: usize) -> (usize, usize) {
        let (a, b) = self.candidate_frames.unwrap_or((0, frames));
        (a.min(frames), b.min(frames).max(a.min(frames)))
    }
}

impl PartialEq for ComparisonKey {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.curves, &other.curves)
            && self.query == other.query
            && self.candidate == other.candidate
            && self.candidate_frames == other.candidate_frames
            && self.params == other.params
            && self.cost == other.cost
    }
}

/// One curve pair under the parameters, with every number the view shows.
pub struct CurveComparison {
    pub query: CurveFeatures,
    pub candidate: CurveFeatures,
    pub lb_keogh: f64,
    pub lb_keogh_lowe_paper: f64,
    /// The exact LB_Keogh_Lowe, SPEC §7 form (a): the full curve against Û, L̂.
    pub lb_keogh_lowe: f64,
    /// The exact LB_Keogh_Lowe, SPEC §7 form (b): V̄ less the per-segment correction.
    pub lb_keogh_lowe_seg: f64,
    pub cdtw: f64,
}

impl CurveComparison {
    pub fn new(query: &[f64], candidate: &[f64], params: &IndexParams, cost: CostMode) -> Self {
        let q = CurveFeatures::new(query.to_vec(), params);
        let c = CurveFeatures::new(candidate.to_vec(), params);
        let m = params.length;
        Self {
            lb_keogh: lb_keogh(&q.envelope, &c.values, cost, f64::INFINITY),
            lb_keogh_lowe_paper: lb_keogh_lowe_paper(&c.lowe, &q.lowe),
            lb_keogh_lowe: lb_keogh_lowe_full(&c.values, &q.lowe, m, cost),
            lb_keogh_lowe_seg: lb_keogh_lowe_seg(&c.lowe, &q.lowe, m, cost),
            cdtw: cdtw(&q.values, &c.values, params.band(), cost, f64::INFINITY),
            query: q,
            candidate: c,
        }
    }
}

/// Samples of the region where a curve leaves [lower, upper]: x and the (from, to) values of
/// the part above and of the part below, on a grid fine enough to follow the polylines.
#[derive(Default)]
pub struct OutlierRegions {
    pub xs: Vec<f64>,
    pub above_from: Vec<f64>,
    pub above_to: Vec<f64>,
    pub below_from: Vec<f64>,
    pub below_to: Vec<f64>,
}

impl OutlierRegions {
    pub fn new(curve: &Polyline, upper: &Polyline, lower: &Polyline, m: usize) -> Self {
        let mut xs: Vec<f64> = (0..(m.saturating_sub(1) * 4 + 1))
            .map(|i| i as f64 / 4.0)
            .collect();
        xs.extend(curve.t.iter().chain(&upper.t).chain(&lower.t));
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        let mut r = Self::default();
        for &x in &xs {
            let (v, u, l) = (curve.value_at(x), upper.value_at(x), lower.value_at(x));
            r.xs.push(x);
            r.above_from.push(u);
            r.above_to.push(v.max(u));
            r.below_from.push(v.min(l));
            r.below_to.push(l);
        }
        r
    }
}

/// What the plots of one curve draw.
pub struct CurvePlot {
    /// 0, 1, …, m - 1.
    pub xs: Vec<f64>,
    pub query: Vec<PlotPoint>,
    pub candidate: Vec<PlotPoint>,
    pub upper_simplified: Vec<PlotPoint>,
    pub lower_simplified: Vec<PlotPoint>,
    pub candidate_simplified: Vec<PlotPoint>,
    /// The value range of the envelope and the candidate.
    pub range: (f64, f64),
}

/// One curve of the comparison.
pub struct CurveView {
    pub numbers: CurveComparison,
    pub regions: OutlierRegions,
    /// The exact form (a)'s regions: the full candidate curve V outside Û, L̂ (SPEC §7).
    pub exact_regions: OutlierRegions,
    pub path: WarpingPath,
    pub plot: CurvePlot,
}

/// The whole comparison.
pub struct Comparison {
    pub key: ComparisonKey,
    pub names: Vec<String>,
    pub curves: Vec<CurveView>,
    /// The curve to show first: the largest outlier area (else the largest cDTW).
    pub largest: usize,
    /// LB_Keogh, LB_Keogh_Lowe exact (a) and (b), LB_Keogh_Lowe (paper), cDTW summed over the
    /// curves.
    pub totals: [f64; 5],
}

fn polyline_points(p: &Polyline) -> Vec<PlotPoint> {
    p.t.iter()
        .zip(&p.p)
        .map(|(&t, &v)| PlotPoint::new(t, v))
        .collect()
}

fn samples(values: &[f64]) -> Vec<PlotPoint> {
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| PlotPoint::new(i as f64, v))
        .collect()
}

fn span<'a>(values: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
        (a.min(v), b.max(v))
    })
}

impl CurvePlot {
    fn new(numbers: &CurveComparison, m: usize) -> Self {
        let (q, c) = (&numbers.query, &numbers.candidate);
        let range = span(
            q.envelope
                .lower
                .iter()
                .chain(&q.envelope.upper)
                .chain(&c.values),
        );
        Self {
            xs: (0..m).map(|i| i as f64).collect(),
            query: samples(&q.values),
            candidate: samples(&c.values),
            upper_simplified: polyline_points(&q.lowe.upper),
            lower_simplified: polyline_points(&q.lowe.lower),
            candidate_simplified: polyline_points(&c.lowe.curve),
            range,
        }
    }
}

impl Comparison {
    /// Compares the query's curves with the candidate's (both at their own length; resampled
    /// here to the working length). None when `cancel` was set midway.
    pub fn compute(key: ComparisonKey, cancel: &AtomicBool) -> Option<Self> {
        let q = &key.query;
        let query = key.curves.get(q.motion)?;
        let (a, b) = (q.frames.0.min(query.len()), q.frames.1.min(query.len()));
        let m = key.params.length;
        let query = query.slice(a..b).resampled(m);
        let candidate = key.curves.get(key.candidate)?;
        let (ca, cb) = key.candidate_range(candidate.len());
        let candidate = candidate.slice(ca..cb).resampled(m);
        let mut curves = Vec::with_capacity(query.curve_count());
        for k in 0..query.curve_count() {
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            let numbers =
                CurveComparison::new(query.curve(k), candidate.curve(k), &key.params, key.cost);
            let (qf, cf) = (&numbers.query, &numbers.candidate);
            let regions = OutlierRegions::new(&cf.lowe.curve, &qf.lowe.upper, &qf.lowe.lower, m);
            let exact_regions = OutlierRegions::new(
                &Polyline::from_samples(&cf.values),
                &qf.lowe.upper,
                &qf.lowe.lower,
                m,
            );
            let path = warping_path(&qf.values, &cf.values, key.params.band(), key.cost);
            let plot = CurvePlot::new(&numbers, m);
            curves.push(CurveView {
                numbers,
                regions,
                exact_regions,
                path,
                plot,
            });
        }
        let rank = |c: &CurveView| (c.numbers.lb_keogh_lowe_paper, c.numbers.cdtw);
        let largest = (0..curves.len())
            .max_by(|&a, &b| {
                rank(&curves[a])
                    .partial_cmp(&rank(&curves[b]))
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .unwrap_or(0);
        let total = |f: fn(&CurveComparison) -> f64| curves.iter().map(|c| f(&c.numbers)).sum();
        let totals = [
            total(|c| c.lb_keogh),
            total(|c| c.lb_keogh_lowe),
            total(|c| c.lb_keogh_lowe_seg),
            total(|c| c.lb_keogh_lowe_paper),
            total(|c| c.cdtw),
        ];
        Some(Self {
            names: query.names().to_vec(),
            key,
            curves,
            largest,
            totals,
        })
    }
}

/// A comparison being computed.
pub struct CompareJob {
    pub key: ComparisonKey,
    job: Job<Option<Comparison>>,
}

impl CompareJob {
    /// Starts computing the comparison `key` asks for; `wake` is called when it is done.
    pub fn start(key: ComparisonKey, wake: impl Fn() + Send + 'static) -> Result<Self, String> {
        let job_key = key.clone();
        let job = Job::spawn(
            "mocurve-compare",
            move |cancel| Comparison::compute(job_key, cancel),
            wake,
        )?;
        Ok(Self { key, job })
    }

    /// The comparison once computed (Some(None): it was cancelled or had nothing to compare).
    pub fn poll(&mut self) -> Option<Option<Comparison>> {
        self.job.poll()
    }
}

/// Maps a frame of a clip of `from_frames` frames to the working length and back through the
/// warping path to a frame of a clip of `to_frames` frames.
pub fn aligned_frame(
    path: &WarpingPath,
    frame: usize,
    from_frames: usize,
    to_frames: usize,
    m: usize,
) -> usize {
    if m < 2 || from_frames < 2 {
        return 0;
    }
    let i = ((frame as f64) * (m - 1) as f64 / (from_frames - 1) as f64).round() as usize;
    let j = path
        .cells
        .iter()
        .find(|&&(a, _)| a >= i)
        .map_or(m - 1, |&(_, b)| b);
    ((j as f64) * (to_frames.saturating_sub(1)) as f64 / (m - 1) as f64).round() as usize
}
