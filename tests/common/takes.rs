//! A folder of long takes made of real clips, for the takes view's tests: bandai1 clips of
//! one rig written one after the other as BVH takes, with the `segments.csv` that labels each
//! clip's frames, and a query clip copied beside them.

use mocurve::library::{Clip, Library, LoadOptions};
use mocurve::motion::{Motion, MotionFormat};
use std::path::Path;

/// bandai1, parsed (None when the data is absent).
pub fn bandai() -> Option<Library> {
    let dir = super::mocap_dir()?.join("bandai1");
    Some(Library::load(&dir, &LoadOptions::default(), &|_| {}))
}

/// The clip of `library` named `name`.
pub fn clip<'a>(library: &'a Library, name: &str) -> &'a Clip {
    library
        .clips
        .iter()
        .find(|c| c.file_name() == name)
        .unwrap_or_else(|| panic!("no clip {name}"))
}

/// Writes each `(file name, clips)` of `takes` into `dir` as one BVH take (the clips' frames
/// in turn, on the first clip's skeleton) and a `segments.csv` with a row per clip.
pub fn write_takes(dir: &Path, takes: &[(&str, Vec<&Clip>)]) {
    let mut csv = String::from("file,start_frame,end_frame,label\n");
    for (name, clips) in takes {
        let rig = &clips[0].motion;
        let joints = |m: &Motion| -> Vec<(String, usize)> {
            let s = &m.skeleton;
            s.joints
                .iter()
                .map(|j| (j.name.clone(), j.channels.len()))
                .collect()
        };
        let mut frames = Vec::new();
        let mut at = 0;
        for c in clips {
            assert_eq!(
                joints(&c.motion),
                joints(rig),
                "{} is of another rig",
                c.file_name()
            );
            frames.extend_from_slice(c.motion.values());
            let n = c.motion.frame_count();
            let label = c.label.clone().unwrap_or_default();
            csv.push_str(&format!("{name},{at},{},{label}\n", at + n));
            at += n;
        }
        let path = dir.join(name);
        let skeleton = rig.skeleton.clone();
        let motion = Motion::new(
            path.clone(),
            MotionFormat::Bvh,
            skeleton,
            rig.frame_time_secs,
            frames,
        );
        std::fs::write(&path, motion.to_bvh()).unwrap();
    }
    std::fs::write(dir.join("segments.csv"), csv).unwrap();
}
