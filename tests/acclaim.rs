//! ASF/AMC: forward kinematics by the Acclaim convention, checked against positions worked out
//! by hand, and against the same poses written as BVH.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use glam::{DQuat, DVec3, EulerRot};
use mocurve::library::{LoadOptions, load_clip};
use mocurve::motion::find_skeleton;
use mocurve::motion::{MotionFormat, ReadOptions, load_motion, parse_bvh_text};
use std::fmt::Write as _;
use std::path::Path;

/// (name, parent, direction, length, axis angles XYZ in degrees, dofs)
type BoneSpec = (
    &'static str,
    &'static str,
    [f64; 3],
    f64,
    [f64; 3],
    &'static str,
);

const BONES: [BoneSpec; 18] = [
    (
        "lhipjoint",
        "root",
        [1.0, 0.0, 0.0],
        1.0,
        [0.0, 0.0, 0.0],
        "",
    ),
    (
        "lfemur",
        "lhipjoint",
        [0.0, -1.0, 0.0],
        4.0,
        [0.0, 0.0, 20.0],
        "rx ry rz",
    ),
    (
        "ltibia",
        "lfemur",
        [0.0, -1.0, 0.0],
        4.0,
        [0.0, 0.0, 20.0],
        "rx",
    ),
    (
        "lfoot",
        "ltibia",
        [0.0, 0.0, 1.0],
        1.0,
        [-90.0, 0.0, 20.0],
        "rx rz",
    ),
    (
        "rhipjoint",
        "root",
        [-1.0, 0.0, 0.0],
        1.0,
        [0.0, 0.0, 0.0],
        "",
    ),
    (
        "rfemur",
        "rhipjoint",
        [0.0, -1.0, 0.0],
        4.0,
        [0.0, 0.0, -20.0],
        "rx ry rz",
    ),
    (
        "rtibia",
        "rfemur",
        [0.0, -1.0, 0.0],
        4.0,
        [0.0, 0.0, -20.0],
        "rx",
    ),
    (
        "rfoot",
        "rtibia",
        [0.0, 0.0, 1.0],
        1.0,
        [-90.0, 0.0, -20.0],
        "rx rz",
    ),
    (
        "lowerback",
        "root",
        [0.0, 1.0, 0.0],
        2.0,
        [0.0, 0.0, 0.0],
        "rx ry rz",
    ),
    (
        "thorax",
        "lowerback",
        [0.0, 1.0, 0.0],
        2.0,
        [0.0, 0.0, 0.0],
        "rx ry rz",
    ),
    (
        "lclavicle",
        "thorax",
        [1.0, 0.0, 0.0],
        2.0,
        [0.0, 0.0, 0.0],
        "ry rz",
    ),
    (
        "lhumerus",
        "lclavicle",
        [1.0, 0.0, 0.0],
        3.0,
        [0.0, 0.0, 90.0],
        "rx ry rz",
    ),
    (
        "lradius",
        "lhumerus",
        [1.0, 0.0, 0.0],
        3.0,
        [0.0, 0.0, 90.0],
        "rx",
    ),
    (
        "lwrist",
        "lradius",
        [1.0, 0.0, 0.0],
        1.0,
        [0.0, 0.0, 90.0],
        "ry",
    ),
    (
        "rclavicle",
        "thorax",
        [-1.0, 0.0, 0.0],
        2.0,
        [0.0, 0.0, 0.0],
        "ry rz",
    ),
    (
        "rhumerus",
        "rclavicle",
        [-1.0, 0.0, 0.0],
        3.0,
        [0.0, 0.0, -90.0],
        "rx ry rz",
    ),
    (
        "rradius",
        "rhumerus",
        [-1.0, 0.0, 0.0],
        3.0,
        [0.0, 0.0, -90.0],
        "rx",
    ),
    (
        "rwrist",
        "rradius",
        [-1.0, 0.0, 0.0],
        1.0,
        [0.0, 0.0, -90.0],
        "ry",
    ),
];

