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
    pub lowe: LoweShape,
    /// Kept sample indices of the simplified curve, upper and lower envelope (for P1 and plots).
    pub kept: [Vec<usize>; 3],
    /// The envelope over segments of [`COARSE`] samples: max of U and min of L per segment, a
    /// wider envelope in an eighth of the memory, for the scan's first, cache-friendly pass.
    pub coarse_upper: Vec<f64>,
    pub coarse_lower: Vec<f64>,
}

/// Samples per segment of the coarse envelope.
pub const COARSE: usize = 8;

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
        let coarse_upper = envelope
            .upper
            .chunks(COARSE)
            .map(|c| c.iter().copied().fold(f64::NEG_INFINITY, f64::max))
            .collect();
        let coarse_lower = envelope
            .lower
            .chunks(COARSE)
            .map(|c| c.iter().copied().fold(f64::INFINITY, f64::min))
            .collect();
        Self {
            values,
            envelope,
            lowe,
            kept: [curve.indices, upper.indices, lower.indices],
            coarse_upper,
            coarse_lower,
        }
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
}

/// P1 (SPEC §6): points of the simplified curves / points of the originals, in percent.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct P1 {
    pub curves: f64,
    pub upper: f64,
    pub lower: f64,
}

/// Every motion's features for one set of parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchIndex {
    pub params: IndexParams,
    pub curve_names: Vec<String>,
    pub motions: Vec<MotionFeatures>,
}

impl SearchIndex {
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
        Ok(Self {
            params,
            curve_names,
            motions,
        })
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
        Ok(Self {
            params,
            curve_names: self.curve_names.clone(),
            motions,
        })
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
                for (sum, indices) in kept.iter_mut().zip(&curve.kept) {
                    *sum += indices.len();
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
