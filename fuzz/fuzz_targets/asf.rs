//! ASF text with a fixed one-frame AMC: the skeleton parser and the rig it builds.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocurve::library::{Clip, LoadOptions};
use mocurve::motion::parse_acclaim_text;
use std::path::Path;

const AMC: &str = ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\n";

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let asf = Path::new("fuzz.asf");
    if let Ok(motion) = parse_acclaim_text(asf, text, Path::new("fuzz_01.amc"), AMC, 120.0) {
        let _ = Clip::from_motion(motion, &LoadOptions::default());
    }
});
