//! The 14-joint mapping across rig conventions, and user mapping files.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::library::{LoadOptions, load_clip};
use mocurve::motion::{LoadErrorKind, UserMapping, parse_bvh_text};
use std::fmt::Write as _;
use std::path::Path;

/// A rig as (name, parent index, offset); written as BVH with one rest frame.
fn rig_bvh(joints: &[(&str, Option<usize>, [f64; 3])]) -> String {
    fn write(s: &mut String, joints: &[(&str, Option<usize>, [f64; 3])], i: usize, depth: usize) {
        let (name, parent, o) = joints[i];
        let pad = "  ".repeat(depth);
        let kw = if parent.is_none() { "ROOT" } else { "JOINT" };
        let channels = if parent.is_none() {
            "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        } else {
            "3 Zrotation Xrotation Yrotation"
        };
        let _ = writeln!(
            s,
            "{pad}{kw} {name}\n{pad}{{\n{pad}  OFFSET {} {} {}\n{pad}  CHANNELS {channels}",
            o[0], o[1], o[2]
        );
        let kids: Vec<usize> = (0..joints.len())
            .filter(|&k| joints[k].1 == Some(i))
            .collect();
        if kids.is_empty() {
            let _ = writeln!(
                s,
                "{pad}  End Site\n{pad}  {{\n{pad}    OFFSET 0 -3 0\n{pad}  }}"
            );
        }
        for k in kids {
            write(s, joints, k, depth + 1);
        }
        let _ = writeln!(s, "{pad}}}");
    }
    let mut s = String::from("HIERARCHY\n");
    write(&mut s, joints, 0, 0);
    let values = 6 + 3 * (joints.len() - 1);
    let zeros = vec!["0"; values].join(" ");
    let _ = writeln!(s, "MOTION\nFrames: 2\nFrame Time: 0.04\n{zeros}\n{zeros}");
    s
}

