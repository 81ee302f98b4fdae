//! View › Rig hierarchy: the joint tree of the selected motion with the 14-joint model on it
//! (SPEC §1), the automatic mapping beside each canonical joint and a combo to pick another
//! rig joint. "Apply to the library" reloads the library with that mapping (the loading path,
//! `LoadOptions::mapping`, so the curves, the index and the search follow); "Save mapping…"
//! writes it as the TOML file `mocurve … --mapping FILE` reads (through the shell's dialog).

use super::Explorer;
use super::jobs::Source;
use crate::library::{Clip, LoadOptions};
use crate::motion::{CanonicalJoint, JointSource, UserMapping, map_joints};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The rig window's state, the mapping the library is read with and the BVH export asked for.
#[derive(Debug, Default)]
pub struct Rig {
    /// Whether the window is shown.
    pub open: bool,
    /// The mapping the library is read with (None: the automatic one) and the library it was
    /// applied to: another library opens with the automatic mapping again.
    applied: Option<UserMapping>,
    applied_to: Option<Source>,
    edit: Option<Edit>,
    /// The motion (by name) to select again once the library has reloaded with a mapping.
    reselect: Option<String>,
    /// The frames the BVH export writes: (motion, frames end exclusive).
    pub(super) export: Option<(usize, (usize, usize))>,
}

/// The mapping being edited, on one clip's rig.
#[derive(Debug, Clone, PartialEq)]
struct Edit {
    /// The clip (by name) and the library (by its clips' address) it was made from.
    clip: String,
    clips: usize,
    /// The rig's joints (end sites left out): name and depth.
    joints: Vec<(String, usize)>,
    /// The automatic mapping's rig joint(s) for each canonical joint ("—" where it finds none).
    automatic: Vec<String>,
    /// The rig joint of each canonical joint (None: the midpoint, for root and chest).
    chosen: Vec<Option<String>>,
    /// `chosen` as the library was last read.
    in_effect: Vec<Option<String>>,
}

/// What the window asks for.
enum RigAction {
    Apply,
    Automatic,
    Save,
}

impl Rig {
    /// How the files of `source` are read: with the applied mapping when it was applied to
    /// that library (another library drops it: its rigs may be others).
    pub fn load_options_for(&mut self, source: &Source) -> LoadOptions {
        if self.applied_to.as_ref() != Some(source) {
            self.applied = None;
            self.applied_to = None;
        }
        LoadOptions {
            mapping: self.applied.clone(),
            ..LoadOptions::default()
        }
    }

    /// The library `from` grows into `to` (a folder added): the mapping applied to it stays.
    pub fn library_grows(&mut self, from: Option<&Source>, to: &Source) {
        if from.is_some() && self.applied_to.as_ref() == from {
            self.applied_to = Some(to.clone());
        }
    }

    /// The mapping the library is read with (None: the automatic one).
    pub fn applied(&self) -> Option<&UserMapping> {
        self.applied.as_ref()
    }
}

impl Edit {
    fn new(clip: &Clip, name: String, clips: usize) -> Self {
        let skeleton = &clip.motion.skeleton;
        let depths = skeleton.depths();
        let joints = skeleton
            .joints
            .iter()
            .zip(depths)
            .filter(|(j, _)| !j.end_site)
            .map(|(j, d)| (j.name.clone(), d))
            .collect();
        let automatic = match map_joints(skeleton, None) {
            Ok(mapping) => mapping
                .describe(skeleton)
                .into_iter()
                .map(|(_, n)| n)
                .collect(),
            Err(_) => vec!["—".into(); CanonicalJoint::ALL.len()],
        };
        let joint_name = |i: usize| skeleton.joints.get(i).map(|j| j.name.clone());
        let chosen: Vec<Option<String>> = CanonicalJoint::ALL
            .iter()
            .map(|&c| match clip.mapping.source(c) {
                JointSource::Joint(i) => joint_name(i),
                JointSource::Midpoint(..) => None,
            })
            .collect();
        Self {
            clip: name,
            clips,
            joints,
            automatic,
            in_effect: chosen.clone(),
            chosen,
        }
    }

    /// The edited mapping as a mapping file's map.
    fn mapping(&self) -> UserMapping {
        let pairs = CanonicalJoint::ALL.iter().zip(&self.chosen);
        UserMapping(
            pairs
                .filter_map(|(c, j)| Some((c.name().to_string(), j.clone()?)))
                .collect::<BTreeMap<_, _>>(),
        )
    }

