//! The explorer's playback and viewer keys: the player advanced on egui's clock with a repaint
//! asked for when its next frame is due (not every frame: playing a clip at 30 fps paints about
//! 30 frames a second), and the keys of the viewer — ← → step a frame per press (every press of
//! the frame counted, not one), I and O set the loop, F frames the skeleton, Home resets it.

use super::transport::Span;
use super::{Explorer, View};
use egui::Key;

impl Explorer {
    /// What the player plays: the motion shown, or in the comparison the query's frames.
    fn playback_span(&self) -> Option<Span> {
        let library = self.library.as_ref()?;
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

    /// The viewer's keys (when no widget has the keyboard).
    pub(super) fn viewer_keys(&mut self, ctx: &egui::Context) {
        // Every press counts: several quick presses can arrive within one frame.
        let (left, right, set_in, set_out, frame, home) = ctx.input(|i| {
            (
                i.num_presses(Key::ArrowLeft),
                i.num_presses(Key::ArrowRight),
                i.key_pressed(Key::I),
                i.key_pressed(Key::O) && !i.modifiers.command,
                i.key_pressed(Key::F),
                i.key_pressed(Key::Home),
            )
        });
        if left != right
            && let Some(span) = self.playback_span()
        {
            let delta = right as isize - left as isize;
            self.player.step(delta, &span);
        }
        if set_in {
            self.player.set_in();
        }
        if set_out {
            self.player.set_out();
        }
        if frame {
            self.camera.frame_skeleton();
        }
        if home {
            self.camera.reset();
        }
    }
}
