//! Polygon areas between polylines (SPEC §5, paper §3): S1 between two non-crossing polylines,
//! S2 of the self-intersecting polygon with the crossing points inserted, and the outlier area
//! of formula 4. Polylines share the time span [t_first, t_last]; their vertices may be any
//! subset of the sample times. Each area runs in O(n1 + n2) by merging the two vertex lists.

/// A polyline: vertex times (increasing) and values.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Polyline {
    pub t: Vec<f64>,
    pub p: Vec<f64>,
}

impl Polyline {
    /// The polyline through `values` at the given sample indices.
    pub fn from_indices(indices: &[usize], curve: &[f64]) -> Self {
        Self {
            t: indices.iter().map(|&i| i as f64).collect(),
            p: indices
                .iter()
                .map(|&i| curve.get(i).copied().unwrap_or(0.0))
                .collect(),
        }
    }

    /// The polyline through every sample of `curve`.
    pub fn from_samples(curve: &[f64]) -> Self {
        Self {
            t: (0..curve.len()).map(|i| i as f64).collect(),
            p: curve.to_vec(),
        }
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The value at time `x` (clamped to the span), by linear interpolation.
    pub fn value_at(&self, x: f64) -> f64 {
        let mut cursor = 0;
        self.value_from(&mut cursor, x)
    }

    /// The value at `x`, advancing `segment` monotonically (for merges).
    fn value_from(&self, segment: &mut usize, x: f64) -> f64 {
        let n = self.t.len();
        if n == 0 {
            return 0.0;
        }
        while *segment + 2 < n && self.t[*segment + 1] < x {
            *segment += 1;
        }
        if n == 1 {
            return self.p[0];
        }
        let (t0, t1) = (self.t[*segment], self.t[*segment + 1]);
        let (p0, p1) = (self.p[*segment], self.p[*segment + 1]);
        if t1 <= t0 {
            return p1;
        }
        let f = ((x - t0) / (t1 - t0)).clamp(0.0, 1.0);
        p0 + (p1 - p0) * f
    }
}

/// Calls `f(t, a(t), b(t))` at every vertex time of either polyline, in increasing order.
fn merge(a: &Polyline, b: &Polyline, mut f: impl FnMut(f64, f64, f64)) {
    let (mut i, mut j) = (0, 0);
    let (mut sa, mut sb) = (0, 0);
    while i < a.t.len() || j < b.t.len() {
        let ta = a.t.get(i).copied().unwrap_or(f64::INFINITY);
        let tb = b.t.get(j).copied().unwrap_or(f64::INFINITY);
        let x = ta.min(tb);
        if ta <= x {
            i += 1;
        }
        if tb <= x {
            j += 1;
        }
        f(x, a.value_from(&mut sa, x), b.value_from(&mut sb, x));
    }
}

/// Integral of |d| over a segment of width h where d runs linearly from d0 to d1; a sign change
/// splits it at the crossing point.
fn abs_area(d0: f64, d1: f64, h: f64) -> f64 {
    if d0 * d1 >= 0.0 {
        h * (d0.abs() + d1.abs()) / 2.0
    } else {
        h * (d0 * d0 + d1 * d1) / (2.0 * (d0.abs() + d1.abs()))
    }
}

/// Integral of max(d, 0) over such a segment.
fn positive_area(d0: f64, d1: f64, h: f64) -> f64 {
    if d0 >= 0.0 && d1 >= 0.0 {
        h * (d0 + d1) / 2.0
    } else if d0 <= 0.0 && d1 <= 0.0 {
        0.0
    } else {
        let (p0, p1) = (d0.max(0.0), d1.max(0.0));
        h * (p0 * p0 + p1 * p1) / (2.0 * (d0.abs() + d1.abs()))
    }
}

/// S1(U, L): the area between two polylines that do not cross, the integral of U - L.
pub fn s1(upper: &Polyline, lower: &Polyline) -> f64 {
    let mut area = 0.0;
    let mut last: Option<(f64, f64)> = None;
    merge(upper, lower, |t, u, l| {
        let d = u - l;
        if let Some((t0, d0)) = last {
            area += (t - t0) * (d0 + d) / 2.0;
        }
        last = Some((t, d));
    });
    area
}

/// S2(U, V): the area of the self-intersecting polygon between two polylines, the integral of
/// |U - V| with their crossing points inserted as vertices.
pub fn s2(a: &Polyline, b: &Polyline) -> f64 {
    let mut area = 0.0;
    let mut last: Option<(f64, f64)> = None;
    merge(a, b, |t, x, y| {
        let d = x - y;
        if let Some((t0, d0)) = last {
            area += abs_area(d0, d, t - t0);
        }
        last = Some((t, d));
    });
    area
}

/// The outlier area of curve C against the envelope (U, L), paper formula 4:
/// S(C, U, L) = (S2(U, C) + S2(C, L) - S1(U, L)) / 2, the integral of
/// max(C - U, 0) + max(L - C, 0).
///
/// ```
/// use mocurve::curve::geometry::{Polyline, outlier_area};
/// let u = Polyline::from_samples(&[1.0, 1.0, 1.0]);
/// let l = Polyline::from_samples(&[0.0, 0.0, 0.0]);
/// let c = Polyline::from_samples(&[3.0, 1.0, 0.5]);
/// // C - U runs 2 -> 0 over [0, 1]: a triangle of area 1.
/// assert!((outlier_area(&c, &u, &l) - 1.0).abs() < 1e-12);
/// ```
pub fn outlier_area(curve: &Polyline, upper: &Polyline, lower: &Polyline) -> f64 {
    ((s2(upper, curve) + s2(curve, lower) - s1(upper, lower)) / 2.0).max(0.0)
}

/// The outlier area ∫ max(V - U, 0) + max(L - V, 0) of V, the polyline through every sample of
/// `values` (times 0, 1, ...), against polylines U and L whose vertices are at sample times (as
/// simplified envelopes' are): one walk over the unit intervals, crossings integrated exactly.
/// O(m + |U| + |L|), no allocation (SPEC §7 form (a)).
pub fn outlier_area_of_samples(values: &[f64], upper: &Polyline, lower: &Polyline) -> f64 {
    let (mut above, mut below) = (0.0, 0.0);
    let (mut cu, mut cl) = (0usize, 0usize);
    let mut last: Option<(f64, f64)> = None;
    for (i, &v) in values.iter().enumerate() {
        let t = i as f64;
        let d = (
            v - upper.value_from(&mut cu, t),
            lower.value_from(&mut cl, t) - v,
        );
        if let Some((a0, b0)) = last {
            above += positive_area(a0, d.0, 1.0);
            below += positive_area(b0, d.1, 1.0);
        }
        last = Some(d);
    }
    above + below
}

/// The same outlier area by direct integration of the positive parts (for checking formula 4).
pub fn outlier_area_direct(curve: &Polyline, upper: &Polyline, lower: &Polyline) -> f64 {
    let mut above = 0.0;
    let mut last: Option<(f64, f64)> = None;
    merge(curve, upper, |t, c, u| {
        let d = c - u;
        if let Some((t0, d0)) = last {
            above += positive_area(d0, d, t - t0);
        }
        last = Some((t, d));
    });
    let mut below = 0.0;
    let mut last: Option<(f64, f64)> = None;
    merge(lower, curve, |t, l, c| {
        let d = l - c;
        if let Some((t0, d0)) = last {
            below += positive_area(d0, d, t - t0);
        }
        last = Some((t, d));
    });
    above + below
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_lines_make_two_triangles() {
        let a = Polyline::from_samples(&[0.0, 2.0]);
        let b = Polyline::from_samples(&[2.0, 0.0]);
        assert!((s2(&a, &b) - 1.0).abs() < 1e-12);
        assert!(s1(&a, &b).abs() < 1e-12);
        // Vertices at different times: a has a vertex at 1, b only its ends.
        let c = Polyline {
            t: vec![0.0, 1.0, 4.0],
            p: vec![0.0, 3.0, 0.0],
        };
        let zero = Polyline {
            t: vec![0.0, 4.0],
            p: vec![0.0, 0.0],
        };
        assert!((s2(&c, &zero) - 6.0).abs() < 1e-12);
        assert!((c.value_at(2.5) - 1.5).abs() < 1e-12);
    }
}
