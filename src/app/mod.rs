//! The desktop explorer (eframe/egui): browse a library, play a skeleton, plot the curves with
//! envelopes and simplifications, pick a query, see ranked matches and tune the parameters.
//! The engine runs on background threads (`jobs`); each panel has its own file.
//!
//! [`Explorer`] is the whole UI state and draws itself into a `Ui`, so tests drive it headless
//! with egui_kittest; [`run`] wraps it in an eframe window with persistence and the native file
//! dialogs (which tests never open: the UI only sets [`Explorer::dialog`]).

pub mod clips;
pub mod compare_panel;
pub mod export;
pub mod jobs;
pub mod library_panel;
pub mod matches_panel;
pub mod motion_panel;
pub mod params_panel;
pub mod skeleton_view;

use crate::curve::BoneAngleCurves;
use crate::library::LoadFailure;
use crate::library::cache::{FeatureCache, OpenReport};
use crate::search::index::P1;
use crate::search::{ScanResult, SearchIndex};
use clips::Clips;
use export::Format;
use jobs::{LoadJob, Opened, QueryJob, QueryRequest, Source};
use motion_panel::Player;
pub use params_panel::Settings;
use skeleton_view::Camera;
use std::path::PathBuf;
use std::sync::Arc;

/// How long the parameters must rest before the query re-runs, seconds.
pub const DEBOUNCE_SECS: f64 = 0.25;

/// A loaded library.
pub struct Loaded {
    pub source: Source,
    pub clips: Arc<Clips>,
    /// Each clip's ten bone-angle curves.
    base_curves: Arc<Vec<BoneAngleCurves>>,
    /// The curves the search sees (shared with query threads): the base curves, or with the
    /// heading curves after them.
    pub curves: Arc<Vec<BoneAngleCurves>>,
    pub failures: Vec<LoadFailure>,
    /// The distinct labels, sorted.
    pub labels: Vec<String>,
    /// Whether `curves` hold the heading curves after the ten bone angles.
    pub heading: bool,
    /// How the feature index was used (None: opened without one).
    pub report: Option<OpenReport>,
}

impl Loaded {
    /// The curves the search sees: the bone angles, with the heading curves if asked (these
    /// need every clip parsed). Fails, naming the file, when a clip no longer parses.
    fn set_heading(&mut self, heading: bool) -> Result<(), String> {
        if heading == self.heading {
            return Ok(());
        }
        if !heading {
            self.curves = Arc::clone(&self.base_curves);
            self.heading = false;
            return Ok(());
        }
        // On all cores: a library opened through the feature index parses its clips here.
        use rayon::prelude::*;
        let curves: Result<Vec<BoneAngleCurves>, String> = (0..self.clips.len())
            .into_par_iter()
            .map(|i| match self.clips.get(i) {
                Some(Ok(clip)) => Ok(clip.with_heading()),
                Some(Err(e)) => Err(format!("No heading curves: {e}")),
                None => Err("No heading curves: a clip is missing".into()),
            })
            .collect();
        self.curves = Arc::new(curves?);
        self.heading = true;
        Ok(())
    }

    fn new(source: Source, opened: Opened) -> Self {
        let mut labels: Vec<String> = opened
            .clips
            .infos()
            .iter()
            .filter_map(|c| c.label.clone())
            .collect();
        labels.sort();
        labels.dedup();
        let curves = Arc::new(opened.curves);
        Self {
            source,
            clips: Arc::new(opened.clips),
            base_curves: Arc::clone(&curves),
            curves,
            failures: opened.failures,
            labels,
            heading: false,
            report: opened.report,
        }
    }
}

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
}

/// What the envelope band of the motion view showed last (tests read it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawnBand {
    pub curve: usize,
    pub radius: usize,
    /// Mean of U - L over the samples, degrees.
    pub mean_width: f64,
}

/// A native dialog the UI asks the shell to open.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DialogRequest {
    OpenFile,
    OpenFolder,
    Export(Format),
}

/// The central view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    Motion,
    Comparison,
}

