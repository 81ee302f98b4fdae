//! The takes view's find: the query asked, the job answering it (on `mocurve-find`), the next
//! run waiting for it, the last answer and the takes it kept. A run that replaces a running
//! one cancels it and starts once it has returned, so the window never waits on a search; a
//! change of the parameters re-runs it after [`DEBOUNCE_SECS`].

use super::takes_job::{ClipRef, FindAnswer, FindJob, FindRequest, FindSettings, TakeSet};
use super::{DEBOUNCE_SECS, Loaded, QuerySpec};
use std::sync::Arc;
use std::sync::atomic::Ordering;

/// The find, its runs and its answer.
#[derive(Default)]
pub struct Finder {
    pub settings: FindSettings,
    pub query: Option<QuerySpec>,
    job: Option<FindJob>,
    /// Whether the running job's answer is for the library shown (false once it is replaced).
    running: bool,
    /// The run to start once no job runs.
    next: Option<(QuerySpec, FindSettings)>,
    answer: Option<Arc<FindAnswer>>,
    takes: Option<Arc<TakeSet>>,
    error: Option<String>,
    changed_at: Option<f64>,
}

impl Finder {
    /// A new library: nothing asked or answered; a running job's answer is thrown away.
    pub fn reset(&mut self) {
        if let Some(job) = &self.job {
            job.cancel();
        }
        *self = Self {
            settings: self.settings,
            job: self.job.take(),
            ..Self::default()
        };
    }

    pub fn answer(&self) -> Option<&Arc<FindAnswer>> {
        self.answer.as_ref()
    }

    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    pub fn job(&self) -> Option<&FindJob> {
        self.job.as_ref()
    }

    /// The takes of the last find (kept for the next one).
    pub fn takes(&self) -> Option<&Arc<TakeSet>> {
        self.takes.as_ref()
    }

    /// True while a find runs or waits to, or a re-run waits for its debounce.
    pub fn is_busy(&self) -> bool {
        self.job.is_some()
            || self.next.is_some()
            || (self.changed_at.is_some() && self.query.is_some())
    }

    /// Finds `query` now (a running find is cancelled).
    pub fn run(&mut self) {
        self.changed_at = None;
        let Some(query) = self.query else {
            return;
        };
        if let Some(job) = &self.job {
            job.cancel();
        }
        self.next = Some((query, self.settings));
    }

    pub fn cancel(&mut self) {
        if let Some(job) = &self.job {
            job.cancel();
        }
        self.next = None;
        self.changed_at = None;
    }

    /// The parameters changed at `now`: re-run after the debounce.
    pub fn parameters_changed(&mut self, now: f64) {
        self.changed_at = Some(now);
    }

    /// Picks up a finished job, re-runs after a debounce, starts the next run when none runs;
    /// true when a new answer arrived.
    pub fn update(&mut self, library: Option<&Loaded>, now: f64, ctx: &egui::Context) -> bool {
        if let Some(at) = self.changed_at {
            if self.query.is_none() {
                self.changed_at = None;
            } else if now - at >= DEBOUNCE_SECS {
                self.run();
            } else {
                ctx.request_repaint_after(std::time::Duration::from_secs_f64(DEBOUNCE_SECS));
            }
        }
        let arrived = self.poll();
        if self.job.is_none()
            && let Some(next) = self.next.take()
            && let Some(library) = library
        {
            self.start(next, library, ctx);
        }
        if self.job.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        arrived
    }

    fn poll(&mut self) -> bool {
        let Some(done) = self.job.as_mut().and_then(FindJob::poll) else {
            return false;
        };
        self.job = None;
        if !std::mem::take(&mut self.running) {
            return false;
        }
        if done.takes.is_some() {
            self.takes = done.takes;
        }
        if self.next.is_some() {
            return false;
        }
        match done.answer {
            Ok(answer) => {
                self.error = None;
                self.answer = Some(Arc::new(answer));
                true
            }
            Err(e) => {
                self.error = Some(e);
                false
            }
        }
    }

    fn start(
        &mut self,
        (query, settings): (QuerySpec, FindSettings),
        library: &Loaded,
        ctx: &egui::Context,
    ) {
        let wake = ctx.clone();
        let request = request(library, self.takes.clone(), query, settings);
        match FindJob::start(request, move || wake.request_repaint()) {
            Ok(job) => {
                self.job = Some(job);
                self.running = true;
            }
            Err(e) => self.error = Some(e),
        }
    }
}

impl Finder {
    /// What the progress bar says: the phase and its fraction.
    pub fn progress(&self) -> Option<(String, f32)> {
        let job = self.job.as_ref()?;
        let (done, total) = job.progress.counts();
        let phase = if job.searching.load(Ordering::Relaxed) {
            format!("searching: {done} of {total} windows")
        } else {
            format!(
                "building the takes at {} fps: {done} of {total}",
                self.settings.fps
            )
        };
        Some((phase, job.progress.fraction()))
    }
}

/// The request for a find of `query` in `library`'s takes.
fn request(
    library: &Loaded,
    takes: Option<Arc<TakeSet>>,
    query: QuerySpec,
    settings: FindSettings,
) -> FindRequest {
    FindRequest {
        curves: Arc::clone(&library.curves),
        clips: library
            .clips
            .infos()
            .iter()
            .enumerate()
            .map(|(i, c)| {
                // Clips parsed at the open (no feature index) know their file only parsed.
                let path = c.path.clone().or_else(|| {
                    let clip = library.clips.clip(i)?;
                    Some(clip.motion.source.clone())
                });
                ClipRef {
                    frame_time: c.frame_time_secs,
                    path,
                    label: c.label.clone(),
                }
            })
            .collect(),
        takes,
        query,
        settings,
    }
}
