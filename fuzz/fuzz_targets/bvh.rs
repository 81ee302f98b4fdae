//! BVH text: parse, then the whole clip (mapping, forward kinematics, curves).
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocurve::library::{Clip, LoadOptions};
use mocurve::motion::parse_bvh_text;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(motion) = parse_bvh_text(Path::new("fuzz.bvh"), text) {
        let _ = Clip::from_motion(motion, &LoadOptions::default());
    }
});
