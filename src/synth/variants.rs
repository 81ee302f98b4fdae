//! Large libraries from a few real clips (`mocurve synth --from DIR --count N`): each variant is
//! a real clip's curves, cropped, time-warped by a smooth monotone map, resampled to the working
//! length, optionally mixed with a second clip, and noised by slow sinusoids plus jitter.
//! Variant `i` depends only on the sources, the seed and `i`, so any subset can be rebuilt in
//! parallel and in any order, and memory never holds more than the variants being indexed.

use crate::curve::BoneAngleCurves;
use crate::rng::SplitMix64;

/// How far each change goes. The defaults keep a variant recognisably its source clip: the
/// nearest neighbours of a variant are variants of the same clip, as in a library of takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VariantParams {
    /// Working length of every variant.
    pub length: usize,
    /// Largest fraction cropped from each end of the source.
    pub crop: f64,
    /// Largest amplitude of the time warp t + a sin(pi t) (|a| < 1/pi keeps it monotone).
    pub warp: f64,
    /// Chance that a second clip is mixed in, and its largest weight.
    pub mix_chance: f64,
    pub mix_weight: f64,
    /// Largest amplitude (degrees) of each of the slow sinusoids, and of the jitter.
    pub drift: f64,
    pub jitter: f64,
}

impl Default for VariantParams {
    fn default() -> Self {
        Self {
            length: 128,
            crop: 0.15,
            warp: 0.2,
            mix_chance: 0.5,
            mix_weight: 0.3,
            drift: 3.0,
            jitter: 0.5,
        }
    }
}

/// A number in [0, 1).
fn unit(rng: &mut SplitMix64) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// A number in [-1, 1).
fn signed(rng: &mut SplitMix64) -> f64 {
    2.0 * unit(rng) - 1.0
}

/// Linear interpolation of `curve` at fractional frame `t` (clamped to the curve).
fn at(curve: &[f64], t: f64) -> f64 {
    let n = curve.len();
    if n == 0 {
        return 0.0;
    }
    let t = t.clamp(0.0, (n - 1) as f64);
    let left = (t.floor() as usize).min(n.saturating_sub(2));
    let a = curve.get(left).copied().unwrap_or(0.0);
    let b = curve.get(left + 1).copied().unwrap_or(a);
    a + (b - a) * (t - left as f64)
}

/// Frames of `curve` from `start` to `end` (fractional) at `m` times warped by t + a sin(pi t).
fn warped(curve: &[f64], start: f64, end: f64, a: f64, m: usize) -> Vec<f64> {
    (0..m)
        .map(|i| {
            let u = if m > 1 {
                i as f64 / (m - 1) as f64
            } else {
                0.0
            };
            let w = u + a * (std::f64::consts::PI * u).sin();
            at(curve, start + (end - start) * w)
        })
        .collect()
}

/// Variant `index` of `sources` (which must all have the same curve names), and the source
/// clip it came from. None when there are no sources or a source has no frames.
pub fn variant(
    sources: &[BoneAngleCurves],
    index: u64,
    seed: u64,
    params: &VariantParams,
) -> Option<(BoneAngleCurves, usize)> {
    if sources.is_empty() || params.length < 2 {
        return None;
    }
    // One independent stream per variant.
    let mut rng = SplitMix64::new(seed ^ index.wrapping_mul(0xD6E8_FEB8_6659_FD93));
    rng.next_u64();
    let from = rng.below(sources.len());
    let source = sources.get(from)?;
    let frames = source.len();
    if frames == 0 {
        return None;
    }
    let span = (frames - 1) as f64;
    let start = unit(&mut rng) * params.crop * span;
    let end = span - unit(&mut rng) * params.crop * span;
    let a = signed(&mut rng) * params.warp.min(0.99 / std::f64::consts::PI);
    let m = params.length;
    let mix = (unit(&mut rng) < params.mix_chance).then(|| {
        let other = rng.below(sources.len());
        (other, unit(&mut rng) * params.mix_weight)
    });
    let mut curves = Vec::with_capacity(source.curve_count());
    for k in 0..source.curve_count() {
        let mut values = warped(source.curve(k), start, end, a, m);
        if let Some((other, weight)) = mix
            && let Some(o) = sources.get(other)
            && o.curve_count() == source.curve_count()
            && !o.is_empty()
        {
            let mixed = warped(o.curve(k), 0.0, (o.len() - 1) as f64, 0.0, m);
            for (v, x) in values.iter_mut().zip(mixed) {
                *v = (1.0 - weight) * *v + weight * x;
            }
        }
        // Two slow sinusoids (under two cycles over the clip) and jitter.
        let waves: Vec<(f64, f64, f64)> = (0..2)
            .map(|_| {
                (
                    signed(&mut rng) * params.drift,
                    0.25 + 1.75 * unit(&mut rng),
                    unit(&mut rng) * std::f64::consts::TAU,
                )
            })
            .collect();
        for (i, v) in values.iter_mut().enumerate() {
            let u = i as f64 / (m - 1) as f64;
            let drift: f64 = waves
                .iter()
                .map(|(amp, cycles, phase)| {
                    amp * (std::f64::consts::TAU * cycles * u + phase).sin()
                })
                .sum();
            *v = (*v + drift + signed(&mut rng) * params.jitter).clamp(0.0, 180.0);
        }
        curves.push(values);
    }
    BoneAngleCurves::from_curves(source.names().to_vec(), &curves).map(|c| (c, from))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sources() -> Vec<BoneAngleCurves> {
        (0..3)
            .map(|s| {
                let curves: Vec<Vec<f64>> = (0..2)
                    .map(|k| {
                        (0..40 + 10 * s)
                            .map(|i| 90.0 + 40.0 * ((i as f64) * 0.2 + k as f64 + s as f64).sin())
                            .collect()
                    })
                    .collect();
                BoneAngleCurves::from_curves(vec!["a".into(), "b".into()], &curves)
                    .unwrap_or_else(|| unreachable!())
            })
            .collect()
    }

    #[test]
    fn a_variant_is_reproducible_in_range_and_near_its_source() {
        let sources = sources();
        let params = VariantParams::default();
        for i in 0..50 {
            let Some((v, from)) = variant(&sources, i, 9, &params) else {
                panic!("no variant");
            };
            assert_eq!(variant(&sources, i, 9, &params), Some((v.clone(), from)));
            assert_ne!(variant(&sources, i, 10, &params), Some((v.clone(), from)));
            assert_eq!(v.len(), 128);
            assert_eq!(v.names(), sources[0].names());
            let plain = sources[from].resampled(128);
            for k in 0..2 {
                assert!(v.curve(k).iter().all(|x| (0.0..=180.0).contains(x)));
                // Mean distance to the plain resampled source stays well under the curves'
                // 80-degree swing.
                let d: f64 = v
                    .curve(k)
                    .iter()
                    .zip(plain.curve(k))
                    .map(|(x, y)| (x - y).abs())
                    .sum::<f64>()
                    / 128.0;
                assert!(d < 40.0, "variant {i} curve {k}: {d}");
            }
        }
        assert!(variant(&[], 0, 0, &params).is_none());
    }
}
