//! The takes as timeline bars, one a row, all on one scale of seconds, and the places found
//! as coloured spans on them: a colour per rank, the rank written on (or above) the span, the
//! take, frames, seconds, distance and label in its tooltip. Each span is a widget labelled
//! "match R: TAKE frames A–B" (what a screen reader, and the tests, read); a click on one
//! opens it, a click on a bar elsewhere plots that take.

use super::clips::ClipInfo;
use super::takes_job::FindAnswer;
use egui::{Align2, Color32, FontId, Rect, Sense, Ui, pos2, vec2};

/// What the timeline draws.
pub struct Timeline<'a> {
    pub names: &'a [ClipInfo],
    pub answer: &'a FindAnswer,
    /// The match chosen (outlined).
    pub selected: Option<usize>,
    /// Only the takes that hold a place.
    pub only_matched: bool,
    /// A take to scroll to (once: a new answer's nearest, a row clicked in the list).
    pub reveal: Option<usize>,
}

/// The colour of rank `rank` (1 the nearest): hues a golden angle apart, so neighbours differ.
pub fn rank_color(rank: usize) -> Color32 {
    let hue = ((rank.saturating_sub(1)) as f32 * 0.381_966).fract();
    egui::ecolor::Hsva::new(hue, 0.8, 0.95, 1.0).into()
}

/// The accessible label of a match's span.
pub fn span_label(rank: usize, take: &str, frames: (usize, usize)) -> String {
    format!("match {rank}: {take} frames {}–{}", frames.0, frames.1)
}

const ROW: f32 = 24.0;

/// Draws the timeline; returns the match clicked and the take whose bar was clicked.
pub fn show(ui: &mut Ui, t: &Timeline<'_>) -> (Option<usize>, Option<usize>) {
    let answer = t.answer;
    let mut by_take: Vec<Vec<usize>> = vec![Vec::new(); answer.takes.takes.len()];
    for (i, m) in answer.matches.iter().enumerate() {
        if let Some(list) = by_take.get_mut(m.take) {
            list.push(i);
        }
    }
    let rows: Vec<usize> = (0..by_take.len())
        .filter(|&take| !t.only_matched || !by_take[take].is_empty())
        .collect();
    let longest = (0..by_take.len())
        .map(|take| answer.takes.seconds(take))
        .fold(0.0f64, f64::max)
        .max(1e-3);
    let (mut clicked, mut bar) = (None, None);
    let height = (ui.ctx().content_rect().height() * 0.3).clamp(120.0, 360.0);
    let mut area = egui::ScrollArea::vertical();
    if let Some(row) = t
        .reveal
        .and_then(|take| rows.iter().position(|&r| r == take))
    {
        // The row in the middle of the view (show_rows spaces rows by the item spacing).
        let pitch = ROW + ui.spacing().item_spacing.y;
        area = area.vertical_scroll_offset((row as f32 * pitch - height / 2.0).max(0.0));
    }
    area.id_salt("takes timeline")
        .max_height(height)
        .auto_shrink([false, true])
        .show_rows(ui, ROW, rows.len(), |ui, range| {
            for &take in &rows[range] {
                let row = Row {
                    take,
                    name: t.names.get(take).map_or("?", |c| c.name.as_str()),
                    matches: &by_take[take],
                    longest,
                };
                let (c, b) = row.show(ui, t);
                clicked = c.or(clicked);
                bar = b.or(bar);
            }
        });
    (clicked, bar)
}

struct Row<'a> {
    take: usize,
    name: &'a str,
    matches: &'a [usize],
    longest: f64,
}

impl Row<'_> {
    fn show(&self, ui: &mut Ui, t: &Timeline<'_>) -> (Option<usize>, Option<usize>) {
        let answer = t.answer;
        let width = ui.available_width().max(120.0);
        let (rect, _) = ui.allocate_exact_size(vec2(width, ROW), Sense::hover());
        let name_w = (width * 0.28).clamp(60.0, 170.0);
        let painter = ui.painter_at(rect);
        let visuals = ui.visuals();
        painter.text(
            pos2(rect.left() + 2.0, rect.center().y),
            Align2::LEFT_CENTER,
            elide(self.name, name_w),
            FontId::proportional(12.0),
            visuals.text_color(),
        );
        let seconds = answer.takes.seconds(self.take);
        let full = (rect.width() - name_w - 8.0).max(40.0);
        let left = rect.left() + name_w + 4.0;
        let bar = Rect::from_min_size(
            pos2(left, rect.top() + 6.0),
            vec2(
                (full * (seconds / self.longest) as f32).max(2.0),
                ROW - 10.0,
            ),
        );
        let bar_response = ui
            .interact(
                bar,
                egui::Id::unique(("take bar", self.take)),
                Sense::click(),
            )
            .on_hover_text(format!("{}: {seconds:.1} s — click to plot it", self.name));
        painter.rect_filled(bar, 2.0, visuals.widgets.inactive.bg_fill);
        let per_second = bar.width() as f64 / seconds.max(1e-9);
        let mut clicked = None;
        // The nearest last, so it is drawn (and hit) over the others.
        for &i in self.matches.iter().rev() {
            let m = &answer.matches[i];
            let x0 = bar.left() + (m.seconds.0 * per_second) as f32;
            let x1 = (bar.left() + (m.seconds.1 * per_second) as f32).max(x0 + 3.0);
            let span = Rect::from_x_y_ranges(x0..=x1, rect.top() + 3.0..=rect.bottom() - 3.0);
            let color = rank_color(m.rank);
            painter.rect_filled(span, 2.0, color.gamma_multiply(0.85));
            if t.selected == Some(i) {
                painter.rect_stroke(
                    span.expand(1.5),
                    2.0,
                    egui::Stroke::new(2.0, visuals.strong_text_color()),
                    egui::StrokeKind::Outside,
                );
            }
            let text = m.rank.to_string();
            painter.text(
                span.center(),
                Align2::CENTER_CENTER,
                text,
                FontId::proportional(11.0),
                Color32::BLACK,
            );
            let label = span_label(m.rank, self.name, m.frames);
            let response = ui.interact(span, egui::Id::unique(("take match", i)), Sense::click());
            response.widget_info(|| {
                egui::WidgetInfo::labeled(egui::Role::Button, true, label.as_str())
            });
            let hover = format!(
                "match {}: {}\nframes {}–{} · {:.2}–{:.2} s\ndistance {:.1}\n{}",
                m.rank,
                self.name,
                m.frames.0,
                m.frames.1,
                m.seconds.0,
                m.seconds.1,
                m.distance,
                m.label.as_deref().unwrap_or("no segment label")
            );
            if response.on_hover_text(hover).clicked() {
                clicked = Some(i);
            }
        }
        (clicked, bar_response.clicked().then_some(self.take))
    }
}

/// `text` cut to about `width` points (7 points a character) with an ellipsis.
fn elide(text: &str, width: f32) -> String {
    let most = ((width / 7.0) as usize).max(4);
    if text.chars().count() <= most {
        text.to_string()
    } else {
        let kept: String = text.chars().take(most - 1).collect();
        format!("{kept}…")
    }
}
