//! The desktop explorer (eframe/egui): browse a library, play a skeleton, plot the curves with
//! envelopes and simplifications, pick a query, see ranked matches and tune the parameters.
//!
//! [`Explorer`] holds the state the panels share (library, selection, player, query) and one
//! struct per panel, each drawing itself with `ui(&mut self, ui, …)` from what it is given and
//! answering with what it asks for. The engine runs on named background threads ([`jobs`]):
//! loading, the query, and the comparison view's numbers ([`comparison`]), each cancelled and
//! joined when its handle drops. Tests drive the explorer headless with egui_kittest; [`run`]
//! wraps it in an eframe window with persistence and the native file dialogs (which tests never
//! open: the UI only asks for one, see [`Explorer::take_dialog`]).

pub mod bvh_export;
pub mod camera;
pub mod clips;
pub mod compare_numbers;
pub mod compare_panel;
pub mod compare_playback;
pub mod compare_plots;
pub mod comparison;
pub mod curves_plot;
pub mod dialogs;
pub mod export;
pub mod folders;
mod frame;
pub mod framing;
pub mod jobs;
pub mod library_panel;
pub mod loaded;
pub mod matches_grid;
pub mod matches_panel;
pub mod motion_panel;
pub mod params_panel;
pub mod performance;
mod playback;
pub mod plot_style;
pub mod query;
pub mod rig_panel;
pub mod script;
mod shell;
pub mod skeleton_view;
pub mod takes_find;
pub mod takes_job;
pub mod takes_panel;
pub mod takes_plot;
pub mod takes_timeline;
mod takes_view;
pub mod transport;
pub mod units;

use crate::library::cache::FeatureCache;
use crate::search::ScanResult;
use compare_panel::ComparePanel;
use comparison::ComparisonKey;
use export::Format;
use jobs::{LoadJob, Source};
use library_panel::LibraryPanel;
pub use loaded::{Loaded, most_varying_curve};
use matches_panel::MatchesPanel;
use motion_panel::{Band, MotionPanel, Player};
use params_panel::ParamsPanel;
pub use params_panel::Settings;
use query::Search;
pub use shell::{RunOptions, load_settings, run, save_settings, start_source};
use skeleton_view::Camera;

/// How long the parameters must rest before the query re-runs, seconds.
pub const DEBOUNCE_SECS: f64 = 0.25;

/// A query: a motion of the library and a frame range of it (end exclusive).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QuerySpec {
    pub motion: usize,
    pub frames: (usize, usize),
}

/// The answer to the last query, with the settings it ran under.
pub struct Results {
    pub query: QuerySpec,
    pub settings: Settings,
    pub result: ScanResult,
    pub index_ms: f64,
    /// The index the query ran on: the comparison asks it for a listed match's bound.
    pub index: Option<std::sync::Arc<crate::search::SearchIndex>>,
}

/// A native dialog the UI asks the shell to open.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DialogRequest {
    OpenFile,
    OpenFolder,
    Export(Format),
    /// File › Add folder…: another folder's clips into the open library.
    AddFolder,
    /// The rig panel's mapping file.
    SaveMapping,
    /// Frames of a motion as BVH ([`bvh_export`]).
    ExportBvh,
}

/// The central view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    Motion,
    Comparison,
    /// The takes: the query found inside every take ([`takes_panel`]).
    Takes,
}

/// A window found in the takes view, compared with its query.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowCompare {
    pub query: QuerySpec,
    /// The take (a motion of the library) and its file frames (end exclusive).
    pub take: usize,
    pub frames: (usize, usize),
    /// The query's frames at the working rate: the comparison's working length.
    pub length: usize,
    pub epsilon: f64,
    pub cost: crate::search::CostMode,
    pub fps: f64,
    pub rank: usize,
    pub distance: f64,
}

