//! FBX and glTF as animators export them: every file of ../shared/mocap/fbx and gltf has the
//! curves of its BVH twin, a library mixing the three formats finds each motion's twins first,
//! a file of another exporter (Maya, committed) loads and maps, a file of several animations is
//! several clips.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::library::{Clip, LoadOptions, load_clip, load_clips};
use mocurve::motion::{CanonicalJoint, MotionFormat};
use mocurve::search::{
    BoundMode, CostMode, IndexParams, NoSink, QueryKind, ScanOptions, SearchIndex, scan,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// The working length the curves are compared at (the query default).
const LENGTH: usize = 128;

/// The largest difference allowed between a file's curves and its BVH twin's, in degrees. The
/// measured largest over all 62 files and ten curves is printed by the test (0.0051°, a GLB's
/// right forearm, as docs/results.md §11 gives it); this leaves room and is still far below what a
/// wrong joint, axis or frame would give (degrees).
const TOLERANCE_DEG: f64 = 0.05;

fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    files.sort();
    files
}

/// The BVH of the same stem in bandai1/ or odd/.
fn twin(mocap: &Path, file: &Path) -> PathBuf {
    let stem = file.file_stem().unwrap().to_string_lossy().to_string();
    ["bandai1", "odd"]
        .iter()
        .map(|d| mocap.join(d).join(format!("{stem}.bvh")))
        .find(|p| p.is_file())
        .unwrap_or_else(|| panic!("no BVH twin of {}", file.display()))
}

/// The largest difference of two clips' curves at the working length, and the curve it is on.
fn largest_difference(a: &Clip, b: &Clip) -> (f64, usize) {
    let (ra, rb) = (a.curves.resampled(LENGTH), b.curves.resampled(LENGTH));
    let mut worst = (0.0, 0);
    for k in 0..ra.curve_count() {
        for (x, y) in ra.curve(k).iter().zip(rb.curve(k)) {
            let d = (x - y).abs();
            if d > worst.0 {
                worst = (d, k);
            }
        }
    }
    worst
}

#[test]
fn every_fbx_and_glb_file_has_the_curves_of_its_bvh_twin() {
    let Some(mocap) = common::mocap_dir() else {
        return;
    };
    let options = LoadOptions::default();
    let mut worst: (f64, String) = (0.0, String::new());
    let mut count = 0;
    for (folder, ext, format) in [
        ("fbx", "fbx", MotionFormat::Fbx),
        ("gltf", "glb", MotionFormat::Gltf),
    ] {
        let list = files(&mocap.join(folder), ext);
        assert_eq!(list.len(), 31, "{folder}");
        for file in list {
            let clip = load_clip(&file, &options).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(clip.motion.format, format);
            assert_eq!(clip.mapping.describe(&clip.motion.skeleton).len(), 14);
            let bvh = load_clip(&twin(&mocap, &file), &options).unwrap();
            assert_eq!(
                clip.motion.frame_count(),
                bvh.motion.frame_count(),
                "{}",
                file.display()
            );
            assert!(
                (clip.motion.frame_time_secs - bvh.motion.frame_time_secs).abs() < 1e-4,
                "{}: {} s a frame against {}",
                file.display(),
                clip.motion.frame_time_secs,
                bvh.motion.frame_time_secs
            );
            let (d, k) = largest_difference(&clip, &bvh);
            assert!(
                d < TOLERANCE_DEG,
                "{}: curve {} differs by {d}°",
                file.display(),
                clip.curves.names()[k]
            );
            if d > worst.0 {
                worst = (
                    d,
                    format!("{} ({})", file.display(), clip.curves.names()[k]),
                );
            }
            count += 1;
        }
    }
    eprintln!(
        "{count} files; largest difference from the BVH twin at length {LENGTH}: {:.6}° in {}",
        worst.0, worst.1
    );
}