fn asf_text() -> String {
    let mut s = String::from(
        "# a hand-made skeleton\n:version 1.10\n:name tiny\n:units\n  mass 1.0\n  length 1.0\n  angle deg\n\
         :documentation\n  made for mocurve's tests\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n\
         position 0 0 0\n  orientation 0 0 0\n:bonedata\n",
    );
    for (id, (name, _, dir, len, axis, dof)) in BONES.iter().enumerate() {
        let _ = writeln!(
            s,
            "  begin\n    id {}\n    name {name}\n    direction {} {} {}\n    length {len}\n    axis {} {} {} XYZ",
            id + 1,
            dir[0],
            dir[1],
            dir[2],
            axis[0],
            axis[1],
            axis[2]
        );
        if !dof.is_empty() {
            let limits: Vec<&str> = dof.split(' ').map(|_| "(-180.0 180.0)").collect();
            let _ = writeln!(
                s,
                "    dof {dof}\n    limits {}",
                limits.join("\n           ")
            );
        }
        s.push_str("  end\n");
    }
    s.push_str(":hierarchy\n  begin\n");
    let mut parents: Vec<&str> = vec!["root"];
    for (_, parent, ..) in BONES {
        if !parents.contains(&parent) {
            parents.push(parent);
        }
    }
    for parent in parents {
        let kids: Vec<&str> = BONES
            .iter()
            .filter(|b| b.1 == parent)
            .map(|b| b.0)
            .collect();
        let _ = writeln!(s, "    {parent} {}", kids.join(" "));
    }
    s.push_str("  end\n");
    s
}

/// Poses: root translation and rotation (RX RY RZ) and each bone's dof values, in degrees.
struct Pose {
    root: [f64; 6],
    bones: Vec<Vec<f64>>,
}

fn amc_text(poses: &[Pose]) -> String {
    let mut s = String::from("#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:DEGREES\n");
    for (i, pose) in poses.iter().enumerate() {
        let _ = writeln!(s, "{}", i + 1);
        let r = pose.root;
        let _ = writeln!(
            s,
            "root {} {} {} {} {} {}",
            r[0], r[1], r[2], r[3], r[4], r[5]
        );
        for ((name, _, _, _, _, dof), values) in BONES.iter().zip(&pose.bones) {
            if dof.is_empty() {
                continue;
            }
            let v: Vec<String> = values.iter().map(|v| v.to_string()).collect();
            let _ = writeln!(s, "{name} {}", v.join(" "));
        }
    }
    s
}

fn rot(axis: char, deg: f64) -> DQuat {
    match axis {
        'x' => DQuat::from_rotation_x(deg.to_radians()),
        'y' => DQuat::from_rotation_y(deg.to_radians()),
        _ => DQuat::from_rotation_z(deg.to_radians()),
    }
}

/// Acclaim order, written out independently of the loader: the first listed applies first.
fn acclaim(axes: &[char], degrees: &[f64]) -> DQuat {
    axes.iter()
        .zip(degrees)
        .fold(DQuat::IDENTITY, |q, (&a, &d)| rot(a, d) * q)
}

/// The same poses as BVH: joint = bone start, offsets = parent's direction * length, every
/// joint's local rotation C M C^-1 written as Zrotation Yrotation Xrotation.
fn bvh_text(poses: &[Pose]) -> String {
    let mut s = String::from(
        "HIERARCHY\nROOT root\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n",
    );
    fn write_children(s: &mut String, parent: &str, depth: usize) {
        let parent_bone = BONES.iter().find(|b| b.0 == parent);
        let offset = parent_bone.map_or([0.0; 3], |b| [b.2[0] * b.3, b.2[1] * b.3, b.2[2] * b.3]);
        let kids: Vec<&BoneSpec> = BONES.iter().filter(|b| b.1 == parent).collect();
        let pad = "  ".repeat(depth);
        if kids.is_empty() {
            let _ = writeln!(
                s,
                "{pad}End Site\n{pad}{{\n{pad}  OFFSET {} {} {}\n{pad}}}",
                offset[0], offset[1], offset[2]
            );
        }
        for kid in kids {
            let _ = writeln!(
                s,
                "{pad}JOINT {}\n{pad}{{\n{pad}  OFFSET {} {} {}\n{pad}  CHANNELS 3 Zrotation Yrotation Xrotation",
                kid.0, offset[0], offset[1], offset[2]
            );
            write_children(s, kid.0, depth + 1);
            let _ = writeln!(s, "{pad}}}");
        }
    }
    write_children(&mut s, "root", 1);
    s.push_str("}\n");
    let _ = writeln!(
        s,
        "MOTION\nFrames: {}\nFrame Time: 0.0083333333",
        poses.len()
    );
    for pose in poses {
        let r = pose.root;
        let q = acclaim(&['x', 'y', 'z'], &r[3..6]);
        let (z, y, x) = q.to_euler(EulerRot::ZYX);
        let mut row = vec![
            r[0],
            r[1],
            r[2],
            z.to_degrees(),
            y.to_degrees(),
            x.to_degrees(),
        ];
        for ((_, _, _, _, axis, dof), values) in BONES.iter().zip(&pose.bones) {
            let c = acclaim(&['x', 'y', 'z'], axis);
            let axes: Vec<char> = dof
                .split_whitespace()
                .map(|d| d.chars().nth(1).unwrap())
                .collect();
            let m = acclaim(&axes, values);
            let (z, y, x) = (c * m * c.inverse()).to_euler(EulerRot::ZYX);
            row.extend([z.to_degrees(), y.to_degrees(), x.to_degrees()]);
        }
        let text: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        s.push_str(&text.join(" "));
        s.push('\n');
    }
    s
}