/// The explorer: the state its panels share, and the panels.
pub struct Explorer {
    settings: Settings,
    library: Option<Loaded>,
    load_job: Option<LoadJob>,
    /// A library to open once no load runs.
    pending_open: Option<Source>,
    selected: Option<usize>,
    player: Player,
    camera: Camera,
    search: Search,
    /// The match the comparison view shows.
    compare_with: Option<usize>,
    view: View,
    library_panel: LibraryPanel,
    params_panel: ParamsPanel,
    matches_panel: MatchesPanel,
    motion_panel: MotionPanel,
    compare_panel: ComparePanel,
    /// A dialog for the shell to open (taken by it).
    dialog: Option<DialogRequest>,
    status: String,
    /// Where libraries' feature indexes live (None: folders are parsed in full at every open).
    cache: Option<FeatureCache>,
    /// The runs of the query the status line has announced.
    announced_search: u64,
    /// View › Performance.
    performance: performance::FrameTimes,
    /// View › Rig hierarchy, the mapping the library is read with, the BVH export asked for.
    rig: rig_panel::Rig,
    /// The takes view's find, its panel, and the window the comparison shows (None: a match
    /// of the ranked list).
    finder: takes_find::Finder,
    takes_panel: takes_panel::TakesPanel,
    compare_window: Option<WindowCompare>,
}

/// Reading the state (tests and the shell).
impl Explorer {
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The settings, changed without the query re-running.
    pub fn settings_mut(&mut self) -> &mut Settings {
        &mut self.settings
    }

    pub fn library(&self) -> Option<&Loaded> {
        self.library.as_ref()
    }

    /// The motion shown.
    pub fn selected(&self) -> Option<usize> {
        self.selected
    }

    pub fn player(&self) -> &Player {
        &self.player
    }

    pub fn player_mut(&mut self) -> &mut Player {
        &mut self.player
    }

