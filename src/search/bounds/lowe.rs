//! LB_Keogh_Lowe (SPEC §7, paper §5.3): the area of a curve outside a simplified envelope, in
//! the paper's form (approximate) and the two exact forms.

use super::CostMode;
use crate::curve::geometry::{Polyline, outlier_area, outlier_area_of_samples};

/// The simplified form of a curve or envelope that LB_Keogh_Lowe works on.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct LoweShape {
    /// Lowe-simplified curve V̄ (sigma_c).
    pub curve: Polyline,
    /// Per segment of V̄, the largest |V - V̄| on it (e_s of SPEC §7's form (b)).
    pub segment_errors: Vec<f64>,
    /// Modified-Lowe simplified upper and lower envelopes Û, L̂ (sigma_e).
    pub upper: Polyline,
    pub lower: Polyline,
}

/// The paper's LB_Keogh_Lowe (SPEC §7): the outlier area S(V̄, Û, L̂) of one curve's simplified
/// form against the other's simplified envelope. NOT a guaranteed lower bound.
pub fn lb_keogh_lowe_paper(candidate: &LoweShape, envelope_of: &LoweShape) -> f64 {
    outlier_area(&candidate.curve, &envelope_of.upper, &envelope_of.lower)
}

/// An area bound as a bound of the cost's sum: the area itself for the abs and paper costs;
/// with the squared cost the area bounds the sum of the outside distances, and by
/// Cauchy-Schwarz its square over m bounds the sum of their squares.
fn area_for_cost(area: f64, m: usize, cost: CostMode) -> f64 {
    match cost {
        CostMode::Squared => area * area / m.max(1) as f64,
        CostMode::Paper | CostMode::Abs => area,
    }
}

/// The exact LB_Keogh_Lowe, form (a) of SPEC §7: S(V, Û, L̂) with V the full polyline through
/// every sample of `values` against the simplified envelope of `envelope_of`. Û ≥ U and L̂ ≤ L
/// at the samples and the outlier distance of piecewise-linear curves is convex on each unit
/// interval, so the area is at most the sampled sum, LB_Keogh, and so at most cDTW. One merge
/// walk: every breakpoint is a sample time (Û and L̂ keep sample indices), so the walk visits
/// the m - 1 unit intervals, advancing along Û and L̂; crossings inside an interval are
/// integrated exactly (`positive_area`). O(m + |Û| + |L̂|).
pub fn lb_keogh_lowe_full(
    values: &[f64],
    envelope_of: &LoweShape,
    m: usize,
    cost: CostMode,
) -> f64 {
    let area = outlier_area_of_samples(values, &envelope_of.upper, &envelope_of.lower);
    area_for_cost(area, m, cost)
}

/// The exact LB_Keogh_Lowe, form (b) of SPEC §7: max(0, S(V̄, Û, L̂) - Σ_s e_s·len_s). The
/// outlier distance is 1-Lipschitz in the curve's value, so replacing V by V̄ changes the area
/// by at most ∫|V - V̄| ≤ Σ_s e_s·len_s; the corrected area is thus at most form (a), hence
/// exact. O(|V̄| + |Û| + |L̂|).
pub fn lb_keogh_lowe_seg(
    candidate: &LoweShape,
    envelope_of: &LoweShape,
    m: usize,
    cost: CostMode,
) -> f64 {
    let area =
        (lb_keogh_lowe_paper(candidate, envelope_of) - segment_correction(candidate)).max(0.0);
    area_for_cost(area, m, cost)
}

/// Form (b)'s correction Σ_s e_s·len_s over the segments of the simplified curve.
pub fn segment_correction(shape: &LoweShape) -> f64 {
    shape
        .curve
        .t
        .windows(2)
        .zip(&shape.segment_errors)
        .map(|(t, e)| e * (t[1] - t[0]))
        .sum()
}
