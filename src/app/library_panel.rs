//! The library panel: every motion with name, label, frames, fps and duration; a text and a
//! label filter; the files that failed, each with its error; loading progress.

use super::Loaded;
use super::jobs::LoadJob;
use egui::Ui;

/// The library panel and its filters.
#[derive(Debug, Default)]
pub struct LibraryPanel {
    /// Text the name or the label must contain (any case).
    pub filter: String,
    /// The label the motions must have (empty: any).
    pub label_filter: String,
}

impl LibraryPanel {
    /// Shows the library (and the load under way); returns the motion clicked, if any.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        library: Option<&Loaded>,
        load: Option<&LoadJob>,
        selected: Option<usize>,
    ) -> Option<usize> {
        ui.heading("Library");
        if let Some(job) = load {
            let (done, total) = job.progress.counts();
            ui.label(format!("Loading {}", job.source.describe()));
            ui.add(
                egui::ProgressBar::new(job.progress.fraction())
                    .text(format!("{done} / {total} files"))
                    .animate(true),
            );
        }
        let Some(library) = library else {
            if load.is_none() {
                ui.label("No library. Open a folder (Ctrl+O) or drop files here.");
            }
            return None;
        };
        ui.label(format!(
            "{} — {} motions, {} failed",
            library.source.describe(),
            library.clips.len(),
            library.failures.len()
        ));
        self.filters(ui, library);
        let shown = self.shown(library);
        failures(ui, library);
        ui.separator();
        list(ui, library, &shown, selected)
    }

    fn filters(&mut self, ui: &mut Ui, library: &Loaded) {
        ui.horizontal(|ui| {
            let label = ui.label("Filter");
            ui.add(
                egui::TextEdit::singleline(&mut self.filter)
                    .hint_text("name or label")
                    .desired_width(140.0),
            )
            .labelled_by(label.id);
        });
        let all = library.clips.len();
        // Short, so that it and its label fit a narrow panel.
        let selected = if self.label_filter.is_empty() {
            format!("all ({all})")
        } else {
            let n = label_counts(library, std::slice::from_ref(&self.label_filter));
            format!(
                "{} ({})",
                self.label_filter,
                n.first().copied().unwrap_or(0)
            )
        };
        egui::ComboBox::from_label("label")
            .selected_text(selected)
            .show_ui(ui, |ui| {
                // Counted only while the list is open.
                let counts = label_counts(library, &library.labels);
                ui.selectable_value(
                    &mut self.label_filter,
                    String::new(),
                    format!("all labels ({all})"),
                );
                for (label, n) in library.labels.iter().zip(counts) {
                    ui.selectable_value(
                        &mut self.label_filter,
                        label.clone(),
                        format!("{label} ({n})"),
                    )
                    .on_hover_text(format!("{n} motions labelled {label}"));
                }
            })
            .response
            .on_hover_text("Show only the motions of one label; each label's count in brackets");
    }

    /// The motions the filters let through.
    fn shown(&self, library: &Loaded) -> Vec<usize> {
        let needle = self.filter.to_lowercase();
        (0..library.clips.len())
            .filter(|&i| {
                let Some(clip) = library.clips.info(i) else {
                    return false;
                };
                let label = clip.label.as_deref().unwrap_or("");
                (self.label_filter.is_empty() || label == self.label_filter)
                    && (needle.is_empty()
                        || clip.name.to_lowercase().contains(&needle)
                        || label.to_lowercase().contains(&needle))
            })
            .collect()
    }
}

fn failures(ui: &mut Ui, library: &Loaded) {
    if library.failures.is_empty() {
        return;
    }
    egui::CollapsingHeader::new(format!(
        "{} failed to load",
        super::loaded::files(library.failures.len())
    ))
    .default_open(true)
    .show(ui, |ui| {
        for failure in &library.failures {
            let name = failure.file.file_name().map_or_else(
                || failure.file.display().to_string(),
                |n| n.to_string_lossy().to_string(),
            );
            ui.colored_label(ui.visuals().error_fg_color, name)
                .on_hover_text(failure.file.display().to_string());
            ui.label(failure.error.to_string());
        }
    });
}

/// How many motions of `library` have each of `labels`.
fn label_counts(library: &Loaded, labels: &[String]) -> Vec<usize> {
    let mut counts = vec![0; labels.len()];
    for info in library.clips.infos() {
        if let Some(label) = &info.label
            && let Some(count) = labels
                .iter()
                .position(|l| l == label)
                .and_then(|at| counts.get_mut(at))
        {
            *count += 1;
        }
    }
    counts
}

/// The motions `shown`, one row each; returns the one clicked.
fn list(ui: &mut Ui, library: &Loaded, shown: &[usize], selected: Option<usize>) -> Option<usize> {
    let mut clicked = None;
    egui::ScrollArea::vertical()
        .id_salt("library list")
        .auto_shrink([false, false])
        .show_rows(ui, 36.0, shown.len(), |ui, rows| {
            for &i in &shown[rows] {
                let Some(clip) = library.clips.info(i) else {
                    continue;
                };
                let response = ui.selectable_label(selected == Some(i), &clip.name);
                ui.small(format!(
                    "{} · {} frames · {:.0} fps · {:.1} s",
                    clip.label.as_deref().unwrap_or("no label"),
                    clip.frames,
                    clip.fps(),
                    clip.duration_secs()
                ));
                if response.clicked() {
                    clicked = Some(i);
                }
            }
        });
    clicked
}