    /// The skeleton view's camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    pub fn view(&self) -> View {
        self.view
    }

    pub fn query(&self) -> Option<QuerySpec> {
        self.search.query
    }

    pub fn results(&self) -> Option<&Results> {
        self.search.results()
    }

    /// The match the comparison view shows.
    pub fn compare_with(&self) -> Option<usize> {
        self.compare_with
    }

    /// The comparison view's outlier area S(V̄, Û, L̂) of the curve it shows, once computed.
    pub fn outlier_area(&self) -> Option<f64> {
        self.compare_panel.outlier_area()
    }

    /// The comparison computed for the view (None before the first).
    pub fn comparison(&self) -> Option<&comparison::Comparison> {
        self.compare_panel.comparison()
    }

    /// The motion view's envelope band, as last computed.
    pub fn envelope_band(&self) -> Option<Band> {
        self.motion_panel.band()
    }

    /// Whether the motion view draws curve `k`.
    pub fn curve_visible(&self, k: usize) -> bool {
        self.motion_panel.curve_visible(k)
    }

    /// The frames selected on the curves plot (end exclusive).
    pub fn selection(&self) -> Option<(usize, usize)> {
        self.motion_panel.selection()
    }

    /// The curves plot's transform as last drawn (visible bounds, x in frames; its rectangle).
    pub fn curves_plot_transform(&self) -> Option<&egui_plot::PlotTransform> {
        self.motion_panel.plot_transform()
    }

    /// The comparison's curve and warping-path plots as last drawn.
    pub fn comparison_plots(&self) -> &compare_plots::ComparePlots {
        self.compare_panel.plots()
    }

    /// The takes view's find (its settings, query and answer).
    pub fn finder(&self) -> &takes_find::Finder {
        &self.finder
    }

    /// The takes view's find settings, changed without the find re-running.
    pub fn find_settings_mut(&mut self) -> &mut takes_job::FindSettings {
        &mut self.finder.settings
    }

    /// The window of a take the comparison shows, if it shows one.
    pub fn compare_window(&self) -> Option<&WindowCompare> {
        self.compare_window.as_ref()
    }

    /// The takes view's take plot as last drawn.
    pub fn take_plot_transform(&self) -> Option<&egui_plot::PlotTransform> {
        self.takes_panel.plot_transform()
    }

    /// The status line.
    pub fn status(&self) -> &str {
        &self.status
    }

    pub fn set_status(&mut self, status: String) {
        self.status = status;
    }

    /// Uses the feature indexes in `cache` for the libraries opened from now on.
    pub fn set_cache(&mut self, cache: Option<FeatureCache>) {
        self.cache = cache;
    }

    /// Empties the library panel's text filter.
    pub fn clear_filter(&mut self) {
        self.library_panel.filter.clear();
    }

    /// The dialog the UI asked for, if any (the shell opens it).
    pub fn take_dialog(&mut self) -> Option<DialogRequest> {
        self.dialog.take()
    }

    /// The envelope radius the current parameters give.
    pub fn envelope_radius(&self) -> usize {
        self.settings.params.band()
    }

    /// True while anything runs in the background, a re-run waits for its debounce, or the
    /// comparison view waits for its numbers.
    pub fn is_busy(&self) -> bool {
        self.pending_open.is_some()
            || self.load_job.is_some()
            || self.search.is_busy()
            || self.finder.is_busy()
            || (self.view == View::Comparison
                && self
                    .compare_panel
                    .is_pending(self.comparison_key().as_ref()))
    }

    /// The current matches as `format` text, if there are any.
    pub fn export_text(&self, format: Format) -> Option<String> {
        let results = self.search.results()?;
        let library = self.library.as_ref()?;
        Some(export::render(results, library.clips.infos(), format))
    }

    /// What the comparison of the query with the chosen match depends on (None: nothing to
    /// compare, or parameters that are not valid).
    fn comparison_key(&self) -> Option<ComparisonKey> {
        if let Some(w) = &self.compare_window {
            return self.window_key(w);
        }
        let (library, results) = (self.library.as_ref()?, self.search.results()?);
        let candidate = self.compare_with?;
        library.curves.get(results.query.motion)?;
        library.curves.get(candidate)?;
        self.settings.params.validate().ok()?;
        Some(ComparisonKey {
            curves: std::sync::Arc::clone(&library.curves),
            query: results.query,
            candidate,
            candidate_frames: None,
            params: self.settings.params,
            cost: self.settings.cost,
        })
    }
}

/// What the explorer does.
impl Explorer {
    /// An explorer that opens `source` on its first frame.
    pub fn new(source: Source, settings: Settings) -> Self {
        Self {
            settings,
            library: None,
            load_job: None,
            pending_open: Some(source),
            selected: None,
            player: Player::default(),
            camera: Camera::default(),
            search: Search::default(),
            compare_with: None,
            view: View::Motion,
            library_panel: LibraryPanel::default(),
            params_panel: ParamsPanel,
            matches_panel: MatchesPanel,
            motion_panel: MotionPanel::default(),
            compare_panel: ComparePanel::default(),
            dialog: None,
            status: String::new(),
            cache: None,
            announced_search: 0,
            performance: performance::FrameTimes::default(),
            rig: rig_panel::Rig::default(),
            finder: takes_find::Finder::default(),
            takes_panel: takes_panel::TakesPanel::default(),
            compare_window: None,
        }
    }

    /// Opens a file or folder (or the demo), replacing the library once it has loaded. A load
    /// under way is cancelled: its library is thrown away when it arrives.
    pub fn open(&mut self, source: Source) {
        if let Some(job) = &self.load_job {
            job.cancel();
        }
        self.pending_open = Some(source);
    }

    fn start_load(&mut self, source: Source, ctx: &egui::Context) {
        let wake = ctx.clone();
        self.status = format!("Opening {}", source.describe());
        let params = self.settings.params;
        let options = self.rig.load_options_for(&source);
        match LoadJob::start_with(source, options, self.cache.clone(), params, move || {
            wake.request_repaint();
        }) {
            Ok(job) => self.load_job = Some(job),
            Err(e) => self.status = e,
        }
    }

