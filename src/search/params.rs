//! Search parameters, their defaults (the paper's), and their validation.

use serde::{Deserialize, Serialize};

/// The local cost of matching point i of one curve with point j of the other (SPEC §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum CostMode {
    /// |p_i - q_j| + |i - j|: the paper's Manhattan cost on (p, t), degrees plus frames.
    #[default]
    Paper,
    /// |p_i - q_j|.
    Abs,
    /// (p_i - q_j)^2.
    Squared,
}

impl CostMode {
    /// The weight of the time term |i - j|.
    pub fn time_weight(self) -> f64 {
        match self {
            CostMode::Paper => 1.0,
            CostMode::Abs | CostMode::Squared => 0.0,
        }
    }

    /// The value part of the cost for a difference `d` of values.
    #[inline(always)]
    pub fn value_cost(self, d: f64) -> f64 {
        match self {
            CostMode::Squared => d * d,
            CostMode::Paper | CostMode::Abs => d.abs(),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            CostMode::Paper => "paper",
            CostMode::Abs => "abs",
            CostMode::Squared => "squared",
        }
    }

    /// Reads a cost mode by its name (`paper`, `abs`, `squared`).
    pub fn from_name(name: &str) -> Option<Self> {
        [CostMode::Paper, CostMode::Abs, CostMode::Squared]
            .into_iter()
            .find(|c| c.name() == name)
    }
}

/// Which lower bound orders and prunes the scan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum BoundMode {
    /// Brute force: cDTW with every motion.
    None,
    /// LB_Kim: first and last points.
    Kim,
    /// LB_Keogh, the larger of the envelope on the query and on the candidate.
    Keogh,
    /// The exact LB_Keogh_Lowe of SPEC §7 form (a), S(V, Û, L̂) with the full curve, both
    /// orientations.
    Lowe,
    /// The exact LB_Keogh_Lowe of SPEC §7 form (b), S(V̄, Û, L̂) minus the per-segment
    /// correction, both orientations.
    LoweSeg,
    /// The paper's LB_Keogh_Lowe in its sequential scan: approximate, may drop true answers.
    LowePaper,
    /// Cheap bounds order the scan; LB_Keogh and the time-aware bound prune each candidate
    /// before an early-abandoning cDTW.
    #[default]
    Cascade,
}

impl BoundMode {
    pub const ALL: [BoundMode; 7] = [
        BoundMode::None,
        BoundMode::Kim,
        BoundMode::Keogh,
        BoundMode::Lowe,
        BoundMode::LoweSeg,
        BoundMode::LowePaper,
        BoundMode::Cascade,
    ];

    /// Whether the answer always equals brute force (SPEC §8).
    pub fn is_exact(self) -> bool {
        self != BoundMode::LowePaper
    }

    pub fn name(self) -> &'static str {
        match self {
            BoundMode::None => "none",
            BoundMode::Kim => "kim",
            BoundMode::Keogh => "keogh",
            BoundMode::Lowe => "lowe",
            BoundMode::LoweSeg => "lowe-seg",
            BoundMode::LowePaper => "lowe-paper",
            BoundMode::Cascade => "cascade",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|b| b.name() == name)
    }
}

/// What shapes the per-motion features: working length, band, simplification thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IndexParams {
    /// Working length m (SPEC §2).
    pub length: usize,
    /// Band radius r = floor(epsilon * m) (SPEC §3).
    pub epsilon: f64,
    /// Modified-Lowe threshold for envelopes, degrees (paper: 5).
    pub sigma_envelope: f64,
    /// Lowe threshold for curves, degrees (paper: 10).
    pub sigma_curve: f64,
}

impl Default for IndexParams {
    fn default() -> Self {
        Self {
            length: 128,
            epsilon: 0.2,
            sigma_envelope: 5.0,
            sigma_curve: 10.0,
        }
    }
}

impl IndexParams {
    /// The Sakoe-Chiba band radius.
    pub fn band(&self) -> usize {
        band_radius(self.epsilon, self.length)
    }

    pub fn validate(&self) -> Result<(), SearchError> {
        if !(self.epsilon.is_finite() && (0.0..=1.0).contains(&self.epsilon)) {
            return Err(SearchError::Parameter(format!(
                "epsilon {} must lie in [0, 1]",
                self.epsilon
            )));
        }
        if self.length < 2 {
            return Err(SearchError::Parameter(format!(
                "length {} must be at least 2",
                self.length
            )));
        }
        if self.length > MAX_LENGTH {
            return Err(SearchError::Parameter(format!(
                "length {} is larger than {MAX_LENGTH}",
                self.length
            )));
        }
        for (name, sigma) in [
            ("sigma-envelope", self.sigma_envelope),
            ("sigma-curve", self.sigma_curve),
        ] {
            if !(sigma.is_finite() && sigma > 0.0) {
                return Err(SearchError::Parameter(format!(
                    "{name} {sigma} must be a positive number of degrees"
                )));
            }
        }
        Ok(())
    }
}

/// The largest working length accepted.
pub const MAX_LENGTH: usize = 1 << 16;

/// r = floor(epsilon * m).
pub fn band_radius(epsilon: f64, length: usize) -> usize {
    let r = (epsilon * length as f64).floor();
    if r.is_finite() && r > 0.0 {
        (r as usize).min(length.saturating_sub(1))
    } else {
        0
    }
}

/// Why a search could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SearchError {
    #[error("bad parameter: {0}")]
    Parameter(String),
    #[error("the library is empty")]
    EmptyLibrary,
    #[error("the query's curves ({query}) differ from the library's ({library})")]
    CurveMismatch { query: String, library: String },
    #[error("query frames {start}..{end} do not fit a clip of {frames} frames (need at least 2)")]
    QueryRange {
        start: usize,
        end: usize,
        frames: usize,
    },
}