fn rest_pose() -> Pose {
    Pose {
        root: [0.0; 6],
        bones: BONES
            .iter()
            .map(|b| vec![0.0; b.5.split_whitespace().count()])
            .collect(),
    }
}

fn set(pose: &mut Pose, bone: &str, values: &[f64]) {
    let i = BONES.iter().position(|b| b.0 == bone).unwrap();
    pose.bones[i] = values.to_vec();
}

fn write_pair(dir: &Path, poses: &[Pose]) -> std::path::PathBuf {
    std::fs::write(dir.join("tiny.asf"), asf_text()).unwrap();
    let amc = dir.join("tiny_01.amc");
    std::fs::write(&amc, amc_text(poses)).unwrap();
    amc
}

fn assert_close(a: DVec3, b: DVec3, what: &str) {
    assert!(a.distance(b) < 1e-9, "{what}: {a} != {b}");
}

#[test]
fn joint_positions_match_the_hand_worked_ones() {
    let dir = tempfile::tempdir().unwrap();
    // Frame 1: rest pose moved to (1, 2, 3).
    let mut moved = rest_pose();
    moved.root[..3].copy_from_slice(&[1.0, 2.0, 3.0]);
    // Frame 2, root at the origin: lhumerus rx=90 about the x axis of its C = Rz(90), which
    // is the world y axis.
    let mut bent = rest_pose();
    set(&mut bent, "lhumerus", &[90.0, 0.0, 0.0]);
    let amc = write_pair(dir.path(), &[moved, bent]);
    let motion = load_motion(&amc, &ReadOptions::default()).unwrap();
    assert_eq!(motion.format, MotionFormat::AsfAmc);
    assert_eq!(motion.frame_count(), 2);
    assert!((motion.frame_time_secs - 1.0 / 120.0).abs() < 1e-15);
    let p = motion.joint_positions();
    let at = |f: usize, name: &str| p.get(f, motion.skeleton.find(name).unwrap()).unwrap();
    // Rest pose at (1,2,3): hip = root + (1,0,0); knee 4 below; ankle 4 below that; toe end 1
    // ahead. Spine 2+2 up to (1,6,3), clavicle 2 out, upper arm 3, forearm 3.
    assert_close(at(0, "lfemur"), DVec3::new(2.0, 2.0, 3.0), "left hip");
    assert_close(at(0, "ltibia"), DVec3::new(2.0, -2.0, 3.0), "left knee");
    assert_close(at(0, "lfoot"), DVec3::new(2.0, -6.0, 3.0), "left ankle");
    assert_close(at(0, "lfoot end"), DVec3::new(2.0, -6.0, 4.0), "left toe");
    assert_close(
        at(0, "lhumerus"),
        DVec3::new(3.0, 6.0, 3.0),
        "left shoulder",
    );
    assert_close(at(0, "lradius"), DVec3::new(6.0, 6.0, 3.0), "left elbow");
    assert_close(at(0, "lwrist"), DVec3::new(9.0, 6.0, 3.0), "left wrist");
    // Frame 2, root at the origin: the upper arm turns 90 degrees about world y, so (3,0,0)
    // becomes (0,0,-3): elbow (2,4,-3), wrist (2,4,-6), hand end (2,4,-7).
    assert_close(
        at(1, "lhumerus"),
        DVec3::new(2.0, 4.0, 0.0),
        "shoulder, bent",
    );
    assert_close(at(1, "lradius"), DVec3::new(2.0, 4.0, -3.0), "elbow, bent");
    assert_close(at(1, "lwrist"), DVec3::new(2.0, 4.0, -6.0), "wrist, bent");
    assert_close(
        at(1, "lwrist end"),
        DVec3::new(2.0, 4.0, -7.0),
        "hand end, bent",
    );
}

