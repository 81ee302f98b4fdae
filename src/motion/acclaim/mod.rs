//! The Acclaim skeleton (ASF) and motion (AMC) formats, as CMU's motion database uses them
//! (SPEC §1).
//!
//! A bone's `axis` and its AMC rotation read in Acclaim order, the other way from a BVH channel
//! list: order `XYZ` applies X first, so M = Rz * Ry * Rx, and C likewise from the axis angles.
//! The local rotation is C * M * C^-1, chained parent first; a bone's end is its start plus the
//! world rotation times direction times length. The skeleton becomes joints at the bones' starts
//! (joint `lhumerus` is the shoulder), plus an end point for each leaf bone.
//!
//! `asf` reads the skeleton, `rig` turns it into the generic skeleton of every format and
//! `amc` reads the frames against that rig; this file holds what they share.

mod amc;
mod asf;
mod rig;

pub use asf::AsfSkeleton;
pub(crate) use asf::parse_asf;

use super::error::{ParseError, syntax};
use super::skeleton::Channel;
use super::text::parse_finite;
use glam::DQuat;

/// The most bones an ASF may declare.
pub const MAX_BONES: usize = 10_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum AngleUnit {
    Degrees,
    Radians,
}

impl AngleUnit {
    fn to_degrees(self, value: f64) -> f64 {
        match self {
            AngleUnit::Degrees => value,
            AngleUnit::Radians => value.to_degrees(),
        }
    }
}

/// A degree of freedom of an Acclaim bone, as `dof` lists it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Dof {
    Rotation(Channel),
    Translation(Channel),
    /// `l`: bone length change; read and ignored.
    Length,
}

impl Dof {
    fn parse(word: &str) -> Option<Dof> {
        Some(match word.to_ascii_lowercase().as_str() {
            "rx" => Dof::Rotation(Channel::Xrotation),
            "ry" => Dof::Rotation(Channel::Yrotation),
            "rz" => Dof::Rotation(Channel::Zrotation),
            "tx" => Dof::Translation(Channel::Xposition),
            "ty" => Dof::Translation(Channel::Yposition),
            "tz" => Dof::Translation(Channel::Zposition),
            "l" => Dof::Length,
            _ => return None,
        })
    }
}

/// Composes rotations in Acclaim order: the first axis listed is applied first (innermost).
fn acclaim_rotation(axes: &[Channel], angles_deg: &[f64]) -> DQuat {
    let mut q = DQuat::IDENTITY;
    for (axis, angle) in axes.iter().zip(angles_deg) {
        q = axis.rotation(angle.to_radians()) * q;
    }
    q
}

fn axis_order(word: &str) -> Option<Vec<Channel>> {
    if word.len() != 3 {
        return None;
    }
    let mut axes = Vec::with_capacity(3);
    for c in word.chars() {
        let channel = match c.to_ascii_uppercase() {
            'X' => Channel::Xrotation,
            'Y' => Channel::Yrotation,
            'Z' => Channel::Zrotation,
            _ => return None,
        };
        if axes.contains(&channel) {
            return None;
        }
        axes.push(channel);
    }
    Some(axes)
}

fn numbers<const N: usize>(
    words: &[&str],
    line: usize,
    what: &str,
) -> Result<[f64; N], ParseError> {
    let mut out = [0.0; N];
    if words.len() < N {
        return Err(syntax(
            line,
            &format!("{N} numbers after {what}"),
            &words.join(" "),
        ));
    }
    for (slot, word) in out.iter_mut().zip(words) {
        *slot = parse_finite(word, line)?;
    }
    Ok(out)
}

/// Lines without comments, with their 1-based numbers.
fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.split('\n').enumerate().filter_map(|(index, raw)| {
        let line = raw.split('#').next().unwrap_or("").trim();
        (!line.is_empty()).then_some((index + 1, line))
    })
}
