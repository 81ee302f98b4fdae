//! The explorer's background work: loading a library, running queries and computing the
//! comparison of the query with a match, each on its own named thread behind a [`Job`] handle:
//! progress counters, a cancel flag, and a result the UI picks up when it polls. Dropping a
//! handle cancels its thread and joins it. The window never waits on the work itself.

use super::clips::{ClipInfo, Clips};
use crate::curve::BoneAngleCurves;
use crate::library::cache::{CachedLibrary, FeatureCache, OpenReport};
use crate::library::{Library, LoadFailure, LoadOptions};
use crate::search::{
    IndexParams, MotionFeatures, ScanOptions, ScanResult, ScanSink, SearchError, SearchIndex, scan,
};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};
use std::thread::JoinHandle;
use std::time::Instant;

/// A background thread with a cancel flag and one answer. Dropping the handle sets the flag
/// and joins the thread, so no work outlives the explorer.
pub struct Job<T> {
    cancel: Arc<AtomicBool>,
    receiver: mpsc::Receiver<T>,
    thread: Option<JoinHandle<()>>,
}

impl<T: Send + 'static> Job<T> {
    /// Runs `work` on a thread named `name`; `wake` is called once its answer is sent. Fails
    /// when the system cannot start a thread.
    pub fn spawn(
        name: &str,
        work: impl FnOnce(&AtomicBool) -> T + Send + 'static,
        wake: impl Fn() + Send + 'static,
    ) -> Result<Self, String> {
        let cancel = Arc::new(AtomicBool::new(false));
        let (sender, receiver) = mpsc::channel();
        let job_cancel = Arc::clone(&cancel);
        let thread = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || {
                let answer = work(&job_cancel);
                // The receiver is gone when the handle was dropped: nothing to do.
                let _ = sender.send(answer);
                wake();
            })
            .map_err(|e| format!("cannot start the {name} thread: {e}"))?;
        Ok(Self {
            cancel,
            receiver,
            thread: Some(thread),
        })
    }

    /// The answer, once there is one (the thread has then finished and is joined).
    pub fn poll(&mut self) -> Option<T> {
        let answer = self.receiver.try_recv().ok()?;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
        Some(answer)
    }

    /// Asks the work to stop early (a query still answers, marked cancelled).
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// Lets go of `value` without the UI thread paying for it: the last reference to a large
/// structure (a search index or a library of 10,000 motions holds millions of allocations, and
/// freeing them took 100 ms) is dropped on a short-lived thread of its own. Other references
/// are dropped in place; so is everything when no thread can be started.
pub fn release<T: Send + Sync + 'static>(value: Arc<T>) {
    if Arc::strong_count(&value) > 1 {
        return;
    }
    let _detached = std::thread::Builder::new()
        .name("mocurve-free".into())
        .spawn(move || drop(value));
}

impl<T> Drop for Job<T> {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// Where a library comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// The demo library embedded in the binary.
    Demo,
    /// A motion file or a folder.
    Path(PathBuf),
    /// Several files or folders as one library (clips named by their folder).
    Folders(Vec<PathBuf>),
}