#[test]
fn a_mixed_library_finds_every_motions_twins_first() {
    let Some(mocap) = common::mocap_dir() else {
        return;
    };
    let options = LoadOptions::default();
    let mut paths: Vec<PathBuf> = files(&mocap.join("bandai1"), "bvh");
    let fbx = files(&mocap.join("fbx"), "fbx");
    let glb = files(&mocap.join("gltf"), "glb");
    let odd_twins: Vec<PathBuf> = fbx
        .iter()
        .map(|f| twin(&mocap, f))
        .filter(|p| p.starts_with(mocap.join("odd")))
        .collect();
    paths.extend(odd_twins);
    paths.extend(fbx.iter().cloned());
    paths.extend(glb.iter().cloned());
    let clips: Vec<Clip> = paths
        .iter()
        .map(|p| load_clip(p, &options).unwrap())
        .collect();
    let curves: Vec<_> = clips.iter().map(|c| c.curves.clone()).collect();
    let index = SearchIndex::build(&curves, IndexParams::default()).unwrap();
    let position = |p: &Path| paths.iter().position(|q| q == p).unwrap();
    let ranked = |q: usize, also: Option<usize>| {
        let options = ScanOptions {
            kind: QueryKind::Nearest(3),
            bound: BoundMode::Cascade,
            cost: CostMode::Paper,
            exclude: std::iter::once(q).chain(also).collect(),
            ..ScanOptions::default()
        };
        scan(
            &index,
            &index.motions[q],
            &options,
            &AtomicBool::new(false),
            &NoSink,
        )
        .unwrap()
        .matches
    };
    let mut largest_twin = 0.0f64;
    let mut smallest_other = f64::INFINITY;
    for (file, other_format) in fbx
        .iter()
        .zip(&glb)
        .flat_map(|(f, g)| [(f, g.clone()), (g, f.clone())])
    {
        let q = position(file);
        let bvh = position(&twin(&mocap, file));
        let other = position(&other_format);
        let m = ranked(q, None);
        let top: Vec<usize> = m.iter().take(2).map(|m| m.motion).collect();
        assert!(
            top.contains(&bvh) && top.contains(&other),
            "{}: ranks 1 and 2 are {:?}, not its twins",
            file.display(),
            top.iter()
                .map(|&i| paths[i].display().to_string())
                .collect::<Vec<_>>()
        );
        largest_twin = largest_twin.max(m[1].distance);
        smallest_other = smallest_other.min(m[2].distance);
        // Its other twin (the same Blender export in the other format, the nearest of the two
        // by rounding) left out, the BVH twin is first.
        let m = ranked(q, Some(other));
        assert_eq!(m[0].motion, bvh, "{}", file.display());
        assert!(m[0].distance * 100.0 < m[1].distance);
    }
    for f in &fbx {
        let bvh = twin(&mocap, f);
        let glb_twin = glb.iter().find(|g| g.file_stem() == f.file_stem()).unwrap();
        let m = ranked(position(&bvh), None);
        let top: Vec<usize> = m.iter().take(2).map(|m| m.motion).collect();
        assert!(
            top.contains(&position(f)) && top.contains(&position(glb_twin)),
            "{}: ranks 1 and 2 are {:?}",
            bvh.display(),
            top.iter()
                .map(|&i| paths[i].display().to_string())
                .collect::<Vec<_>>()
        );
        largest_twin = largest_twin.max(m[1].distance);
        smallest_other = smallest_other.min(m[2].distance);
    }
    // Near 0: a twin's distance is rounding, any other motion's is a real difference.
    assert!(
        largest_twin * 100.0 < smallest_other,
        "twins at up to {largest_twin}, the nearest other motion at {smallest_other}"
    );
    eprintln!(
        "{} motions; 62 FBX/GLB queries and 31 BVH queries find their twins at ranks 1-2, the \
         BVH twin first with the other format's left out; twins' distance at most \
         {largest_twin:.4}, the nearest other motion at {smallest_other:.1}",
        paths.len()
    );
}

