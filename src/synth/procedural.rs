//! A procedural demo library: labelled motions on a 14-joint skeleton (plus a head), written as
//! BVH with a `labels.csv`, so the explorer opens on something real without any download.
//!
//! Every motion is a function of time and a few parameters (speed, amplitude, style, noise);
//! a fixed seed makes the output byte-for-byte reproducible, which is how the committed copy in
//! `assets/demo/` is checked against this generator.

use super::pose::{Pose, Variation, pose_at};
use crate::rng::SplitMix64;
use std::fmt::Write as _;

/// The actions of the demo library.
pub const ACTIONS: [&str; 7] = ["walk", "run", "jump", "wave", "kick", "squat", "bow"];

/// The variations of each action: (style name, speed factor, amplitude factor, noise degrees).
pub const STYLES: [(&str, f64, f64, f64); 5] = [
    ("normal", 1.0, 1.0, 0.5),
    ("fast", 1.35, 1.0, 0.5),
    ("slow", 0.7, 0.9, 0.5),
    ("big", 1.0, 1.3, 0.8),
    ("noisy", 1.1, 0.85, 2.5),
];

/// Frames per second of the demo clips.
pub const FPS: f64 = 30.0;

/// One generated clip: its file name, label and BVH text.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthClip {
    pub file: String,
    pub label: String,
    pub style: String,
    pub bvh: String,
}

// Joints in file order: (name, parent index, offset in cm). Left is +x, the character faces +z.
const JOINTS: [(&str, Option<usize>, [f64; 3]); 15] = [
    ("Hips", None, [0.0, 95.0, 0.0]),
    ("Chest", Some(0), [0.0, 28.0, 0.0]),
    ("Head", Some(1), [0.0, 26.0, 2.0]),
    ("LeftShoulder", Some(1), [17.0, 20.0, 0.0]),
    ("LeftElbow", Some(3), [0.0, -28.0, 0.0]),
    ("LeftWrist", Some(4), [0.0, -25.0, 0.0]),
    ("RightShoulder", Some(1), [-17.0, 20.0, 0.0]),
    ("RightElbow", Some(6), [0.0, -28.0, 0.0]),
    ("RightWrist", Some(7), [0.0, -25.0, 0.0]),
    ("LeftHip", Some(0), [9.0, -4.0, 0.0]),
    ("LeftKnee", Some(9), [0.0, -43.0, 0.0]),
    ("LeftAnkle", Some(10), [0.0, -42.0, 0.0]),
    ("RightHip", Some(0), [-9.0, -4.0, 0.0]),
    ("RightKnee", Some(12), [0.0, -43.0, 0.0]),
    ("RightAnkle", Some(13), [0.0, -42.0, 0.0]),
];

// End sites of the leaves: Head, wrists, ankles.
fn end_site(joint: usize) -> Option<[f64; 3]> {
    match JOINTS[joint].0 {
        "Head" => Some([0.0, 18.0, 0.0]),
        "LeftWrist" | "RightWrist" => Some([0.0, -9.0, 0.0]),
        "LeftAnkle" | "RightAnkle" => Some([0.0, -6.0, 13.0]),
        _ => None,
    }
}

fn hierarchy() -> String {
    let mut out = String::from("HIERARCHY\n");
    let children = |j: usize| -> Vec<usize> {
        (0..JOINTS.len())
            .filter(|&c| JOINTS[c].1 == Some(j))
            .collect()
    };
    fn write_joint(
        out: &mut String,
        j: usize,
        depth: usize,
        children: &dyn Fn(usize) -> Vec<usize>,
    ) {
        let pad = "  ".repeat(depth);
        let (name, parent, offset) = JOINTS[j];
        let kind = if parent.is_none() { "ROOT" } else { "JOINT" };
        let _ = writeln!(out, "{pad}{kind} {name}\n{pad}{{");
        let _ = writeln!(
            out,
            "{pad}  OFFSET {:.2} {:.2} {:.2}",
            offset[0], offset[1], offset[2]
        );
        if parent.is_none() {
            let _ = writeln!(
                out,
                "{pad}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
            );
        } else {
            let _ = writeln!(out, "{pad}  CHANNELS 3 Zrotation Xrotation Yrotation");
        }
        for c in children(j) {
            write_joint(out, c, depth + 1, children);
        }
        if let Some(end) = end_site(j) {
            let _ = writeln!(
                out,
                "{pad}  End Site\n{pad}  {{\n{pad}    OFFSET {:.2} {:.2} {:.2}\n{pad}  }}",
                end[0], end[1], end[2]
            );
        }
        let _ = writeln!(out, "{pad}}}");
    }
    write_joint(&mut out, 0, 0, &children);
    out
}

