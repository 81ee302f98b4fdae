//! The comparison view's numbers: every curve's bounds and cDTW with their totals, each column
//! saying what it holds and in which unit; the bound the ranked list showed for this match,
//! rebuilt curve by curve (the "scan bound" column) so that the two can be checked against each
//! other; and the exact LB_Keogh_Lowe in both forms beside the paper's.

use super::Results;
use super::comparison::{Comparison, CurveComparison};
use super::skeleton_view::curve_color;
use super::units;
use crate::search::bounds::{
    TimeLevels, lb_keogh, lb_keogh_lowe_full, lb_keogh_lowe_seg, lb_kim, segment_correction,
};
use crate::search::{BoundMode, CostMode, Stage};
use egui::{RichText, Ui};
use std::hash::{Hash, Hasher};
use std::sync::Arc;

/// The bounds the scan takes that the comparison does not hold, per curve.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScanBounds {
    /// LB_Keogh with the candidate's envelope.
    pub keogh_candidate: Vec<f64>,
    /// The levelled time-aware bound (SPEC §4); None when the cost has no time term (the
    /// cascade does not run it then).
    pub time_aware: Option<Vec<f64>>,
    /// The bound the scan's mode takes, per curve: their sum is the bound it reports.
    pub scan: Vec<f64>,
}

impl ScanBounds {
    /// The bounds of `comparison`'s curves under the scan mode `bound`, as the scan computes
    /// them (SPEC §4, §7, §8; weights all 1); `engine`, when given, the scan's own per-curve
    /// bounds for the candidate ([`crate::search::visited_bounds`]), which the "scan bound"
    /// column then shows (the cascade takes some of its bounds in the first-pass table's
    /// rounded steps, which curves alone cannot rebuild).
    pub fn new(comparison: &Comparison, bound: BoundMode, engine: Option<Vec<f64>>) -> Self {
        let key = &comparison.key;
        let (cost, band, m) = (key.cost, key.params.band(), key.params.length);
        let timed = cost.time_weight() > 0.0;
        let mut out = Self {
            time_aware: timed.then(Vec::new),
            ..Self::default()
        };
        let mut scratch = Vec::new();
        for view in &comparison.curves {
            let n = &view.numbers;
            let (q, c) = (&n.query, &n.candidate);
            let on_candidate = lb_keogh(&c.envelope, &q.values, cost, f64::INFINITY);
            let time = timed.then(|| {
                TimeLevels::new(&q.values, band, cost).bound(&c.values, cost, &mut scratch)
            });
            let scan = match bound {
                BoundMode::Cascade => n.lb_keogh.max(on_candidate).max(time.unwrap_or(0.0)),
                BoundMode::Keogh => n.lb_keogh.max(on_candidate),
                BoundMode::Lowe => n
                    .lb_keogh_lowe
                    .max(lb_keogh_lowe_full(&q.values, &c.lowe, m, cost)),
                BoundMode::LoweSeg => n
                    .lb_keogh_lowe_seg
                    .max(lb_keogh_lowe_seg(&q.lowe, &c.lowe, m, cost)),
                BoundMode::Kim => lb_kim(&q.values, &c.values, cost),
                BoundMode::None => 0.0,
                BoundMode::LowePaper => n.lb_keogh_lowe_paper,
            };
            let scan = engine
                .as_ref()
                .and_then(|e| e.get(out.scan.len()).copied())
                .unwrap_or(scan);
            out.keogh_candidate.push(on_candidate);
            if let (Some(all), Some(t)) = (out.time_aware.as_mut(), time) {
                all.push(t);
            }
            out.scan.push(scan);
        }
        out
    }
}

/// The scan bounds of `comparison` under `bound`, computed once per comparison and kept in
/// egui's memory (the time-aware bound is O(m log r) a curve: not for every frame).
fn scan_bounds(
    ui: &Ui,
    comparison: &Comparison,
    bound: BoundMode,
    results: Option<&Results>,
) -> Arc<ScanBounds> {
    let key = &comparison.key;
    let p = &key.params;
    let mut hasher = std::hash::DefaultHasher::new();
    (
        Arc::as_ptr(&key.curves) as usize,
        key.query.motion,
        key.query.frames,
        key.candidate,
        key.candidate_frames,
        p.length,
        [p.epsilon, p.sigma_curve, p.sigma_envelope].map(f64::to_bits),
        format!("{:?} {bound:?}", key.cost),
        results
            .and_then(|r| r.index.as_ref())
            .map(|i| Arc::as_ptr(i) as usize),
    )
        .hash(&mut hasher);
    let stamp = hasher.finish();
    let id = egui::Id::unique("comparison scan bounds");
    if let Some((at, bounds)) = ui.data(|d| d.get_temp::<(u64, Arc<ScanBounds>)>(id))
        && at == stamp
    {
        return bounds;
    }
    let bounds = Arc::new(ScanBounds::new(
        comparison,
        bound,
        engine_bounds(comparison, results),
    ));
    ui.data_mut(|d| d.insert_temp(id, (stamp, Arc::clone(&bounds))));
    bounds
}

