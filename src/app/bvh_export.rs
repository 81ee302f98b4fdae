//! File › Export frames as BVH… and Export the match as BVH…: the frames selected on the
//! motion's curves plot (else the whole motion), or the match the comparison view shows, written
//! as BVH trimmed to those frames with the same rig and the source's frame time
//! ([`crate::motion::export::trimmed_bvh`]: exact for BVH sources; an ASF/AMC source's fixed
//! bone axes are re-expressed as ZYX angles, the same rotations to rounding, and the status
//! line says so). The shell's dialog asks where.

use super::{DialogRequest, Explorer};
use crate::motion::export::trimmed_bvh;

impl Explorer {
    /// The frames the motion view would export: the selected motion, its selected frames or
    /// all of them.
    fn frames_to_export(&self) -> Option<(usize, (usize, usize))> {
        let motion = self.selected?;
        let info = self.library.as_ref()?.clips.info(motion)?;
        let frames = self.motion_panel.selection().unwrap_or((0, info.frames));
        (frames.0 < frames.1).then_some((motion, frames))
    }

    /// The match the comparison view shows, all its frames.
    fn match_to_export(&self) -> Option<(usize, (usize, usize))> {
        let motion = self.compare_with?;
        let info = self.library.as_ref()?.clips.info(motion)?;
        Some((motion, (0, info.frames)))
    }

    /// The File menu's BVH export items.
    pub(super) fn bvh_menu(&mut self, ui: &mut egui::Ui) {
        let frames = self.frames_to_export();
        let label = match frames {
            Some((_, (a, b))) => format!("Export frames {a}..{b} as BVH…"),
            None => "Export frames as BVH…".into(),
        };
        let hover = "The selected motion's frames selected on the plot (else all of them), \
                     as BVH with the same rig and frame time";
        if ui
            .add_enabled(frames.is_some(), egui::Button::new(label))
            .on_hover_text(hover)
            .clicked()
        {
            self.ask_bvh_export(frames);
        }
        let matched = self.match_to_export();
        if ui
            .add_enabled(
                matched.is_some(),
                egui::Button::new("Export the match as BVH…"),
            )
            .on_hover_text("The match the comparison view shows, as BVH")
            .clicked()
        {
            self.ask_bvh_export(matched);
        }
    }

    fn ask_bvh_export(&mut self, what: Option<(usize, (usize, usize))>) {
        self.rig.export = what;
        self.dialog = Some(DialogRequest::ExportBvh);
    }

    /// What the BVH export writes, for the status line: "frames A..B of NAME", and a note when
    /// the rig's fixed axes were re-expressed.
    pub fn bvh_export_what(&self) -> String {
        let Some((motion, (a, b))) = self.rig.export else {
            return "no frames".into();
        };
        let Some(library) = &self.library else {
            return "no frames".into();
        };
        let name = library.clips.info(motion).map_or("", |c| c.name.as_str());
        let exact = library
            .clips
            .clip(motion)
            .is_none_or(|c| crate::motion::export::exact_for(&c.motion.skeleton));
        let note = if exact {
            ""
        } else {
            " (its ASF axes re-expressed as ZYX angles: the same rotations to rounding)"
        };
        format!("frames {a}..{b} of {name}{note}")
    }

    /// The BVH text of the frames asked for (the dialog writes it), or why there is none.
    pub fn bvh_export_text(&self) -> Result<String, String> {
        let (motion, (a, b)) = self
            .rig
            .export
            .ok_or_else(|| "No frames to export.".to_string())?;
        let library = self
            .library
            .as_ref()
            .ok_or_else(|| "No library.".to_string())?;
        let name = library
            .clips
            .info(motion)
            .map(|c| c.name.clone())
            .unwrap_or_default();
        let clip = match library.clips.get(motion) {
            Some(Ok(clip)) => clip,
            Some(Err(e)) => return Err(format!("Cannot export {name}: {e}")),
            None => return Err("The motion to export is no longer in the library.".into()),
        };
        trimmed_bvh(&clip.motion, a..b)
            .map_err(|e| format!("Cannot export frames {a}..{b} of {name} as BVH: {e}"))
    }
}