/// A humanoid with the given names: [trunk..., l arm chain, r arm chain, l leg chain, r leg chain].
fn humanoid(
    trunk: &[&'static str],
    left_arm: &[&'static str],
    right_arm: &[&'static str],
    left_leg: &[&'static str],
    right_leg: &[&'static str],
) -> Vec<(&'static str, Option<usize>, [f64; 3])> {
    let mut joints: Vec<(&str, Option<usize>, [f64; 3])> = Vec::new();
    for (i, name) in trunk.iter().enumerate() {
        let parent = i.checked_sub(1);
        joints.push((
            name,
            parent,
            if i == 0 { [0.0; 3] } else { [0.0, 10.0, 0.0] },
        ));
    }
    let top = trunk.len() - 1;
    let mut chain = |names: &[&'static str], from: usize, step: [f64; 3]| {
        let mut parent = from;
        for name in names {
            joints.push((name, Some(parent), step));
            parent = joints.len() - 1;
        }
    };
    chain(left_arm, top, [8.0, 0.0, 0.0]);
    chain(right_arm, top, [-8.0, 0.0, 0.0]);
    chain(left_leg, 0, [0.0, -20.0, 1.0]);
    chain(right_leg, 0, [0.0, -20.0, -1.0]);
    joints
}

fn mapping_names(text: &str) -> Vec<(String, String)> {
    let motion = parse_bvh_text(Path::new("rig.bvh"), text).unwrap();
    let clip = mocurve::library::Clip::from_motion(motion, &LoadOptions::default()).unwrap();
    clip.mapping
        .describe(&clip.motion.skeleton)
        .into_iter()
        .skip(2)
        .map(|(c, n)| (c.name().to_string(), n))
        .collect()
}

fn limbs(names: [&str; 12]) -> Vec<(String, String)> {
    [
        "l_shoulder",
        "l_elbow",
        "l_wrist",
        "l_hip",
        "l_knee",
        "l_ankle",
        "r_shoulder",
        "r_elbow",
        "r_wrist",
        "r_hip",
        "r_knee",
        "r_ankle",
    ]
    .iter()
    .zip(names)
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .collect()
}

#[test]
fn motionbuilder_names_take_left_arm_as_the_shoulder() {
    let rig = humanoid(
        &["Hips", "Spine", "Spine1"],
        &[
            "LeftShoulder",
            "LeftArm",
            "LeftArmRoll",
            "LeftForeArm",
            "LeftForeArmRoll",
            "LeftHand",
        ],
        &["RightShoulder", "RightArm", "RightForeArm", "RightHand"],
        &[
            "LeftUpLeg",
            "LeftUpLegRoll",
            "LeftLeg",
            "LeftFoot",
            "LeftToeBase",
        ],
        &["RightUpLeg", "RightLeg", "RightFoot"],
    );
    assert_eq!(
        mapping_names(&rig_bvh(&rig)),
        limbs([
            "LeftArm",
            "LeftForeArm",
            "LeftHand",
            "LeftUpLeg",
            "LeftLeg",
            "LeftFoot",
            "RightArm",
            "RightForeArm",
            "RightHand",
            "RightUpLeg",
            "RightLeg",
            "RightFoot"
        ])
    );
}

#[test]
fn biped_and_character_creator_rigs_map_past_twist_bones() {
    let biped = humanoid(
        &["Bip01", "Bip01 Pelvis", "Bip01 Spine", "Bip01 Spine1"],
        &[
            "Bip01 L Clavicle",
            "Bip01 L UpperArm",
            "Bip01 L UpArmTwist",
            "Bip01 L Forearm",
            "Bip01 L ForeTwist",
            "Bip01 L Hand",
        ],
        &[
            "Bip01 R Clavicle",
            "Bip01 R UpperArm",
            "Bip01 R Forearm",
            "Bip01 R Hand",
        ],
        &[
            "Bip01 L Thigh",
            "Bip01 L Calf",
            "Bip01 L Foot",
            "Bip01 L Toe0",
            "Bip01 L Toe0Nub",
        ],
        &["Bip01 R Thigh", "Bip01 R Calf", "Bip01 R Foot"],
    );
    assert_eq!(
        mapping_names(&rig_bvh(&biped)),
        limbs([
            "Bip01 L UpperArm",
            "Bip01 L Forearm",
            "Bip01 L Hand",
            "Bip01 L Thigh",
            "Bip01 L Calf",
            "Bip01 L Foot",
            "Bip01 R UpperArm",
            "Bip01 R Forearm",
            "Bip01 R Hand",
            "Bip01 R Thigh",
            "Bip01 R Calf",
            "Bip01 R Foot"
        ])
    );
    let cc = humanoid(
        &[
            "CC_Base_BoneRoot",
            "CC_Base_Hip",
            "CC_Base_Waist",
            "CC_Base_Spine01",
        ],
        &[
            "CC_Base_L_Clavicle",
            "CC_Base_L_Upperarm",
            "CC_Base_L_UpperarmTwist01",
            "CC_Base_L_Forearm",
            "CC_Base_L_Hand",
        ],
        &[
            "CC_Base_R_Clavicle",
            "CC_Base_R_Upperarm",
            "CC_Base_R_Forearm",
            "CC_Base_R_ForearmTwist02",
            "CC_Base_R_Hand",
        ],
        &[
            "CC_Base_L_Thigh",
            "CC_Base_L_ThighTwist01",
            "CC_Base_L_Calf",
            "CC_Base_L_Foot",
        ],
        &[
            "CC_Base_R_Thigh",
            "CC_Base_R_Calf",
            "CC_Base_R_CalfTwist01",
            "CC_Base_R_Foot",
        ],
    );
    assert_eq!(
        mapping_names(&rig_bvh(&cc)),
        limbs([
            "CC_Base_L_Upperarm",
            "CC_Base_L_Forearm",
            "CC_Base_L_Hand",
            "CC_Base_L_Thigh",
            "CC_Base_L_Calf",
            "CC_Base_L_Foot",
            "CC_Base_R_Upperarm",
            "CC_Base_R_Forearm",
            "CC_Base_R_Hand",
            "CC_Base_R_Thigh",
            "CC_Base_R_Calf",
            "CC_Base_R_Foot"
        ])
    );
}

#[test]
fn asf_bone_names_in_bvh_and_suffix_sides_map_too() {
    let asf = humanoid(
        &["root", "lowerback", "upperback", "thorax"],
        &["lclavicle", "lhumerus", "lradius", "lwrist", "lhand"],
        &["rclavicle", "rhumerus", "rradius", "rwrist", "rhand"],
        &["lhipjoint", "lfemur", "ltibia", "lfoot", "ltoes"],
        &["rhipjoint", "rfemur", "rtibia", "rfoot", "rtoes"],
    );
    assert_eq!(
        mapping_names(&rig_bvh(&asf)),
        limbs([
            "lhumerus", "lradius", "lwrist", "lfemur", "ltibia", "lfoot", "rhumerus", "rradius",
            "rwrist", "rfemur", "rtibia", "rfoot"
        ])
    );
    let blender = humanoid(
        &["pelvis", "spine", "chest"],
        &["shoulder.L", "upper_arm.L", "forearm.L", "hand.L"],
        &["shoulder.R", "upper_arm.R", "forearm.R", "hand.R"],
        &["thigh.L", "shin.L", "foot.L"],
        &["thigh.R", "shin.R", "foot.R"],
    );
    assert_eq!(
        mapping_names(&rig_bvh(&blender)),
        limbs([
            "upper_arm.L",
            "forearm.L",
            "hand.L",
            "thigh.L",
            "shin.L",
            "foot.L",
            "upper_arm.R",
            "forearm.R",
            "hand.R",
            "thigh.R",
            "shin.R",
            "foot.R"
        ])
    );
}

#[test]
fn a_user_mapping_overrides_and_an_incomplete_one_lists_what_is_missing() {
    let path = common::test_data().join("good/minimal.bvh");
    // Deliberately odd: the collar-less rig mapped with elbows as shoulders, in TOML.
    let toml = r#"
        l_shoulder = "LeftElbow"
        l_elbow = "LeftWrist"
        l_wrist = "LeftWrist End Site"
        l_hip = "LeftHip"
        l_knee = "LeftKnee"
        l_ankle = "LeftAnkle"
        r_shoulder = "RightElbow"
        r_elbow = "RightWrist"
        r_wrist = "RightWrist End Site"
        r_hip = "RightHip"
        r_knee = "RightKnee"
        r_ankle = "RightAnkle"
        chest = "Chest"
    "#;
    let options = LoadOptions {
        mapping: Some(UserMapping::parse(toml).unwrap()),
        ..LoadOptions::default()
    };
    let clip = load_clip(&path, &options).unwrap();
    let described = clip.mapping.describe(&clip.motion.skeleton);
    assert_eq!(described[1].1, "Chest");
    assert_eq!(described[2].1, "LeftElbow");
    assert_eq!(described[0].1, "midpoint(LeftHip, RightHip)");
    let automatic = load_clip(&path, &LoadOptions::default()).unwrap();
    assert_ne!(clip.curves, automatic.curves);

    let json = r#"{"l_shoulder": "LeftShoulder", "l_elbow": "LeftElbow", "r_hip": "RightHip"}"#;
    let options = LoadOptions {
        mapping: Some(UserMapping::parse(json).unwrap()),
        ..LoadOptions::default()
    };
    let error = load_clip(&path, &options).unwrap_err();
    match &error.kind {
        LoadErrorKind::IncompleteMapping { missing, joints } => {
            assert_eq!(
                missing,
                &[
                    "l_wrist",
                    "l_hip",
                    "l_knee",
                    "l_ankle",
                    "r_shoulder",
                    "r_elbow",
                    "r_wrist",
                    "r_knee",
                    "r_ankle"
                ]
            );
            assert_eq!(joints.len(), 14);
            assert!(joints.contains(&"LeftKnee".to_string()));
        }
        other => panic!("{other:?}"),
    }
    assert!(error.to_string().contains("minimal.bvh"));

    let wrong = UserMapping::parse(r#"l_knee = "Knee_Left""#).unwrap();
    let options = LoadOptions {
        mapping: Some(wrong),
        ..LoadOptions::default()
    };
    let error = load_clip(&path, &options).unwrap_err();
    assert!(
        matches!(error.kind, LoadErrorKind::MappedJointMissing { .. }),
        "{error}"
    );
    assert!(UserMapping::parse(r#"left_knee = "LeftKnee""#).is_err());
    assert!(UserMapping::parse("l_knee = ").is_err());
}
