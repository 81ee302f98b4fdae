//! The per-motion features a scan needs at working length m: the curves, their envelopes for
//! the current epsilon, the simplified envelopes (sigma_e) and simplified curves (sigma_c) with
//! their errors. Rebuilding for new parameters reuses the resampled curves when m is unchanged.

use super::bounds::LoweShape;
use super::params::{IndexParams, SearchError};
use crate::curve::BoneAngleCurves;
use crate::curve::envelope::Envelope;
use crate::curve::geometry::Polyline;
use crate::curve::simplify::{lowe, lowe_lower, lowe_upper};
use rayon::prelude::*;

/// One curve of one motion, ready to search.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CurveFeatures {
    pub values: Vec<f64>,
    pub envelope: Envelope,
    /// The simplified curve and envelopes; their vertices' times are the kept sample indices.
    pub lowe: LoweShape,
}

/// Samples per segment of [`FirstPass`].
pub const SEGMENT: usize = 4;
/// Samples per segment of [`FirstPass`]'s summary level.
pub const SUMMARY: usize = 32;

impl CurveFeatures {
    pub fn new(values: Vec<f64>, params: &IndexParams) -> Self {
        let envelope = Envelope::new(&values, params.band());
        let curve = lowe(&values, params.sigma_curve);
        let upper = lowe_upper(&envelope.upper, params.sigma_envelope);
        let lower = lowe_lower(&envelope.lower, params.sigma_envelope);
        let lowe = LoweShape {
            curve: Polyline::from_indices(&curve.indices, &values),
            curve_error: curve.max_error,
            upper: Polyline::from_indices(&upper.indices, &envelope.upper),
            lower: Polyline::from_indices(&lower.indices, &envelope.lower),
        };
        Self {
            values,
            envelope,
            lowe,
        }
    }

    /// Vertices kept by the simplification of the curve, the upper and the lower envelope.
    pub fn kept_counts(&self) -> [usize; 3] {
        [
            self.lowe.curve.t.len(),
            self.lowe.upper.t.len(),
            self.lowe.lower.t.len(),
        ]
    }

    /// Bytes of the curve and its two envelopes (what the scale target is measured against).
    pub fn curve_envelope_bytes(&self) -> usize {
        8 * (self.values.len() + self.envelope.upper.len() + self.envelope.lower.len())
    }

    /// Heap bytes held (capacities), every feature included.
    pub fn heap_bytes(&self) -> usize {
        let f = |v: &Vec<f64>| 8 * v.capacity();
        let p = |p: &Polyline| f(&p.t) + f(&p.p);
        f(&self.values)
            + f(&self.envelope.upper)
            + f(&self.envelope.lower)
            + p(&self.lowe.curve)
            + p(&self.lowe.upper)
            + p(&self.lowe.lower)
    }
}

/// All curves of one motion.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct MotionFeatures {
    pub curves: Vec<CurveFeatures>,
}

impl MotionFeatures {
    /// Resamples `curves` to the working length and builds the features.
    pub fn new(curves: &BoneAngleCurves, params: &IndexParams) -> Self {
        let at_m = curves.resampled(params.length);
        Self::from_resampled(&at_m, params)
    }

    /// Builds the features of curves already at the working length.
    pub fn from_resampled(curves: &BoneAngleCurves, params: &IndexParams) -> Self {
        Self {
            curves: (0..curves.curve_count())
                .map(|k| CurveFeatures::new(curves.curve(k).to_vec(), params))
                .collect(),
        }
    }

    pub fn curve_count(&self) -> usize {
        self.curves.len()
    }

    /// Heap bytes held, the curves' own vector included.
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of::<CurveFeatures>() * self.curves.capacity()
            + self
                .curves
                .iter()
                .map(CurveFeatures::heap_bytes)
                .sum::<usize>()
    }
}

/// P1 (SPEC §6): points of the simplified curves / points of the originals, in percent.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct P1 {
    pub curves: f64,
    pub upper: f64,
    pub lower: f64,
}

/// What the scan's first pass reads of every candidate, in one contiguous table, so that the
/// pass streams through memory instead of visiting each motion's curves: per motion and curve,
/// the first and last values (LB_Kim) and, over segments of [`SEGMENT`] samples, the means of
/// the curve (rounded down) and of its envelope (U rounded up, L rounded down), for
/// [`super::bounds::lb_segment_means`]. The means are stored as u16 steps of `step` above
/// `origin` (a power of two, so each step converts back exactly): the pass is limited by how
/// many bytes it reads, and halving them from f32 cut its time by about a quarter (~48 to
/// ~35 ms at 100,000 motions).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FirstPass {
    pub curves: usize,
    pub segments: usize,
    /// [motion][curve][first, last].
    pub ends: Vec<f64>,
    /// [motion][curve][segment], in steps above `origin`.
    pub mean: Vec<u16>,
    pub upper: Vec<u16>,
    pub lower: Vec<u16>,
    /// The same over segments of [`SUMMARY`] samples, read first: a candidate whose bound
    /// from these already prunes needs none of the finer ones.
    pub summary_segments: usize,
    pub summary_mean: Vec<u16>,
    pub summary_upper: Vec<u16>,
    pub summary_lower: Vec<u16>,
    /// Every curve's values in steps rounded down, [motion][curve][sample], for LB_Keogh with
    /// the envelope on the query ([`super::bounds::lb_keogh_steps`]): a quarter of the bytes
    /// of the f64 curves, side by side.
    pub values: Vec<u16>,
    /// Samples per curve.
    pub length: usize,
    pub origin: f64,
    /// Zero when the values do not fit (not finite): the segment bound is then left out.
    pub step: f64,
}

