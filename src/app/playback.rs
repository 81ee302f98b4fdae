//! The explorer's playback and viewer keys: the player advanced on egui's clock with a repaint
//! asked for when its next frame is due (not every frame: playing a clip at 30 fps paints about
//! 30 frames a second), and the keys of the viewer — space plays and pauses, ← → step a frame
//! per press (every press a frame brings, in order, not one per frame), I and O set the loop, F
//! frames the skeleton, Home resets it.

use super::transport::Span;
use super::{Explorer, View};
use egui::Key;

impl Explorer {
    /// What the player plays: the motion shown, or in the comparison the query's frames.
    fn playback_span(&self) -> Option<Span> {
        let library = self.library.as_ref()?;
        let window_query = self.compare_window.as_ref().map(|w| w.query);
        if self.view == View::Comparison
            && let Some(q) = window_query
        {
            let info = library.clips.info(q.motion)?;
            return Some(Span {
                frames: info.frames,
                frame_time: info.frame_time_secs,
                range: q.frames.0..q.frames.1,
            });
        }
        if self.view == View::Comparison
            && let Some(results) = self.search.results()
        {
            let info = library.clips.info(results.query.motion)?;
            let (a, b) = results.query.frames;
            return Some(Span {
                frames: info.frames,
                frame_time: info.frame_time_secs,
                range: a..b,
            });
        }
        let info = library.clips.info(self.selected?)?;
        Some(Span::whole(info.frames, info.frame_time_secs))
    }

    /// Advances playback to this frame's time; while playing, asks for the frame after it when
    /// it is due.
    pub(super) fn play(&mut self, ctx: &egui::Context) {
        let now = ctx.input(|i| i.time);
        let Some(span) = self.playback_span() else {
            return;
        };
        if let Some(wait) = self.player.advance(now, &span) {
            ctx.request_repaint_after(wait);
        }
    }

    /// The viewer's keys (when no widget has the keyboard), taken in the order they came: a
    /// slow frame can hold several quick presses (each arrow press steps a frame, and "→ → I"
    /// sets the in point two frames on).
    pub(super) fn viewer_keys(&mut self, ctx: &egui::Context) {
        let keys: Vec<ViewerKey> = ctx.input(|i| i.events.iter().filter_map(viewer_key).collect());
        let span = self.playback_span();
        for key in keys {
            match key {
                ViewerKey::Step(delta) => {
                    if let Some(span) = &span {
                        self.player.step(delta, span);
                    }
                }
                ViewerKey::PlayPause => self.player.playing = !self.player.playing,
                ViewerKey::In => self.player.set_in(),
                ViewerKey::Out => self.player.set_out(),
                ViewerKey::Frame => self.camera.frame_skeleton(),
                ViewerKey::Home => self.camera.reset(),
            }
        }
    }
}

/// What a key of the viewer does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ViewerKey {
    /// Frames on (or back): ← →, with shift ten at a time.
    Step(isize),
    /// Space.
    PlayPause,
    /// I: the loop's in point.
    In,
    /// O: the loop's out point.
    Out,
    /// F: frame the skeleton.
    Frame,
    /// Home: reset the view.
    Home,
}

/// The viewer's key an event presses, if any (Ctrl and Alt combinations are others').
fn viewer_key(event: &egui::Event) -> Option<ViewerKey> {
    let egui::Event::Key {
        key,
        pressed: true,
        repeat,
        modifiers,
        ..
    } = event
    else {
        return None;
    };
    if modifiers.command || modifiers.ctrl || modifiers.alt {
        return None;
    }
    let step = if modifiers.shift { 10 } else { 1 };
    Some(match key {
        Key::ArrowLeft => ViewerKey::Step(-step),
        Key::ArrowRight => ViewerKey::Step(step),
        // Held down, space would toggle on every repeat.
        Key::Space if !repeat => ViewerKey::PlayPause,
        Key::I => ViewerKey::In,
        Key::O => ViewerKey::Out,
        Key::F => ViewerKey::Frame,
        Key::Home => ViewerKey::Home,
        _ => return None,
    })
}