impl Source {
    pub fn describe(&self) -> String {
        match self {
            Source::Demo => "embedded demo library".into(),
            Source::Path(p) => p.display().to_string(),
            Source::Folders(paths) => super::folders::describe(paths),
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

/// A library as the explorer opens it.
pub struct Opened {
    pub clips: Clips,
    /// Each clip's ten bone-angle curves.
    pub curves: Vec<BoneAngleCurves>,
    pub failures: Vec<LoadFailure>,
    /// The search index from the feature index, at the parameters the open was given.
    pub index: Option<SearchIndex>,
    /// How the feature index was used (None when there is none).
    pub report: Option<OpenReport>,
}

impl Opened {
    /// A library whose clips are all parsed.
    pub fn parsed(library: Library) -> Self {
        let curves = library.clips.iter().map(|c| c.curves.clone()).collect();
        Self {
            clips: Clips::parsed(library.clips),
            curves,
            failures: library.failures,
            index: None,
            report: None,
        }
    }

    /// A library opened through the feature index: listed and searchable at once, each clip
    /// parsed when first shown.
    pub fn cached(library: CachedLibrary, options: LoadOptions) -> Self {
        let CachedLibrary {
            entries,
            labels,
            failures,
            index,
            report,
        } = library;
        let mut infos = Vec::with_capacity(entries.len());
        let mut curves = Vec::with_capacity(entries.len());
        for (entry, label) in entries.into_iter().zip(labels) {
            infos.push(ClipInfo {
                name: entry
                    .path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                path: Some(entry.path),
                label,
                frames: entry.frames,
                frame_time_secs: entry.frame_time_secs,
            });
            curves.push(entry.curves);
        }
        Self {
            clips: Clips::lazy(infos, options),
            curves,
            failures,
            index: Some(index),
            report: Some(report),
        }
    }
}

/// A library being loaded.
pub struct LoadJob {
    pub source: Source,
    pub progress: Arc<Progress>,
    job: Job<Opened>,
}

impl LoadJob {
    /// Starts loading `source` on the thread `mocurve-load`, through the feature index in
    /// `cache` when there is one (its search features built at `params`); `wake` is called
    /// after each file (the UI repaints). The loaders cannot stop midway: a cancelled load
    /// finishes and is thrown away.
    pub fn start(
        source: Source,
        cache: Option<FeatureCache>,
        params: IndexParams,
        wake: impl Fn() + Send + Sync + 'static,
    ) -> Result<Self, String> {
        Self::start_with(source, LoadOptions::default(), cache, params, wake)
    }

    /// [`LoadJob::start`] with the files read by `options` (a user mapping, say).
    pub fn start_with(
        source: Source,
        options: LoadOptions,
        cache: Option<FeatureCache>,
        params: IndexParams,
        wake: impl Fn() + Send + Sync + 'static,
    ) -> Result<Self, String> {
        let progress = Arc::new(Progress::default());
        let job_source = source.clone();
        let job_progress = Arc::clone(&progress);
        let wake = Arc::new(wake);
        let job_wake = Arc::clone(&wake);
        let job = Job::spawn(
            "mocurve-load",
            move |_cancel| {
                let report = |done: usize, total: usize| {
                    job_progress.total.store(total, Ordering::Relaxed);
                    job_progress.done.store(done, Ordering::Relaxed);
                    job_wake();
                };
                load(&job_source, options, cache, params, &report)
            },
            move || wake(),
        )?;
        Ok(Self {
            source,
            progress,
            job,
        })
    }

    /// The library, once loaded.
    pub fn poll(&mut self) -> Option<Opened> {
        self.job.poll()
    }

    /// Marks the load as superseded (its library is thrown away when it arrives).
    pub fn cancel(&self) {
        self.job.cancel();
    }

    pub fn is_cancelled(&self) -> bool {
        self.job.is_cancelled()
    }
}

fn load(
    source: &Source,
    options: LoadOptions,
    cache: Option<FeatureCache>,
    params: IndexParams,
    report: &(dyn Fn(usize, usize) + Sync),
) -> Opened {
    match (source, cache) {
        (Source::Folders(roots), cache) => {
            super::folders::load(roots, options, cache, params, report)
        }
        (Source::Demo, _) => {
            let n = crate::library::demo::FILES.len();
            report(0, n);
            let library = crate::library::demo::library_with(&options);
            report(n, n);
            Opened::parsed(library)
        }
        (Source::Path(path), Some(cache)) => {
            match cache.open_with_progress(path, &options, params, report) {
                Ok(library) => Opened::cached(library, options),
                // Parameters the index cannot take: open without it.
                Err(_) => {
                    Opened::parsed(Library::load(path, &options, &|p| report(p.done, p.total)))
                }
            }
        }
        (Source::Path(path), None) => {
            Opened::parsed(Library::load(path, &options, &|p| report(p.done, p.total)))
        }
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

/// A running query, on the thread `mocurve-query`.
pub struct QueryJob {
    pub progress: Arc<Progress>,
    job: Job<QueryDone>,
}

/// The scan's progress into a job's counters, waking the UI every 16 steps.
pub struct Sink {
    progress: Arc<Progress>,
    wake: Arc<dyn Fn() + Send + Sync>,
}

impl Sink {
    pub fn new(progress: Arc<Progress>, wake: Arc<dyn Fn() + Send + Sync>) -> Self {
        Self { progress, wake }
    }

    /// The counters it writes.
    pub fn counters(&self) -> &Progress {
        &self.progress
    }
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
    pub fn start(
        request: QueryRequest,
        wake: impl Fn() + Send + Sync + 'static,
    ) -> Result<Self, String> {
        let progress = Arc::new(Progress::default());
        let wake: Arc<dyn Fn() + Send + Sync> = Arc::new(wake);
        let sink = Sink {
            progress: Arc::clone(&progress),
            wake: Arc::clone(&wake),
        };
        let job = Job::spawn(
            "mocurve-query",
            move |cancel| run_query(request, cancel, &sink),
            move || wake(),
        )?;
        Ok(Self { progress, job })
    }

    pub fn poll(&mut self) -> Option<QueryDone> {
        self.job.poll()
    }

    /// Stops the scan early: its partial result still arrives, marked cancelled.
    pub fn cancel(&self) {
        self.job.cancel();
    }
}

/// Threads a search may take: every core but one, which the window keeps (on 2 cores a search
/// on both delayed frames by 20 ms; issue 13 wants every frame under 16 ms while one runs).
pub fn search_threads() -> usize {
    std::thread::available_parallelism()
        .map_or(1, usize::from)
        .saturating_sub(1)
        .max(1)
}

/// The pool the queries' parallel work (index builds, the scan's first pass) runs in:
/// [`search_threads`] threads, made once.
pub fn search_pool() -> Option<&'static rayon::ThreadPool> {
    static POOL: std::sync::OnceLock<Option<rayon::ThreadPool>> = std::sync::OnceLock::new();
    POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(search_threads())
            .thread_name(|i| format!("mocurve-search-{i}"))
            .build()
            .ok()
    })
    .as_ref()
}

fn run_query(request: QueryRequest, cancel: &AtomicBool, sink: &Sink) -> QueryDone {
    match search_pool() {
        Some(pool) => pool.install(|| run_query_here(request, cancel, sink)),
        None => run_query_here(request, cancel, sink),
    }
}

fn run_query_here(request: QueryRequest, cancel: &AtomicBool, sink: &Sink) -> QueryDone {
    let started = Instant::now();
    // An index is reused (or rebuilt from its resampled curves) only for the same motions and
    // curves (the heading curves change the set).
    let same_curves = |index: &SearchIndex| {
        index.len() == request.curves.len()
            && request
                .curves
                .first()
                .is_none_or(|c| c.names() == index.curve_names.as_slice())
    };
    let index = match request.index {
        Some(index) if same_curves(&index) && index.params == request.params => Ok(index),
        Some(index) if same_curves(&index) => {
            index.rebuild(request.params, &request.curves).map(Arc::new)
        }
        _ => SearchIndex::build(&request.curves, request.params).map(Arc::new),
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
