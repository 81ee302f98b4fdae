//! What the explorer does by itself at start (`mocurve --query FILE [--screenshot OUT.png]`):
//! once the library has loaded, make FILE (a clip of it) the query and run it, open the
//! comparison with the first match, and report when every background job is idle and the
//! layout has settled (the shell then saves the screenshot and closes the window).

use super::{Explorer, QuerySpec, View};
use crate::cli::CliError;
use std::path::{Path, PathBuf};

/// Frames drawn with nothing busy before the window counts as settled.
const SETTLE_FRAMES: u32 = 4;

/// A query to run once the library has loaded.
#[derive(Debug, Clone, PartialEq)]
pub struct StartQuery {
    /// A clip of the library: its path, or its file name.
    pub file: PathBuf,
    /// Its frames (end exclusive; None: all).
    pub frames: Option<(usize, usize)>,
}

/// Where a start script is.
#[derive(Debug, Clone, PartialEq)]
pub enum ScriptState {
    /// Still loading, searching or comparing.
    Running,
    /// Everything is idle and drawn.
    Settled,
    /// The script cannot go on (the message says why).
    Failed(String),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    Loading,
    Querying,
    Comparing,
    Settling(u32),
    Settled,
}

/// The start script: a query to run and the view to end on.
#[derive(Debug, Clone)]
pub struct Script {
    query: Option<StartQuery>,
    /// The view to end on (None: the comparison when there is a query, else the motion).
    view: Option<View>,
    stage: Stage,
    failed: Option<String>,
}

impl Script {
    pub fn new(query: Option<StartQuery>, view: Option<View>) -> Self {
        Self {
            query,
            view,
            stage: Stage::Loading,
            failed: None,
        }
    }

    /// Advances the script by one frame (call after [`Explorer::ui`]).
    pub fn step(&mut self, explorer: &mut Explorer) -> ScriptState {
        if let Some(message) = &self.failed {
            return ScriptState::Failed(message.clone());
        }
        if explorer.is_busy() {
            if let Stage::Settling(_) = self.stage {
                self.stage = Stage::Settling(0);
            }
            return ScriptState::Running;
        }
        match self.stage {
            Stage::Loading => {
                self.stage = Stage::Querying;
                if let Some(query) = self.query.clone()
                    && let Err(message) = explorer.query_file(&query.file, query.frames)
                {
                    self.failed = Some(message.clone());
                    return ScriptState::Failed(message);
                }
                // The takes view: the same query found inside every take as well.
                if self.view == Some(View::Takes) {
                    explorer.find_the_query_in_takes();
                }
            }
            Stage::Querying => {
                self.stage = Stage::Comparing;
                let first = explorer
                    .results()
                    .and_then(|r| r.result.matches.first())
                    .map(|m| m.motion);
                let view = self.view.unwrap_or(if self.query.is_some() {
                    View::Comparison
                } else {
                    View::Motion
                });
                if let Some(first) = first {
                    explorer.compare(first);
                }
                explorer.show_view(view);
            }
            Stage::Comparing => self.stage = Stage::Settling(0),
            Stage::Settling(n) if n + 1 >= SETTLE_FRAMES => self.stage = Stage::Settled,
            Stage::Settling(n) => self.stage = Stage::Settling(n + 1),
            Stage::Settled => return ScriptState::Settled,
        }
        ScriptState::Running
    }
}

impl Explorer {
    /// Makes clip `file` of the library (by path, else by file name) the query, frames
    /// `frames` of it (None: all), and runs it.
    pub fn query_file(
        &mut self,
        file: &Path,
        frames: Option<(usize, usize)>,
    ) -> Result<(), String> {
        let library = self
            .library
            .as_ref()
            .ok_or_else(|| "no library is open".to_string())?;
        let canonical = |p: &Path| std::fs::canonicalize(p).ok();
        let wanted = canonical(file);
        let infos = library.clips.infos();
        let by_path = infos.iter().position(|info| {
            wanted.is_some() && info.path.as_deref().and_then(canonical) == wanted
        });
        let name = file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let motion = by_path
            .or_else(|| infos.iter().position(|info| info.name == name))
            .ok_or_else(|| {
                format!(
                    "the query {} is not a clip of the library {} (open a folder that holds it)",
                    file.display(),
                    library.source.describe()
                )
            })?;
        let total = infos.get(motion).map_or(0, |info| info.frames);
        let (a, b) = frames.unwrap_or((0, total));
        if a >= b || b > total || b - a < 2 {
            return Err(format!(
                "the query frames {a}..{b} are not within the clip's {total} frames (at least 2)"
            ));
        }
        self.select(motion);
        self.search.query = Some(QuerySpec {
            motion,
            frames: (a, b),
        });
        self.run_query();
        Ok(())
    }

    /// Shows `view` in the centre.
    pub fn show_view(&mut self, view: View) {
        self.view = view;
    }
}

/// Writes `image` (a window: opaque) to `path` as an 8-bit RGB PNG.
pub fn save_png(path: &Path, image: &egui::ColorImage) -> Result<(), CliError> {
    let io = CliError::io("write the screenshot", path);
    let file = std::fs::File::create(path).map_err(&io)?;
    let [width, height] = image.size;
    let (width, height) = (
        u32::try_from(width).unwrap_or(u32::MAX),
        u32::try_from(height).unwrap_or(u32::MAX),
    );
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::High);
    let pixels: Vec<u8> = image
        .pixels
        .iter()
        .flat_map(|p| {
            let [r, g, b, _] = p.to_srgba_unmultiplied();
            [r, g, b]
        })
        .collect();
    let encoded = encoder.write_header().and_then(|mut writer| {
        writer
            .write_image_data(&pixels)
            .and_then(|()| writer.finish())
    });
    encoded.map_err(|e| io(std::io::Error::other(e)))
}
