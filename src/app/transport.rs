//! Playback: the [`Player`] (frame, play/pause, speed, a loop range) and the transport rows that
//! drive it — play/pause, a scrubber with the time in seconds and frames, the loop's in and out
//! points (I, O) and the speed. Playback asks for a repaint when its next frame is due, not
//! every frame.

use egui::{Color32, Stroke, Ui};
use std::ops::Range;
use std::time::Duration;

/// The shortest wait between two repaints while playing (the display rate at most).
const SHORTEST_WAIT_SECS: f64 = 1.0 / 60.0;

/// What is played: a clip of `frames` frames `frame_time` seconds apart, within `range` (the
/// whole clip, or the query's frames in the comparison).
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    pub frames: usize,
    pub frame_time: f64,
    pub range: Range<usize>,
}

impl Span {
    /// The whole of a clip.
    pub fn whole(frames: usize, frame_time: f64) -> Self {
        Self {
            frames,
            frame_time,
            range: 0..frames,
        }
    }

    /// The range, within the clip and never empty (for a clip with frames).
    fn bounds(&self) -> Range<usize> {
        let end = self.range.end.min(self.frames);
        let start = self.range.start.min(end.saturating_sub(1));
        start..end.max(start + 1)
    }
}

/// Playback state of the motion shown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Player {
    pub frame: usize,
    pub playing: bool,
    pub speed: f32,
    /// Time carried between frames, seconds.
    pub carry: f64,
    /// The loop's in point, a frame (None: the start).
    pub loop_in: Option<usize>,
    /// The loop's out point, end exclusive (None: the end).
    pub loop_out: Option<usize>,
    /// When playback last advanced (egui's clock, seconds; None: paused).
    clock: Option<f64>,
}

impl Default for Player {
    fn default() -> Self {
        Self {
            frame: 0,
            playing: false,
            speed: 1.0,
            carry: 0.0,
            loop_in: None,
            loop_out: None,
            clock: None,
        }
    }
}

impl Player {
    /// Sets the loop's in point at the current frame (an out point before it is dropped).
    pub fn set_in(&mut self) {
        self.loop_in = Some(self.frame);
        if self.loop_out.is_some_and(|out| out <= self.frame) {
            self.loop_out = None;
        }
    }

    /// Sets the loop's out point after the current frame, so the loop ends on it (an in point
    /// after it is dropped).
    pub fn set_out(&mut self) {
        self.loop_out = Some(self.frame + 1);
        if self.loop_in.is_some_and(|i| i > self.frame) {
            self.loop_in = None;
        }
    }

    pub fn clear_loop(&mut self) {
        self.loop_in = None;
        self.loop_out = None;
    }

    /// A new clip: its first frame, no loop (playing and speed stay).
    pub fn new_clip(&mut self) {
        self.frame = 0;
        self.carry = 0.0;
        self.clear_loop();
    }

    /// The frames playback stays in: the loop within the span (the span if they do not meet).
    pub fn playable(&self, span: &Span) -> Range<usize> {
        let bounds = span.bounds();
        let start = self.loop_in.unwrap_or(bounds.start).max(bounds.start);
        let end = self.loop_out.unwrap_or(bounds.end).min(bounds.end);
        if start < end { start..end } else { bounds }
    }

    /// Steps one frame back (`delta` < 0) or on per unit, within the span.
    pub fn step(&mut self, delta: isize, span: &Span) {
        let bounds = span.bounds();
        let frame = self.frame.saturating_add_signed(delta);
        self.frame = frame.clamp(bounds.start, bounds.end.saturating_sub(1));
        self.carry = 0.0;
    }

    /// Advances to `now` (egui's clock, seconds), looping inside the playable frames; returns
    /// how long until the next frame is due, while playing.
    pub fn advance(&mut self, now: f64, span: &Span) -> Option<Duration> {
        if !self.playing || span.frames == 0 || span.frame_time <= 0.0 {
            self.clock = None;
            return None;
        }
        let range = self.playable(span);
        let dt = self.clock.map_or(0.0, |t| (now - t).clamp(0.0, 0.25));
        self.clock = Some(now);
        if !range.contains(&self.frame) {
            self.frame = range.start;
            self.carry = 0.0;
        }
        let speed = f64::from(self.speed.max(0.01));
        self.carry += dt * speed;
        // A wake-up a little early still takes its step (timers are not exact).
        let steps = ((self.carry + 0.002) / span.frame_time).floor().max(0.0);
        self.carry -= steps * span.frame_time;
        let len = range.len().max(1);
        self.frame = range.start + (self.frame - range.start + steps as usize) % len;
        let due = (span.frame_time - self.carry) / speed;
        Some(Duration::from_secs_f64(due.clamp(SHORTEST_WAIT_SECS, 1.0)))
    }
}

