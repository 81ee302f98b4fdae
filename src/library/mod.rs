//! Libraries of clips: a motion file becomes a [`Clip`] (mapping and curves), a folder a
//! [`Library`] (loaded in parallel, failures listed, `labels.csv` read), the embedded demo
//! library, and the persistent feature index that stores search features per folder. Sits
//! above `motion`, `curve` and `search`; knows nothing of experiments or user interfaces.

pub mod cache;
pub mod clip;
pub mod demo;
pub mod folder;
pub mod labels;
pub mod multi;
pub mod takes;

pub use clip::{Clip, LoadOptions, load_clip, load_clips};
pub use folder::{Library, LoadFailure, LoadProgress, motion_files, no_motion_files};
pub use labels::{label_of, parse_labels, read_labels};
