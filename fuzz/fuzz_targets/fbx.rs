//! FBX bytes (binary or ASCII) through ufbx, the skeleton, the sampling of every stack and the
//! whole clip (mapping, forward kinematics, curves).
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocurve::library::{Clip, LoadOptions};
use mocurve::motion::{ReadOptions, parse_binary_motions};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let options = ReadOptions::default();
    if let Ok(motions) = parse_binary_motions(Path::new("fuzz.fbx"), data, &options) {
        for motion in motions {
            let _ = Clip::from_motion(motion, &LoadOptions::default());
        }
    }
});
