//! Moving a take in the capture space (a rotation about the up axis, a translation) through its
//! file text: every joint moves rigidly, and no feature of any method changes (the ten bone
//! angles, the heading curves, the joint positions in the body's frame).

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use glam::{DQuat, DVec3};
use mocurve::library::{Clip, LoadOptions};
use mocurve::motion::parse_bvh_text;
use mocurve::motion::transform::move_take;

fn clip_of(path: &std::path::Path, text: &str) -> Clip {
    Clip::from_motion(parse_bvh_text(path, text).unwrap(), &LoadOptions::default()).unwrap()
}

#[test]
fn a_take_moved_through_its_bvh_text_keeps_its_bone_angles_and_moves_rigidly() {
    let Some(data) = common::mocap_dir() else {
        return;
    };
    for file in [
        "bandai1/dataset-1_walk-left_normal_001.bvh",
        "bandai1/dataset-1_bow_active_001.bvh",
        "odd/cmu_131_03.bvh",
        "odd/test_mocapbank.bvh",
    ] {
        let path = data.join(file);
        let text = std::fs::read_to_string(&path).unwrap();
        let clip = clip_of(&path, &text);
        let scale = clip.motion.joint_positions().frame(0)[0]
            .length()
            .max(100.0);
        for degrees in [37.0, 90.0, 200.0] {
            let shift = clip.up_axis.vector().any_orthonormal_vector() * 3.0 * scale
                + clip.up_axis.vector() * 0.5;
            let moved = move_take(&clip.motion, clip.up_axis, degrees, shift).unwrap();
            let again = clip_of(&path, &moved.to_bvh());
            let g = DQuat::from_axis_angle(clip.up_axis.vector(), degrees.to_radians());
            let (before, after) = (
                clip.motion.joint_positions(),
                again.motion.joint_positions(),
            );
            assert_eq!(before.frame_count(), after.frame_count());
            for f in 0..before.frame_count() {
                for (p, q) in before.frame(f).iter().zip(after.frame(f)) {
                    let expected: DVec3 = g * *p + shift;
                    assert!(
                        expected.distance(*q) < 1e-6 * scale,
                        "{file} {degrees}° frame {f}: {expected} vs {q}"
                    );
                }
            }
            common::assert_same_features(&clip, &again, &format!("{file} {degrees}°"));
        }
    }
}
