//! glTF bytes (a GLB, or glTF JSON with data URIs; a file URI names nothing there) through the
//! document, the accessors, the sampling of every animation and the whole clip.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocurve::library::{Clip, LoadOptions};
use mocurve::motion::{ReadOptions, parse_binary_motions};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let options = ReadOptions::default();
    let path = Path::new("/nonexistent-mocurve-fuzz/fuzz.glb");
    if let Ok(motions) = parse_binary_motions(path, data, &options) {
        for motion in motions {
            let _ = Clip::from_motion(motion, &LoadOptions::default());
        }
    }
});
