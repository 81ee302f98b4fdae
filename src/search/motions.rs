//! The motions of a [`super::SearchIndex`]: held in memory, or read on demand from a source
//! (an index file's column blocks) the first time a scan asks for one, and kept from then on.

use super::index::MotionFeatures;
use std::sync::{Arc, OnceLock};

/// Reads one motion's features on demand.
pub trait MotionSource: Send + Sync + std::fmt::Debug {
    /// The features of motion `c`, or None when they cannot be read (the source keeps why).
    fn load(&self, c: usize) -> Option<MotionFeatures>;
    /// Why a load failed, the first time one did (None: none has).
    fn error(&self) -> Option<String>;
}

/// Every motion of an index, in memory or read on demand.
#[derive(Debug, Clone)]
pub struct Motions(Store);

#[derive(Debug, Clone)]
enum Store {
    Owned(Vec<MotionFeatures>),
    OnDemand {
        cells: Vec<OnceLock<MotionFeatures>>,
        source: Arc<dyn MotionSource>,
    },
}

/// What indexing answers for a motion that is not there (out of range, or unreadable: the
/// source says why): no curves, which bounds and matches nothing.
static NONE: MotionFeatures = MotionFeatures { curves: Vec::new() };

impl Default for Motions {
    fn default() -> Self {
        Self(Store::Owned(Vec::new()))
    }
}

impl From<Vec<MotionFeatures>> for Motions {
    fn from(motions: Vec<MotionFeatures>) -> Self {
        Self(Store::Owned(motions))
    }
}

impl Motions {
    /// `len` motions read from `source` when first asked for.
    pub fn on_demand(len: usize, source: Arc<dyn MotionSource>) -> Self {
        Self(Store::OnDemand {
            cells: (0..len).map(|_| OnceLock::new()).collect(),
            source,
        })
    }

    /// Motion `c` (read now if it is read on demand and was not yet); None when out of range
    /// or unreadable ([`Motions::load_error`] says why).
    pub fn get(&self, c: usize) -> Option<&MotionFeatures> {
        match &self.0 {
            Store::Owned(v) => v.get(c),
            Store::OnDemand { cells, source } => {
                let cell = cells.get(c)?;
                if let Some(m) = cell.get() {
                    return Some(m);
                }
                let m = source.load(c)?;
                Some(cell.get_or_init(|| m))
            }
        }
    }

    pub fn len(&self) -> usize {
        match &self.0 {
            Store::Owned(v) => v.len(),
            Store::OnDemand { cells, .. } => cells.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Which motion `query` is, when it is one of these (the same object, not an equal copy)
    /// and already in memory; `first` is tried before the rest (a scan's excluded motions:
    /// a motion searched against the others). Reads none on demand.
    pub fn position_of(&self, query: &MotionFeatures, first: &[usize]) -> Option<usize> {
        let held = |c: usize| match &self.0 {
            Store::Owned(v) => v.get(c),
            Store::OnDemand { cells, .. } => cells.get(c).and_then(OnceLock::get),
        };
        let is = |c: &usize| held(*c).is_some_and(|m| std::ptr::eq(m, query));
        first
            .iter()
            .copied()
            .find(is)
            .or_else(|| (0..self.len()).find(is))
    }

    /// Motions held in memory (capacity for owned ones, those read so far for the others).
    pub fn capacity(&self) -> usize {
        match &self.0 {
            Store::Owned(v) => v.capacity(),
            Store::OnDemand { cells, .. } => cells.iter().filter(|c| c.get().is_some()).count(),
        }
    }

    /// The motions as a slice when they are in memory.
    pub fn as_slice(&self) -> Option<&[MotionFeatures]> {
        match &self.0 {
            Store::Owned(v) => Some(v),
            Store::OnDemand { .. } => None,
        }
    }

    /// Whether the motions are read on demand.
    pub fn is_on_demand(&self) -> bool {
        matches!(self.0, Store::OnDemand { .. })
    }

    /// Why a motion could not be read, the first time one could not (None for owned motions).
    pub fn load_error(&self) -> Option<String> {
        match &self.0 {
            Store::Owned(_) => None,
            Store::OnDemand { source, .. } => source.error(),
        }
    }

    /// Every readable motion in order.
    pub fn iter(&self) -> Iter<'_> {
        Iter {
            motions: self,
            next: 0,
        }
    }

    /// Copies of every readable motion.
    pub fn to_vec(&self) -> Vec<MotionFeatures> {
        self.iter().cloned().collect()
    }

    /// Every readable motion, owned.
    pub fn into_vec(self) -> Vec<MotionFeatures> {
        match self.0 {
            Store::Owned(v) => v,
            Store::OnDemand { cells, source } => cells
                .into_iter()
                .enumerate()
                .filter_map(|(c, cell)| cell.into_inner().or_else(|| source.load(c)))
                .collect(),
        }
    }
}

/// Equal when every motion is (read on demand where needed).
impl PartialEq for Motions {
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len() && (0..self.len()).all(|c| self.get(c) == other.get(c))
    }
}

impl std::ops::Index<usize> for Motions {
    type Output = MotionFeatures;

    /// Motion `c`, or a motion without curves when there is none (see [`Motions::get`]).
    fn index(&self, c: usize) -> &MotionFeatures {
        self.get(c).unwrap_or(&NONE)
    }
}

/// The readable motions in order.
pub struct Iter<'a> {
    motions: &'a Motions,
    next: usize,
}

impl<'a> Iterator for Iter<'a> {
    type Item = &'a MotionFeatures;

    fn next(&mut self) -> Option<&'a MotionFeatures> {
        while self.next < self.motions.len() {
            let c = self.next;
            self.next += 1;
            if let Some(m) = self.motions.get(c) {
                return Some(m);
            }
        }
        None
    }
}

impl<'a> IntoIterator for &'a Motions {
    type Item = &'a MotionFeatures;
    type IntoIter = Iter<'a>;

    fn into_iter(self) -> Iter<'a> {
        self.iter()
    }
}

impl IntoIterator for Motions {
    type Item = MotionFeatures;
    type IntoIter = std::vec::IntoIter<MotionFeatures>;

    fn into_iter(self) -> Self::IntoIter {
        self.into_vec().into_iter()
    }
}
