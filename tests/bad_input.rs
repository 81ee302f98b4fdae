//! The bad-input corpus: every file gives a typed error that names the file and the line.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::library::{Library, LoadOptions, load_clip};
use mocurve::motion::LoadErrorKind as K;
use std::path::Path;

fn check(name: &str, line: Option<usize>, kind: fn(&K) -> bool) {
    let path = common::test_data().join("bad").join(name);
    let error = match load_clip(&path, &LoadOptions::default()) {
        Ok(_) => panic!("{name} loaded"),
        Err(e) => e,
    };
    assert!(
        kind(&error.kind),
        "{name}: unexpected kind {:?}",
        error.kind
    );
    assert_eq!(error.line, line, "{name}: {error}");
    let text = error.to_string();
    let file_named = text.contains(name)
        || (name.ends_with(".amc") && text.contains(&name.replace("_01.amc", ".asf")));
    assert!(file_named, "{name}: the message names the file: {text}");
    if let Some(line) = line {
        assert!(text.contains(&format!(":{line}: ")), "{name}: {text}");
    }
}

#[test]
fn each_bad_file_gives_its_typed_error_at_its_line() {
    check("empty.bvh", None, |k| matches!(k, K::Empty));
    check("whitespace_only.bvh", None, |k| matches!(k, K::Empty));
    // A PNG: its first byte no text holds (bytes above 0x7F read as Latin-1) is the 0x0E at
    // offset 50, on line 3.
    check("binary_garbage.bvh", Some(3), |k| {
        matches!(k, K::NotText { byte: 50 })
    });
    check("truncated_hierarchy.bvh", Some(70), |k| {
        matches!(k, K::UnexpectedEof { .. })
    });
    check("truncated_motion.bvh", Some(93), |k| {
        matches!(
            k,
            K::MissingFrames {
                declared: 10,
                found: 3
            }
        )
    });
    check("too_few_values.bvh", Some(92), |k| {
        matches!(
            k,
            K::ValueCount {
                expected: 45,
                found: 44
            }
        )
    });
    check("too_many_values.bvh", Some(93), |k| {
        matches!(
            k,
            K::ValueCount {
                expected: 45,
                found: 46
            }
        )
    });
    check(
        "non_numeric.bvh",
        Some(92),
        |k| matches!(k, K::BadNumber { token } if token == "12.5abc"),
    );
    check("nan_value.bvh", Some(91), |k| {
        matches!(k, K::NonFinite { .. })
    });
    check("inf_value.bvh", Some(93), |k| {
        matches!(k, K::NonFinite { .. })
    });
    check("overflow_value.bvh", Some(93), |k| {
        matches!(k, K::NonFinite { .. })
    });
    check("negative_frames.bvh", Some(89), |k| {
        matches!(k, K::BadFrameCount { .. })
    });
    check("zero_frames.bvh", Some(89), |k| {
        matches!(k, K::BadFrameCount { .. })
    });
    check("absurd_frames.bvh", Some(89), |k| {
        matches!(k, K::BadFrameCount { .. })
    });
    check("huge_frames.bvh", Some(93), |k| {
        matches!(
            k,
            K::MissingFrames {
                declared: 4_000_000_000,
                found: 3
            }
        )
    });
    check("extra_frames.bvh", Some(93), |k| {
        matches!(k, K::ExtraFrames { declared: 2 })
    });
    check("zero_frame_time.bvh", Some(90), |k| {
        matches!(k, K::BadFrameTime { .. })
    });
    check("negative_frame_time.bvh", Some(90), |k| {
        matches!(k, K::BadFrameTime { .. })
    });
    check("nan_frame_time.bvh", Some(90), |k| {
        matches!(k, K::BadFrameTime { .. })
    });
    check("missing_frame_time.bvh", Some(90), |k| {
        matches!(k, K::Syntax { .. })
    });
    check(
        "channels_7.bvh",
        Some(5),
        |k| matches!(k, K::ChannelCount { count } if count == "7"),
    );
    check(
        "unknown_channel.bvh",
        Some(5),
        |k| matches!(k, K::UnknownChannel { name } if name == "Qrotation"),
    );
    check("unbalanced_open.bvh", Some(87), |k| {
        matches!(k, K::UnbalancedBraces(_))
    });
    check("unbalanced_close.bvh", Some(50), |k| {
        matches!(k, K::UnbalancedBraces(_))
    });
    check("no_root.bvh", Some(2), |k| matches!(k, K::NoRoot));
    check("joint_before_root.bvh", Some(2), |k| {
        matches!(k, K::Syntax { .. })
    });
    check("no_hierarchy.bvh", Some(1), |k| {
        matches!(k, K::Syntax { .. })
    });
    check(
        "digit_line.bvh",
        Some(1),
        |k| matches!(k, K::Syntax { found, .. } if found.len() < 100),
    );
    // Found by the gltf fuzz target: a GLB whose header declares fewer bytes than itself.
    check(
        "glb_short_length.glb",
        None,
        |k| matches!(k, K::Malformed { message, .. } if message.contains("fewer than")),
    );
    check("zero_length_bones.bvh", None, |k| {
        matches!(k, K::ZeroLengthBone { .. })
    });
    check("missing_knee.bvh", None, |k| {
        matches!(k, K::IncompleteMapping { missing, joints }
            if missing == &["l_knee", "r_knee"] && joints.iter().any(|j| j == "LeftAnkle"))
    });
    check(
        "nobonedata_01.amc",
        None,
        |k| matches!(k, K::MissingSection { section } if section == ":bonedata"),
    );
    check(
        "unknownbone_01.amc",
        Some(6),
        |k| matches!(k, K::UnknownBone { name } if name == "lhumerus"),
    );
    check("amcvalues_01.amc", Some(5), |k| {
        matches!(
            k,
            K::ValueCount {
                expected: 3,
                found: 2
            }
        )
    });
}

