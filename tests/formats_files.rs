//! glTF files the tests write from a real BVH clip (several animations, the three kinds of
//! buffer, three interpolations), Latin-1 text as archives write it, and bad FBX and glTF input:
//! truncated and byte-flipped copies, a missing buffer, files with no skeletal animation.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use common::gltf_writer::{Clip as GltfClip, Storage, write};
use mocurve::library::{Clip, Library, LoadOptions, load_clip, load_clips};
use mocurve::motion::LoadErrorKind as K;
use std::path::PathBuf;

/// How far curves from f32 keys may be from the f64 BVH's, in degrees (measured: 0.0012).
const F32_DEG: f64 = 0.005;

/// A real clip: bandai1's guide, else the committed minimal BVH.
fn source_bvh() -> PathBuf {
    match common::mocap_dir() {
        Some(dir) => dir.join("bandai1/dataset-1_guide_active_001.bvh"),
        None => common::test_data().join("good/minimal.bvh"),
    }
}

fn bvh_clip() -> Clip {
    load_clip(&source_bvh(), &LoadOptions::default()).unwrap()
}

/// The largest difference of two clips' raw curves, frame by frame, `b` from frame `offset`.
fn difference_from(a: &Clip, b: &Clip, offset: usize) -> f64 {
    let mut worst = 0.0f64;
    for k in 0..a.curves.curve_count() {
        let (x, y) = (a.curves.curve(k), b.curves.curve(k));
        assert!(offset + x.len() <= y.len());
        for (i, v) in x.iter().enumerate() {
            worst = worst.max((v - y[offset + i]).abs());
        }
    }
    worst
}

#[test]
fn two_animations_are_two_clips_named_file_hash_animation() {
    let bvh = bvh_clip();
    let frames = bvh.motion.frame_count();
    let half = frames / 2;
    let clips = [
        GltfClip {
            name: "first half",
            frames: 0..half,
            interpolation: "LINEAR",
        },
        GltfClip {
            name: "second/half",
            frames: half..frames,
            interpolation: "CUBICSPLINE",
        },
    ];
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("two.glb");
    std::fs::write(&path, write(&bvh.motion, &clips, Storage::Glb).0).unwrap();
    let loaded = load_clips(&path, &LoadOptions::default()).unwrap();
    assert_eq!(loaded.len(), 2);
    let names: Vec<String> = loaded
        .iter()
        .map(|c| c.motion.source.display().to_string())
        .collect();
    assert_eq!(
        names,
        [
            format!("{}#first half", path.display()),
            format!("{}#second_half", path.display())
        ]
    );
    assert_eq!(loaded[0].motion.frame_count(), half);
    assert_eq!(loaded[1].motion.frame_count(), frames - half);
    // f32 keys: the curves agree with the BVH's to a few thousandths of a degree (most of it
    // where an angle is near 0 or 180, where acos magnifies rounding).
    assert!(difference_from(&loaded[0], &bvh, 0) < F32_DEG);
    assert!(difference_from(&loaded[1], &bvh, half) < F32_DEG);
    // Each clip is addressable by its name; the file alone names no single clip.
    let second = PathBuf::from(format!("{}#second_half", path.display()));
    let one = load_clip(&second, &LoadOptions::default()).unwrap();
    assert_eq!(one.curves, loaded[1].curves);
    let error = load_clip(&path, &LoadOptions::default()).unwrap_err();
    assert!(matches!(error.kind, K::SeveralAnimations { ref names } if names.len() == 2));
    let missing = PathBuf::from(format!("{}#third", path.display()));
    let error = load_clip(&missing, &LoadOptions::default()).unwrap_err();
    assert!(matches!(error.kind, K::UnknownAnimation { .. }), "{error}");
    // A folder lists both clips.
    let library = Library::load(dir.path(), &LoadOptions::default(), &|_| {});
    assert_eq!(library.clips.len(), 2);
}

