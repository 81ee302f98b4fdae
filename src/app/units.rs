//! What the explorer's numbers mean, in one place: the unit of a distance under each cost
//! (SPEC §3), which lower bound the scan reports under each bound mode (SPEC §4, §7, §8), and
//! the distance a range query's delta stands for (SPEC §7). The panels' headers, tooltips and
//! notes read from here.

use crate::curve::DEFAULT_BONE_NAMES;
use crate::curve::heading::HEADING_NAMES;
use crate::search::{BoundMode, CostMode};

/// The unit of a distance or a bound under `cost`.
pub fn unit(cost: CostMode) -> &'static str {
    match cost {
        CostMode::Paper | CostMode::Abs => "°",
        CostMode::Squared => "°²",
    }
}

/// What one aligned pair of samples costs under `cost`, in words.
pub fn cost_words(cost: CostMode) -> &'static str {
    match cost {
        CostMode::Paper => {
            "|p_i − q_j| + |i − j|: the angles' difference in degrees plus the time shift in \
             samples, one sample counted as one degree (the paper's cost)"
        }
        CostMode::Abs => "|p_i − q_j|: the angles' difference in degrees",
        CostMode::Squared => "(p_i − q_j)²: the angles' difference in degrees, squared",
    }
}

/// The curves a search compares: the ten bone angles, and the four heading curves with them.
pub fn curve_count(heading: bool) -> usize {
    DEFAULT_BONE_NAMES.len() + if heading { HEADING_NAMES.len() } else { 0 }
}

/// What the search's numbers were computed under.
#[derive(Debug, Clone, Copy)]
pub struct Scale {
    pub cost: CostMode,
    /// Working length m.
    pub length: usize,
    /// Band radius r.
    pub band: usize,
    pub curves: usize,
}

/// What a distance is, for its tooltip.
pub fn distance_help(s: Scale) -> String {
    format!(
        "cDTW distance (SPEC §3), in {unit}: the sum over the {curves} curves of each curve \
         pair's cheapest warping path within the band r = {band} at working length m = {m}; \
         along the path each aligned pair of samples costs {words}. 0: the same curves; \
         smaller is nearer.",
        unit = unit(s.cost),
        curves = s.curves,
        band = s.band,
        m = s.length,
        words = cost_words(s.cost),
    )
}

/// The ranked list's short name of the bound `bound` reports.
pub fn bound_name(bound: BoundMode) -> &'static str {
    match bound {
        BoundMode::Cascade => "cascade LB",
        BoundMode::Keogh => "LB_Keogh",
        BoundMode::Lowe => "LB_KL (a)",
        BoundMode::LoweSeg => "LB_KL (b)",
        BoundMode::Kim => "LB_Kim",
        BoundMode::None => "no bound",
        BoundMode::LowePaper => "LB_KL paper",
    }
}

/// Which lower bound the scan reports for a candidate under `bound` and `cost`, and how it
/// relates to the comparison view's per-curve table.
pub fn bound_help(bound: BoundMode, cost: CostMode) -> String {
    let unit = unit(cost);
    let what = match bound {
        BoundMode::Cascade => {
            let time = if cost.time_weight() > 0.0 {
                " and the time-aware bound (SPEC §4), which also counts the |i − j| term of the \
                 paper's cost: that is why it is often well above the LB_Keogh total"
            } else {
                ""
            };
            format!(
                "The cascade's lower bound for this candidate, the one it was decided on \
                 (SPEC §4, §8): summed over the curves, per curve the largest of LB_Keogh with \
                 the query's envelope, LB_Keogh with the candidate's envelope{time} (and a \
                 coarse first-pass bound over segment means, rarely the largest). The \
                 comparison view's “scan bound” column shows it curve by curve."
            )
        }
        BoundMode::Keogh => "LB_Keogh (SPEC §4) summed over the curves, per curve the larger \
             of the envelope on the query and on the candidate."
            .into(),
        BoundMode::Lowe => "The exact LB_Keogh_Lowe, form (a) of SPEC §7, summed over the \
             curves, per curve the larger of the two orientations: the area of the full curve \
             outside the other's simplified envelope."
            .into(),
        BoundMode::LoweSeg => "The exact LB_Keogh_Lowe, form (b) of SPEC §7, summed over the \
             curves, per curve the larger of the two orientations: the simplified curve's area \
             outside the other's simplified envelope, less each segment's error times its \
             length."
            .into(),
        BoundMode::Kim => {
            "LB_Kim (SPEC §4): the cost of the first and of the last samples, which every \
             warping path pairs, summed over the curves."
                .into()
        }
        BoundMode::None => "Brute force computes every distance and uses no bound (—).".into(),
        BoundMode::LowePaper => "The paper's LB_Keogh_Lowe S(V', U', L') (SPEC §7) summed over \
             the curves. NOT a guaranteed lower bound: it can exceed the distance, and the scan \
             can drop true matches with it."
            .into(),
    };
    format!("{what} In {unit}, like the distance; never above it for the exact modes.")
}

/// The distance a range query's `delta` stands for: delta × m × K (SPEC §7).
pub fn range_threshold(delta: f64, length: usize, curves: usize) -> f64 {
    delta * length as f64 * curves as f64
}

/// "distance ≤ 10.0° × 128 × 10 = 12800.0 °": the range threshold and how it is made.
pub fn range_words(delta: f64, length: usize, curves: usize, cost: CostMode) -> String {
    format!(
        "distance ≤ {delta:.1}° × {length} × {curves} = {:.1} {}",
        range_threshold(delta, length, curves),
        unit(cost)
    )
}