/// Steps of a quantised table: the lowest value and a power of two that spans the values in
/// fewer than 65,000 steps (None when a value is not finite).
fn quantisation(motions: &[MotionFeatures]) -> Option<(f64, f64)> {
    let (lo, hi) = motions
        .par_iter()
        .flat_map_iter(|m| &m.curves)
        .map(|c| {
            let all = c
                .values
                .iter()
                .chain(&c.envelope.upper)
                .chain(&c.envelope.lower);
            all.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            })
        })
        .reduce(
            || (f64::INFINITY, f64::NEG_INFINITY),
            |a, b| (a.0.min(b.0), a.1.max(b.1)),
        );
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    // Steps no finer than f64 resolves at these magnitudes, so that rounding stays a
    // fraction of a step (see `steps_error`).
    let span = (hi - lo)
        .max(lo.abs().max(hi.abs()) * 2f64.powi(-40) * 65_000.0)
        .max(f64::MIN_POSITIVE);
    let step = 2f64.powi((span / 65_000.0).log2().ceil() as i32);
    let origin = (lo / step).floor() * step;
    (step.is_finite() && step > 0.0 && (hi - origin) / step < 65_400.0).then_some((origin, step))
}

impl FirstPass {
    pub fn new(motions: &[MotionFeatures], curves: usize, length: usize) -> Self {
        let segments = length.div_ceil(SEGMENT);
        let summary_segments = length.div_ceil(SUMMARY);
        let n = motions.len();
        let (origin, step) = quantisation(motions).unwrap_or((0.0, 0.0));
        let mut pass = Self {
            curves,
            segments,
            ends: vec![f64::NAN; n * curves * 2],
            mean: vec![0; n * curves * segments],
            upper: vec![u16::MAX; n * curves * segments],
            lower: vec![0; n * curves * segments],
            summary_segments,
            summary_mean: vec![0; n * curves * summary_segments],
            summary_upper: vec![u16::MAX; n * curves * summary_segments],
            summary_lower: vec![0; n * curves * summary_segments],
            values: vec![0; n * curves * length],
            length,
            origin,
            step,
        };
        if step == 0.0 {
            // Values that do not fit: only LB_Kim's ends (the rest bounds nothing).
            for (ends, motion) in pass.ends.chunks_mut(2 * curves.max(1)).zip(motions) {
                for (e, c) in ends.chunks_mut(2).zip(&motion.curves) {
                    if let ([first, last], Some(&f), Some(&l)) =
                        (e, c.values.first(), c.values.last())
                    {
                        (*first, *last) = (f, l);
                    }
                }
            }
            return pass;
        }
        // In steps, rounded outwards past the rounding error of the means and the conversion.
        // A power of two: multiplying by its inverse is exact.
        let per_step = 1.0 / step;
        let to_steps = |x: f64, up: bool| -> u16 {
            let t = (x - origin) * per_step;
            let margin = 1e-6 + super::bounds::steps_error(x, origin, per_step);
            // Casts truncate (and saturate): the floor of a non-negative number, without a
            // call into libm.
            if up {
                let u = (t + margin).max(0.0);
                let f = u as u16;
                if f64::from(f) < u {
                    f.saturating_add(1)
                } else {
                    f
                }
            } else {
                (t - margin).max(0.0) as u16
            }
        };
        let means = |out: &mut [u16], v: &[f64], width: usize, up: bool| {
            for (o, chunk) in out.iter_mut().zip(v.chunks(width)) {
                *o = to_steps(chunk.iter().sum::<f64>() / chunk.len() as f64, up);
            }
        };
        let c = curves.max(1);
        let rows = motions
            .par_iter()
            .zip(pass.ends.par_chunks_mut(2 * c))
            .zip(pass.mean.par_chunks_mut(c * segments))
            .zip(pass.upper.par_chunks_mut(c * segments))
            .zip(pass.lower.par_chunks_mut(c * segments))
            .zip(pass.summary_mean.par_chunks_mut(c * summary_segments))
            .zip(pass.summary_upper.par_chunks_mut(c * summary_segments))
            .zip(pass.summary_lower.par_chunks_mut(c * summary_segments))
            .zip(pass.values.par_chunks_mut(c * length));
        rows.for_each(
            |((((((((motion, ends), mean), upper), lower), s_mean), s_upper), s_lower), values)| {
                for k in 0..curves {
                    // A motion with fewer curves keeps bounds of zero (never prunes).
                    let Some(curve) = motion.curves.get(k).filter(|c| c.values.len() == length)
                    else {
                        continue;
                    };
                    let (v, env) = (&curve.values, &curve.envelope);
                    let fine = k * segments..(k + 1) * segments;
                    let coarse = k * summary_segments..(k + 1) * summary_segments;
                    if let (Some(e), Some(&first), Some(&last)) =
                        (ends.get_mut(2 * k..2 * k + 2), v.first(), v.last())
                    {
                        e.copy_from_slice(&[first, last]);
                    }
                    let parts = [
                        (mean.get_mut(fine.clone()), v, SEGMENT, false),
                        (upper.get_mut(fine.clone()), &env.upper, SEGMENT, true),
                        (lower.get_mut(fine), &env.lower, SEGMENT, false),
                        (s_mean.get_mut(coarse.clone()), v, SUMMARY, false),
                        (s_upper.get_mut(coarse.clone()), &env.upper, SUMMARY, true),
                        (s_lower.get_mut(coarse), &env.lower, SUMMARY, false),
                    ];
                    for (out, source, width, up) in parts {
                        if let Some(out) = out {
                            means(out, source, width, up);
                        }
                    }
                    if let Some(out) = values.get_mut(k * length..(k + 1) * length) {
                        for (o, &x) in out.iter_mut().zip(v) {
                            *o = to_steps(x, false);
                        }
                    }
                }
            },
        );
        pass
    }

