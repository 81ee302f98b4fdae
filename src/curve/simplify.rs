//! Curve simplification (SPEC §6, paper §5): Lowe's method with vertical distance for curves,
//! and the modified Lowe for upper and lower envelopes. Iterative (an explicit stack), so long
//! curves cannot overflow the call stack. Like geo's `simplify_idx`, they return the kept
//! indices, so a viewer can map simplified points back to frames.

/// A simplified curve: the kept sample indices (sorted, first and last included) and the
/// largest vertical distance from the original samples to the simplified polyline.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Simplified {
    pub indices: Vec<usize>,
    pub max_error: f64,
}

impl Simplified {
    /// The kept points' values.
    pub fn values(&self, curve: &[f64]) -> Vec<f64> {
        self.indices
            .iter()
            .map(|&i| curve.get(i).copied().unwrap_or(0.0))
            .collect()
    }

    /// P1 for this curve (SPEC §6): kept points / original points x 100.
    pub fn p1_percent(&self, original_len: usize) -> f64 {
        if original_len == 0 {
            return 0.0;
        }
        100.0 * self.indices.len() as f64 / original_len as f64
    }
}

/// The value at `t` of the chord from (a, pa) to (b, pb).
fn chord(a: usize, pa: f64, b: usize, pb: f64, t: usize) -> f64 {
    if b == a {
        return pa;
    }
    pa + (pb - pa) * (t - a) as f64 / (b - a) as f64
}

/// Splits intervals with `choose`, which returns the index to keep inside (a, b) or None.
fn split(n: usize, mut choose: impl FnMut(usize, usize) -> Option<usize>) -> Vec<usize> {
    match n {
        0 => return Vec::new(),
        1 => return vec![0],
        _ => {}
    }
    let mut kept = vec![0, n - 1];
    let mut stack = vec![(0, n - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        if let Some(k) = choose(a, b) {
            kept.push(k);
            stack.push((a, k));
            stack.push((k, b));
        }
    }
    kept.sort_unstable();
    kept
}

/// The largest |p_i - polyline(i)| over all samples.
pub fn max_vertical_error(curve: &[f64], indices: &[usize]) -> f64 {
    segment_errors(curve, indices)
        .into_iter()
        .fold(0.0, f64::max)
}

/// Per segment of the simplified polyline (between consecutive kept indices), the largest
/// |p_i - polyline(i)| over the samples it spans: e_s of SPEC §7's form (b). Both the curve and
/// the polyline are linear between samples, so this is the largest distance on the segment.
pub fn segment_errors(curve: &[f64], indices: &[usize]) -> Vec<f64> {
    indices
        .windows(2)
        .map(|pair| {
            let (a, b) = (pair[0], pair[1]);
            let (pa, pb) = (curve[a], curve[b]);
            curve
                .get(a..=b)
                .unwrap_or(&[])
                .iter()
                .enumerate()
                .map(|(offset, &p)| (p - chord(a, pa, b, pb, a + offset)).abs())
                .fold(0.0, f64::max)
        })
        .collect()
}

/// Lowe simplification (SPEC §6.1): in each interval keep the point farthest from the chord by
/// vertical distance while that distance is at least `sigma`.
///
/// ```
/// use mocurve::curve::simplify::lowe;
/// let s = lowe(&[0.0, 1.0, 0.0, 10.0, 0.0], 2.0);
/// assert_eq!(s.indices, vec![0, 2, 3, 4]);
/// assert!(s.max_error < 2.0);
/// ```
#[allow(
    clippy::needless_range_loop,
    reason = "t is a time as well as an index"
)]
pub fn lowe(curve: &[f64], sigma: f64) -> Simplified {
    let indices = split(curve.len(), |a, b| {
        let (pa, pb) = (curve[a], curve[b]);
        let mut best = (0.0, None);
        for t in a + 1..b {
            let d = (curve[t] - chord(a, pa, b, pb, t)).abs();
            if d > best.0 {
                best = (d, Some(t));
            }
        }
        if best.0 >= sigma { best.1 } else { None }
    });
    let max_error = max_vertical_error(curve, &indices);
    Simplified { indices, max_error }
}

/// Modified Lowe for an upper envelope (SPEC §6.2): the result never passes below `upper` at a
/// sample and stays less than `sigma` above it.
#[allow(
    clippy::needless_range_loop,
    reason = "t is a time as well as an index"
)]
pub fn lowe_upper(upper: &[f64], sigma: f64) -> Simplified {
    let indices = split(upper.len(), |a, b| {
        let (pa, pb) = (upper[a], upper[b]);
        let (mut max, mut argmax) = (0.0, None);
        let (mut min, mut argmin) = (f64::INFINITY, None);
        for t in a + 1..b {
            let d = upper[t] - chord(a, pa, b, pb, t);
            if d > max {
                max = d;
                argmax = Some(t);
            }
            if d < min {
                min = d;
                argmin = Some(t);
            }
        }
        if argmax.is_some() {
            argmax
        } else if min <= -sigma {
            argmin
        } else {
            None
        }
    });
    let max_error = max_vertical_error(upper, &indices);
    Simplified { indices, max_error }
}

/// Modified Lowe for a lower envelope: the mirror image of [`lowe_upper`].
pub fn lowe_lower(lower: &[f64], sigma: f64) -> Simplified {
    let mirrored: Vec<f64> = lower.iter().map(|v| -v).collect();
    lowe_upper(&mirrored, sigma)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_straight_line_keeps_its_ends_and_a_spike_is_kept() {
        let line: Vec<f64> = (0..100).map(|i| 2.0 * i as f64).collect();
        assert_eq!(lowe(&line, 0.5).indices, vec![0, 99]);
        let mut spike = vec![0.0; 50];
        spike[20] = 30.0;
        let s = lowe(&spike, 5.0);
        assert!(s.indices.contains(&20));
        assert_eq!(lowe(&[], 1.0).indices, Vec::<usize>::new());
        assert_eq!(lowe(&[4.0], 1.0).indices, vec![0]);
    }

    #[test]
    #[allow(
        clippy::needless_range_loop,
        reason = "t is a time as well as an index"
    )]
    fn the_upper_simplification_stays_above_and_within_sigma() {
        let u: Vec<f64> = (0..300)
            .map(|i| 40.0 * (i as f64 * 0.05).sin() + 5.0 * (i as f64 * 0.7).cos())
            .collect();
        for sigma in [0.5, 2.0, 10.0] {
            let s = lowe_upper(&u, sigma);
            let values = s.values(&u);
            for w in s.indices.windows(2).zip(values.windows(2)) {
                let ((a, b), (pa, pb)) = ((w.0[0], w.0[1]), (w.1[0], w.1[1]));
                for t in a..=b {
                    let c = chord(a, pa, b, pb, t);
                    assert!(c >= u[t] - 1e-9 && c < u[t] + sigma, "sigma {sigma} t {t}");
                }
            }
        }
    }
}