/// Smooth noise: a few seeded sinusoids per channel, `amplitude` degrees at most.
struct Noise {
    waves: Vec<[(f64, f64, f64); 3]>,
}

impl Noise {
    fn new(channels: usize, amplitude: f64, rng: &mut SplitMix64) -> Self {
        let mut unit = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let waves = (0..channels)
            .map(|_| {
                let mut w = [(0.0, 0.0, 0.0); 3];
                for wave in &mut w {
                    let a = amplitude * (0.2 + 0.8 * unit()) / 3.0;
                    let f = 0.3 + 2.5 * unit();
                    let p = std::f64::consts::TAU * unit();
                    *wave = (a, f, p);
                }
                w
            })
            .collect();
        Self { waves }
    }

    fn at(&self, channel: usize, t: f64) -> f64 {
        self.waves.get(channel).map_or(0.0, |w| {
            w.iter()
                .map(|(a, f, p)| a * (std::f64::consts::TAU * f * t + p).sin())
                .sum()
        })
    }
}

/// The BVH text of one motion of `action` (one of [`ACTIONS`]) with `frames` frames.
pub fn motion_bvh(action: &str, variation: &Variation, frames: usize) -> String {
    let mut rng = SplitMix64::new(variation.seed);
    let values_per_frame = 6 + 3 * (JOINTS.len() - 1);
    let noise = Noise::new(values_per_frame, variation.noise, &mut rng);
    let mut out = hierarchy();
    let _ = writeln!(
        out,
        "MOTION\nFrames: {frames}\nFrame Time: {:.6}",
        1.0 / FPS
    );
    let mut line = Vec::with_capacity(values_per_frame);
    for f in 0..frames {
        let t = f as f64 / FPS;
        let pose: Pose = pose_at(action, variation, t);
        line.clear();
        line.extend_from_slice(&pose.root_position);
        line.extend_from_slice(&pose.rotations[0]);
        for j in 1..JOINTS.len() {
            line.extend_from_slice(&pose.rotations[j]);
        }
        let text: Vec<String> = line
            .iter()
            .enumerate()
            .map(|(c, v)| {
                let v = if c >= 3 { v + noise.at(c, t) } else { *v };
                format!("{v:.2}")
            })
            .collect();
        let _ = writeln!(out, "{}", text.join(" "));
    }
    out
}

/// The joint names of the demo skeleton, in file order (the pose model indexes them so).
pub fn joint_names() -> Vec<&'static str> {
    JOINTS.iter().map(|j| j.0).collect()
}

/// The whole demo library: every action in every style, `seed` fixing all randomness.
pub fn demo_library(seed: u64) -> Vec<SynthClip> {
    let mut rng = SplitMix64::new(seed);
    let mut clips = Vec::new();
    for action in ACTIONS {
        for (n, (style, speed, amplitude, noise)) in STYLES.iter().enumerate() {
            let variation = Variation {
                speed: *speed,
                amplitude: *amplitude,
                noise: *noise,
                mirrored: n % 2 == 1,
                seed: rng.next_u64(),
            };
            // 3 to 4 seconds, a little different per take.
            let frames = 90 + rng.below(31);
            clips.push(SynthClip {
                file: format!("{action}_{style}_001.bvh"),
                label: action.to_string(),
                style: style.to_string(),
                bvh: motion_bvh(action, &variation, frames),
            });
        }
    }
    clips
}

/// The `labels.csv` of a set of clips (columns file, content, style).
pub fn labels_csv(clips: &[SynthClip]) -> String {
    let mut out = String::from("file,content,style\n");
    for clip in clips {
        let _ = writeln!(out, "{},{},{}", clip.file, clip.label, clip.style);
    }
    out
}

/// The seed of the committed demo library.
pub const DEMO_SEED: u64 = 2026;