#[test]
fn a_maya_fbx_loads_and_maps_to_the_14_joints() {
    let path = common::test_data().join("exporters/maya_kenney_character_7700_binary.fbx");
    let clip = load_clip(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(clip.motion.format, MotionFormat::Fbx);
    // Its stack runs 0 to 0.833 s (keys to 0.667 s): 21 frames at the file's 24 fps, both ends
    // included.
    assert_eq!(clip.motion.frame_count(), 21);
    assert!((clip.motion.frame_time_secs - 1.0 / 24.0).abs() < 1e-9);
    let described = clip.mapping.describe(&clip.motion.skeleton);
    let name = |j: CanonicalJoint| {
        described
            .iter()
            .find(|(c, _)| *c == j)
            .map(|(_, n)| n.clone())
            .unwrap()
    };
    assert_eq!(name(CanonicalJoint::LElbow), "LeftForeArm");
    assert_eq!(name(CanonicalJoint::RKnee), "RightLeg");
    assert_eq!(name(CanonicalJoint::LWrist), "LeftHand");
    assert_eq!(name(CanonicalJoint::RAnkle), "RightFoot");
    // A human's proportions: the thigh about as long as the shin, the upper arm as the forearm.
    let positions = clip.motion.joint_positions();
    let at = |j: CanonicalJoint| clip.mapping.position(j, positions.frame(0));
    let thigh = (at(CanonicalJoint::LHip) - at(CanonicalJoint::LKnee)).length();
    let shin = (at(CanonicalJoint::LKnee) - at(CanonicalJoint::LAnkle)).length();
    let upper = (at(CanonicalJoint::RShoulder) - at(CanonicalJoint::RElbow)).length();
    let fore = (at(CanonicalJoint::RElbow) - at(CanonicalJoint::RWrist)).length();
    assert!((0.6..1.6).contains(&(thigh / shin)), "{thigh} {shin}");
    assert!((0.6..1.6).contains(&(upper / fore)), "{upper} {fore}");
    // Standing: the chest above the root along the detected up axis.
    let up = clip.up_axis.vector();
    assert!((at(CanonicalJoint::Chest) - at(CanonicalJoint::Root)).dot(up) > 0.0);
    for k in 0..10 {
        assert!(
            clip.curves
                .curve(k)
                .iter()
                .all(|a| (0.0..=180.0).contains(a))
        );
    }
}

#[test]
fn a_file_of_one_stack_is_one_clip_named_as_the_file() {
    let path = common::test_data().join("exporters/maya_kenney_character_7700_binary.fbx");
    let clips = load_clips(&path, &LoadOptions::default()).unwrap();
    assert_eq!(clips.len(), 1, "one stack, one clip");
    assert_eq!(
        clips[0].motion.source, path,
        "a single stack keeps the file's name"
    );
}

/// ASCII FBX 7.4 from Maya with a HumanIK rig (`Character1_LeftUpLeg`, ...), in its T-pose:
/// read, mapped to the 14 joints, the arms out level (upper arms at 90° to the trunk) and the
/// legs straight down (thighs at 180°).
#[test]
fn an_ascii_fbx_of_a_humanik_rig_maps_and_stands_in_its_t_pose() {
    let path = common::test_data().join("exporters/maya_human_ik_7400_ascii.fbx");
    assert!(
        std::fs::read(&path)
            .unwrap()
            .starts_with(b"; FBX 7.4.0 project file")
    );
    let clip = load_clip(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(clip.motion.format, MotionFormat::Fbx);
    assert_eq!(clip.motion.skeleton.joints.len(), 62);
    let described = clip.mapping.describe(&clip.motion.skeleton);
    assert!(
        described
            .iter()
            .any(|(j, n)| *j == CanonicalJoint::LHip && n == "Character1_LeftUpLeg"),
        "{described:?}"
    );
    for (curve, angle) in [
        ("l_upper_arm", 90.0),
        ("r_upper_arm", 90.0),
        ("l_thigh", 180.0),
        ("r_thigh", 180.0),
    ] {
        let values = clip.curves.by_name(curve).unwrap();
        assert!(
            values.iter().all(|v| (v - angle).abs() < 0.5),
            "{curve}: {:?}",
            &values[..3]
        );
    }
}

/// An FBX of two animation stacks is two clips, `FILE#Take 001` and `FILE#Take 002`, each
/// sampled over its own stack's time span: the Maya ASCII file given a second stack (a copy of
/// the first over half its time, with a layer of its own holding the same curves).
#[test]
fn an_fbx_of_two_stacks_is_two_clips_over_their_own_spans() {
    let source = common::test_data().join("exporters/maya_human_ik_7400_ascii.fbx");
    let bytes = std::fs::read(&source).unwrap();
    assert!(bytes.is_ascii());
    let mut text = String::from_utf8(bytes).unwrap();
    let (stack_id, layer_id) = ("2376895519472", "2376790115088");
    let stack_at = text
        .find(&format!("\tAnimationStack: {stack_id},"))
        .unwrap();
    let stack_end = stack_at + text[stack_at..].find("\n\t}\n").unwrap() + 4;
    let stack = text[stack_at..stack_end].to_string();
    let second = stack
        .replace(stack_id, "1000000000001")
        .replace("Take 001", "Take 002")
        .replace("230930790000", "115465395000");
    text.insert_str(stack_end, &second);
    let layer = format!("\tAnimationLayer: {layer_id}, \"AnimLayer::BaseLayer\", \"\" {{\n\t}}\n");
    let layer_at = text.find(&layer).unwrap() + layer.len();
    text.insert_str(layer_at, &layer.replace(layer_id, "1000000000002"));
    let mut connections = String::new();
    for line in text.lines() {
        if let Some(node) = line
            .strip_prefix("\tC: \"OO\",")
            .and_then(|rest| rest.strip_suffix(&format!(",{layer_id}")))
        {
            connections.push_str(&format!("\tC: \"OO\",{node},1000000000002\n"));
        }
    }
    assert!(connections.lines().count() > 200);
    connections.push_str("\tC: \"OO\",1000000000002,1000000000001\n");
    let anchor = format!("\tC: \"OO\",{layer_id},{stack_id}\n");
    let at = text.find(&anchor).unwrap() + anchor.len();
    text.insert_str(at, &connections);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("two_stacks.fbx");
    std::fs::write(&path, text).unwrap();
    let clips = load_clips(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<String> = clips
        .iter()
        .map(|c| c.motion.source.display().to_string())
        .collect();
    assert_eq!(
        names,
        [
            format!("{}#Take 001", path.display()),
            format!("{}#Take 002", path.display())
        ]
    );
    let one = load_clip(&source, &LoadOptions::default()).unwrap();
    assert_eq!(clips[0].motion.frame_count(), one.motion.frame_count());
    assert_eq!(clips[0].curves, one.curves);
    // Half the span: 0.042 s to 2.5 s at 24 fps.
    assert_eq!(clips[1].motion.frame_count(), 60);
}
