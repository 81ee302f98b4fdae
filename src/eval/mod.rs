//! Measurements anyone can rerun: the paper's experiments (`experiment`), retrieval quality
//! (`evaluate`), and the charts and reports they write. Engine code: no egui.

pub mod chart;
pub mod evaluate;
pub mod experiment;
pub mod report;
pub mod scale;
