//! Retrieval quality, leave-one-out over labelled clips: 1-NN accuracy, precision@k, mean
//! average precision and the 1-NN confusion matrix, for several distances: bone-angle cDTW in
//! each cost mode (SPEC §3), Euclidean distance on the resampled bone angles, dependent DTW on
//! joint positions in the body's frame (a baseline on other features), and bone-angle cDTW with the
//! heading curves added (beyond the paper, `curve::heading`).

use crate::curve::BoneAngleCurves;
use crate::curve::resample::resample_linear;
use crate::library::Clip;
use crate::motion::CanonicalJoint;
use crate::search::CostMode;
use crate::search::dtw::{cdtw, dependent_cdtw};
use crate::search::params::band_radius;
use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;

/// A distance between two motions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Method {
    /// Sum over the ten bone-angle curves of cDTW in a cost mode.
    Cdtw(CostMode),
    /// Euclidean distance of the ten resampled bone-angle curves.
    Euclidean,
    /// Dependent cDTW (abs cost, no time term) on the 13 joints' positions in the body's
    /// frame, in trunk lengths ([`body_frame_positions`]).
    Positions,
    /// As `Cdtw(Paper)` with the four heading curves added.
    CdtwHeading,
}

impl Method {
    pub const ALL: [Method; 6] = [
        Method::Cdtw(CostMode::Paper),
        Method::Cdtw(CostMode::Abs),
        Method::Cdtw(CostMode::Squared),
        Method::Euclidean,
        Method::Positions,
        Method::CdtwHeading,
    ];

    pub fn name(self) -> String {
        match self {
            Method::Cdtw(cost) => format!("cdtw-{}", cost.name()),
            Method::Euclidean => "euclidean".into(),
            Method::Positions => "positions-dtw".into(),
            Method::CdtwHeading => "cdtw-paper+heading".into(),
        }
    }

    /// What the method compares, and whether it depends on where a take faced: every method
    /// here is invariant to a rotation of the take about the up axis and to a translation.
    pub fn describe(self) -> &'static str {
        match self {
            Method::Cdtw(CostMode::Paper) => {
                "ten bone angles, cDTW, paper cost |dp| + |dt| (the paper); heading-invariant"
            }
            Method::Cdtw(CostMode::Abs) => "ten bone angles, cDTW, |dp|; heading-invariant",
            Method::Cdtw(CostMode::Squared) => "ten bone angles, cDTW, dp²; heading-invariant",
            Method::Euclidean => {
                "ten bone angles resampled, Euclidean (no warping); heading-invariant"
            }
            Method::Positions => {
                "13 joint positions in the body's frame (root-relative, the clip's mean \
                 facing), dependent cDTW, |dp|; heading-invariant"
            }
            Method::CdtwHeading => {
                "ten bone angles + 4 heading curves (travel against facing and left, turn \
                 rate, heading change), cDTW, paper cost; heading-invariant"
            }
        }
    }
}

/// One labelled motion's features at the working length.
pub struct Item {
    pub file: String,
    pub label: String,
    bones: BoneAngleCurves,
    heading: BoneAngleCurves,
    positions: Vec<Vec<f64>>,
}

/// The 13 other canonical joints' positions in the body's frame, in trunk lengths, per frame:
/// relative to the root, then in the clip's own horizontal basis (forward, left) and its up
/// axis. The basis is the clip's mean facing (the mean over frames of the horizontal direction
/// from the right hip to the left one), so the features do not depend on where the take faced
/// or stood, and turning within the clip still shows.
pub fn body_frame_positions(clip: &Clip) -> Vec<Vec<f64>> {
    let positions = clip.motion.joint_positions();
    let frames = positions.frame_count();
    let up = clip.up_axis.vector().normalize_or(DVec3::Y);
    let flat = |v: DVec3| v - up * v.dot(up);
    let mut dims: Vec<Vec<f64>> = (0..39).map(|_| Vec::with_capacity(frames)).collect();
    let (mut trunk, mut left) = (0.0, DVec3::ZERO);
    for f in 0..frames {
        let p = positions.frame(f);
        let root = clip.mapping.position(CanonicalJoint::Root, p);
        trunk += (clip.mapping.position(CanonicalJoint::Chest, p) - root).length();
        let hips = clip.mapping.position(CanonicalJoint::LHip, p)
            - clip.mapping.position(CanonicalJoint::RHip, p);
        left += flat(hips).normalize_or_zero();
    }
    let trunk = (trunk / frames.max(1) as f64).max(1e-9);
    let left = left.normalize_or(up.any_orthonormal_vector());
    let forward = left.cross(up);
    for f in 0..frames {
        let p = positions.frame(f);
        let root = clip.mapping.position(CanonicalJoint::Root, p);
        for (j, joint) in CanonicalJoint::ALL.iter().skip(1).enumerate() {
            let v = (clip.mapping.position(*joint, p) - root) / trunk;
            dims[3 * j].push(v.dot(forward));
            dims[3 * j + 1].push(v.dot(left));
            dims[3 * j + 2].push(v.dot(up));
        }
    }
    dims
}

impl Item {
    pub fn new(clip: &Clip, label: String, length: usize) -> Self {
        Self {
            file: clip.file_name(),
            label,
            bones: clip.curves.resampled(length),
            heading: clip.with_heading().resampled(length),
            positions: body_frame_positions(clip)
                .iter()
                .map(|d| resample_linear(d, length))
                .collect(),
        }
    }
}