/// The explorer's whole state.
pub struct Explorer {
    pub settings: Settings,
    pub library: Option<Loaded>,
    pub load_job: Option<LoadJob>,
    pending_open: Option<Source>,
    pub selected: Option<usize>,
    pub filter: String,
    pub label_filter: String,
    pub player: Player,
    pub camera: Camera,
    pub visible_curves: Vec<bool>,
    pub show_envelope: bool,
    pub focus_curve: usize,
    pub selection: Option<(usize, usize)>,
    drag_anchor: Option<usize>,
    pub query: Option<QuerySpec>,
    pub include_self: bool,
    pub query_job: Option<QueryJob>,
    query_pending: Option<(QuerySpec, Settings)>,
    pub query_error: Option<String>,
    pub results: Option<Results>,
    pub compare_with: Option<usize>,
    pub compare_curve: usize,
    /// Pick the curve to show (the one with the largest outlier area) on the next frame.
    compare_curve_auto: bool,
    pub view: View,
    index: Option<Arc<SearchIndex>>,
    pub p1: Option<P1>,
    changed_at: Option<f64>,
    pub drawn_band: Option<DrawnBand>,
    pub drawn_outlier_area: Option<f64>,
    /// Where the curves plot was drawn last (tests drag on it).
    pub curves_plot_rect: Option<egui::Rect>,
    /// A dialog for the shell to open (taken by it).
    pub dialog: Option<DialogRequest>,
    pub status: String,
    /// Where libraries' feature indexes live (None: folders are parsed in full at every open).
    pub cache: Option<FeatureCache>,
}

impl Explorer {
    /// An explorer that opens `source` on its first frame.
    pub fn new(source: Source, settings: Settings) -> Self {
        Self {
            settings,
            library: None,
            load_job: None,
            pending_open: Some(source),
            selected: None,
            filter: String::new(),
            label_filter: String::new(),
            player: Player::default(),
            camera: Camera::default(),
            visible_curves: Vec::new(),
            show_envelope: true,
            focus_curve: 0,
            selection: None,
            drag_anchor: None,
            query: None,
            include_self: false,
            query_job: None,
            query_pending: None,
            query_error: None,
            results: None,
            compare_with: None,
            compare_curve: 0,
            compare_curve_auto: true,
            view: View::Motion,
            index: None,
            p1: None,
            changed_at: None,
            drawn_band: None,
            drawn_outlier_area: None,
            curves_plot_rect: None,
            dialog: None,
            status: String::new(),
            cache: None,
        }
    }

    /// True while anything runs in the background or a re-run waits for its debounce.
    pub fn is_busy(&self) -> bool {
        self.pending_open.is_some()
            || self.load_job.is_some()
            || self.query_job.is_some()
            || self.query_pending.is_some()
            || (self.changed_at.is_some() && self.query.is_some())
    }

    /// Opens a file or folder (or the demo), replacing the library once it has loaded.
    pub fn open(&mut self, source: Source) {
        self.pending_open = Some(source);
    }

    fn start_load(&mut self, source: Source, ctx: &egui::Context) {
        let wake = ctx.clone();
        self.status = format!("Opening {}", source.describe());
        let params = self.settings.params;
        self.load_job = Some(LoadJob::start(
            source,
            self.cache.clone(),
            params,
            move || wake.request_repaint(),
        ));
    }

    fn poll_load(&mut self) {
        let Some(job) = &self.load_job else {
            return;
        };
        let Some(mut opened) = job.poll() else {
            return;
        };
        let cached_index = opened.index.take();
        let source = job.source.clone();
        self.load_job = None;
        if let Some(job) = self.query_job.take() {
            job.cancel();
        }
        self.settings.last_path = match &source {
            Source::Path(p) => Some(p.clone()),
            Source::Demo => None,
        };
        let mut loaded = Loaded::new(source, opened);
        let heading = loaded.set_heading(self.settings.heading);
        self.status = format!(
            "Loaded {} motions from {}{}{}",
            loaded.clips.len(),
            loaded.source.describe(),
            if loaded.failures.is_empty() {
                String::new()
            } else {
                format!("; {} files failed", loaded.failures.len())
            },
            match &loaded.report {
                Some(r) => format!(
                    " (feature index: {} reused, {} parsed{})",
                    r.reused,
                    r.parsed,
                    match &r.rebuilt {
                        None => String::new(),
                        Some(crate::library::cache::CacheError::Missing) => ", new index".into(),
                        Some(e) => format!(", rebuilt: {e}"),
                    }
                ),
                None => String::new(),
            }
        );
        if let Err(e) = heading {
            self.settings.heading = false;
            self.status = format!("{}. {e}", self.status);
        }
        self.selected = None;
        let first = (!loaded.clips.is_empty()).then_some(0);
        self.library = Some(loaded);
        if let Some(first) = first {
            self.select(first);
        }
        self.player = Player::default();
        self.selection = None;
        self.query = None;
        self.results = None;
        self.compare_with = None;
        // The feature index's search index serves the first query when nothing changed since.
        self.index = cached_index.map(Arc::new);
        self.p1 = None;
        self.query_error = None;
        self.view = View::Motion;
    }