    /// The mapping file: TOML, `canonical = "rig joint"`, in the model's order.
    fn file_text(&self) -> String {
        let mut text = format!(
            "# The 14-joint mapping of {} (canonical joint = rig joint), for `mocurve --mapping FILE`.\n\
             # Root and chest, when not given, are the midpoints of the hips and of the shoulders.\n",
            self.clip.replace('\n', " ")
        );
        for (c, joint) in CanonicalJoint::ALL.iter().zip(&self.chosen) {
            if let Some(joint) = joint {
                // A JSON string is a TOML basic string (the same escapes).
                let quoted = serde_json::to_string(joint).unwrap_or_else(|_| "\"\"".into());
                text.push_str(&format!("{} = {quoted}\n", c.name()));
            }
        }
        text
    }

    /// The canonical joints the edit puts on rig joint `name`.
    fn roles_of(&self, name: &str) -> Vec<&'static str> {
        CanonicalJoint::ALL
            .iter()
            .zip(&self.chosen)
            .filter(|(_, j)| j.as_deref() == Some(name))
            .map(|(c, _)| c.name())
            .collect()
    }
}

impl Explorer {
    /// The mapping file of the rig window's edit (the dialog writes it).
    pub fn mapping_file_text(&self) -> Result<String, String> {
        self.rig
            .edit
            .as_ref()
            .map(Edit::file_text)
            .ok_or_else(|| "No rig to save a mapping of: select a motion first.".into())
    }

    /// The mapping the library is read with (None: the automatic one).
    pub fn applied_mapping(&self) -> Option<&UserMapping> {
        self.rig.applied()
    }

    /// The rig window (when open), and the motion to select again after a reload.
    pub(super) fn rig_window(&mut self, ctx: &egui::Context) {
        self.reselect_after_mapping();
        if !self.rig.open {
            return;
        }
        self.refresh_edit();
        let mut open = true;
        let mut action = None;
        let (edit, applied) = (&mut self.rig.edit, self.rig.applied.is_some());
        let screen = ctx.content_rect().size();
        egui::Window::new("Rig hierarchy")
            .open(&mut open)
            // Beside the library panel, so its list stays in reach.
            .default_pos([screen.x * 0.2 + 10.0, 40.0])
            .default_size([
                780.0f32.min(screen.x * 0.8 - 20.0),
                470.0f32.min(screen.y - 60.0),
            ])
            .show(ctx, |ui| match edit {
                Some(edit) => action = rig_ui(ui, edit, applied),
                None => {
                    ui.label("Select a motion to see its rig.");
                }
            });
        self.rig.open = open;
        match action {
            Some(RigAction::Apply) => {
                let mapping = self.rig.edit.as_ref().map(Edit::mapping);
                self.apply_mapping(mapping);
            }
            Some(RigAction::Automatic) => self.apply_mapping(None),
            Some(RigAction::Save) => self.dialog = Some(super::DialogRequest::SaveMapping),
            None => {}
        }
    }

    /// Makes the edit follow the selected motion (and a reloaded library).
    fn refresh_edit(&mut self) {
        let Some(library) = &self.library else {
            self.rig.edit = None;
            return;
        };
        let Some(i) = self.selected else {
            self.rig.edit = None;
            return;
        };
        let Some(info) = library.clips.info(i) else {
            return;
        };
        let clips = Arc::as_ptr(&library.clips) as usize;
        let same = |e: &Edit| e.clip == info.name && e.clips == clips;
        if self.rig.edit.as_ref().is_some_and(same) {
            return;
        }
        if let Some(clip) = library.clips.clip(i) {
            self.rig.edit = Some(Edit::new(&clip, info.name.clone(), clips));
        }
    }

    /// Reloads the library read with `mapping` (None: the automatic one), the motion shown
    /// selected again once it is back.
    fn apply_mapping(&mut self, mapping: Option<UserMapping>) {
        let Some(library) = &self.library else {
            return;
        };
        let source: Source = library.source.clone();
        self.rig.reselect = self
            .selected
            .and_then(|i| library.clips.info(i))
            .map(|c| c.name.clone());
        self.rig.applied_to = mapping.is_some().then(|| source.clone());
        self.rig.applied = mapping;
        self.open(source);
    }

    fn reselect_after_mapping(&mut self) {
        if self.load_job.is_some() || self.pending_open.is_some() || self.rig.reselect.is_none() {
            return;
        }
        let Some(name) = self.rig.reselect.take() else {
            return;
        };
        let Some(library) = &self.library else {
            return;
        };
        let found = library.clips.infos().iter().position(|c| c.name == name);
        let how = if self.rig.applied.is_some() {
            "the edited mapping"
        } else {
            "the automatic mapping"
        };
        self.status = format!("Curves recomputed with {how}. {}", library.summary());
        if let Some(i) = found {
            self.select(i);
        }
    }
}