fn distance(a: &Item, b: &Item, method: Method, band: usize) -> f64 {
    let curves = |x: &BoneAngleCurves, y: &BoneAngleCurves, cost: CostMode| {
        (0..x.curve_count().min(y.curve_count()))
            .map(|k| cdtw(x.curve(k), y.curve(k), band, cost, f64::INFINITY))
            .sum::<f64>()
    };
    match method {
        Method::Cdtw(cost) => curves(&a.bones, &b.bones, cost),
        Method::CdtwHeading => curves(&a.heading, &b.heading, CostMode::Paper),
        Method::Euclidean => (0..a.bones.curve_count())
            .map(|k| {
                a.bones
                    .curve(k)
                    .iter()
                    .zip(b.bones.curve(k))
                    .map(|(x, y)| (x - y) * (x - y))
                    .sum::<f64>()
            })
            .sum::<f64>()
            .sqrt(),
        Method::Positions => {
            let pa: Vec<&[f64]> = a.positions.iter().map(Vec::as_slice).collect();
            let pb: Vec<&[f64]> = b.positions.iter().map(Vec::as_slice).collect();
            dependent_cdtw(&pa, &pb, &[], band, CostMode::Abs, f64::INFINITY)
        }
    }
}

/// One method's scores.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scores {
    pub method: String,
    pub description: String,
    pub one_nn_accuracy: f64,
    /// (k, precision@k).
    pub precision: Vec<(usize, f64)>,
    pub mean_average_precision: f64,
    /// Rows: true label; columns: the 1-NN's label (order of `labels`).
    pub confusion: Vec<Vec<usize>>,
    pub labels: Vec<String>,
    pub elapsed_ms: f64,
}

/// The full distance matrix of `items` under `method` (symmetric, zero diagonal).
pub fn distance_matrix(items: &[Item], method: Method, band: usize) -> Vec<Vec<f64>> {
    let n = items.len();
    let rows: Vec<Vec<f64>> = (0..n)
        .into_par_iter()
        .map(|i| {
            (0..n)
                .map(|j| {
                    if j <= i {
                        0.0
                    } else {
                        distance(&items[i], &items[j], method, band)
                    }
                })
                .collect()
        })
        .collect();
    // Mirror the upper triangle: d(i, j) = d(j, i) for j < i.
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| if j < i { rows[j][i] } else { rows[i][j] })
                .collect()
        })
        .collect()
}

/// Scores of `method` over `items`, leave-one-out, at working length `length`, band epsilon.
pub fn score(items: &[Item], method: Method, length: usize, epsilon: f64, ks: &[usize]) -> Scores {
    let started = std::time::Instant::now();
    let band = band_radius(epsilon, length);
    let d = distance_matrix(items, method, band);
    let mut labels: Vec<String> = items.iter().map(|i| i.label.clone()).collect();
    labels.sort();
    labels.dedup();
    let index_of = |l: &str| labels.iter().position(|x| x == l).unwrap_or(0);
    let mut confusion = vec![vec![0usize; labels.len()]; labels.len()];
    let mut right = 0usize;
    let mut precision = vec![0.0; ks.len()];
    let mut ap_sum = 0.0;
    let n = items.len();
    for i in 0..n {
        let mut order: Vec<usize> = (0..n).filter(|&j| j != i).collect();
        order.sort_by(|&a, &b| d[i][a].total_cmp(&d[i][b]).then(a.cmp(&b)));
        let same = |j: usize| items[j].label == items[i].label;
        if let Some(&first) = order.first() {
            if same(first) {
                right += 1;
            }
            confusion[index_of(&items[i].label)][index_of(&items[first].label)] += 1;
        }
        for (slot, &k) in precision.iter_mut().zip(ks) {
            let k = k.min(order.len()).max(1);
            *slot += order.iter().take(k).filter(|&&j| same(j)).count() as f64 / k as f64;
        }
        let (mut hits, mut sum) = (0usize, 0.0);
        for (rank, &j) in order.iter().enumerate() {
            if same(j) {
                hits += 1;
                sum += hits as f64 / (rank + 1) as f64;
            }
        }
        if hits > 0 {
            ap_sum += sum / hits as f64;
        }
    }
    let n = n.max(1) as f64;
    Scores {
        method: method.name(),
        description: method.describe().into(),
        one_nn_accuracy: right as f64 / n,
        precision: ks
            .iter()
            .copied()
            .zip(precision.iter().map(|p| p / n))
            .collect(),
        mean_average_precision: ap_sum / n,
        confusion,
        labels,
        elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
    }
}

/// The pairs of labels the 1-NN confuses most (true, predicted, count), largest first.
pub fn top_confusions(scores: &Scores, count: usize) -> Vec<(String, String, usize)> {
    let mut pairs = Vec::new();
    for (i, row) in scores.confusion.iter().enumerate() {
        for (j, &c) in row.iter().enumerate() {
            if i != j && c > 0 {
                pairs.push((scores.labels[i].clone(), scores.labels[j].clone(), c));
            }
        }
    }
    pairs.sort_by(|a, b| b.2.cmp(&a.2).then_with(|| a.0.cmp(&b.0)));
    pairs.truncate(count);
    pairs
}
