//! mocurve: find human motion-capture clips by similarity.
//!
//! Data flows file -> [`motion::Motion`] -> [`curve::BoneAngleCurves`] -> (search index, scan,
//! matches). The engine (motion, curve, search) knows nothing of any user interface.

#[cfg(feature = "gui")]
pub mod app;
pub mod cache;
pub mod cli;
pub mod curve;
pub mod demo;
pub mod eval;
pub mod motion;
pub mod search;
