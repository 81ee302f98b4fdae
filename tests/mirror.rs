//! Mirror invariance (`--mirror`): the scan keeps each motion at the nearer of the query and its
//! mirror image, exactly as brute force over both does; a clip mirrored through its BVH text
//! has the mirrored curves and is found first, at a distance near 0, only with `--mirror`.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use mocurve::curve::BoneAngleCurves;
use mocurve::curve::mirror::mirrored;
use mocurve::library::{Clip, Library, LoadOptions};
use mocurve::motion::parse_bvh_text;
use mocurve::motion::skeleton::Channel;
use mocurve::search::dtw::cdtw;
use mocurve::search::scan::mirror::scan_mirrored;
use mocurve::search::scan::{QueryKind, ScanOptions};
use mocurve::search::{BoundMode, CostMode, IndexParams, MotionFeatures, NoSink, SearchIndex};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// Sum over curves of cDTW between two motions' features.
fn distance(a: &MotionFeatures, b: &MotionFeatures, band: usize, cost: CostMode) -> f64 {
    a.curves
        .iter()
        .zip(&b.curves)
        .map(|(x, y)| cdtw(&x.values, &y.values, band, cost, f64::INFINITY))
        .sum()
}

#[test]
fn the_mirrored_scan_equals_brute_force_over_the_query_and_its_mirror_image() {
    let Some(mocap) = common::mocap_dir() else {
        return;
    };
    let library = Library::load(&mocap.join("bandai1"), &LoadOptions::default(), &|_| {});
    let params = IndexParams::default();
    let band = params.band();
    for heading in [false, true] {
        let curves: Vec<BoneAngleCurves> = library
            .clips
            .iter()
            .map(|c| c.curves_for(heading))
            .collect();
        let index = SearchIndex::build(&curves, params).unwrap();
        for q in (0..curves.len()).step_by(if heading { 23 } else { 9 }) {
            let query = MotionFeatures::new(&curves[q], &params);
            let image = MotionFeatures::new(&mirrored(&curves[q]), &params);
            for cost in [CostMode::Paper, CostMode::Abs] {
                // The oracle: every other motion at the nearer of the two.
                let mut oracle: Vec<(f64, usize, bool)> = (0..index.len())
                    .filter(|&c| c != q)
                    .map(|c| {
                        let plain = distance(&query, &index.motions[c], band, cost);
                        let mirror = distance(&image, &index.motions[c], band, cost);
                        (plain.min(mirror), c, mirror < plain)
                    })
                    .collect();
                oracle.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                for (kind, bound) in [
                    (QueryKind::Nearest(1), BoundMode::Cascade),
                    (QueryKind::Nearest(5), BoundMode::Cascade),
                    (QueryKind::Nearest(5), BoundMode::Keogh),
                    (QueryKind::Range, BoundMode::Cascade),
                ] {
                    let options = ScanOptions {
                        kind,
                        bound,
                        cost,
                        delta: 12.0,
                        exclude: vec![q],
                        ..ScanOptions::default()
                    };
                    let got = scan_mirrored(
                        &index,
                        &query,
                        &image,
                        &options,
                        &AtomicBool::new(false),
                        &NoSink,
                    )
                    .unwrap();
                    let expected: Vec<&(f64, usize, bool)> = match kind {
                        QueryKind::Nearest(k) => oracle.iter().take(k).collect(),
                        QueryKind::Range => {
                            let limit =
                                12.0 * params.length as f64 * curves[q].curve_count() as f64;
                            oracle.iter().filter(|o| o.0 <= limit).collect()
                        }
                    };
                    let what = format!("query {q} heading {heading} {cost:?} {kind:?} {bound:?}");
                    assert!(got.result.exact, "{what}");
                    assert_eq!(got.result.matches.len(), expected.len(), "{what}");
                    for ((m, from_mirror), e) in
                        got.result.matches.iter().zip(&got.mirrored).zip(&expected)
                    {
                        assert!(
                            (m.distance - e.0).abs() <= 1e-9 * e.0.max(1.0),
                            "{what}: {} vs {}",
                            m.distance,
                            e.0
                        );
                        if m.motion == e.1 {
                            assert_eq!(*from_mirror, e.2, "{what}");
                        }
                    }
                }
            }
        }
    }
}

/// The lateral axis of a rig (0 x, 1 y, 2 z): where its left and right shoulders' offsets
/// differ in sign.
fn lateral_axis(clip: &Clip) -> usize {
    let s = &clip.motion.skeleton;
    let (l, r) = (
        s.joints[s.find("Shoulder_L").unwrap()].offset,
        s.joints[s.find("Shoulder_R").unwrap()].offset,
    );
    let d = (l - r).abs();
    let axis = (0..3).max_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap();
    assert!((l[axis] + r[axis]).abs() < 1e-3, "a symmetric rig: {l} {r}");
    axis
}