    /// Selects motion `i` of the library; the envelope follows its most varying curve.
    pub fn select(&mut self, i: usize) {
        if self.selected != Some(i) {
            self.selected = Some(i);
            self.selection = None;
            self.player.frame = 0;
            self.view = View::Motion;
            if let Some(curves) = self.library.as_ref().and_then(|l| l.curves.get(i)) {
                self.focus_curve = most_varying_curve(curves);
            }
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
        let frames = self.selection.unwrap_or((0, info.frames));
        self.query = Some(QuerySpec { motion, frames });
        self.run_query();
    }

    /// Runs the current query now (a running one is cancelled).
    pub fn run_query(&mut self) {
        self.changed_at = None;
        let Some(query) = self.query else {
            return;
        };
        if let Some(job) = self.query_job.take() {
            job.cancel();
        }
        self.query_pending = Some((query, self.settings.clone()));
    }

    fn start_query(&mut self, ctx: &egui::Context) {
        let Some((query, settings)) = self.query_pending.take() else {
            return;
        };
        let Some(library) = &self.library else {
            return;
        };
        let Some(curves) = library.curves.get(query.motion) else {
            return;
        };
        let (a, b) = (
            query.frames.0.min(curves.len()),
            query.frames.1.min(curves.len()),
        );
        if b < a + 2 {
            self.query_error = Some(format!("The query range {a}..{b} has fewer than 2 frames."));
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
        self.query_job = Some(QueryJob::start(request, move || wake.request_repaint()));
        self.query_pending = Some((query, settings));
    }

    fn poll_query(&mut self) {
        let Some(job) = &self.query_job else {
            return;
        };
        let Some(done) = job.poll() else {
            return;
        };
        self.query_job = None;
        let Some((query, settings)) = self.query_pending.take() else {
            return;
        };
        if let Some(index) = done.index {
            self.p1 = Some(index.p1());
            self.index = Some(index);
        }
        match done.result {
            Ok(result) => {
                self.query_error = None;
                let keep = self
                    .compare_with
                    .filter(|c| result.matches.iter().any(|m| m.motion == *c));
                self.compare_with = keep.or(result.matches.first().map(|m| m.motion));
                self.status = format!(
                    "{} matches in {:.1} ms",
                    result.matches.len(),
                    result.stats.elapsed_ms
                );
                self.results = Some(Results {
                    query,
                    settings,
                    result,
                    index_ms: done.index_ms,
                });
            }
            Err(error) => {
                self.query_error = Some(error.to_string());
            }
        }
    }

    /// Cancels the running query (its partial result still arrives, marked cancelled).
    pub fn cancel_query(&mut self) {
        if let Some(job) = &self.query_job {
            job.cancel();
        }
    }

    /// Compares the query with motion `motion` in the comparison view.
    pub fn compare(&mut self, motion: usize) {
        self.compare_with = Some(motion);
        self.compare_curve_auto = true;
        self.view = View::Comparison;
        if let Some(r) = &self.results {
            self.player.frame = r.query.frames.0;
        }
    }

    /// The envelope radius the current parameters give.
    pub fn envelope_radius(&self) -> usize {
        self.settings.params.band()
    }

    fn keyboard(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let (space, enter, escape, left, right, open) = ctx.input(|i| {
            (
                i.key_pressed(egui::Key::Space),
                i.key_pressed(egui::Key::Enter),
                i.key_pressed(egui::Key::Escape),
                i.key_pressed(egui::Key::ArrowLeft),
                i.key_pressed(egui::Key::ArrowRight),
                i.modifiers.command && i.key_pressed(egui::Key::O),
            )
        });
        if space {
            self.player.playing = !self.player.playing;
        }
        if enter {
            if self.query.is_none() {
                self.set_query_from_selection();
            } else {
                self.run_query();
            }
        }
        if escape {
            self.cancel_query();
        }
        if left {
            self.player.frame = self.player.frame.saturating_sub(1);
        }
        if right {
            self.player.frame += 1;
        }
        if open {
            self.dialog = Some(DialogRequest::OpenFolder);
        }
    }

    fn dropped_files(&mut self, ctx: &egui::Context) {
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        if let Some(first) = dropped.first() {
            if dropped.len() > 1 {
                self.status = format!(
                    "{} items dropped: opening {} (drop a folder to open many files)",
                    dropped.len(),
                    first.display()
                );
            }
            self.open(Source::Path(first.clone()));
        }
    }

    fn frame_length(&self) -> Option<(usize, f64)> {
        let library = self.library.as_ref()?;
        let info = library.clips.info(self.selected?)?;
        Some((info.frames, info.frame_time_secs))
    }

    /// Draws the whole explorer into `ui` and does the frame's work.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if let Some(source) = self.pending_open.take() {
            self.start_load(source, &ctx);
        }
        self.poll_load();
        self.poll_query();
        if self.query_pending.is_some() && self.query_job.is_none() {
            self.start_query(&ctx);
        }
        self.keyboard(&ctx);
        self.dropped_files(&ctx);
        let now = ctx.input(|i| i.time);
        let dt = ctx.input(|i| f64::from(i.stable_dt).min(0.1));
        if let Some((frames, frame_time)) = self.frame_length() {
            self.player.advance(dt, frames, frame_time);
            if self.player.playing {
                ctx.request_repaint();
            }
        }
        self.top_bar(ui);
        egui::Panel::left("library panel")
            .resizable(true)
            .default_size(290.0)
            .show(ui, |ui| {
                if let Some(library_panel::Action::Select(i)) = library_panel::show(ui, self) {
                    self.select(i);
                }
            });
        egui::Panel::right("query panel")
            .resizable(true)
            .default_size(400.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .id_salt("query panel scroll")
                    .show(ui, |ui| {
                        egui::CollapsingHeader::new("Parameters")
                            .default_open(true)
                            .show(ui, |ui| {
                                if params_panel::show(ui, &mut self.settings) {
                                    self.changed_at = Some(now);
                                    if let Some(library) = &mut self.library
                                        && library.heading != self.settings.heading
                                    {
                                        if let Err(e) = library.set_heading(self.settings.heading) {
                                            self.settings.heading = false;
                                            self.status = e;
                                        }
                                        self.index = None;
                                    }
                                }
                                ui.checkbox(&mut self.include_self, "include the query itself");
                            });
                        ui.separator();
                        matches_panel::show(ui, self);
                    });
            });
        egui::CentralPanel::default().show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.selectable_value(&mut self.view, View::Motion, "Motion");
                ui.selectable_value(&mut self.view, View::Comparison, "Comparison");
            });
            ui.separator();
            match self.view {
                View::Motion => motion_panel::show(ui, self),
                View::Comparison => compare_panel::show(ui, self),
            }
        });
        if let Some(at) = self.changed_at {
            if self.query.is_none() {
                self.changed_at = None;
            } else if now - at >= DEBOUNCE_SECS {
                self.run_query();
                ctx.request_repaint();
            } else {
                ctx.request_repaint_after(std::time::Duration::from_secs_f64(DEBOUNCE_SECS));
            }
        }
        if self.load_job.is_some() || self.query_job.is_some() || self.query_pending.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        egui::Panel::top("top bar").show(ui, |ui| {
            egui::MenuBar::new().ui(ui, |ui| {
                ui.menu_button("File", |ui| {
                    if ui.button("Open file…").clicked() {
                        self.dialog = Some(DialogRequest::OpenFile);
                    }
                    if ui.button("Open folder…  (Ctrl+O)").clicked() {
                        self.dialog = Some(DialogRequest::OpenFolder);
                    }
                    if ui.button("Open the demo library").clicked() {
                        self.open(Source::Demo);
                    }
                    ui.separator();
                    let has_results = self.results.is_some();
                    if ui
                        .add_enabled(has_results, egui::Button::new("Export matches as CSV…"))
                        .clicked()
                    {
                        self.dialog = Some(DialogRequest::Export(Format::Csv));
                    }
                    if ui
                        .add_enabled(has_results, egui::Button::new("Export matches as JSON…"))
                        .clicked()
                    {
                        self.dialog = Some(DialogRequest::Export(Format::Json));
                    }
                });
                ui.separator();
                ui.label(&self.status);
            });
        });
    }

    /// The current matches as `format` text, if there are any.
    pub fn export_text(&self, format: Format) -> Option<String> {
        let results = self.results.as_ref()?;
        let library = self.library.as_ref()?;
        Some(export::render(results, library.clips.infos(), format))
    }
}

