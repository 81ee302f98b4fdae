//! Bone sets, resampling and slicing on real curves.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::curve::{Bone, BoneSet, DEFAULT_BONE_NAMES};
use mocurve::library::{LoadOptions, load_clip};
use mocurve::motion::CanonicalJoint;

fn clip_path() -> std::path::PathBuf {
    match common::mocap_dir() {
        Some(dir) => dir.join("odd/test_mocapbank.bvh"),
        None => common::test_data().join("good/minimal.bvh"),
    }
}

#[test]
fn a_subset_and_an_extra_bone_give_the_same_angles_as_the_default_set() {
    let path = clip_path();
    let full = load_clip(&path, &LoadOptions::default()).unwrap();
    let legs = BoneSet::subset(&["r_shin", "l_thigh"])
        .unwrap()
        .with(Bone::new(
            "l_leg",
            CanonicalJoint::LHip,
            CanonicalJoint::LAnkle,
        ));
    let options = LoadOptions {
        bones: legs,
        ..LoadOptions::default()
    };
    let some = load_clip(&path, &options).unwrap();
    assert_eq!(some.curves.names(), ["l_thigh", "r_shin", "l_leg"]);
    assert_eq!(
        some.curves.curve(0),
        full.curves.by_name("l_thigh").unwrap()
    );
    assert_eq!(some.curves.curve(1), full.curves.by_name("r_shin").unwrap());
    // The extra bone, recomputed from forward kinematics over the whole take.
    let positions = full.motion.joint_positions();
    let skeleton = &full.motion.skeleton;
    let joint = |name: &str| skeleton.find(name).unwrap();
    let (lh, rh, ls, rs, la) = (
        joint("LeftHip"),
        joint("RightHip"),
        joint("LeftShoulder"),
        joint("RightShoulder"),
        joint("LeftAnkle"),
    );
    let leg = some.curves.curve(2);
    for (f, angle) in leg.iter().enumerate() {
        let p = |j: usize| positions.get(f, j).unwrap();
        let trunk = (p(ls) + p(rs)) * 0.5 - (p(lh) + p(rh)) * 0.5;
        let bone = p(la) - p(lh);
        let expected = (trunk.dot(bone) / (trunk.length() * bone.length()))
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees();
        assert!(
            (angle - expected).abs() < 1e-6,
            "frame {f}: {angle} vs {expected}"
        );
    }
    assert!(BoneSet::subset(&["l_tail"]).is_none());
    assert_eq!(BoneSet::default().len(), DEFAULT_BONE_NAMES.len());
}

#[test]
fn girdle_angles_mirror_each_other() {
    // With chest the shoulders' midpoint, L = 180 - R (SPEC §1).
    let clip = load_clip(&clip_path(), &LoadOptions::default()).unwrap();
    let (l, r) = (
        clip.curves.by_name("l_girdle").unwrap(),
        clip.curves.by_name("r_girdle").unwrap(),
    );
    for (a, b) in l.iter().zip(r) {
        assert!((a + b - 180.0).abs() < 1e-9, "{a} + {b}");
    }
}

#[test]
fn resampling_and_slicing_keep_the_curves() {
    let clip = load_clip(&clip_path(), &LoadOptions::default()).unwrap();
    let n = clip.curves.len();
    let m = 128;
    let resampled = clip.curves.resampled(m);
    assert_eq!(resampled.len(), m);
    assert_eq!(resampled.curve_count(), 10);
    for k in 0..10 {
        let (a, b) = (clip.curves.curve(k), resampled.curve(k));
        assert_eq!(a[0], b[0]);
        assert!((a[n - 1] - b[m - 1]).abs() < 1e-9);
        // Every resampled point lies between the two original samples around it.
        for (i, v) in b.iter().enumerate() {
            let t = i as f64 * (n - 1) as f64 / (m - 1) as f64;
            let (j0, j1) = (t.floor() as usize, (t.ceil() as usize).min(n - 1));
            let (lo, hi) = (a[j0].min(a[j1]), a[j0].max(a[j1]));
            assert!(*v >= lo - 1e-9 && *v <= hi + 1e-9);
        }
    }
    let part = clip.curves.slice(1..3);
    assert_eq!(part.len(), 2);
    assert_eq!(part.curve(4), &clip.curves.curve(4)[1..3]);
    assert_eq!(clip.curves.slice(2..1_000_000).len(), n - 2);
    let (start, end) = (5, 2);
    assert!(clip.curves.slice(start..end).is_empty());
}