/// Bandai's BVH text mirrored through the body's sagittal plane: the reflection M across the
/// lateral axis conjugates every local rotation (M R M: a rotation about the lateral axis keeps
/// its angle, one about the other two axes changes sign), reflects every position channel, and
/// left and right joints trade their channels. (Every joint of this rig has position channels,
/// so its offsets do not matter; its rest pose has no rotations.)
fn mirrored_bvh(path: &Path) -> (Clip, String) {
    let text = std::fs::read_to_string(path).unwrap();
    let clip = Clip::from_motion(
        parse_bvh_text(path, &text).unwrap(),
        &LoadOptions::default(),
    )
    .unwrap();
    let lateral = lateral_axis(&clip);
    let mut motion = clip.motion.clone();
    let skeleton = motion.skeleton.clone();
    let axis_of = |c: Channel| match c {
        Channel::Xposition | Channel::Xrotation => 0,
        Channel::Yposition | Channel::Yrotation => 1,
        _ => 2,
    };
    let partner = |name: &str| {
        let other = if let Some(base) = name.strip_suffix("_L") {
            format!("{base}_R")
        } else if let Some(base) = name.strip_suffix("_R") {
            format!("{base}_L")
        } else {
            name.to_string()
        };
        skeleton.find(&other).unwrap()
    };
    let per_frame = skeleton.values_per_frame;
    let original = clip.motion.values().to_vec();
    for joint in &skeleton.joints {
        let source = &skeleton.joints[partner(&joint.name)];
        assert_eq!(source.channels, joint.channels);
        for (c, channel) in joint.channels.iter().enumerate() {
            let on_lateral = axis_of(*channel) == lateral;
            let flip = if channel.is_rotation() {
                !on_lateral
            } else {
                on_lateral
            };
            for f in 0..motion.frame_count() {
                let v = original[f * per_frame + source.first_value + c];
                motion.values_mut()[f * per_frame + joint.first_value + c] =
                    if flip { -v } else { v };
            }
        }
    }
    (clip, motion.to_bvh())
}

fn assert_close(a: &BoneAngleCurves, b: &BoneAngleCurves, what: &str) {
    assert_eq!(a.curve_count(), b.curve_count());
    for k in 0..a.curve_count() {
        for (f, (x, y)) in a.curve(k).iter().zip(b.curve(k)).enumerate() {
            assert!(
                (x - y).abs() < 1e-6,
                "{what} {} frame {f}: {x} vs {y}",
                a.names()[k]
            );
        }
    }
}

#[test]
fn a_clip_mirrored_through_its_text_is_found_first_only_with_mirror() {
    let Some(mocap) = common::mocap_dir() else {
        return;
    };
    let bandai = mocap.join("bandai1");
    let query = bandai.join("dataset-1_bye_normal_001.bvh");
    let (clip, text) = mirrored_bvh(&query);
    let dir = tempfile::tempdir().unwrap();
    let image = dir.path().join("bye_normal_mirrored.bvh");
    std::fs::write(&image, &text).unwrap();
    let again = Clip::from_motion(
        parse_bvh_text(&image, &text).unwrap(),
        &LoadOptions::default(),
    )
    .unwrap();
    // The curves of the mirrored file are the mirrored curves, heading curves included.
    assert_close(&again.curves, &mirrored(&clip.curves), "bone angles");
    assert_close(
        &again.with_heading(),
        &mirrored(&clip.with_heading()),
        "with heading",
    );
    // A library of 40 clips (the original among them) and the mirror image.
    let mut files: Vec<_> = std::fs::read_dir(&bandai)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "bvh"))
        .collect();
    files.sort();
    for f in files.iter().step_by(5).chain([&query]) {
        std::fs::copy(f, dir.path().join(f.file_name().unwrap())).unwrap();
    }
    let query_copy = dir.path().join(query.file_name().unwrap());
    for heading in [false, true] {
        let run = |mirror: bool| {
            let mut args = vec![
                "query",
                "--library",
                dir.path().to_str().unwrap(),
                "--query",
                query_copy.to_str().unwrap(),
                "-k",
                "3",
                "--no-cache",
                "--json",
            ];
            if mirror {
                args.push("--mirror");
            }
            if heading {
                args.push("--heading");
            }
            let (code, stdout, stderr) = common::mocurve(&args);
            assert_eq!(code, 0, "{stderr}");
            serde_json::from_str::<serde_json::Value>(&stdout).unwrap()
        };
        let (plain, with_mirror) = (run(false), run(true));
        let first = &with_mirror["matches"][0];
        assert_eq!(
            first["file"],
            image.to_str().unwrap(),
            "heading {heading}: {first}"
        );
        assert_eq!(first["mirrored"], true);
        let nearest_other = with_mirror["matches"][1]["distance"].as_f64().unwrap();
        let d = first["distance"].as_f64().unwrap();
        assert!(
            d < 1e-6 * nearest_other,
            "heading {heading}: near 0: {d} vs {nearest_other}"
        );
        assert_ne!(
            plain["matches"][0]["file"],
            image.to_str().unwrap(),
            "heading {heading}: without --mirror a left-hand wave is not a right-hand one"
        );
        assert_eq!(with_mirror["params"]["mirror"], true);
    }
}