#[test]
fn external_embedded_and_binary_buffers_and_step_keys_give_the_same_curves() {
    let bvh = bvh_clip();
    let frames = bvh.motion.frame_count();
    let dir = tempfile::tempdir().unwrap();
    let whole = |interpolation| {
        [GltfClip {
            name: "take",
            frames: 0..frames,
            interpolation,
        }]
    };
    let (json, bin) = write(
        &bvh.motion,
        &whole("LINEAR"),
        Storage::External("take data.bin"),
    );
    let external = dir.path().join("external.gltf");
    std::fs::write(&external, json).unwrap();
    std::fs::write(dir.path().join("take data.bin"), bin).unwrap();
    let embedded = dir.path().join("embedded.gltf");
    std::fs::write(
        &embedded,
        write(&bvh.motion, &whole("STEP"), Storage::Embedded).0,
    )
    .unwrap();
    let glb = dir.path().join("binary.glb");
    std::fs::write(&glb, write(&bvh.motion, &whole("LINEAR"), Storage::Glb).0).unwrap();
    for path in [&external, &embedded, &glb] {
        let clip = load_clip(path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(clip.motion.frame_count(), frames, "{}", path.display());
        let d = difference_from(&clip, &bvh, 0);
        assert!(d < F32_DEG, "{}: {d}", path.display());
    }
    // With the buffer gone the .gltf is a typed error naming it and the missing .bin.
    std::fs::remove_file(dir.path().join("take data.bin")).unwrap();
    let error = load_clip(&external, &LoadOptions::default()).unwrap_err();
    assert_eq!(error.path, external);
    assert!(matches!(error.kind, K::Io(_)), "{error}");
    assert!(error.to_string().contains("take data.bin"), "{error}");
}

#[test]
fn a_sampling_rate_asked_for_resamples_the_keys() {
    let bvh = bvh_clip();
    let frames = bvh.motion.frame_count();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("take.glb");
    let clip = [GltfClip {
        name: "take",
        frames: 0..frames,
        interpolation: "LINEAR",
    }];
    std::fs::write(&path, write(&bvh.motion, &clip, Storage::Glb).0).unwrap();
    let options = LoadOptions {
        sample_fps: Some(60.0),
        ..LoadOptions::default()
    };
    let fast = load_clip(&path, &options).unwrap();
    assert!((fast.motion.frame_time_secs - 1.0 / 60.0).abs() < 1e-12);
    let own_rate = (1.0 / bvh.motion.frame_time_secs).round();
    let expected = ((frames - 1) as f64 * 60.0 / own_rate).round() as usize + 1;
    assert_eq!(fast.motion.frame_count(), expected);
    // Every second frame of the 60 fps clip is a key of the 30 fps one.
    let at_keys = fast.curves.curve(0).iter().step_by(2).copied();
    let keys = bvh.curves.curve(0).iter().copied();
    assert!(at_keys.zip(keys).all(|(a, b)| (a - b).abs() < F32_DEG));
}

/// Latin-1 bytes of a UTF-8 text (every character below U+0100).
fn latin1(text: &str) -> Vec<u8> {
    text.chars()
        .map(|c| u8::try_from(u32::from(c)).unwrap())
        .collect()
}

#[test]
fn a_latin1_bvh_reads_as_its_utf8_copy_and_binary_stays_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = std::fs::read_to_string(common::test_data().join("good/minimal.bvh")).unwrap();
    // BVH has no comment syntax, but archives put notes in joint names; a Latin-1 name then.
    let renamed = bvh.replacen("ROOT ", "ROOT Hüfte_", 1);
    let (utf8, latin) = (dir.path().join("utf8.bvh"), dir.path().join("latin1.bvh"));
    std::fs::write(&utf8, &renamed).unwrap();
    std::fs::write(&latin, latin1(&renamed)).unwrap();
    assert!(std::str::from_utf8(&std::fs::read(&latin).unwrap()).is_err());
    let (a, b) = (
        load_clip(&utf8, &LoadOptions::default()).unwrap(),
        load_clip(&latin, &LoadOptions::default()).unwrap(),
    );
    assert_eq!(a.curves, b.curves);
    assert!(b.motion.skeleton.joints[0].name.starts_with("Hüfte_"));

    // A real binary file stays an error.
    let binary = dir.path().join("binary.bvh");
    std::fs::write(&binary, [0x42, 0x56, 0x00, 0x01, 0xff, 0x10]).unwrap();
    let error = load_clip(&binary, &LoadOptions::default()).unwrap_err();
    assert!(matches!(error.kind, K::NotText { byte: 2 }), "{error}");
}