/// "2.37 s · frame 71 / 120": the time and frame on the scrubber.
pub fn time_label(frame: usize, span: &Span) -> String {
    format!(
        "{:.2} s · frame {frame} / {}",
        frame as f64 * span.frame_time,
        span.frames
    )
}

/// The transport rows: play/pause, the scrubber with its time, the loop and the speed.
pub fn transport(ui: &mut Ui, player: &mut Player, span: &Span) {
    let bounds = span.bounds();
    ui.horizontal(|ui| {
        let label = if player.playing { "Pause" } else { "Play" };
        if ui
            .button(label)
            .on_hover_text("Play or pause (space); ← → step a frame")
            .clicked()
        {
            player.playing = !player.playing;
        }
        ui.monospace(time_label(player.frame, span));
        // The scrubber takes what the button and the time leave, so the row never grows wider
        // than the view.
        ui.spacing_mut().slider_width = (ui.available_width() - 8.0).clamp(60.0, 1200.0);
        let last = bounds.end.saturating_sub(1);
        let scrubber = ui
            .add(egui::Slider::new(&mut player.frame, bounds.start..=last).show_value(false))
            .on_hover_text("Drag to scrub; the loop is shaded");
        paint_loop(ui, &scrubber, player, &bounds);
    });
    ui.horizontal_wrapped(|ui| loop_row(ui, player, span));
}

/// A small button with its tooltip; whether it was clicked.
pub fn tool_button(ui: &mut Ui, text: &str, hover: &str) -> bool {
    ui.small_button(text).on_hover_text(hover).clicked()
}

/// The loop's buttons and the speed.
fn loop_row(ui: &mut Ui, player: &mut Player, span: &Span) {
    if tool_button(ui, "In", "The loop starts at this frame (I)") {
        player.set_in();
    }
    if tool_button(ui, "Out", "The loop ends on this frame (O)") {
        player.set_out();
    }
    if player.loop_in.is_some() || player.loop_out.is_some() {
        let range = player.playable(span);
        ui.label(format!(
            "loop {}..{} ({:.2}–{:.2} s)",
            range.start,
            range.end,
            range.start as f64 * span.frame_time,
            range.end as f64 * span.frame_time
        ))
        .on_hover_text("Playback stays in these frames (end exclusive)");
        if tool_button(ui, "Clear loop", "Play the whole clip again") {
            player.clear_loop();
        }
    } else {
        ui.weak("no loop");
    }
    ui.spacing_mut().slider_width = 90.0;
    ui.add(
        egui::Slider::new(&mut player.speed, 0.1..=4.0)
            .logarithmic(true)
            .text("speed")
            .suffix("×"),
    );
}

/// The loop shaded on the scrubber's rail, its ends marked.
fn paint_loop(ui: &Ui, scrubber: &egui::Response, player: &Player, bounds: &Range<usize>) {
    if player.loop_in.is_none() && player.loop_out.is_none() {
        return;
    }
    let rect = scrubber.rect;
    // The handle's centre travels between the rail's ends inset by its radius.
    let inset = rect.height() / 2.5;
    let (left, right) = (rect.left() + inset, rect.right() - inset);
    let last = bounds.end.saturating_sub(1).max(bounds.start + 1);
    let x = |f: usize| {
        let t = (f.clamp(bounds.start, last) - bounds.start) as f32 / (last - bounds.start) as f32;
        left + t * (right - left)
    };
    let start = player.loop_in.unwrap_or(bounds.start);
    let end = player.loop_out.map_or(last, |o| o.saturating_sub(1));
    let band = egui::Rect::from_x_y_ranges(x(start)..=x(end), rect.y_range());
    let color = Color32::from_rgb(255, 190, 0);
    ui.painter()
        .rect_filled(band, 2.0, color.gamma_multiply(0.35));
    for f in [start, end] {
        ui.painter()
            .vline(x(f), rect.y_range(), Stroke::new(2.0, color));
    }
}
