//! The demo library embedded in the binary: the committed output of `mocurve synth assets/demo`
//! (see [`crate::synth`]).

use super::{Library, LoadOptions, parse_labels};
use std::path::PathBuf;

mod files {
    include!(concat!(env!("OUT_DIR"), "/demo.rs"));
}

pub use files::{FILES, LABELS};

/// The name the demo library goes by in the explorer (its clips' paths start with it).
pub const NAME: &str = "demo";

/// Loads the embedded demo library.
pub fn library() -> Library {
    library_with(&LoadOptions::default())
}

/// Loads the embedded demo library with `options` (a user mapping, say).
pub fn library_with(options: &LoadOptions) -> Library {
    let sources: Vec<(PathBuf, &str)> = FILES
        .iter()
        .map(|(name, text)| (PathBuf::from(NAME).join(name), *text))
        .collect();
    Library::from_texts(&sources, &parse_labels(LABELS), options)
}