/// The curve whose values span the widest range (the most telling one to show first).
pub fn most_varying_curve(curves: &BoneAngleCurves) -> usize {
    (0..curves.curve_count())
        .map(|k| {
            let c = curves.curve(k);
            let (lo, hi) = c
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            (k, hi - lo)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(0, |(k, _)| k)
}

/// The key under which eframe stores the settings.
const SETTINGS_KEY: &str = "mocurve settings";

/// The eframe application: the explorer plus persistence and native dialogs.
struct Shell {
    explorer: Explorer,
    dialog: Option<(DialogRequest, std::sync::mpsc::Receiver<Option<PathBuf>>)>,
}

impl Shell {
    fn open_dialog(&mut self, request: DialogRequest, ctx: &egui::Context) {
        let (sender, receiver) = std::sync::mpsc::channel();
        let wake = ctx.clone();
        std::thread::spawn(move || {
            let dialog = rfd::FileDialog::new();
            let path = match request {
                DialogRequest::OpenFile => dialog
                    .add_filter("motion files", &["bvh", "amc"])
                    .pick_file(),
                DialogRequest::OpenFolder => dialog.pick_folder(),
                DialogRequest::Export(format) => dialog
                    .set_file_name(format!("matches.{}", format.extension()))
                    .save_file(),
            };
            let _ = sender.send(path);
            wake.request_repaint();
        });
        self.dialog = Some((request, receiver));
    }

    fn poll_dialog(&mut self) {
        let Some((request, receiver)) = &self.dialog else {
            return;
        };
        let Ok(answer) = receiver.try_recv() else {
            return;
        };
        let request = *request;
        self.dialog = None;
        let Some(path) = answer else {
            return;
        };
        match request {
            DialogRequest::OpenFile | DialogRequest::OpenFolder => {
                self.explorer.open(Source::Path(path));
            }
            DialogRequest::Export(format) => {
                let Some(text) = self.explorer.export_text(format) else {
                    return;
                };
                self.explorer.status = match std::fs::write(&path, text) {
                    Ok(()) => format!("Exported the matches to {}", path.display()),
                    Err(e) => format!("Could not write {}: {e}", path.display()),
                };
            }
        }
    }
}

impl eframe::App for Shell {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.poll_dialog();
        self.explorer.ui(ui);
        if let Some(request) = self.explorer.dialog.take()
            && self.dialog.is_none()
        {
            self.open_dialog(request, ui.ctx());
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, SETTINGS_KEY, &self.explorer.settings);
    }
}

/// Opens the explorer's window on `open` (else the last library, else the demo), with the
/// feature indexes of libraries in `cache_dir` (None: folders are parsed at every open).
pub fn run(open: Option<PathBuf>, cache_dir: Option<PathBuf>) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("mocurve")
            .with_inner_size([1500.0, 950.0])
            .with_drag_and_drop(true),
        ..Default::default()
    };
    eframe::run_native(
        "mocurve",
        options,
        Box::new(move |cc| {
            let settings: Settings = cc
                .storage
                .and_then(|s| eframe::get_value(s, SETTINGS_KEY))
                .unwrap_or_default();
            let source = match (open, &settings.last_path) {
                (Some(path), _) => Source::Path(path),
                (None, Some(last)) if last.exists() => Source::Path(last.clone()),
                _ => Source::Demo,
            };
            let mut explorer = Explorer::new(source, settings);
            explorer.cache = cache_dir.map(FeatureCache::new);
            Ok(Box::new(Shell {
                explorer,
                dialog: None,
            }))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
}
