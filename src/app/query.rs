//! The query's state: what is asked, the job answering it (on the thread `mocurve-query`), the
//! next run waiting for it, the last answer and the search index it kept. A run that replaces a
//! running one cancels it and starts once it has returned, so the window never waits on a scan.

use super::jobs::{QueryJob, QueryRequest};
use super::{DEBOUNCE_SECS, Loaded, QuerySpec, Results, Settings};
use crate::search::SearchIndex;
use crate::search::index::P1;
use std::sync::Arc;

/// A run of the query: what and under which settings.
type Run = (QuerySpec, Settings);

/// The query, its runs and its answer.
#[derive(Default)]
pub struct Search {
    pub query: Option<QuerySpec>,
    /// Let the query's own motion be a match.
    pub include_self: bool,
    job: Option<QueryJob>,
    /// What the running job answers (None: its answer is for a library since replaced).
    running: Option<Run>,
    /// The run to start once no job runs.
    next: Option<Run>,
    error: Option<String>,
    results: Option<Results>,
    index: Option<Arc<SearchIndex>>,
    p1: Option<P1>,
    /// When the parameters last changed (the query re-runs after [`DEBOUNCE_SECS`]).
    changed_at: Option<f64>,
    /// How many runs have been asked for (the status line says when a new one is).
    requested: u64,
}

impl Search {
    /// A new library: nothing asked or answered; `index` (from its feature index) serves the
    /// first query when nothing changed since. A running job's answer is thrown away.
    pub fn reset(&mut self, index: Option<SearchIndex>) {
        if let Some(job) = &self.job {
            job.cancel();
        }
        if let Some(old) = self.index.take() {
            super::jobs::release(old);
        }
        *self = Self {
            include_self: self.include_self,
            job: self.job.take(),
            index: index.map(Arc::new),
            requested: self.requested,
            ..Self::default()
        };
    }

    /// How many runs have been asked for so far.
    pub fn requested(&self) -> u64 {
        self.requested
    }

    pub fn job(&self) -> Option<&QueryJob> {
        self.job.as_ref()
    }

    pub fn results(&self) -> Option<&Results> {
        self.results.as_ref()
    }

    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    pub fn p1(&self) -> Option<&P1> {
        self.p1.as_ref()
    }

    /// True while a query runs or waits to, or a re-run waits for its debounce.
    pub fn is_busy(&self) -> bool {
        self.job.is_some()
            || self.next.is_some()
            || (self.changed_at.is_some() && self.query.is_some())
    }

    /// Runs the query now under `settings` (a running one is cancelled).
    pub fn run(&mut self, settings: &Settings) {
        self.changed_at = None;
        let Some(query) = self.query else {
            return;
        };
        if let Some(job) = &self.job {
            job.cancel();
        }
        self.next = Some((query, settings.clone()));
        self.requested += 1;
    }

    /// Cancels the running query (its partial result still arrives, marked cancelled).
    pub fn cancel(&mut self) {
        if let Some(job) = &self.job {
            job.cancel();
        }
    }

    /// The parameters changed at `now`: re-run after the debounce.
    pub fn parameters_changed(&mut self, now: f64) {
        self.changed_at = Some(now);
    }

    /// The search curves changed (the heading curves): the index no longer holds.
    pub fn curves_changed(&mut self) {
        self.index = None;
    }

    /// Re-runs the query once the parameters have rested for [`DEBOUNCE_SECS`].
    pub fn debounce(&mut self, now: f64, settings: &Settings, ctx: &egui::Context) {
        let Some(at) = self.changed_at else {
            return;
        };
        if self.query.is_none() {
            self.changed_at = None;
        } else if now - at >= DEBOUNCE_SECS {
            self.run(settings);
            ctx.request_repaint();
        } else {
            ctx.request_repaint_after(std::time::Duration::from_secs_f64(DEBOUNCE_SECS));
        }
    }

    /// Picks up a finished job and starts the next run when none is running; true when new
    /// results arrived.
    pub fn update(&mut self, library: Option<&Loaded>, ctx: &egui::Context) -> bool {
        let arrived = self.poll();
        if self.job.is_none()
            && let Some(next) = self.next.take()
            && let Some(library) = library
        {
            self.start(next, library, ctx);
        }
        arrived
    }

    fn poll(&mut self) -> bool {
        let Some(done) = self.job.as_mut().and_then(QueryJob::poll) else {
            return false;
        };
        self.job = None;
        // An answer for a replaced library: nothing of it holds.
        let Some((query, settings)) = self.running.take() else {
            return false;
        };
        if let Some(index) = done.index {
            self.p1 = Some(index.p1());
            if let Some(old) = self.index.replace(index) {
                super::jobs::release(old);
            }
        }
        // A newer run replaces this answer.
        if self.next.is_some() {
            return false;
        }
        match done.result {
            Ok(result) => {
                self.error = None;
                self.results = Some(Results {
                    query,
                    settings,
                    result,
                    index_ms: done.index_ms,
                    index: self.index.clone(),
                });
                true
            }
            Err(error) => {
                self.error = Some(error.to_string());
                false
            }
        }
    }

    fn start(&mut self, (query, settings): Run, library: &Loaded, ctx: &egui::Context) {
        let Some(curves) = library.curves.get(query.motion) else {
            return;
        };
        let (a, b) = (
            query.frames.0.min(curves.len()),
            query.frames.1.min(curves.len()),
        );
        if b < a + 2 {
            self.error = Some(format!("The query range {a}..{b} has fewer than 2 frames."));
            return;
        }
        let exclude = if self.include_self {
            Vec::new()
        } else {
            vec![query.motion]
        };
        let request = QueryRequest {
            curves: Arc::clone(&library.curves),
            index: self.index.clone(),
            params: settings.params,
            query: curves.slice(a..b),
            options: settings.scan_options(exclude),
        };
        let wake = ctx.clone();
        match QueryJob::start(request, move || wake.request_repaint()) {
            Ok(job) => {
                self.job = Some(job);
                self.running = Some((query, settings));
            }
            Err(e) => self.error = Some(e),
        }
    }
}