/// The window's content: the joint tree on the left; on the right the mapping (a combo per
/// canonical joint), the buttons and the mapping file's text.
fn rig_ui(ui: &mut egui::Ui, edit: &mut Edit, applied: bool) -> Option<RigAction> {
    ui.horizontal_wrapped(|ui| {
        ui.strong(format!(
            "Rig of {}: {} joints.",
            edit.clip,
            edit.joints.len()
        ));
        ui.label(if applied {
            "The library is read with an edited mapping."
        } else {
            "The library is read with the automatic mapping."
        });
    });
    let mut action = None;
    let height = ui.available_height().max(120.0);
    // Deep rigs scroll sideways in their column, so a small window keeps room for the mapping.
    let tree_width = (ui.available_width() * 0.3).clamp(120.0, 240.0);
    ui.horizontal_top(|ui| {
        ui.vertical(|ui| {
            ui.set_width(tree_width);
            ui.label("Joint tree");
            egui::ScrollArea::both()
                .id_salt("rig tree")
                .max_height(height - 24.0)
                .auto_shrink([false, true])
                .show(ui, |ui| joint_tree(ui, edit));
        });
        ui.separator();
        ui.vertical(|ui| {
            egui::ScrollArea::vertical()
                .id_salt("rig mapping scroll")
                .max_height(height)
                .show(ui, |ui| action = mapping_ui(ui, edit));
        });
    });
    action
}

/// The 14-joint model on the rig: a combo per canonical joint, the buttons, the file's text.
fn mapping_ui(ui: &mut egui::Ui, edit: &mut Edit) -> Option<RigAction> {
    ui.label("The 14-joint model: pick the rig joint of each canonical joint.");
    egui::Grid::new("rig mapping")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            for (k, canonical) in CanonicalJoint::ALL.iter().enumerate() {
                mapping_row(ui, edit, k, *canonical);
                ui.end_row();
            }
        });
    let mut action = None;
    ui.horizontal_wrapped(|ui| {
        let changed = edit.chosen != edit.in_effect;
        if ui
            .add_enabled(changed, egui::Button::new("Apply to the library"))
            .on_hover_text("Reload the library with this mapping: the curves and the search follow")
            .clicked()
        {
            action = Some(RigAction::Apply);
        }
        if ui
            .button("Save mapping…")
            .on_hover_text("A TOML file that `mocurve inspect|query|… --mapping FILE` reads")
            .clicked()
        {
            action = Some(RigAction::Save);
        }
        if ui
            .button("Automatic mapping")
            .on_hover_text("Reload the library with the automatic mapping")
            .clicked()
        {
            action = Some(RigAction::Automatic);
        }
    });
    egui::CollapsingHeader::new("Mapping file").show(ui, |ui| {
        let mut text = edit.file_text();
        ui.add(
            egui::TextEdit::multiline(&mut text)
                .code_editor()
                .desired_width(f32::INFINITY),
        );
    });
    action
}

/// One canonical joint: its combo of rig joints and what the automatic mapping says.
fn mapping_row(ui: &mut egui::Ui, edit: &mut Edit, k: usize, canonical: CanonicalJoint) {
    let derived = matches!(canonical, CanonicalJoint::Root | CanonicalJoint::Chest);
    let midpoint = match canonical {
        CanonicalJoint::Root => "midpoint of the hips",
        _ => "midpoint of the shoulders",
    };
    let Some(slot) = edit.chosen.get_mut(k) else {
        return;
    };
    let shown = slot.clone().unwrap_or_else(|| midpoint.to_string());
    egui::ComboBox::from_label(canonical.name())
        .selected_text(shown)
        .width(170.0)
        .height(320.0)
        .show_ui(ui, |ui| {
            if derived {
                ui.selectable_value(slot, None, midpoint);
            }
            for (name, _) in &edit.joints {
                ui.selectable_value(slot, Some(name.clone()), name);
            }
        });
    let automatic = edit.automatic.get(k).map_or("—", String::as_str);
    let text = format!("automatic: {automatic}");
    let same = match edit.chosen.get(k) {
        Some(Some(joint)) => joint == automatic,
        _ => automatic.starts_with("midpoint("),
    };
    // Amber where the choice differs from what the automatic mapping finds; cut short (whole
    // on hover) in a narrow window.
    let color = if same {
        ui.visuals().weak_text_color()
    } else {
        ui.visuals().warn_fg_color
    };
    ui.add(egui::Label::new(egui::RichText::new(text).color(color)).truncate());
}

/// The rig's joints, indented by depth, each with the canonical joints put on it.
fn joint_tree(ui: &mut egui::Ui, edit: &Edit) {
    for (name, depth) in &edit.joints {
        ui.horizontal(|ui| {
            ui.add_space(*depth as f32 * 12.0);
            let roles = edit.roles_of(name);
            if roles.is_empty() {
                ui.label(name);
            } else {
                ui.label(egui::RichText::new(name).strong());
                ui.colored_label(ui.visuals().hyperlink_color, roles.join(", "));
            }
        });
    }
}
