//! Generators, for the demo library, tests and benchmarks: procedural clips (a pose function of
//! time per action, written as BVH) and variants of real curves (cropped, time-warped, mixed,
//! noised). Seeded through [`crate::rng`], so the same seed gives the same output everywhere.
//! Uses `motion` and `curve`; nothing below it uses this module.

pub mod pose;
pub mod procedural;
pub mod variants;

pub use pose::Variation;
pub use procedural::{
    ACTIONS, DEMO_SEED, FPS, STYLES, SynthClip, demo_library, joint_names, labels_csv, motion_bvh,
};
