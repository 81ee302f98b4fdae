//! The eframe window around the explorer: persistence of the settings, the native file
//! dialogs ([`super::dialogs`], rfd), which tests never open, and the start script with its
//! screenshot (`--query`, `--screenshot`).

use super::dialogs::{self, Dialogs};
use super::jobs::Source;
use super::script::{Script, ScriptState, StartQuery};
use super::{Explorer, Settings, View};
use crate::cli::CliError;
use crate::library::cache::FeatureCache;
use std::path::PathBuf;
use std::sync::mpsc;

/// The key under which eframe stores the settings.
const SETTINGS_KEY: &str = "mocurve settings";

/// The largest window side asked of the window manager, points: the size of the largest texture
/// every wgpu adapter makes (a larger surface is a wgpu panic).
const MAX_WINDOW_SIDE: f32 = 8192.0;

/// egui's wgpu set-up, except that the device asks for the largest textures the adapter can
/// make (egui asks for 8192): a window resized beyond 8192 pixels where no window manager keeps
/// it within [`MAX_WINDOW_SIDE`] (a bare X server) then still has a surface, up to the GPU's
/// limit (16384 on lavapipe and most desktop GPUs).
fn wgpu_options() -> eframe::WgpuConfiguration {
    use eframe::egui_wgpu::{WgpuSetup, WgpuSetupCreateNew};
    let mut setup = WgpuSetupCreateNew::without_display_handle();
    let egui_descriptor = std::sync::Arc::clone(&setup.device_descriptor);
    setup.device_descriptor = std::sync::Arc::new(move |adapter| {
        let mut descriptor = egui_descriptor(adapter);
        let limits = &mut descriptor.required_limits;
        limits.max_texture_dimension_2d = limits
            .max_texture_dimension_2d
            .max(adapter.limits().max_texture_dimension_2d);
        descriptor
    });
    eframe::WgpuConfiguration {
        wgpu_setup: WgpuSetup::CreateNew(setup),
        ..Default::default()
    }
}

/// The eframe application: the explorer plus persistence and native dialogs.
struct Shell {
    explorer: Explorer,
    dialogs: Dialogs,
    script: Option<Script>,
    screenshot: Option<Screenshot>,
    /// A size asked for on the command line, applied on the first frame: it wins over the
    /// size eframe restores from the last window.
    resize: Option<[f32; 2]>,
}

/// A screenshot to save once the start script has settled, then close the window.
struct Screenshot {
    path: PathBuf,
    /// The image, once asked for.
    receiver: Option<mpsc::Receiver<std::sync::Arc<egui::ColorImage>>>,
    /// What happened, read by [`run`] after the window closed.
    outcome: mpsc::Sender<Result<(), CliError>>,
}

/// How the explorer starts.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// A file or folder to open (None: the last library, else the demo).
    pub open: Option<PathBuf>,
    /// More files or folders, opened with `open` as one library.
    pub also_open: Vec<PathBuf>,
    /// The folder of the feature indexes (None: folders are parsed at every open).
    pub cache_dir: Option<PathBuf>,
    /// A clip of the library to run as the query once it has loaded.
    pub query: Option<StartQuery>,
    /// The view to end the start on (None: the comparison with a query, else the motion).
    pub view: Option<View>,
    /// Save a PNG of the window here once everything is idle, then exit (settings are then
    /// the defaults, and not saved).
    pub screenshot: Option<PathBuf>,
    /// The window's inner size, points (None: 1500 x 950).
    pub size: Option<[f32; 2]>,
    /// The envelope width parameter to start with (None: the saved one).
    pub epsilon: Option<f64>,
    /// The takes view's k to start with (None: `find`'s default).
    pub find_k: Option<usize>,
}

