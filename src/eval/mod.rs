//! Measurements anyone can rerun: the paper's experiments (`experiment`), retrieval quality
//! (`evaluate`), the experiment sets (`dataset`), the large-library benchmark (`scale`), and the
//! charts and reports they write. Above the library layer; no egui.

pub mod chart;
pub mod dataset;
pub mod evaluate;
pub mod experiment;
pub mod report;
pub mod rotate;
pub mod scale;
pub mod scale_save;
pub mod takes;
