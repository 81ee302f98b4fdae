//! The comparison of the query with one match, curve by curve: the query's envelope U/L as a
//! band (SPEC §4), its simplified envelopes Û/L̂ (SPEC §6.2), the candidate and its simplified
//! curve V̄ (SPEC §6.1), the outlier area S(V̄, Û, L̂) shaded — LB_Keogh_Lowe (SPEC §7) — with
//! its value beside LB_Keogh and cDTW; the warping path as alignment lines (SPEC §3); and both
//! skeletons played side by side, the match's frame following the query's through the path.

use super::skeleton_view::{self, curve_color};
use super::{Explorer, motion_panel};
use crate::curve::BoneAngleCurves;
use crate::curve::geometry::Polyline;
use crate::search::bounds::{lb_keogh, lb_keogh_lowe, lb_keogh_lowe_paper};
use crate::search::dtw::{WarpingPath, cdtw, warping_path};
use crate::search::index::CurveFeatures;
use crate::search::{CostMode, IndexParams};
use egui::{Color32, Ui, Vec2};
use egui_plot::{FilledArea, Legend, Line, Plot, PlotPoints};

/// One curve pair under the current parameters, with every number the view shows.
pub struct CurveComparison {
    pub query: CurveFeatures,
    pub candidate: CurveFeatures,
    pub lb_keogh: f64,
    pub lb_keogh_lowe_paper: f64,
    pub lb_keogh_lowe: f64,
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
            lb_keogh_lowe: lb_keogh_lowe(&c.lowe, &q.lowe, m, cost),
            cdtw: cdtw(&q.values, &c.values, params.band(), cost, f64::INFINITY),
            query: q,
            candidate: c,
        }
    }
}

/// The query's and the candidate's curves at the working length.
fn working_curves(app: &Explorer, candidate: usize) -> Option<(BoneAngleCurves, BoneAngleCurves)> {
    let library = app.library.as_ref()?;
    let results = app.results.as_ref()?;
    let q = &results.query;
    let query = library.curves.get(q.motion)?;
    let (a, b) = (q.frames.0.min(query.len()), q.frames.1.min(query.len()));
    let m = app.settings.params.length;
    Some((
        query.slice(a..b).resampled(m),
        library.curves.get(candidate)?.resampled(m),
    ))
}

/// Samples of the region where `curve` leaves [lower, upper]: x and the (from, to) values of
/// the part above and of the part below, on a grid fine enough to follow the polylines.
fn outlier_regions(
    curve: &Polyline,
    upper: &Polyline,
    lower: &Polyline,
    m: usize,
) -> OutlierRegions {
    let mut xs: Vec<f64> = (0..(m.saturating_sub(1) * 4 + 1))
        .map(|i| i as f64 / 4.0)
        .collect();
    xs.extend(curve.t.iter().chain(&upper.t).chain(&lower.t));
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let mut r = OutlierRegions::default();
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

#[derive(Default)]
struct OutlierRegions {
    xs: Vec<f64>,
    above_from: Vec<f64>,
    above_to: Vec<f64>,
    below_from: Vec<f64>,
    below_to: Vec<f64>,
}

fn polyline_points(p: &Polyline) -> PlotPoints<'static> {
    p.t.iter().zip(&p.p).map(|(&t, &v)| [t, v]).collect()
}

fn samples(values: &[f64]) -> PlotPoints<'static> {
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| [i as f64, v])
        .collect()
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

/// Shows the comparison of the query with the chosen match.
pub fn show(ui: &mut Ui, app: &mut Explorer) {
    egui::ScrollArea::vertical()
        .id_salt("comparison scroll")
        .show(ui, |ui| show_inner(ui, app));
}