#[test]
fn acclaim_order_applies_the_first_listed_axis_first() {
    let dir = tempfile::tempdir().unwrap();
    // The root's C is the identity: with RX=90 and RY=90, X applies first.
    let mut pose = rest_pose();
    pose.root[3..6].copy_from_slice(&[90.0, 90.0, 0.0]);
    let amc = write_pair(dir.path(), &[pose]);
    let motion = load_motion(&amc, &ReadOptions::default()).unwrap();
    let p = motion.joint_positions();
    let at = |name: &str| p.get(0, motion.skeleton.find(name).unwrap()).unwrap();
    // The spine (0,2,0) goes to (0,0,2) after X, then to (2,0,0) after Y; read the BVH way
    // (Y first, then X) it would end at (0,0,2).
    assert_close(at("thorax"), DVec3::new(2.0, 0.0, 0.0), "thorax");
}

fn random_poses(count: usize, seed: u64) -> Vec<Pose> {
    let mut state = seed;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    (0..count)
        .map(|_| {
            let mut pose = rest_pose();
            for (i, v) in pose.root.iter_mut().enumerate() {
                *v = if i < 3 { 10.0 * next() } else { 80.0 * next() };
            }
            for values in &mut pose.bones {
                for v in values.iter_mut() {
                    *v = 60.0 * next();
                }
            }
            pose
        })
        .collect()
}