#[test]
fn the_corpus_has_every_file_covered() {
    let dir = common::test_data().join("bad");
    let motion_files = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            let p = e.path();
            mocurve::motion::is_motion_file(&p)
        })
        .count();
    assert!(motion_files >= 20, "{motion_files} bad files");
    // A folder of bad files still loads the rest: here, none, with one failure per file.
    let library = Library::load(&dir, &LoadOptions::default(), &|_| {});
    assert!(library.clips.is_empty());
    assert_eq!(library.failures.len(), motion_files);
}

#[test]
fn a_folder_with_bad_files_loads_the_good_ones_and_lists_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let good = common::test_data().join("good/minimal.bvh");
    for name in ["a.bvh", "sub/b.bvh"] {
        let to = dir.path().join(name);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(&good, to).unwrap();
    }
    let bad = common::test_data().join("bad/nan_value.bvh");
    std::fs::copy(&bad, dir.path().join("sub/broken.bvh")).unwrap();
    std::fs::write(dir.path().join("notes.txt"), "not a motion").unwrap();
    let seen = std::sync::Mutex::new(Vec::new());
    let library = Library::load(dir.path(), &LoadOptions::default(), &|p| {
        seen.lock().unwrap().push((p.done, p.total));
    });
    assert_eq!(library.clips.len(), 2);
    assert_eq!(library.failures.len(), 1);
    assert!(library.failures[0].file.ends_with("sub/broken.bvh"));
    assert!(library.failures[0].to_string().contains("broken.bvh:91:"));
    let mut seen = seen.into_inner().unwrap();
    seen.sort();
    assert_eq!(seen, vec![(1, 3), (2, 3), (3, 3)]);
}

fn write_big(path: &Path, build: impl Fn(&mut std::io::BufWriter<std::fs::File>)) {
    let file = std::fs::File::create(path).unwrap();
    let mut out = std::io::BufWriter::new(file);
    build(&mut out);
}

#[test]
fn a_50_mb_line_of_digits_is_refused_quickly_and_by_line() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("digits.bvh");
    write_big(&path, |out| {
        for _ in 0..5_000_000 {
            out.write_all(b"1234567890").unwrap();
        }
    });
    let error = load_clip(&path, &LoadOptions::default()).unwrap_err();
    assert_eq!(error.line, Some(1));
    assert!(error.to_string().len() < 400, "the message stays short");
    // The same digits as a frame line: one value per line expected, fifty million digits given.
    let good = std::fs::read_to_string(common::test_data().join("good/minimal.bvh")).unwrap();
    let header = &good[..good.find("Frame Time").unwrap()];
    let path = dir.path().join("digits_in_motion.bvh");
    write_big(&path, |out| {
        out.write_all(header.replace("Frames: 3", "Frames: 1").as_bytes())
            .unwrap();
        out.write_all(b"Frame Time: 0.03\n").unwrap();
        for _ in 0..5_000_000 {
            out.write_all(b"1234567890").unwrap();
        }
    });
    let error = load_clip(&path, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(error.kind, K::NonFinite { .. } | K::ValueCount { .. }),
        "{error}"
    );
    assert_eq!(error.line, Some(91));
}