impl Shell {
    /// Steps the start script; once it has settled, asks for the screenshot, saves it and
    /// closes the window.
    fn script(&mut self, ctx: &egui::Context) {
        let Some(script) = &mut self.script else {
            return;
        };
        let state = script.step(&mut self.explorer);
        let Some(shot) = &mut self.screenshot else {
            if state != ScriptState::Running {
                if let ScriptState::Failed(message) = state {
                    self.explorer.set_status(message);
                }
                self.script = None;
            }
            ctx.request_repaint();
            return;
        };
        match (state, &shot.receiver) {
            (ScriptState::Running, _) => {}
            (ScriptState::Failed(message), _) => {
                let _ = shot.outcome.send(Err(CliError::usage(message)));
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            (ScriptState::Settled, None) => {
                let (sender, receiver) = mpsc::channel();
                let wake = ctx.clone();
                ctx.request_screenshot(move |image| {
                    let _ = sender.send(image);
                    wake.request_repaint();
                });
                shot.receiver = Some(receiver);
            }
            (ScriptState::Settled, Some(receiver)) => {
                if let Ok(image) = receiver.try_recv() {
                    let saved = super::script::save_png(&shot.path, &image);
                    let _ = shot.outcome.send(saved);
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
        }
        ctx.request_repaint();
    }
}

impl eframe::App for Shell {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        if let Some([w, h]) = self.resize.take() {
            ui.ctx()
                .send_viewport_cmd(egui::ViewportCommand::InnerSize(egui::vec2(w, h)));
        }
        self.explorer.ui(ui);
        self.dialogs.update(&mut self.explorer, ui.ctx());
        self.script(ui.ctx());
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        // A screenshot run starts from the defaults and leaves the saved settings alone.
        if self.screenshot.is_none() {
            save_settings(self.explorer.settings(), storage);
        }
    }
}

/// Stores `settings` as the window does when it closes.
pub fn save_settings(settings: &Settings, storage: &mut dyn eframe::Storage) {
    eframe::set_value(storage, SETTINGS_KEY, settings);
}

/// The settings the window starts with: those stored (else the defaults).
pub fn load_settings(storage: Option<&dyn eframe::Storage>) -> Settings {
    storage
        .and_then(|s| eframe::get_value(s, SETTINGS_KEY))
        .unwrap_or_default()
}

/// What the window opens: `open`, else the last library when it still exists, else the demo.
pub fn start_source(open: Option<PathBuf>, settings: &Settings) -> Source {
    match (open, &settings.last_path) {
        (Some(path), _) => Source::Path(path),
        (None, Some(last)) if last.exists() => {
            // Several folders come back as one library, less those that are gone.
            let also: Vec<PathBuf> = settings
                .also_paths
                .iter()
                .filter(|p| p.exists())
                .cloned()
                .collect();
            if also.is_empty() {
                Source::Path(last.clone())
            } else {
                Source::Folders(std::iter::once(last.clone()).chain(also).collect())
            }
        }
        _ => Source::Demo,
    }
}

/// Opens the explorer's window as `options` say. Errors: no window could be made (exit 2), the
/// start script could not run (exit 2), the screenshot could not be written (exit 3).
pub fn run(options: RunOptions) -> anyhow::Result<()> {
    let size = options.size.unwrap_or([1500.0, 950.0]);
    let screenshot_run = options.screenshot.is_some();
    // A screenshot run keeps its state in a folder of its own, emptied first, so it starts
    // from the defaults (window size, panels, parameters) and leaves the saved ones alone.
    let scratch = screenshot_run.then(|| {
        let dir = std::env::temp_dir().join(format!("mocurve-screenshot-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    });
    let native = eframe::NativeOptions {
        persistence_path: scratch.clone(),
        wgpu_options: wgpu_options(),
        viewport: egui::ViewportBuilder::default()
            .with_title("mocurve")
            .with_inner_size(size)
            .with_max_inner_size([MAX_WINDOW_SIDE, MAX_WINDOW_SIDE])
            .with_drag_and_drop(true),
        ..Default::default()
    };
    let (outcome, outcome_receiver) = mpsc::channel();
    let ran = eframe::run_native(
        "mocurve",
        native,
        Box::new(move |cc| Ok(Box::new(Shell::new(options, cc.storage, outcome)))),
    )
    .map_err(|e| CliError::usage(format!("cannot open the window: {e}")));
    if let Some(scratch) = &scratch {
        let _ = std::fs::remove_dir_all(scratch);
    }
    ran?;
    if screenshot_run {
        match outcome_receiver.try_recv() {
            Ok(result) => result?,
            Err(_) => {
                return Err(CliError::usage("the window closed before the screenshot").into());
            }
        }
    }
    Ok(())
}

impl Shell {
    fn new(
        options: RunOptions,
        storage: Option<&dyn eframe::Storage>,
        outcome: mpsc::Sender<Result<(), CliError>>,
    ) -> Self {
        let mut settings = match &options.screenshot {
            None => load_settings(storage),
            Some(_) => Settings::default(),
        };
        if let Some(epsilon) = options.epsilon {
            settings.params.epsilon = epsilon;
        }
        let paths = options.open.into_iter().chain(options.also_open).collect();
        let source = super::folders::start_sources(paths, &settings);
        let mut explorer = Explorer::new(source, settings);
        explorer.set_cache(options.cache_dir.map(FeatureCache::new));
        if let Some(k) = options.find_k {
            explorer.find_settings_mut().k = k.max(1);
        }
        let scripted = options.query.is_some() || options.view.is_some();
        let resize = options.size;
        let screenshot = options.screenshot.map(|path| Screenshot {
            path,
            receiver: None,
            outcome,
        });
        Self {
            explorer,
            dialogs: Dialogs::new(dialogs::rfd_opener(), dialogs::system_availability()),
            script: (scripted || screenshot.is_some())
                .then(|| Script::new(options.query, options.view)),
            screenshot,
            resize,
        }
    }
}
