//! LB_Keogh envelopes (SPEC §4): U_i = max(p_{i-r} .. p_{i+r}), L_i = min(..), the window
//! clipped to [0, m-1], in linear time with monotonic deques (streaming min/max).

use std::collections::VecDeque;

/// The upper and lower envelope of a curve for one radius. U_i >= p_i >= L_i.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Envelope {
    pub radius: usize,
    pub upper: Vec<f64>,
    pub lower: Vec<f64>,
}

impl Envelope {
    /// The envelope of `curve` for radius `r`, in O(m) whatever r.
    ///
    /// ```
    /// use mocurve::curve::envelope::Envelope;
    /// let e = Envelope::new(&[0.0, 3.0, 1.0, 2.0], 1);
    /// assert_eq!(e.upper, vec![3.0, 3.0, 3.0, 2.0]);
    /// assert_eq!(e.lower, vec![0.0, 0.0, 1.0, 1.0]);
    /// ```
    pub fn new(curve: &[f64], radius: usize) -> Self {
        let mut envelope = Self::default();
        envelope.rebuild(curve, radius);
        envelope
    }

    /// Recomputes in place, reusing the buffers: by blocks (van Herk / Gil-Werman, a few
    /// branch-free passes) unless a value is NaN, where the deques keep their ordering rules.
    pub fn rebuild(&mut self, curve: &[f64], radius: usize) {
        self.radius = radius;
        self.upper.clear();
        self.lower.clear();
        if curve.iter().any(|v| v.is_nan()) {
            self.rebuild_by_deques(curve, radius);
            return;
        }
        let larger = |a: f64, b: f64| if a >= b { a } else { b };
        let smaller = |a: f64, b: f64| if a <= b { a } else { b };
        by_blocks(curve, radius, f64::NEG_INFINITY, larger, &mut self.upper);
        by_blocks(curve, radius, f64::INFINITY, smaller, &mut self.lower);
    }

    /// [`Envelope::rebuild`] with monotonic deques (streaming min/max).
    fn rebuild_by_deques(&mut self, curve: &[f64], radius: usize) {
        let m = curve.len();
        self.upper.reserve(m);
        self.lower.reserve(m);
        let mut maxq: VecDeque<usize> = VecDeque::with_capacity(2 * radius + 2);
        let mut minq: VecDeque<usize> = VecDeque::with_capacity(2 * radius + 2);
        let value = |i: usize| curve.get(i).copied().unwrap_or(0.0);
        // Index `next` enters the window; output i once i + r has entered (or the curve ended).
        let mut next = 0usize;
        for i in 0..m {
            let last = (i + radius).min(m - 1);
            while next <= last {
                let v = value(next);
                while maxq.back().is_some_and(|&b| value(b) <= v) {
                    maxq.pop_back();
                }
                maxq.push_back(next);
                while minq.back().is_some_and(|&b| value(b) >= v) {
                    minq.pop_back();
                }
                minq.push_back(next);
                next += 1;
            }
            let first = i.saturating_sub(radius);
            while maxq.front().is_some_and(|&f| f < first) {
                maxq.pop_front();
            }
            while minq.front().is_some_and(|&f| f < first) {
                minq.pop_front();
            }
            self.upper.push(maxq.front().map_or(0.0, |&f| value(f)));
            self.lower.push(minq.front().map_or(0.0, |&f| value(f)));
        }
    }

    pub fn len(&self) -> usize {
        self.upper.len()
    }

    pub fn is_empty(&self) -> bool {
        self.upper.is_empty()
    }
}

/// The best (by `better`) of every window [i - r, i + r] of `curve` (clipped), into `out`: the
/// curve padded with `pad` by r on both sides, cut into blocks of 2r + 1, the running best from
/// each block's start and from its end; a window spans at most two blocks.
fn by_blocks(
    curve: &[f64],
    radius: usize,
    pad: f64,
    better: impl Fn(f64, f64) -> f64 + Copy,
    out: &mut Vec<f64>,
) {
    let m = curve.len();
    if m == 0 {
        return;
    }
    let r = radius.min(m);
    let w = 2 * r + 1;
    let padded: Vec<f64> = std::iter::repeat_n(pad, r)
        .chain(curve.iter().copied())
        .chain(std::iter::repeat_n(pad, r))
        .collect();
    let mut from_start = padded.clone();
    for block in from_start.chunks_mut(w) {
        for j in 1..block.len() {
            block[j] = better(block[j - 1], block[j]);
        }
    }
    let mut from_end = padded;
    for block in from_end.chunks_mut(w) {
        for j in (0..block.len() - 1).rev() {
            block[j] = better(block[j + 1], block[j]);
        }
    }
    out.extend(
        from_end[..m]
            .iter()
            .zip(&from_start[w - 1..])
            .map(|(&a, &b)| better(a, b)),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_definition_for_every_radius() {
        let curve: Vec<f64> = (0..40)
            .map(|i| ((i * 37 % 17) as f64).sin() * 10.0)
            .collect();
        for r in [0, 1, 2, 5, 39, 100] {
            let e = Envelope::new(&curve, r);
            for i in 0..curve.len() {
                let lo = i.saturating_sub(r);
                let hi = (i + r).min(curve.len() - 1);
                let window = &curve[lo..=hi];
                let max = window.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                let min = window.iter().cloned().fold(f64::INFINITY, f64::min);
                assert_eq!(e.upper[i], max, "r={r} i={i}");
                assert_eq!(e.lower[i], min, "r={r} i={i}");
            }
        }
        assert!(Envelope::new(&[], 3).is_empty());
    }

    #[test]
    fn the_blocks_and_the_deques_agree() {
        let mut state = 7u64;
        for m in [1, 2, 3, 17, 128, 301] {
            let curve: Vec<f64> = (0..m)
                .map(|_| {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    // Ties on purpose: few distinct values.
                    ((state >> 33) % 23) as f64 - 5.0
                })
                .collect();
            for r in [0, 1, 4, 25, m, 3 * m] {
                let blocks = Envelope::new(&curve, r);
                let mut deques = Envelope::default();
                deques.rebuild_by_deques(&curve, r);
                assert_eq!(blocks.upper, deques.upper, "m={m} r={r}");
                assert_eq!(blocks.lower, deques.lower, "m={m} r={r}");
            }
        }
        let with_nan = Envelope::new(&[1.0, f64::NAN, 3.0], 1);
        assert_eq!(with_nan.len(), 3);
    }
}