    pub fn heap_bytes(&self) -> usize {
        8 * self.ends.capacity()
            + 2 * (self.mean.capacity()
                + self.upper.capacity()
                + self.lower.capacity()
                + self.summary_mean.capacity()
                + self.summary_upper.capacity()
                + self.summary_lower.capacity()
                + self.values.capacity())
    }
}

/// Every motion's features for one set of parameters.
#[derive(Debug, Clone)]
pub struct SearchIndex {
    pub params: IndexParams,
    pub curve_names: Vec<String>,
    /// Not to be changed once the index has been scanned: the first-pass table is derived from
    /// them (build a new index with [`SearchIndex::from_motions`] instead).
    pub motions: Vec<MotionFeatures>,
    /// Built on the first scan (see [`SearchIndex::first_pass`]).
    first_pass: std::sync::OnceLock<FirstPass>,
}

/// Equal when the motions and parameters are: the first-pass table is derived from them.
impl PartialEq for SearchIndex {
    fn eq(&self, other: &Self) -> bool {
        self.params == other.params
            && self.curve_names == other.curve_names
            && self.motions == other.motions
    }
}

impl SearchIndex {
    /// An index of motions whose features are built.
    pub fn from_motions(
        params: IndexParams,
        curve_names: Vec<String>,
        motions: Vec<MotionFeatures>,
    ) -> Self {
        Self {
            params,
            curve_names,
            motions,
            first_pass: std::sync::OnceLock::new(),
        }
    }

    /// The first-pass table, built on first use and kept.
    pub fn first_pass(&self) -> &FirstPass {
        self.first_pass.get_or_init(|| {
            FirstPass::new(&self.motions, self.curve_names.len(), self.params.length)
        })
    }

    /// Builds the index in parallel.
    pub fn build(curves: &[BoneAngleCurves], params: IndexParams) -> Result<Self, SearchError> {
        params.validate()?;
        let curve_names = curves
            .first()
            .map(|c| c.names().to_vec())
            .unwrap_or_default();
        if let Some(other) = curves.iter().find(|c| c.names() != curve_names.as_slice()) {
            return Err(SearchError::CurveMismatch {
                query: other.names().join(","),
                library: curve_names.join(","),
            });
        }
        let motions = curves
            .par_iter()
            .map(|c| MotionFeatures::new(c, &params))
            .collect();
        Ok(Self::from_motions(params, curve_names, motions))
    }

    /// The same motions under new parameters; when the length is unchanged the resampled
    /// curves are reused and only envelopes and simplifications are redone.
    pub fn rebuild(
        &self,
        params: IndexParams,
        curves: &[BoneAngleCurves],
    ) -> Result<Self, SearchError> {
        params.validate()?;
        if params.length != self.params.length || curves.len() != self.motions.len() {
            return Self::build(curves, params);
        }
        let motions = self
            .motions
            .par_iter()
            .map(|m| MotionFeatures {
                curves: m
                    .curves
                    .iter()
                    .map(|c| CurveFeatures::new(c.values.clone(), &params))
                    .collect(),
            })
            .collect();
        Ok(Self::from_motions(
            params,
            self.curve_names.clone(),
            motions,
        ))
    }

    pub fn len(&self) -> usize {
        self.motions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.motions.is_empty()
    }

    /// P1 over the whole index.
    pub fn p1(&self) -> P1 {
        let mut kept = [0usize; 3];
        let mut total = 0usize;
        for motion in &self.motions {
            for curve in &motion.curves {
                total += curve.values.len();
                for (sum, n) in kept.iter_mut().zip(curve.kept_counts()) {
                    *sum += n;
                }
            }
        }
        let pct = |n: usize| {
            if total == 0 {
                0.0
            } else {
                100.0 * n as f64 / total as f64
            }
        };
        P1 {
            curves: pct(kept[0]),
            upper: pct(kept[1]),
            lower: pct(kept[2]),
        }
    }
}
