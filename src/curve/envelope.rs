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
        if radius == 0 {
            self.upper.extend_from_slice(curve);
            self.lower.extend_from_slice(curve);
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

    /// The envelope of the same curve for `radius`, from this one in one branch-free pass,
    /// equal to [`Envelope::new`] for it when `radius` is in [R, 3R + 1] (R this radius) and the
    /// curve has no NaN; None when `radius` is outside that range or this envelope holds a NaN
    /// (an envelope built from a curve with NaN need not, so the curve's own check is the
    /// caller's: every curve the search builds is finite). The window [i - T, i + T] is the union of the windows of
    /// radius R centred at i - d, i and i + d (d = T - R; they leave no gap while d <= 2R + 1),
    /// a centre clipped to the curve covering no more than the clipped window: so the widest of
    /// the three is the widened envelope. Chains of radii 0, 1, 3, 7, ... (the time-aware
    /// bound's levels) cost a few loads per sample instead of a new envelope each.
    pub fn widened(&self, radius: usize) -> Option<Self> {
        let r = self.radius;
        let m = self.upper.len();
        if radius < r || radius > r.saturating_mul(3).saturating_add(1) || self.lower.len() != m {
            return None;
        }
        // A fold rather than `any`: it vectorises (this runs once per level of every query).
        let nan = |v: &[f64]| v.iter().fold(false, |seen, x| seen | x.is_nan());
        if nan(&self.upper) || nan(&self.lower) {
            return None;
        }
        Some(Self {
            radius,
            upper: widen::<true>(&self.upper, radius - r),
            lower: widen::<false>(&self.lower, radius - r),
        })
    }

    pub fn len(&self) -> usize {
        self.upper.len()
    }

    pub fn is_empty(&self) -> bool {
        self.upper.is_empty()
    }
}

/// out[i] = the best of v[i - d], v[i], v[i + d] (the largest when `LARGER`, else the
/// smallest), the outer indices clipped to the curve.
fn widen<const LARGER: bool>(v: &[f64], d: usize) -> Vec<f64> {
    let mut out = vec![0.0; v.len()];
    widen_into::<f64, LARGER>(v, d, &mut out);
    out
}

/// [`widen`] into `out` (as long as `v`; a shorter `out` takes the first values), without
/// allocating: the time-aware bound's levels are widened seven at a time into one buffer per
/// query curve (in f64, or in f32 steps). Compiled for the wider vector units too.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl+avx2+avx", "x86_64+avx2+avx"))]
pub fn widen_into<T: Copy + PartialOrd, const LARGER: bool>(v: &[T], d: usize, out: &mut [T]) {
    let better = |a: T, b: T| {
        if LARGER {
            if a >= b { a } else { b }
        } else if a <= b {
            a
        } else {
            b
        }
    };
    let m = v.len().min(out.len());
    let (v, out) = (&v[..m], &mut out[..m]);
    let at = |i: usize| {
        better(
            better(v[i.saturating_sub(d)], v[i]),
            v[i.saturating_add(d).min(m - 1)],
        )
    };
    if d.saturating_mul(2) >= m {
        for (i, o) in out.iter_mut().enumerate() {
            *o = at(i);
        }
        return;
    }
    for (i, o) in out[..d].iter_mut().enumerate() {
        *o = at(i);
    }
    for (((o, &l), &c), &r) in out[d..m - d]
        .iter_mut()
        .zip(v)
        .zip(&v[d..])
        .zip(&v[2 * d..])
    {
        *o = better(better(l, c), r);
    }
    for (i, o) in out.iter_mut().enumerate().skip(m - d) {
        *o = at(i);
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
    use crate::rng::SplitMix64;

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

    /// A random curve of `m` samples among `distinct` values: ties on purpose.
    fn few_values(rng: &mut SplitMix64, m: usize, distinct: usize) -> Vec<f64> {
        (0..m).map(|_| rng.below(distinct) as f64 - 5.0).collect()
    }

    #[test]
    fn the_blocks_and_the_deques_agree() {
        let mut rng = SplitMix64::new(7);
        for m in [1, 2, 3, 17, 128, 301] {
            let curve = few_values(&mut rng, m, 23);
            for r in [0, 1, 4, 25, m, 3 * m] {
                let blocks = Envelope::new(&curve, r);
                let mut deques = Envelope::default();
                deques.rebuild_by_deques(&curve, r);
                assert_eq!(blocks.upper, deques.upper, "m={m} r={r}");
                assert_eq!(blocks.lower, deques.lower, "m={m} r={r}");
            }
        }
        let with_nan = Envelope::new(&[1.0, f64::NAN, 3.0], 1);
        assert_eq!(with_nan.widened(2), None);
        assert_eq!(with_nan.len(), 3);
    }

    #[test]
    fn a_widened_envelope_equals_a_new_one_for_every_radius_it_reaches() {
        let mut rng = SplitMix64::new(11);
        for m in [1, 2, 3, 9, 64, 257] {
            let curve = few_values(&mut rng, m, 19);
            for r in [0, 1, 2, 5, 20, m] {
                let e = Envelope::new(&curve, r);
                for to in r..=3 * r + 1 {
                    assert_eq!(
                        e.widened(to),
                        Some(Envelope::new(&curve, to)),
                        "m={m} {r}->{to}"
                    );
                }
                assert_eq!(e.widened(3 * r + 2), None);
                if r > 0 {
                    assert_eq!(e.widened(r - 1), None);
                }
            }
        }
    }
}
