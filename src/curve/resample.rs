//! Linear resampling in time (uniform scaling) to a working length (SPEC §2).

/// Resamples `curve` to `m` points: point i of the result sits at time i * (n-1)/(m-1) of the
/// original and interpolates linearly between its neighbours. First and last points are kept.
///
/// ```
/// use mocurve::curve::resample::resample_linear;
/// assert_eq!(resample_linear(&[0.0, 10.0], 3), vec![0.0, 5.0, 10.0]);
/// ```
pub fn resample_linear(curve: &[f64], m: usize) -> Vec<f64> {
    let n = curve.len();
    match (n, m) {
        (_, 0) | (0, _) => return Vec::new(),
        (1, _) => return vec![curve[0]; m],
        (_, 1) => return vec![curve[0]],
        _ => {}
    }
    let scale = (n - 1) as f64 / (m - 1) as f64;
    (0..m)
        .map(|i| {
            let t = i as f64 * scale;
            let left = (t.floor() as usize).min(n - 2);
            let frac = t - left as f64;
            let a = curve.get(left).copied().unwrap_or(0.0);
            let b = curve.get(left + 1).copied().unwrap_or(a);
            a + (b - a) * frac
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampling_keeps_ends_and_lines() {
        let line: Vec<f64> = (0..50).map(|i| 3.0 * i as f64 + 1.0).collect();
        let out = resample_linear(&line, 128);
        assert_eq!(out.len(), 128);
        assert_eq!(out[0], 1.0);
        assert!((out[127] - line[49]).abs() < 1e-12);
        for (i, v) in out.iter().enumerate() {
            let t = i as f64 * 49.0 / 127.0;
            assert!((v - (3.0 * t + 1.0)).abs() < 1e-9);
        }
        assert_eq!(resample_linear(&line, 50), line);
    }
}
