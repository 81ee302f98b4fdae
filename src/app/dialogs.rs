//! The native file dialogs the UI asks for ([`DialogRequest`]), each run on the thread
//! `mocurve-dialog` and answered on a later frame. On Linux the dialog is the desktop portal
//! (xdg-desktop-portal over D-Bus) or else zenity; with neither, rfd answers nothing, exactly
//! as if the person had cancelled. So the explorer checks first ([`availability`]) and says
//! so in the status line, and says what happened when a dialog closes without a path. The
//! window uses rfd; tests give their own opener and availability.

use super::jobs::Source;
use super::{DialogRequest, Explorer};
use std::path::{Path, PathBuf};
use std::sync::{Arc, mpsc};

/// Opens a dialog and blocks until it is answered (None: cancelled or failed).
pub type Opener = Arc<dyn Fn(DialogRequest) -> Option<PathBuf> + Send + Sync>;

/// What a dialog would do.
fn purpose(request: DialogRequest) -> &'static str {
    match request {
        DialogRequest::OpenFile => "open a file",
        DialogRequest::OpenFolder => "open a folder",
        DialogRequest::Export(_) => "export the matches",
        DialogRequest::AddFolder => "add a folder",
        DialogRequest::SaveMapping => "save the mapping",
        DialogRequest::ExportBvh => "export the frames as BVH",
    }
}

/// What to do instead of a dialog.
fn instead(request: DialogRequest) -> &'static str {
    match request {
        DialogRequest::OpenFile | DialogRequest::OpenFolder => {
            "drop a file or folder on the window, or start with `mocurve --open PATH`"
        }
        DialogRequest::Export(_) => "`mocurve query --json` writes the same matches",
        DialogRequest::AddFolder => "start with `mocurve --open A --open B`",
        DialogRequest::SaveMapping => {
            "copy the mapping file's text shown in the rig panel into a file for `--mapping FILE`"
        }
        DialogRequest::ExportBvh => "install zenity (or start a desktop portal) and export again",
    }
}

