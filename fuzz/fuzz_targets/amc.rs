//! AMC text against a fixed ASF skeleton (the tiny rig of tests/data/bad/amcvalues.asf).
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocurve::motion::parse_acclaim_text;
use std::path::Path;

const ASF: &str = include_str!("../../tests/data/bad/amcvalues.asf");

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = parse_acclaim_text(
        Path::new("fuzz.asf"),
        ASF,
        Path::new("fuzz_01.amc"),
        text,
        120.0,
    );
});
