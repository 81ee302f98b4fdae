//! glTF animation channels as tracks: key times and values, their rate, their value at a time
//! (LINEAR with slerp for rotations, STEP, CUBICSPLINE as the glTF specification's Hermite
//! spline).

use super::data::read_floats;
use super::{malformed, quat};
use crate::motion::error::LoadErrorKind;
use ::gltf::animation::{Interpolation, Property};

/// One animated property of one node: key times, values (dimension 3 or 4, with tangents for
/// CUBICSPLINE) and interpolation.
pub(super) struct Track {
    pub(super) node: usize,
    pub(super) property: Property,
    pub(super) times: Vec<f64>,
    pub(super) values: Vec<f64>,
    pub(super) interpolation: Interpolation,
}

/// The node tracks of one animation (morph weights left out).
pub(super) fn tracks(
    animation: &::gltf::Animation<'_>,
    buffers: &[Vec<u8>],
) -> Result<Vec<Track>, LoadErrorKind> {
    let mut tracks = Vec::new();
    for channel in animation.channels() {
        let property = channel.target().property();
        if property == Property::MorphTargetWeights {
            continue;
        }
        let sampler = channel.sampler();
        let times = read_floats(&sampler.input(), buffers, 1)?;
        let dims = if property == Property::Rotation { 4 } else { 3 };
        let values = read_floats(&sampler.output(), buffers, dims)?;
        let interpolation = sampler.interpolation();
        let per_key = if interpolation == Interpolation::CubicSpline {
            3 * dims
        } else {
            dims
        };
        if times.is_empty() || values.len() < times.len().saturating_mul(per_key) {
            return Err(malformed(format!(
                "animation {} channel {}: {} keys and {} values",
                animation.index(),
                channel.index(),
                times.len(),
                values.len() / dims
            )));
        }
        if times.iter().any(|t| !t.is_finite()) || times.windows(2).any(|w| w[1] < w[0]) {
            return Err(malformed(format!(
                "animation {} channel {}: key times not increasing",
                animation.index(),
                channel.index()
            )));
        }
        tracks.push(Track {
            node: channel.target().node().index(),
            property,
            times,
            values,
            interpolation,
        });
    }
    Ok(tracks)
}

/// The rate of the keys when every key of every track lies on one regular grid.
pub(super) fn key_rate(tracks: &[Track]) -> Option<f64> {
    let longest = tracks.iter().max_by_key(|t| t.times.len())?;
    let (first, last) = (longest.times.first()?, longest.times.last()?);
    let steps = longest.times.len().checked_sub(1).filter(|&s| s > 0)?;
    let dt = (last - first) / steps as f64;
    if !(dt.is_finite() && dt > 0.0) {
        return None;
    }
    // Every key on the grid, and every step between keys a whole number of steps, at least
    // one (keys squeezed together by a far last key are no grid).
    let on_grid = tracks.iter().all(|t| {
        t.times.iter().all(|&time| {
            let k = (time - first) / dt;
            (k - k.round()).abs() < 0.01
        }) && t.times.windows(2).all(|w| (w[1] - w[0]) / dt > 0.99)
    });
    if !on_grid {
        return None;
    }
    let fps = 1.0 / dt;
    // Key times are f32: 29.99997 keys a second are 30.
    Some(if (fps - fps.round()).abs() < 1e-3 * fps {
        fps.round()
    } else {
        fps
    })
}

/// A track's value at `time`, in the first `dims` of four.
pub(super) fn evaluate(track: &Track, time: f64, dims: usize) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (o, v) in out.iter_mut().zip(evaluate_values(track, time, dims)) {
        *o = v;
    }
    out
}

fn evaluate_values(track: &Track, time: f64, dims: usize) -> Vec<f64> {
    let keys = track.times.len();
    let cubic = track.interpolation == Interpolation::CubicSpline;
    let value_at = |k: usize, part: usize| -> &[f64] {
        let index = if cubic { k * 3 + part } else { k };
        track
            .values
            .get(index * dims..(index + 1) * dims)
            .unwrap_or(&[])
    };
    let next = track.times.partition_point(|&t| t <= time);
    if next == 0 {
        return value_at(0, 1).to_vec();
    }
    if next >= keys {
        return value_at(keys - 1, 1).to_vec();
    }
    let (k0, k1) = (next - 1, next);
    let (t0, t1) = (track.times[k0], track.times[k1]);
    let span = t1 - t0;
    let u = if span > 0.0 { (time - t0) / span } else { 0.0 };
    match track.interpolation {
        Interpolation::Step => value_at(k0, 1).to_vec(),
        Interpolation::Linear => {
            let (a, b) = (value_at(k0, 1), value_at(k1, 1));
            if dims == 4 {
                let qa = quat([a[0], a[1], a[2], a[3]]);
                let qb = quat([b[0], b[1], b[2], b[3]]);
                let q = qa.slerp(qb, u);
                vec![q.x, q.y, q.z, q.w]
            } else {
                a.iter().zip(b).map(|(x, y)| x + (y - x) * u).collect()
            }
        }
        Interpolation::CubicSpline => {
            let (p0, m0) = (value_at(k0, 1), value_at(k0, 2));
            let (p1, m1) = (value_at(k1, 1), value_at(k1, 0));
            let (u2, u3) = (u * u, u * u * u);
            let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
            let h10 = u3 - 2.0 * u2 + u;
            let h01 = -2.0 * u3 + 3.0 * u2;
            let h11 = u3 - u2;
            (0..dims)
                .map(|d| {
                    let at = |s: &[f64]| s.get(d).copied().unwrap_or(0.0);
                    h00 * at(p0) + h10 * span * at(m0) + h01 * at(p1) + h11 * span * at(m1)
                })
                .collect()
        }
    }
}