/// Whether a file dialog can appear: on Linux and the BSDs a D-Bus session for the desktop
/// portal (`DBUS_SESSION_BUS_ADDRESS`, or the bus socket in `XDG_RUNTIME_DIR`) or zenity on
/// `PATH`. `var` reads the environment; `exists` tells whether a path exists.
pub fn availability(
    var: impl Fn(&str) -> Option<String>,
    exists: impl Fn(&Path) -> bool,
) -> Result<(), String> {
    if !cfg!(all(unix, not(target_os = "macos"))) {
        return Ok(());
    }
    let bus = var("DBUS_SESSION_BUS_ADDRESS").is_some_and(|a| !a.is_empty())
        || var("XDG_RUNTIME_DIR").is_some_and(|d| exists(&Path::new(&d).join("bus")));
    let zenity = var("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|dir| exists(&dir.join("zenity"))));
    if bus || zenity {
        Ok(())
    } else {
        Err(
            "no file dialog can open here: no desktop portal (no D-Bus session) and no zenity"
                .into(),
        )
    }
}

/// The availability of this process's environment.
pub fn system_availability() -> Result<(), String> {
    availability(|name| std::env::var(name).ok(), Path::exists)
}

/// The rfd dialogs.
pub fn rfd_opener() -> Opener {
    Arc::new(|request| {
        let dialog = rfd::FileDialog::new();
        match request {
            DialogRequest::OpenFile => dialog
                .add_filter("motion files", &crate::motion::MOTION_EXTENSIONS)
                .pick_file(),
            DialogRequest::OpenFolder | DialogRequest::AddFolder => dialog.pick_folder(),
            DialogRequest::SaveMapping => dialog
                .add_filter("mapping files", &["toml", "json"])
                .set_file_name("mapping.toml")
                .save_file(),
            DialogRequest::ExportBvh => dialog
                .add_filter("BVH files", &["bvh"])
                .set_file_name("frames.bvh")
                .save_file(),
            DialogRequest::Export(format) => dialog
                .set_file_name(format!("matches.{}", format.extension()))
                .save_file(),
        }
    })
}

/// The dialog open, if any, and how dialogs are opened.
pub struct Dialogs {
    opener: Opener,
    available: Result<(), String>,
    open: Option<(DialogRequest, mpsc::Receiver<Option<PathBuf>>)>,
}

impl Dialogs {
    pub fn new(opener: Opener, available: Result<(), String>) -> Self {
        Self {
            opener,
            available,
            open: None,
        }
    }

    /// True while a dialog is open.
    pub fn is_open(&self) -> bool {
        self.open.is_some()
    }

    /// Picks up the answer of the open dialog, then opens the one the explorer asks for (one
    /// at a time); every outcome is said in the status line.
    pub fn update(&mut self, explorer: &mut Explorer, ctx: &egui::Context) {
        if self.open.is_some() {
            self.poll(explorer);
            if self.open.is_none() {
                // What the answer did shows in the status line, drawn before it: draw again.
                ctx.request_repaint();
            }
        }
        if self.open.is_some() {
            return;
        }
        let Some(request) = explorer.take_dialog() else {
            return;
        };
        // The status line below changes after this frame drew it.
        ctx.request_repaint();
        if let Err(why) = &self.available {
            explorer.set_status(format!(
                "Cannot {}: {why}. Instead, {}.",
                purpose(request),
                instead(request)
            ));
            return;
        }
        let (sender, receiver) = mpsc::channel();
        let (opener, wake) = (Arc::clone(&self.opener), ctx.clone());
        // The dialog blocks its thread until answered; it is not joined (a window closed with
        // a dialog open leaves with it).
        let spawned = std::thread::Builder::new()
            .name("mocurve-dialog".into())
            .spawn(move || {
                let _ = sender.send(opener(request));
                wake.request_repaint();
            });
        match spawned {
            Ok(_) => {
                explorer.set_status(format!("Waiting for the dialog to {}…", purpose(request)));
                self.open = Some((request, receiver));
            }
            Err(e) => explorer.set_status(format!("Cannot open the dialog: {e}")),
        }
    }

    fn poll(&mut self, explorer: &mut Explorer) {
        let Some((request, receiver)) = &self.open else {
            return;
        };
        let answer = match receiver.try_recv() {
            Ok(answer) => answer,
            Err(mpsc::TryRecvError::Empty) => return,
            Err(mpsc::TryRecvError::Disconnected) => None,
        };
        let request = *request;
        self.open = None;
        let Some(path) = answer else {
            explorer.set_status(format!(
                "Nothing chosen to {} (if no dialog appeared, none can open here: {}).",
                purpose(request),
                instead(request)
            ));
            return;
        };
        match request {
            DialogRequest::OpenFile | DialogRequest::OpenFolder => {
                explorer.open(Source::Path(path));
            }
            DialogRequest::AddFolder => explorer.add_folder(path),
            DialogRequest::Export(format) => {
                let text = explorer
                    .export_text(format)
                    .ok_or_else(|| "No matches to export.".to_string());
                write_file(explorer, &path, text, "Exported the matches");
            }
            DialogRequest::SaveMapping => {
                let text = explorer.mapping_file_text();
                write_file(explorer, &path, text, "Saved the mapping");
            }
            DialogRequest::ExportBvh => {
                let (text, what) = (explorer.bvh_export_text(), explorer.bvh_export_what());
                write_file(explorer, &path, text, &format!("Exported {what}"));
            }
        }
    }
}

/// Writes `text` (or says why there is none) to `path`, saying what happened in the status
/// line: `done` ("Exported the matches") and where.
fn write_file(explorer: &mut Explorer, path: &Path, text: Result<String, String>, done: &str) {
    explorer.set_status(match text {
        Err(why) => why,
        Ok(text) => match std::fs::write(path, text) {
            Ok(()) => format!("{done} to {}", path.display()),
            Err(e) => format!("Could not write {}: {e}", path.display()),
        },
    });
}