    fn poll_load(&mut self) {
        let Some(job) = &mut self.load_job else {
            return;
        };
        let Some(mut opened) = job.poll() else {
            return;
        };
        let (source, superseded) = (job.source.clone(), job.is_cancelled());
        self.load_job = None;
        if superseded {
            return;
        }
        let cached_index = opened.index.take();
        self.settings.last_path = match &source {
            Source::Path(p) => Some(p.clone()),
            Source::Folders(roots) => roots.first().cloned(),
            Source::Demo => None,
        };
        self.settings.also_paths = match &source {
            Source::Folders(roots) => roots.iter().skip(1).cloned().collect(),
            Source::Path(_) | Source::Demo => Vec::new(),
        };
        let mut loaded = Loaded::new(source, opened);
        let heading = loaded.set_heading(self.settings.heading);
        self.status = loaded.summary();
        if let Err(e) = heading {
            self.settings.heading = false;
            self.status = format!("{}. {e}", self.status);
        }
        self.selected = None;
        let first = (!loaded.clips.is_empty()).then_some(0);
        if let Some(old) = self.library.replace(loaded) {
            old.release();
        }
        if let Some(first) = first {
            self.select(first);
        }
        self.player = Player::default();
        self.camera.new_clip();
        self.motion_panel.new_motion(None);
        self.compare_with = None;
        self.compare_window = None;
        self.finder.reset();
        self.takes_panel = takes_panel::TakesPanel::default();
        // The feature index's search index serves the first query when nothing changed since.
        self.search.reset(cached_index);
        self.view = View::Motion;
    }

    /// Selects motion `i` of the library; the envelope follows its most varying curve.
    pub fn select(&mut self, i: usize) {
        if self.selected != Some(i) {
            self.selected = Some(i);
            self.player.new_clip();
            self.camera.new_clip();
            self.view = View::Motion;
            let focus = self
                .library
                .as_ref()
                .and_then(|l| l.curves.get(i))
                .map(most_varying_curve);
            self.motion_panel.new_motion(focus);
        }
    }

    /// Makes the selected motion (its selected frames, if any) the query and runs it.
    pub fn set_query_from_selection(&mut self) {
        let (Some(library), Some(motion)) = (&self.library, self.selected) else {
            return;
        };
        let Some(info) = library.clips.info(motion) else {
            return;
        };
        let frames = self.motion_panel.selection().unwrap_or((0, info.frames));
        self.search.query = Some(QuerySpec { motion, frames });
        self.run_query();
    }

    /// Runs the current query now (a running one is cancelled).
    pub fn run_query(&mut self) {
        self.search.run(&self.settings);
    }

    /// Cancels the running query (its partial result still arrives, marked cancelled).
    pub fn cancel_query(&mut self) {
        self.search.cancel();
    }

    /// New results: the match compared stays compared even when the new results leave it out
    /// (the panels say so; it never switches by itself); with none yet, compare the first.
    fn results_arrived(&mut self) {
        let Some(results) = self.search.results() else {
            return;
        };
        let result = &results.result;
        if self.compare_with.is_none() {
            self.compare_with = result.matches.first().map(|m| m.motion);
        }
        self.status = format!(
            "{} matches in {:.1} ms",
            result.matches.len(),
            result.stats.elapsed_ms
        );
    }

    /// Compares the query with motion `motion` in the comparison view.
    pub fn compare(&mut self, motion: usize) {
        self.compare_with = Some(motion);
        self.compare_window = None;
        self.compare_panel.pick_curve_automatically();
        self.view = View::Comparison;
        self.camera.new_clip();
        if let Some(r) = self.search.results() {
            self.player.frame = r.query.frames.0;
        }
    }
}
