//! The explorer's background work: loading a library and running queries on their own threads,
//! with progress counters, cancellation and a result the UI picks up when it polls. The window
//! never waits on either.

use crate::curve::BoneAngleCurves;
use crate::motion::{Library, LoadOptions};
use crate::search::{
    IndexParams, MotionFeatures, ScanOptions, ScanResult, ScanSink, SearchError, SearchIndex, scan,
};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};
use std::time::Instant;

/// Where a library comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// The demo library embedded in the binary.
    Demo,
    /// A motion file or a folder.
    Path(PathBuf),
}

impl Source {
    pub fn describe(&self) -> String {
        match self {
            Source::Demo => "embedded demo library".into(),
            Source::Path(p) => p.display().to_string(),
        }
    }
}

/// Counters a job updates and the UI reads.
#[derive(Debug, Default)]
pub struct Progress {
    pub done: AtomicUsize,
    pub total: AtomicUsize,
}

impl Progress {
    /// Done / total in [0, 1] (0 while the total is unknown).
    pub fn fraction(&self) -> f32 {
        let total = self.total.load(Ordering::Relaxed);
        if total == 0 {
            0.0
        } else {
            self.done.load(Ordering::Relaxed) as f32 / total as f32
        }
    }

    pub fn counts(&self) -> (usize, usize) {
        (
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
        )
    }
}

/// A library being loaded.
pub struct LoadJob {
    pub source: Source,
    pub progress: Arc<Progress>,
    receiver: mpsc::Receiver<Library>,
}

impl LoadJob {
    /// Starts loading `source`; `wake` is called after each file (the UI repaints).
    pub fn start(source: Source, wake: impl Fn() + Send + Sync + 'static) -> Self {
        let progress = Arc::new(Progress::default());
        let (sender, receiver) = mpsc::channel();
        let job_source = source.clone();
        let job_progress = Arc::clone(&progress);
        std::thread::spawn(move || {
            let library = match &job_source {
                Source::Demo => {
                    job_progress
                        .total
                        .store(crate::demo::FILES.len(), Ordering::Relaxed);
                    let library = crate::demo::library();
                    job_progress
                        .done
                        .store(crate::demo::FILES.len(), Ordering::Relaxed);
                    library
                }
                Source::Path(path) => Library::load(path, &LoadOptions::default(), &|p| {
                    job_progress.total.store(p.total, Ordering::Relaxed);
                    job_progress.done.store(p.done, Ordering::Relaxed);
                    wake();
                }),
            };
            // The receiver is gone when a newer load replaced this one: nothing to do.
            let _ = sender.send(library);
            wake();
        });
        Self {
            source,
            progress,
            receiver,
        }
    }

    /// The library, once loaded.
    pub fn poll(&self) -> Option<Library> {
        self.receiver.try_recv().ok()
    }
}

/// Everything a query needs, moved to its thread.
pub struct QueryRequest {
    /// Each library motion's curves (at their own length).
    pub curves: Arc<Vec<BoneAngleCurves>>,
    /// The index of the last query, reused when its parameters still hold.
    pub index: Option<Arc<SearchIndex>>,
    pub params: IndexParams,
    /// The query's curves (its frame range, not yet resampled).
    pub query: BoneAngleCurves,
    pub options: ScanOptions,
}

/// What a query thread hands back.
pub struct QueryDone {
    pub index: Option<Arc<SearchIndex>>,
    pub result: Result<ScanResult, SearchError>,
    /// Time spent building or rebuilding the index, ms (0 when reused).
    pub index_ms: f64,
}

/// A running query.
pub struct QueryJob {
    pub cancel: Arc<AtomicBool>,
    pub progress: Arc<Progress>,
    receiver: mpsc::Receiver<QueryDone>,
}

struct Sink {
    progress: Arc<Progress>,
    wake: Box<dyn Fn() + Send + Sync>,
}

impl ScanSink for Sink {
    fn progress(&self, visited: usize, total: usize) {
        self.progress.total.store(total, Ordering::Relaxed);
        self.progress.done.store(visited, Ordering::Relaxed);
        if visited.is_multiple_of(16) || visited == total {
            (self.wake)();
        }
    }
}

impl QueryJob {
    pub fn start(request: QueryRequest, wake: impl Fn() + Send + Sync + 'static) -> Self {
        let cancel = Arc::new(AtomicBool::new(false));
        let progress = Arc::new(Progress::default());
        let (sender, receiver) = mpsc::channel();
        let job_cancel = Arc::clone(&cancel);
        let sink = Sink {
            progress: Arc::clone(&progress),
            wake: Box::new(wake),
        };
        std::thread::spawn(move || {
            let done = run_query(request, &job_cancel, &sink);
            let _ = sender.send(done);
            (sink.wake)();
        });
        Self {
            cancel,
            progress,
            receiver,
        }
    }

    pub fn poll(&self) -> Option<QueryDone> {
        self.receiver.try_recv().ok()
    }

    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

fn run_query(request: QueryRequest, cancel: &AtomicBool, sink: &Sink) -> QueryDone {
    let started = Instant::now();
    let index = match request.index {
        Some(index) if index.params == request.params && index.len() == request.curves.len() => {
            Ok(index)
        }
        Some(index) => index.rebuild(request.params, &request.curves).map(Arc::new),
        None => SearchIndex::build(&request.curves, request.params).map(Arc::new),
    };
    let index_ms = started.elapsed().as_secs_f64() * 1e3;
    match index {
        Ok(index) => {
            let query = MotionFeatures::new(&request.query, &request.params);
            let result = scan(&index, &query, &request.options, cancel, sink);
            QueryDone {
                index: Some(index),
                result,
                index_ms,
            }
        }
        Err(error) => QueryDone {
            index: None,
            result: Err(error),
            index_ms,
        },
    }
}
