//! A first-pass table that comes with its index (read from an index file) rather than being
//! built: the count of builds, and the table's curves in steps derived from the curves.

use super::first_pass::{FirstPass, Steps};
use crate::search::index::MotionFeatures;
use rayon::prelude::*;

/// First-pass tables built by [`FirstPass::new`] in this process (a saved index brings its own,
/// so a query against it builds none; tests count them).
static BUILDS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// How many first-pass tables this process has built.
pub fn first_pass_builds() -> usize {
    BUILDS.load(std::sync::atomic::Ordering::Relaxed)
}

/// Counts one build ([`FirstPass::new`] calls it).
pub(super) fn count_build() {
    BUILDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
}

impl FirstPass {
    /// Fills [`FirstPass::values`] from the motions' curves as [`FirstPass::new`] does, for a
    /// table read from an index file (which stores no copy of the curves in steps: they are
    /// derived in one pass, and the rest of the table is not rebuilt).
    pub fn derive_values(&mut self, motions: &[MotionFeatures]) {
        let (curves, length) = (self.curves, self.length);
        self.values = vec![0; motions.len() * curves * length];
        if self.step == 0.0 {
            return;
        }
        let steps = Steps {
            origin: self.origin,
            per_step: 1.0 / self.step,
        };
        let rows = self.values.par_chunks_mut(curves.max(1) * length.max(1));
        rows.zip(motions).for_each(|(row, motion)| {
            for (k, curve) in motion.curves.iter().enumerate().take(curves) {
                if curve.values.len() != length {
                    continue;
                }
                if let Some(out) = row.get_mut(k * length..(k + 1) * length) {
                    for (o, &x) in out.iter_mut().zip(&curve.values) {
                        *o = steps.of(x, false);
                    }
                }
            }
        });
    }
}
