//! The search engine (SPEC §3–8): cDTW, lower bounds, the per-motion index and the scan of
//! whole motions; the subsequence search over every window of long takes.
//! It knows nothing of any user interface.

pub mod bounds;
pub mod dtw;
pub mod index;
pub mod motions;
pub mod params;
pub mod scan;
pub mod subseq;
mod workers;

pub use index::{MotionFeatures, SearchIndex};
pub use motions::{MotionSource, Motions};
pub use params::{BoundMode, CostMode, IndexParams, SearchError};
pub use scan::{
    Match, NoSink, QueryKind, ScanOptions, ScanResult, ScanSink, ScanStats, Stage, scan,
    visited_bounds,
};