#[test]
fn the_same_poses_as_bvh_and_as_asf_amc_give_the_same_curves() {
    let dir = tempfile::tempdir().unwrap();
    let poses = random_poses(40, 11);
    let amc = write_pair(dir.path(), &poses);
    let bvh_path = dir.path().join("tiny.bvh");
    std::fs::write(&bvh_path, bvh_text(&poses)).unwrap();
    let from_amc = load_clip(&amc, &LoadOptions::default()).unwrap();
    let from_bvh = load_clip(&bvh_path, &LoadOptions::default()).unwrap();
    assert_eq!(from_amc.curves.len(), 40);
    let names = from_amc.mapping.describe(&from_amc.motion.skeleton);
    assert_eq!(names, from_bvh.mapping.describe(&from_bvh.motion.skeleton));
    let expected: Vec<(&str, &str)> = vec![
        ("l_shoulder", "lhumerus"),
        ("l_elbow", "lradius"),
        ("l_wrist", "lwrist"),
        ("l_hip", "lfemur"),
        ("l_knee", "ltibia"),
        ("l_ankle", "lfoot"),
    ];
    for (canonical, rig) in expected {
        assert!(
            names.iter().any(|(c, n)| c.name() == canonical && n == rig),
            "{canonical} -> {rig} in {names:?}"
        );
    }
    let mut worst: f64 = 0.0;
    let mut spread: f64 = 0.0;
    for k in 0..10 {
        let (a, b) = (from_amc.curves.curve(k), from_bvh.curves.curve(k));
        for (x, y) in a.iter().zip(b) {
            worst = worst.max((x - y).abs());
        }
        let (lo, hi) = a
            .iter()
            .fold((180.0f64, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
        spread = spread.max(hi - lo);
    }
    assert!(worst < 1e-6, "curves differ by {worst} degrees");
    assert!(spread > 20.0, "the poses move: spread {spread}");
}

/// HDM05's AMC files begin with a comment in Latin-1 (`#!OML:ASF X:\für Bonn\...`): such a
/// file reads as its UTF-8 copy.
#[test]
fn an_amc_with_a_latin1_comment_reads_as_its_utf8_copy() {
    let dir = tempfile::tempdir().unwrap();
    let amc = write_pair(dir.path(), &random_poses(5, 7));
    let text = std::fs::read_to_string(&amc).unwrap();
    let commented = format!("#!OML:ASF X:\\für Bonn\\Aufnahmen\\tiny.asf\n{text}");
    let latin1: Vec<u8> = commented
        .chars()
        .map(|c| u8::try_from(u32::from(c)).unwrap())
        .collect();
    assert!(std::str::from_utf8(&latin1).is_err());
    let (utf8_path, latin1_path) = (dir.path().join("utf8.amc"), dir.path().join("latin1.amc"));
    std::fs::write(&utf8_path, &commented).unwrap();
    std::fs::write(&latin1_path, &latin1).unwrap();
    let options = LoadOptions::default();
    let a = mocurve::library::load_clip(&utf8_path, &options).unwrap();
    let b = mocurve::library::load_clip(&latin1_path, &options).unwrap();
    assert_eq!(a.motion.frame_count(), 5);
    assert_eq!(a.curves, b.curves);
    assert_eq!(a.motion.values(), b.motion.values());
}

#[test]
fn the_skeleton_is_found_beside_the_amc() {
    let dir = tempfile::tempdir().unwrap();
    let amc = write_pair(dir.path(), &random_poses(2, 3));
    assert_eq!(find_skeleton(&amc), Some(dir.path().join("tiny.asf")));
    // With two skeletons, the one whose stem begins the AMC's stem.
    std::fs::write(dir.path().join("02.asf"), asf_text()).unwrap();
    std::fs::copy(&amc, dir.path().join("02_01.amc")).unwrap();
    assert_eq!(
        find_skeleton(&dir.path().join("02_01.amc")),
        Some(dir.path().join("02.asf"))
    );
    assert_eq!(find_skeleton(&amc), Some(dir.path().join("tiny.asf")));
    // --skeleton wins, and --fps sets the frame time.
    let other = tempfile::tempdir().unwrap();
    let lone = other.path().join("take.amc");
    std::fs::copy(&amc, &lone).unwrap();
    let missing = load_motion(&lone, &ReadOptions::default()).unwrap_err();
    assert!(missing.to_string().contains("--skeleton"), "{missing}");
    let options = LoadOptions {
        skeleton: Some(dir.path().join("tiny.asf")),
        amc_fps: 60.0,
        ..LoadOptions::default()
    };
    let motion = load_motion(&lone, &options.read_options()).unwrap();
    assert!((motion.frame_time_secs - 1.0 / 60.0).abs() < 1e-15);
}

#[test]
fn radians_in_the_asf_and_amc_are_read_as_radians() {
    let dir = tempfile::tempdir().unwrap();
    let mut pose = rest_pose();
    set(&mut pose, "lhumerus", &[90.0, 0.0, 0.0]);
    let amc = write_pair(dir.path(), &[pose]);
    let degrees = load_motion(&amc, &ReadOptions::default()).unwrap();
    let asf = asf_text().replace("angle deg", "angle rad");
    let asf = asf.replace(
        "axis 0 0 90 XYZ",
        &format!("axis 0 0 {} XYZ", 90f64.to_radians()),
    );
    let asf = asf.replace(
        "axis 0 0 20 XYZ",
        &format!("axis 0 0 {} XYZ", 20f64.to_radians()),
    );
    let asf = asf.replace(
        "axis 0 0 -90 XYZ",
        &format!("axis 0 0 {} XYZ", (-90f64).to_radians()),
    );
    let asf = asf.replace(
        "axis 0 0 -20 XYZ",
        &format!("axis 0 0 {} XYZ", (-20f64).to_radians()),
    );
    let asf = asf.replace(
        "axis -90 0 20 XYZ",
        &format!(
            "axis {} 0 {} XYZ",
            (-90f64).to_radians(),
            20f64.to_radians()
        ),
    );
    let asf = asf.replace(
        "axis -90 0 -20 XYZ",
        &format!(
            "axis {} 0 {} XYZ",
            (-90f64).to_radians(),
            (-20f64).to_radians()
        ),
    );
    std::fs::write(dir.path().join("tiny.asf"), asf).unwrap();
    let amc_text = std::fs::read_to_string(&amc).unwrap();
    let amc_text = amc_text.replace(":DEGREES", ":RADIANS").replace(
        "lhumerus 90 0 0",
        &format!("lhumerus {} 0 0", 90f64.to_radians()),
    );
    std::fs::write(&amc, amc_text).unwrap();
    let radians = load_motion(&amc, &ReadOptions::default()).unwrap();
    let (a, b) = (degrees.joint_positions(), radians.joint_positions());
    for j in 0..a.joint_count() {
        assert_close(a.get(0, j).unwrap(), b.get(0, j).unwrap(), "joint");
    }
}

#[test]
fn an_amc_line_with_the_wrong_number_of_values_names_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let amc = write_pair(dir.path(), &random_poses(2, 5));
    let text = std::fs::read_to_string(&amc).unwrap();
    let broken: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 7 {
                format!("{l} 1.0")
            } else {
                l.to_string()
            }
        })
        .collect();
    std::fs::write(&amc, broken.join("\n")).unwrap();
    let error = load_motion(&amc, &ReadOptions::default()).unwrap_err();
    assert_eq!(error.line, Some(8), "{error}");
    assert!(error.to_string().contains("tiny_01.amc:8:"), "{error}");
}

