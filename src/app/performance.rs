//! View › Performance: how long the explorer's own frames take (the work of `Explorer::ui`:
//! layout, plots, polling the jobs; not the GPU's drawing) over the last seconds — last, median
//! and worst — and what the background jobs are doing.

use std::collections::VecDeque;

/// Seconds of frames the readout keeps.
const WINDOW_SECS: f64 = 5.0;

/// The recent frames' times.
#[derive(Debug, Default)]
pub struct FrameTimes {
    /// (when, in egui's seconds; how long, ms).
    frames: VecDeque<(f64, f64)>,
    /// Whether the window is shown.
    pub open: bool,
}

/// What the readout says.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSummary {
    pub frames: usize,
    pub last_ms: f64,
    pub median_ms: f64,
    pub worst_ms: f64,
}

impl FrameTimes {
    /// Records a frame that took `ms` at time `now`; forgets frames older than the window.
    pub fn record(&mut self, now: f64, ms: f64) {
        self.frames.push_back((now, ms));
        while self
            .frames
            .front()
            .is_some_and(|(at, _)| now - at > WINDOW_SECS)
        {
            self.frames.pop_front();
        }
    }

    /// Last, median and worst over the window (None before the first frame).
    pub fn summary(&self) -> Option<FrameSummary> {
        let &(_, last_ms) = self.frames.back()?;
        let mut sorted: Vec<f64> = self.frames.iter().map(|(_, ms)| *ms).collect();
        sorted.sort_by(f64::total_cmp);
        Some(FrameSummary {
            frames: sorted.len(),
            last_ms,
            median_ms: sorted[sorted.len() / 2],
            worst_ms: sorted[sorted.len() - 1],
        })
    }

    /// The readout window, when open; `jobs` says what runs in the background.
    pub fn ui(&mut self, ctx: &egui::Context, jobs: &str) {
        let mut open = self.open;
        let summary = self.summary();
        egui::Window::new("Performance")
            .open(&mut open)
            .resizable(false)
            .default_pos([420.0, 80.0])
            .show(ctx, |ui| {
                match summary {
                    Some(s) => {
                        ui.label(format!(
                            "frame time over the last {WINDOW_SECS:.0} s ({} frames): last {:.2} ms, median {:.2} ms, worst {:.2} ms",
                            s.frames, s.last_ms, s.median_ms, s.worst_ms
                        ));
                    }
                    None => {
                        ui.label("no frame yet");
                    }
                }
                ui.label(format!("background: {jobs}"));
                ui.weak("The explorer's own work per frame (layout, plots, polling), not the GPU's.");
            });
        self.open = open;
        if self.open {
            ctx.request_repaint_after(std::time::Duration::from_millis(250));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::FrameTimes;

    #[test]
    fn the_readout_keeps_the_last_seconds() {
        let mut t = FrameTimes::default();
        assert!(t.summary().is_none());
        for (i, ms) in [3.0, 1.0, 2.0, 9.0, 4.0].into_iter().enumerate() {
            t.record(i as f64, ms);
        }
        let s = t.summary().unwrap();
        assert_eq!(
            (s.frames, s.last_ms, s.median_ms, s.worst_ms),
            (5, 4.0, 3.0, 9.0)
        );
        t.record(8.5, 2.0);
        let s = t.summary().unwrap();
        assert_eq!(
            (s.frames, s.worst_ms),
            (2, 4.0),
            "frames older than 5 s forgotten"
        );
    }
}
