//! The library panel: every motion with name, label, frames, fps and duration; a text and a
//! label filter; the files that failed, each with its error; loading progress.

use super::Explorer;
use egui::Ui;

/// What the panel asks of the explorer.
pub enum Action {
    Select(usize),
}

/// Shows the library; returns the motion clicked, if any.
pub fn show(ui: &mut Ui, app: &mut Explorer) -> Option<Action> {
    let mut action = None;
    ui.heading("Library");
    if let Some(job) = &app.load_job {
        let (done, total) = job.progress.counts();
        ui.label(format!("Loading {}", job.source.describe()));
        ui.add(
            egui::ProgressBar::new(job.progress.fraction())
                .text(format!("{done} / {total} files"))
                .animate(true),
        );
    }
    let Some(library) = &app.library else {
        if app.load_job.is_none() {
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
    ui.horizontal(|ui| {
        let label = ui.label("Filter");
        ui.add(
            egui::TextEdit::singleline(&mut app.filter)
                .hint_text("name or label")
                .desired_width(140.0),
        )
        .labelled_by(label.id);
    });
    egui::ComboBox::from_label("label")
        .selected_text(if app.label_filter.is_empty() {
            "all labels"
        } else {
            app.label_filter.as_str()
        })
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut app.label_filter, String::new(), "all labels");
            for label in &library.labels {
                ui.selectable_value(&mut app.label_filter, label.clone(), label);
            }
        });
    let needle = app.filter.to_lowercase();
    let shown: Vec<usize> = (0..library.clips.len())
        .filter(|&i| {
            let Some(clip) = library.clips.info(i) else {
                return false;
            };
            let label = clip.label.as_deref().unwrap_or("");
            (app.label_filter.is_empty() || label == app.label_filter)
                && (needle.is_empty()
                    || clip.name.to_lowercase().contains(&needle)
                    || label.to_lowercase().contains(&needle))
        })
        .collect();
    if !library.failures.is_empty() {
        egui::CollapsingHeader::new(format!("{} files failed to load", library.failures.len()))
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
    ui.separator();
    egui::ScrollArea::vertical()
        .id_salt("library list")
        .auto_shrink([false, false])
        .show_rows(ui, 36.0, shown.len(), |ui, rows| {
            for &i in &shown[rows] {
                let Some(clip) = library.clips.info(i) else {
                    continue;
                };
                let selected = app.selected == Some(i);
                let response = ui.selectable_label(selected, &clip.name);
                ui.small(format!(
                    "{} · {} frames · {:.0} fps · {:.1} s",
                    clip.label.as_deref().unwrap_or("no label"),
                    clip.frames,
                    clip.fps(),
                    clip.duration_secs()
                ));
                if response.clicked() {
                    action = Some(Action::Select(i));
                }
            }
        });
    action
}