#[test]
fn parse_bvh_text_and_load_agree() {
    let path = common::test_data().join("good/minimal.bvh");
    let loaded = load_motion(&path, &ReadOptions::default()).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(parse_bvh_text(&path, &text).unwrap(), loaded);
}

/// The same poses with the whole take turned by `degrees` about `up` and shifted by `shift`,
/// worked out here (not by the library's `move_take`): root rotation G·R split again into
/// Acclaim's X, Y, Z angles, root position G·t + d.
fn moved_poses(poses: &[Pose], up: DVec3, degrees: f64, shift: DVec3) -> Vec<Pose> {
    let g = DQuat::from_axis_angle(up, degrees.to_radians());
    poses
        .iter()
        .map(|pose| {
            let r = pose.root;
            let q = g * acclaim(&['x', 'y', 'z'], &r[3..6]);
            let (z, y, x) = q.to_euler(EulerRot::ZYX);
            let t = g * DVec3::new(r[0], r[1], r[2]) + shift;
            Pose {
                root: [
                    t.x,
                    t.y,
                    t.z,
                    x.to_degrees(),
                    y.to_degrees(),
                    z.to_degrees(),
                ],
                bones: pose.bones.clone(),
            }
        })
        .collect()
}

#[test]
fn an_asf_amc_take_turned_and_moved_through_its_amc_text_keeps_every_feature() {
    let dir = tempfile::tempdir().unwrap();
    // Poses that change smoothly, so the root travels and turns as a take does.
    let poses: Vec<Pose> = (0..60)
        .map(|f| {
            let t = f as f64 / 59.0;
            let mut pose = rest_pose();
            pose.root = [8.0 * t, 0.5 * t, 3.0 * t * t, 5.0 * t, 120.0 * t, -4.0 * t];
            set(&mut pose, "lfemur", &[40.0 * (6.0 * t).sin(), 5.0, 0.0]);
            set(&mut pose, "rfemur", &[-40.0 * (6.0 * t).sin(), -5.0, 0.0]);
            set(&mut pose, "lhumerus", &[30.0 * (6.0 * t).cos(), 10.0, 20.0]);
            pose
        })
        .collect();
    let original = load_clip(&write_pair(dir.path(), &poses), &LoadOptions::default()).unwrap();
    let up = original.up_axis.vector();
    let spread = |k: usize| {
        let c = original.with_heading();
        let (lo, hi) = c
            .curve(k)
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
        hi - lo
    };
    assert!(
        spread(13) > 20.0,
        "the take turns: heading change spreads {}",
        spread(13)
    );
    for degrees in [37.0, 90.0, 200.0] {
        let shift = up.any_orthonormal_vector() * 300.0 + up * 2.0;
        let moved_dir = tempfile::tempdir().unwrap();
        let amc = write_pair(moved_dir.path(), &moved_poses(&poses, up, degrees, shift));
        let moved = load_clip(&amc, &LoadOptions::default()).unwrap();
        let (a, b) = (
            original.motion.joint_positions(),
            moved.motion.joint_positions(),
        );
        let g = DQuat::from_axis_angle(up, degrees.to_radians());
        let root = original.motion.skeleton.find("lfemur").unwrap();
        let (p, q) = (a.get(30, root).unwrap(), b.get(30, root).unwrap());
        assert!(
            (g * p + shift).distance(q) < 1e-6,
            "moved rigidly: {p} -> {q}"
        );
        common::assert_same_features(&original, &moved, &format!("tiny.amc {degrees}°"));
    }
}
