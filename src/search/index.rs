//! The per-motion features a scan needs at working length m: the curves, their envelopes for
//! the current epsilon, the simplified envelopes (sigma_e) and simplified curves (sigma_c) with
//! their errors. Rebuilding for new parameters reuses the resampled curves when m is unchanged.

use super::bounds::LoweShape;
use super::motions::Motions;
use super::params::{IndexParams, SearchError};
use crate::curve::BoneAngleCurves;
use crate::curve::envelope::Envelope;
use crate::curve::geometry::Polyline;
use crate::curve::simplify::{lowe, lowe_lower, lowe_upper, segment_errors};
use rayon::prelude::*;

pub use super::scan::first_pass::{FirstPass, SEGMENT, SUMMARY};
pub use super::scan::first_pass_stored::first_pass_builds;

/// One curve of one motion, ready to search.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CurveFeatures {
    pub values: Vec<f64>,
    pub envelope: Envelope,
    /// The simplified curve and envelopes; their vertices' times are the kept sample indices.
    pub lowe: LoweShape,
}

impl CurveFeatures {
    pub fn new(values: Vec<f64>, params: &IndexParams) -> Self {
        let envelope = Envelope::new(&values, params.band());
        let curve = lowe(&values, params.sigma_curve);
        let upper = lowe_upper(&envelope.upper, params.sigma_envelope);
        let lower = lowe_lower(&envelope.lower, params.sigma_envelope);
        let lowe = LoweShape {
            curve: Polyline::from_indices(&curve.indices, &values),
            segment_errors: segment_errors(&values, &curve.indices),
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
            + f(&self.lowe.segment_errors)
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

/// Every motion's features for one set of parameters.
#[derive(Debug, Clone)]
pub struct SearchIndex {
    pub params: IndexParams,
    pub curve_names: Vec<String>,
    /// Not to be changed once the index has been scanned: the first-pass table is derived from
    /// them (build a new index with [`SearchIndex::from_motions`] instead). In memory, or read
    /// on demand from an index file ([`Motions::on_demand`]).
    pub motions: Motions,
    /// Built with the index, or read with it from an index file ([`SearchIndex::from_parts`]);
    /// else on the first scan (see [`SearchIndex::first_pass`]).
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
        Self::from_parts(params, curve_names, motions.into(), None)
    }

    /// An index of motions (in memory or read on demand) with its first-pass table when there
    /// is one already (read from an index file), so that no scan builds it.
    pub fn from_parts(
        params: IndexParams,
        curve_names: Vec<String>,
        motions: Motions,
        first_pass: Option<FirstPass>,
    ) -> Self {
        Self {
            params,
            curve_names,
            motions,
            first_pass: first_pass.map_or_else(std::sync::OnceLock::new, std::sync::OnceLock::from),
        }
    }

    /// The first-pass table, built on first use and kept (none is built when the index came
    /// with one).
    pub fn first_pass(&self) -> &FirstPass {
        self.first_pass.get_or_init(|| {
            let (curves, length) = (self.curve_names.len(), self.params.length);
            match self.motions.as_slice() {
                Some(motions) => FirstPass::new(motions, curves, length),
                None => FirstPass::new(&self.motions.to_vec(), curves, length),
            }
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
        let motions = (0..self.motions.len())
            .into_par_iter()
            .filter_map(|c| self.motions.get(c))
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