/// The rigs these files carry: bandai1's joints renamed as Mixamo's (`mixamorig:LeftForeArm`)
/// and as UE4's mannequin (`lowerarm_l`) in a GLB map to the same 14 joints, with the BVH's
/// curves.
#[test]
fn mixamo_and_ue4_names_in_a_glb_map_to_the_14_joints() {
    let bvh = bvh_clip();
    if bvh.motion.skeleton.find("UpperArm_L").is_none() {
        eprintln!("skipping: needs bandai1's rig");
        return;
    }
    let rigs: [(&str, [(&str, &str); 21]); 2] = [
        (
            "mixamorig:",
            [
                ("joint_Root", "Root"),
                ("Hips", "Hips"),
                ("Spine", "Spine"),
                ("Chest", "Spine1"),
                ("Neck", "Neck"),
                ("Head", "Head"),
                ("Shoulder_L", "LeftShoulder"),
                ("UpperArm_L", "LeftArm"),
                ("LowerArm_L", "LeftForeArm"),
                ("Hand_L", "LeftHand"),
                ("Shoulder_R", "RightShoulder"),
                ("UpperArm_R", "RightArm"),
                ("LowerArm_R", "RightForeArm"),
                ("Hand_R", "RightHand"),
                ("UpperLeg_L", "LeftUpLeg"),
                ("LowerLeg_L", "LeftLeg"),
                ("Foot_L", "LeftFoot"),
                ("Toes_L", "LeftToeBase"),
                ("UpperLeg_R", "RightUpLeg"),
                ("LowerLeg_R", "RightLeg"),
                ("Foot_R", "RightFoot"),
            ],
        ),
        (
            "",
            [
                ("joint_Root", "root"),
                ("Hips", "pelvis"),
                ("Spine", "spine_01"),
                ("Chest", "spine_02"),
                ("Neck", "neck_01"),
                ("Head", "head"),
                ("Shoulder_L", "clavicle_l"),
                ("UpperArm_L", "upperarm_l"),
                ("LowerArm_L", "lowerarm_l"),
                ("Hand_L", "hand_l"),
                ("Shoulder_R", "clavicle_r"),
                ("UpperArm_R", "upperarm_r"),
                ("LowerArm_R", "lowerarm_r"),
                ("Hand_R", "hand_r"),
                ("UpperLeg_L", "thigh_l"),
                ("LowerLeg_L", "calf_l"),
                ("Foot_L", "foot_l"),
                ("Toes_L", "ball_l"),
                ("UpperLeg_R", "thigh_r"),
                ("LowerLeg_R", "calf_r"),
                ("Foot_R", "foot_r"),
            ],
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    let frames = bvh.motion.frame_count();
    for (prefix, names) in rigs {
        let mut motion = bvh.motion.clone();
        for joint in &mut motion.skeleton.joints {
            if let Some((_, to)) = names.iter().find(|(from, _)| *from == joint.name) {
                joint.name = format!("{prefix}{to}");
            } else if joint.name == "Toes_R" {
                joint.name = format!(
                    "{prefix}{}",
                    if prefix.is_empty() {
                        "ball_r"
                    } else {
                        "RightToeBase"
                    }
                );
            }
        }
        let clip = [GltfClip {
            name: "take",
            frames: 0..frames,
            interpolation: "LINEAR",
        }];
        let path = dir.path().join(format!("rig{}.glb", prefix.len()));
        std::fs::write(&path, write(&motion, &clip, Storage::Glb).0).unwrap();
        let loaded = load_clip(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let described: Vec<(String, String)> = loaded
            .mapping
            .describe(&loaded.motion.skeleton)
            .into_iter()
            .map(|(j, n)| (j.name().to_string(), n))
            .collect();
        let expected = |canonical: &str, bandai: &str| {
            let to = names.iter().find(|(from, _)| *from == bandai).unwrap().1;
            assert!(
                described.contains(&(canonical.to_string(), format!("{prefix}{to}"))),
                "{prefix}{to} as {canonical}: {described:?}"
            );
        };
        expected("l_shoulder", "UpperArm_L");
        expected("l_elbow", "LowerArm_L");
        expected("l_wrist", "Hand_L");
        expected("r_hip", "UpperLeg_R");
        expected("r_knee", "LowerLeg_R");
        expected("r_ankle", "Foot_R");
        let d = difference_from(&loaded, &bvh, 0);
        assert!(d < F32_DEG, "{}: {d}", path.display());
    }
}

/// A file of two animations through the feature index and the command line: both clips are
/// entries (reused as such when the file is unchanged, parsed again when it changes), their
/// labels come from the file's row, and `query --query FILE#NAME` leaves that clip out and finds
/// the other half of the take.
#[test]
fn a_file_of_two_animations_through_the_index_and_the_query_command() {
    use mocurve::library::cache::FeatureCache;
    use mocurve::search::IndexParams;
    let bvh = bvh_clip();
    let frames = bvh.motion.frame_count();
    let data = tempfile::tempdir().unwrap();
    let cache_dir = tempfile::tempdir().unwrap();
    let clips = [
        GltfClip {
            name: "a",
            frames: 0..frames / 2,
            interpolation: "LINEAR",
        },
        GltfClip {
            name: "b",
            frames: frames / 2..frames,
            interpolation: "LINEAR",
        },
    ];
    let path = data.path().join("take.glb");
    std::fs::write(&path, write(&bvh.motion, &clips, Storage::Glb).0).unwrap();
    std::fs::copy(source_bvh(), data.path().join("take.bvh")).unwrap();
    std::fs::write(
        data.path().join("labels.csv"),
        "file,content\ntake.glb,guide\n",
    )
    .unwrap();
    let cache = FeatureCache::new(cache_dir.path());
    let params = IndexParams::default();
    let open = || {
        cache
            .open(data.path(), &LoadOptions::default(), params)
            .unwrap()
    };
    let cold = open();
    let names: Vec<String> = cold
        .entries
        .iter()
        .map(|e| e.path.file_name().unwrap().to_string_lossy().to_string())
        .collect();
    assert_eq!(names, ["take.bvh", "take.glb#a", "take.glb#b"]);
    assert_eq!(
        cold.labels,
        [None, Some("guide".into()), Some("guide".into())]
    );
    assert_eq!((cold.report.parsed, cold.report.reused), (2, 0));
    let warm = open();
    assert_eq!((warm.report.parsed, warm.report.reused), (0, 2));
    assert_eq!(warm.entries, cold.entries);
    assert_eq!(warm.index, cold.index);
    // The file rewritten with one animation: one clip, named as the file.
    std::thread::sleep(std::time::Duration::from_millis(20));
    std::fs::write(&path, write(&bvh.motion, &clips[..1], Storage::Glb).0).unwrap();
    let changed = open();
    assert_eq!(changed.report.parsed, 1);
    let names: Vec<_> = changed.entries.iter().map(|e| e.path.clone()).collect();
    assert_eq!(names, [data.path().join("take.bvh"), path.clone()]);

    std::fs::write(&path, write(&bvh.motion, &clips, Storage::Glb).0).unwrap();
    let query = format!("{}#b", path.display());
    let (code, stdout, stderr) = common::mocurve(&[
        "query",
        "--library",
        data.path().to_str().unwrap(),
        "--query",
        &query,
        "--no-cache",
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let files: Vec<&str> = report["matches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["file"].as_str().unwrap())
        .collect();
    assert_eq!(files.len(), 2, "{files:?}");
    assert!(!files.iter().any(|f| f.ends_with("#b")), "{files:?}");
    let (code, stdout, stderr) = common::mocurve(&["inspect", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("take.glb#a") && stdout.contains("take.glb#b"),
        "{stdout}"
    );
    let (code, stdout, stderr) = common::mocurve(&["inspect", "--json", &query]);
    assert_eq!(code, 0, "{stderr}");
    let records: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(records.as_array().unwrap().len(), 1);
    assert_eq!(records[0]["file"], query.as_str());
    assert_eq!(records[0]["format"], "gltf");
    let (code, _, stderr) = common::mocurve(&[
        "query",
        "--library",
        data.path().to_str().unwrap(),
        "--query",
        path.to_str().unwrap(),
        "--no-cache",
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("2 animations (a, b)"), "{stderr}");
}