fn show_inner(ui: &mut Ui, app: &mut Explorer) {
    let Some(candidate) = app.compare_with else {
        ui.label("Run a query and click a match to compare it with the query.");
        return;
    };
    let Some((query, cand)) = working_curves(app, candidate) else {
        ui.label("Nothing to compare: run the query again.");
        return;
    };
    let (Some(library), Some(results)) = (&app.library, &app.results) else {
        return;
    };
    let params = app.settings.params;
    if params.validate().is_err() {
        ui.label("The parameters are not valid.");
        return;
    }
    let cost = app.settings.cost;
    let all: Vec<CurveComparison> = (0..query.curve_count())
        .map(|c| CurveComparison::new(query.curve(c), cand.curve(c), &params, cost))
        .collect();
    if app.compare_curve_auto {
        // First show the curve whose outlier area is largest (else the largest cDTW).
        let key = |c: &CurveComparison| (c.lb_keogh_lowe_paper, c.cdtw);
        app.compare_curve = (0..all.len())
            .max_by(|&a, &b| {
                key(&all[a])
                    .partial_cmp(&key(&all[b]))
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .unwrap_or(0);
        app.compare_curve_auto = false;
    }
    let k = app.compare_curve.min(query.curve_count().saturating_sub(1));
    let (Some(query_clip), Some(match_clip)) = (
        library.clips.clip(results.query.motion),
        library.clips.clip(candidate),
    ) else {
        ui.label("The query's or the match's file no longer parses.");
        return;
    };
    let (query_clip, match_clip) = (query_clip.as_ref(), match_clip.as_ref());
    ui.horizontal(|ui| {
        ui.strong(format!(
            "Query {} against {}",
            query_clip.file_name(),
            match_clip.file_name()
        ));
    });
    // Every curve's numbers, and the chosen curve.
    egui::CollapsingHeader::new("Per-curve bounds and distances")
        .default_open(true)
        .show(ui, |ui| {
            egui::Grid::new("per curve")
                .striped(true)
                .num_columns(5)
                .show(ui, |ui| {
                    for h in [
                        "curve",
                        "LB_Keogh",
                        "LB_Keogh_Lowe (exact)",
                        "LB_Keogh_Lowe (paper)",
                        "cDTW",
                    ] {
                        ui.strong(h);
                    }
                    ui.end_row();
                    for (c, cmp) in all.iter().enumerate() {
                        let name = query.names()[c].clone();
                        if ui
                            .selectable_label(
                                c == k,
                                egui::RichText::new(&name).color(curve_color(c)),
                            )
                            .clicked()
                        {
                            app.compare_curve = c;
                        }
                        ui.label(format!("{:.1}", cmp.lb_keogh));
                        ui.label(format!("{:.1}", cmp.lb_keogh_lowe));
                        ui.label(format!("{:.1}", cmp.lb_keogh_lowe_paper));
                        ui.label(format!("{:.1}", cmp.cdtw));
                        ui.end_row();
                    }
                    ui.strong("total");
                    for f in [
                        |c: &CurveComparison| c.lb_keogh,
                        |c: &CurveComparison| c.lb_keogh_lowe,
                        |c: &CurveComparison| c.lb_keogh_lowe_paper,
                        |c: &CurveComparison| c.cdtw,
                    ] {
                        ui.strong(format!("{:.1}", all.iter().map(f).sum::<f64>()));
                    }
                    ui.end_row();
                });
        });
    let Some(cmp) = all.get(k) else {
        return;
    };
    let m = params.length;
    let q = &cmp.query;
    let c = &cmp.candidate;
    app.drawn_outlier_area = Some(cmp.lb_keogh_lowe_paper);
    let regions = outlier_regions(&c.lowe.curve, &q.lowe.upper, &q.lowe.lower, m);
    ui.label(format!(
        "{}: outlier area S(V', U', L') = {:.1} (LB_Keogh_Lowe, paper), exact form {:.1}, LB_Keogh {:.1}, cDTW {:.1}",
        query.names()[k],
        cmp.lb_keogh_lowe_paper,
        cmp.lb_keogh_lowe,
        cmp.lb_keogh,
        cmp.cdtw
    ));
    let xs: Vec<f64> = (0..m).map(|i| i as f64).collect();
    let (lo, hi) = q
        .envelope
        .lower
        .iter()
        .chain(&q.envelope.upper)
        .chain(&c.values)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let room = (hi - lo).max(1.0);
    Plot::new("comparison plot")
        .legend(Legend::default())
        .height(300.0)
        .include_y(hi + 0.45 * room)
        .include_y(lo - 0.05 * room)
        .x_axis_label("sample at working length")
        .y_axis_label("°")
        .show(ui, |plot| {
            plot.add(
                FilledArea::new(
                    "query envelope U/L",
                    &xs,
                    &q.envelope.lower,
                    &q.envelope.upper,
                )
                .fill_color(Color32::from_rgba_unmultiplied(70, 130, 220, 50)),
            );
            plot.add(
                FilledArea::new(
                    "outlier area",
                    &regions.xs,
                    &regions.above_from,
                    &regions.above_to,
                )
                .fill_color(Color32::from_rgba_unmultiplied(230, 60, 40, 120)),
            );
            plot.add(
                FilledArea::new(
                    "outlier area",
                    &regions.xs,
                    &regions.below_from,
                    &regions.below_to,
                )
                .fill_color(Color32::from_rgba_unmultiplied(230, 60, 40, 120)),
            );
            plot.add(
                Line::new("simplified envelope U'/L'", polyline_points(&q.lowe.upper))
                    .color(Color32::from_rgb(30, 80, 180))
                    .style(egui_plot::LineStyle::dashed_dense()),
            );
            plot.add(
                Line::new("simplified envelope U'/L'", polyline_points(&q.lowe.lower))
                    .color(Color32::from_rgb(30, 80, 180))
                    .style(egui_plot::LineStyle::dashed_dense()),
            );
            plot.add(
                Line::new("query", samples(&q.values))
                    .color(Color32::from_rgb(30, 80, 180))
                    .width(2.0),
            );
            plot.add(
                Line::new("candidate", samples(&c.values))
                    .color(Color32::from_rgb(200, 120, 0))
                    .width(1.5),
            );
            plot.add(
                Line::new("simplified candidate V'", polyline_points(&c.lowe.curve))
                    .color(Color32::from_rgb(160, 40, 20))
                    .width(2.0),
            );
        });
    let path = warping_path(&q.values, &c.values, params.band(), cost);
    // Side-by-side playback through the path.
    let query_frames = query_clip.motion.frame_count();
    motion_panel::transport(ui, &mut app.player, query_frames);
    let (a, b) = results.query.frames;
    let span = b.saturating_sub(a).max(1);
    let local = app.player.frame.clamp(a, a + span - 1) - a;
    let other = aligned_frame(&path, local, span, match_clip.motion.frame_count(), m);
    let side = 210.0;
    ui.horizontal(|ui| {
        ui.vertical(|ui| {
            ui.set_width((ui.available_width() - 2.0 * side - 24.0).max(240.0));
            alignment_plot(ui, &q.values, &c.values, &path);
        });
        ui.vertical(|ui| {
            ui.label(format!("query, frame {}", a + local));
            skeleton_view::show(
                ui,
                query_clip,
                a + local,
                &mut app.camera,
                Vec2::splat(side),
            );
        });
        ui.vertical(|ui| {
            ui.label(format!("match, aligned frame {other}"));
            let mut camera = app.camera;
            skeleton_view::show(ui, match_clip, other, &mut camera, Vec2::splat(side));
            app.camera = camera;
        });
    });
}

fn alignment_plot(ui: &mut Ui, q: &[f64], c: &[f64], path: &WarpingPath) {
    let (lo, hi) = q
        .iter()
        .chain(c)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let shift = (hi - lo).max(1.0) * 1.2;
    ui.label(format!(
        "Warping path: {} cells, cDTW {:.1}",
        path.cells.len(),
        path.distance
    ))
    .on_hover_text(format!(
        "Lines join the samples the path aligns; the candidate is drawn {shift:.0}° lower"
    ));
    let every = (path.cells.len() / 60).max(1);
    Plot::new("alignment plot")
        .height(190.0)
        .show_axes([true, false])
        .show(ui, |plot| {
            for (n, &(i, j)) in path.cells.iter().enumerate() {
                if n % every != 0 {
                    continue;
                }
                let (Some(&a), Some(&b)) = (q.get(i), c.get(j)) else {
                    continue;
                };
                plot.add(
                    Line::new(
                        "alignment",
                        PlotPoints::from(vec![[i as f64, a], [j as f64, b - shift]]),
                    )
                    .color(Color32::from_gray(150))
                    .width(0.8),
                );
            }
            plot.add(
                Line::new("query", samples(q))
                    .color(Color32::from_rgb(30, 80, 180))
                    .width(2.0),
            );
            let shifted: PlotPoints = c
                .iter()
                .enumerate()
                .map(|(i, &v)| [i as f64, v - shift])
                .collect();
            plot.add(
                Line::new("candidate", shifted)
                    .color(Color32::from_rgb(200, 120, 0))
                    .width(2.0),
            );
        });
}