/// The scan's own per-curve bounds for the comparison's candidate, when the ranked list's
/// index is at hand and the comparison holds what the list ran on (the whole motion, the same
/// parameters and cost).
fn engine_bounds(comparison: &Comparison, results: Option<&Results>) -> Option<Vec<f64>> {
    let key = &comparison.key;
    let results = results?;
    let index = results.index.as_ref()?;
    let settings = &results.settings;
    if key.candidate_frames.is_some() || settings.params != key.params || settings.cost != key.cost
    {
        return None;
    }
    let query = crate::search::MotionFeatures {
        curves: comparison
            .curves
            .iter()
            .map(|v| v.numbers.query.clone())
            .collect(),
    };
    let options = settings.scan_options(Vec::new());
    crate::search::visited_bounds(index, &query, &options, key.candidate)
}

/// The table's columns: header and tooltip.
fn headers(cost: CostMode, bound: BoundMode) -> [(&'static str, String); 9] {
    let unit = units::unit(cost);
    let scan = units::bound_name(bound);
    [
        ("curve", "The curve pair; click one to plot it".into()),
        (
            "LB_Keogh",
            format!(
                "LB_Keogh with the query's envelope U/L (SPEC §4): the sum over the samples of \
                 how far the candidate leaves the envelope, in {unit}"
            ),
        ),
        (
            "LB_Keogh C",
            format!(
                "LB_Keogh with the candidate's envelope: how far the query leaves it, in {unit}"
            ),
        ),
        (
            "time-aware",
            format!(
                "The time-aware bound (SPEC §4), in {unit}: each row of a warping path pays at \
                 least the distance to the envelope of radius k plus the time cost k, so it \
                 counts the |i − j| term LB_Keogh ignores. Only for the paper's cost (—: none)"
            ),
        ),
        (
            "scan bound",
            format!(
                "The bound the search ran ({scan}) for this curve, as the search computes it \
                 (the cascade partly over the first-pass table's values rounded outwards, so \
                 a little below the columns beside it in f64): its total is the ranked list's \
                 bound for this match. {}",
                units::bound_help(bound, cost)
            ),
        ),
        (
            "LB_KL (a)",
            format!(
                "The exact LB_Keogh_Lowe, form (a) of SPEC §7: S(V, U', L'), the area of the \
                 full candidate curve outside the query's simplified envelope, in {unit}; a \
                 guaranteed lower bound (never above LB_Keogh), shaded in the plot in its own \
                 colour. `--bound lowe`"
            ),
        ),
        (
            "LB_KL (b)",
            format!(
                "The exact LB_Keogh_Lowe, form (b) of SPEC §7: S(V', U', L') less Σ e_s × len_s, \
                 each segment's largest error of the simplified candidate times its length, in \
                 {unit}; a guaranteed lower bound, cheaper than (a) and at most (a). \
                 `--bound lowe-seg`. Hover a value for its parts"
            ),
        ),
        (
            "LB_KL paper",
            format!(
                "The paper's LB_Keogh_Lowe: the outlier area S(V', U', L') shaded in the plot, \
                 in {unit} (° × samples). Not a guaranteed lower bound"
            ),
        ),
        (
            "cDTW",
            format!(
                "This curve pair's cDTW (SPEC §3), in {unit}: {}. The total is the match's \
                 distance",
                units::cost_words(cost)
            ),
        ),
    ]
}

/// Form (b)'s parts for one curve: the area, the per-segment correction, the result.
fn exact_parts(n: &CurveComparison) -> String {
    let c = &n.candidate.lowe;
    let correction = segment_correction(c);
    format!(
        "area S(V', U', L') {:.1} − Σ e_s × len_s {correction:.1} over {} segments, so {:.1}",
        n.lb_keogh_lowe_paper,
        c.segment_errors.len(),
        n.lb_keogh_lowe_seg
    )
}

/// Every curve's numbers with their totals, and what they mean beside the ranked list's;
/// returns the curve clicked.
pub fn numbers_grid(
    ui: &mut Ui,
    comparison: &Comparison,
    k: usize,
    results: Option<&Results>,
) -> Option<usize> {
    // A window of a take: the subsequence search's bounds are the cascade's.
    let bound = results.map_or(BoundMode::Cascade, |r| r.settings.bound);
    let scan = scan_bounds(ui, comparison, bound, results);
    if let Some(results) = results {
        notes(ui, comparison, results, &scan);
    }
    let mut clicked = None;
    // Folded at first in a small window, so the plots show.
    let roomy = ui.ctx().content_rect().height() >= 800.0;
    let unit = units::unit(comparison.key.cost);
    egui::CollapsingHeader::new(format!("Per-curve bounds and distances ({unit})"))
        .default_open(roomy)
        .show(ui, |ui| {
            egui::ScrollArea::horizontal()
                .id_salt("per curve scroll")
                .show(ui, |ui| {
                    egui::Grid::new("per curve")
                        .striped(true)
                        .num_columns(9)
                        .show(ui, |ui| clicked = rows(ui, comparison, k, &scan, bound));
                });
        });
    clicked
}

/// The table's rows: the headers, a row per curve, the totals.
fn rows(
    ui: &mut Ui,
    comparison: &Comparison,
    k: usize,
    scan: &ScanBounds,
    bound: BoundMode,
) -> Option<usize> {
    let mut clicked = None;
    for (h, help) in headers(comparison.key.cost, bound) {
        ui.strong(h).on_hover_text(help);
    }
    ui.end_row();
    let value = |ui: &mut Ui, v: Option<f64>| match v {
        Some(v) => ui.label(format!("{v:.1}")),
        None => ui.label("—"),
    };
    for (c, view) in comparison.curves.iter().enumerate() {
        let name = comparison.names.get(c).map_or("?", String::as_str);
        if ui
            .selectable_label(c == k, RichText::new(name).color(curve_color(c)))
            .clicked()
        {
            clicked = Some(c);
        }
        let n = &view.numbers;
        value(ui, Some(n.lb_keogh));
        value(ui, scan.keogh_candidate.get(c).copied());
        value(ui, scan.time_aware.as_ref().and_then(|t| t.get(c).copied()));
        value(ui, scan.scan.get(c).copied());
        value(ui, Some(n.lb_keogh_lowe));
        value(ui, Some(n.lb_keogh_lowe_seg)).on_hover_text(exact_parts(n));
        value(ui, Some(n.lb_keogh_lowe_paper));
        value(ui, Some(n.cdtw));
        ui.end_row();
    }
    let [keogh, full, seg, paper, cdtw] = comparison.totals;
    let sum = |v: &[f64]| v.iter().sum::<f64>();
    ui.strong("total");
    for total in [
        Some(keogh),
        Some(sum(&scan.keogh_candidate)),
        scan.time_aware.as_deref().map(sum),
        Some(sum(&scan.scan)),
        Some(full),
        Some(seg),
        Some(paper),
        Some(cdtw),
    ] {
        match total {
            Some(t) => ui.strong(format!("{t:.1}")),
            None => ui.strong("—"),
        };
    }
    ui.end_row();
    clicked
}

/// What the numbers mean for this match: whether it is among the current results, the ranked
/// list's bound against the scan bound total.
fn notes(ui: &mut Ui, comparison: &Comparison, results: &Results, scan: &ScanBounds) {
    let key = &comparison.key;
    let warn = ui.visuals().warn_fg_color;
    let unit = units::unit(key.cost);
    let listed = results
        .result
        .matches
        .iter()
        .any(|m| m.motion == key.candidate);
    if !listed {
        ui.colored_label(
            warn,
            "This motion is not in the current results: the comparison stays on it until \
             you click a match.",
        );
    }
    let same = results.settings.params == key.params && results.settings.cost == key.cost;
    let outcome = results.result.outcomes.get(key.candidate);
    let total: f64 = scan.scan.iter().sum();
    let name = units::bound_name(results.settings.bound);
    match outcome {
        _ if !same => {
            ui.colored_label(
                warn,
                "The ranked list ran under other parameters: its bounds are not these.",
            );
        }
        Some(o) if o.stage == Stage::Excluded => {
            ui.label("The query's own motion: left out of the search, it has no bound.");
        }
        Some(o) => {
            let whose = if listed {
                "The ranked list's bound for this motion"
            } else {
                "The search's bound for this motion"
            };
            let agrees = (o.lower_bound - total).abs() <= 0.05 + 1e-6 * total.abs();
            let text = if agrees {
                format!(
                    "{whose} ({name}), {:.1} {unit}, is the “scan bound” total below.",
                    o.lower_bound
                )
            } else {
                format!(
                    "{whose} ({name}) is {:.1} {unit}; the “scan bound” total below is \
                     {total:.1} {unit}: the search stops a bound once it rules the motion out, \
                     takes its bounds over the first-pass table's values rounded outwards (a \
                     little lower), and a motion it settled early keeps that first, coarser \
                     bound.",
                    o.lower_bound
                )
            };
            ui.label(text)
                .on_hover_text(units::bound_help(results.settings.bound, key.cost));
        }
        None => {}
    }
}
