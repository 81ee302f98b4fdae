//! mocurve: find human motion-capture clips by similarity.
//!
//! Data flows one way, and every module imports only from those before it in this list
//! (`scripts/check_imports.sh` holds the order):
//!
//! `rng` → [`motion`] (files, skeletons, kinematics, mapping) → [`curve`] (bone angles,
//! envelopes, simplification) → [`synth`] (generators) → [`search`] (cDTW, bounds, index, scan)
//! → [`library`] (clips, folders, labels, the feature index) → [`eval`] (experiments,
//! evaluation) → [`cli`] → `app` (the explorer, feature `gui`).

#[cfg(feature = "gui")]
pub mod app;
pub mod cli;
pub mod curve;
pub mod eval;
pub mod library;
pub mod motion;
pub mod rng;
pub mod search;
pub mod synth;
