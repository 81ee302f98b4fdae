//! The eframe window around the explorer: persistence of the settings and the native file
//! dialogs (each on the thread `mocurve-dialog`), which tests never open.

use super::jobs::Source;
use super::{DialogRequest, Explorer, Settings};
use crate::library::cache::FeatureCache;
use std::path::PathBuf;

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
        // The dialog blocks its thread until answered; it is not joined (a window closed with
        // a dialog open leaves with it).
        let spawned = std::thread::Builder::new()
            .name("mocurve-dialog".into())
            .spawn(move || {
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
        match spawned {
            Ok(_) => self.dialog = Some((request, receiver)),
            Err(e) => self
                .explorer
                .set_status(format!("Cannot open the dialog: {e}")),
        }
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
                self.explorer.set_status(match std::fs::write(&path, text) {
                    Ok(()) => format!("Exported the matches to {}", path.display()),
                    Err(e) => format!("Could not write {}: {e}", path.display()),
                });
            }
        }
    }
}

impl eframe::App for Shell {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.poll_dialog();
        self.explorer.ui(ui);
        if self.dialog.is_none()
            && let Some(request) = self.explorer.take_dialog()
        {
            self.open_dialog(request, ui.ctx());
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, SETTINGS_KEY, self.explorer.settings());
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
            explorer.set_cache(cache_dir.map(FeatureCache::new));
            Ok(Box::new(Shell {
                explorer,
                dialog: None,
            }))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
}
