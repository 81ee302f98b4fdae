//! The rig, the BVH export and libraries of several folders, driven headless with egui_kittest
//! as a person would (menus, combos, buttons by role and label), with a test's dialog opener:
//! the rig window's mapping edited, applied and saved, then read back by `mocurve inspect
//! --mapping`; frames and a match exported as BVH and re-read to the same curves; two folders
//! opened as one library and searched across.

#![cfg(feature = "gui")]
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use common::ui::{WithDialogs, settle_dialogs as settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use mocurve::app::dialogs::Opener;
use mocurve::app::jobs::Source;
use mocurve::app::{DialogRequest, Settings, View};
use mocurve::library::{LoadOptions, load_clip};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// An opener that answers each request with the path given for it and records the requests.
fn opener(answers: Vec<(DialogRequest, PathBuf)>) -> (Opener, Arc<Mutex<Vec<DialogRequest>>>) {
    let asked = Arc::new(Mutex::new(Vec::new()));
    let log = Arc::clone(&asked);
    let opener: Opener = Arc::new(move |request| {
        log.lock().unwrap().push(request);
        answers
            .iter()
            .find(|(r, _)| *r == request)
            .map(|(_, p)| p.clone())
    });
    (opener, asked)
}

fn harness(source: Source, cache: Option<&Path>, opener: Opener) -> Harness<'static, WithDialogs> {
    harness_at(source, cache, opener, [1500.0, 950.0])
}

fn harness_at(
    source: Source,
    cache: Option<&Path>,
    opener: Opener,
    size: [f32; 2],
) -> Harness<'static, WithDialogs> {
    harness_with(source, cache, opener, size, Ok(()))
}

fn harness_with(
    source: Source,
    cache: Option<&Path>,
    opener: Opener,
    size: [f32; 2],
    available: Result<(), String>,
) -> Harness<'static, WithDialogs> {
    common::ui::dialogs_harness(source, cache, opener, size, available)
}

/// Selects a motion as a person would: types its name into the filter, clicks its row.
fn select(harness: &mut Harness<'static, WithDialogs>, name: &str) {
    harness
        .get_by_role_and_label(Role::TextInput, "Filter")
        .click();
    harness.run_steps(1);
    harness.state_mut().explorer.clear_filter();
    harness
        .get_by_role_and_label(Role::TextInput, "Filter")
        .type_text(name);
    harness.run_steps(2);
    harness
        .get_all_by_role_and_label(Role::Button, name)
        .next()
        .unwrap()
        .click();
    settle(harness);
}

fn motion_index(harness: &Harness<'static, WithDialogs>, name: &str) -> usize {
    let library = harness.state().explorer.library().unwrap();
    library
        .clips
        .infos()
        .iter()
        .position(|c| c.name == name)
        .unwrap_or_else(|| panic!("no motion {name}"))
}

/// Clicks menu `menu`, then its item whose label contains `item`.
fn menu(harness: &mut Harness<'static, WithDialogs>, menu: &str, item: &str) {
    harness.get_by_label(menu).click();
    harness.run_steps(2);
    harness.get_by_label_contains(item).click();
    settle(harness);
}

/// A folder holding copies of the named bandai1 clips (None without the real data).
fn bandai_copies(names: &[&str]) -> Option<tempfile::TempDir> {
    let bandai = common::mocap_dir()?.join("bandai1");
    let dir = tempfile::tempdir().unwrap();
    for name in names {
        std::fs::copy(bandai.join(name), dir.path().join(name)).unwrap();
    }
    Some(dir)
}

const BOW: &str = "dataset-1_bow_active_001.bvh";
const WALK: &str = "dataset-1_walk_normal_001.bvh";
const RUN: &str = "dataset-1_run_active_001.bvh";

/// (min, max, mean) of a curve, as `mocurve inspect` sums them.
fn summary(curve: &[f64]) -> (f64, f64, f64) {
    let (min, max, sum) = curve.iter().fold(
        (f64::INFINITY, f64::NEG_INFINITY, 0.0),
        |(lo, hi, s), &v| (lo.min(v), hi.max(v), s + v),
    );
    (min, max, sum / curve.len().max(1) as f64)
}

/// In the rig window: l_shoulder picked from its combo as the clavicle Shoulder_L, applied.
fn shoulder_on_the_clavicle(harness: &mut Harness<'static, WithDialogs>) {
    harness
        .get_by_role_and_label(Role::ComboBox, "l_shoulder")
        .click();
    harness.run_steps(2);
    harness
        .get_by_role_and_label(Role::Button, "Shoulder_L")
        .click();
    harness.run_steps(2);
    harness
        .get_by_role_and_label(Role::Button, "Apply to the library")
        .click();
    settle(harness);
}

#[test]
fn an_edited_mapping_saved_from_the_rig_window_reads_back_in_the_cli() {
    let Some(data) = bandai_copies(&[BOW, WALK, RUN]) else {
        return;
    };
    let out = tempfile::tempdir().unwrap();
    let mapping_file = out.path().join("mapping.toml");
    let (opener, _) = opener(vec![(DialogRequest::SaveMapping, mapping_file.clone())]);
    let cache = out.path().join("cache");
    let mut harness = harness(
        Source::Path(data.path().to_path_buf()),
        Some(&cache),
        opener,
    );
    select(&mut harness, WALK);
    let walk = motion_index(&harness, WALK);
    let automatic = harness.state().explorer.library().unwrap().curves[walk].clone();
    menu(&mut harness, "View", "Rig hierarchy");
    harness.get_by_label_contains("Rig of dataset-1_walk_normal_001.bvh: 22 joints");
    // The automatic mapping, shown beside each canonical joint.
    harness.get_by_label("automatic: UpperArm_L");
    harness.get_by_label("automatic: midpoint(UpperLeg_L, UpperLeg_R)");
    // The left shoulder on the clavicle instead: pick it from the combo.
    shoulder_on_the_clavicle(&mut harness);
    let explorer = &harness.state().explorer;
    let applied = explorer.applied_mapping().expect("a mapping is applied");
    assert_eq!(applied.0["l_shoulder"], "Shoulder_L");
    assert_eq!(applied.0["r_shoulder"], "UpperArm_R");
    assert!(
        !applied.0.contains_key("root"),
        "root stays the hips' midpoint"
    );
    // The window says how the library is read.
    harness.get_by_label("The library is read with an edited mapping.");
    // The edited mapping's feature index is a file of its own beside the automatic one's.
    assert_eq!(std::fs::read_dir(&cache).unwrap().count(), 2);
    assert!(
        explorer
            .status()
            .contains("Curves recomputed with the edited mapping")
    );
    // The same motion is shown again, its curves recomputed: the left upper arm's angle most
    // (every angle is to the trunk, whose chest is the shoulders' midpoint).
    let walk = motion_index(&harness, WALK);
    assert_eq!(harness.state().explorer.selected(), Some(walk));
    let library = harness.state().explorer.library().unwrap();
    assert_eq!(library.clips.len(), 3);
    let edited = library.curves[walk].clone();
    let names = edited.names().to_vec();
    let at = |name: &str| names.iter().position(|n| n == name).unwrap();
    let moved = |k: usize| {
        edited
            .curve(k)
            .iter()
            .zip(automatic.curve(k))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    assert!(moved(at("l_upper_arm")) > 5.0, "the upper arm moved");
    assert!(moved(at("l_upper_arm")) > moved(at("r_shin")));
    // Save mapping… writes the file through the dialog.
    harness
        .get_by_role_and_label(Role::Button, "Save mapping…")
        .click();
    settle(&mut harness);
    assert!(
        harness
            .state()
            .explorer
            .status()
            .contains("Saved the mapping to")
    );
    let text = std::fs::read_to_string(&mapping_file).unwrap();
    assert!(text.contains("l_shoulder = \"Shoulder_L\""), "{text}");
    // The CLI reads it and finds the curves the app shows.
    let (code, stdout, stderr) = common::mocurve(&[
        "inspect",
        "--json",
        "--mapping",
        mapping_file.to_str().unwrap(),
        data.path().join(WALK).to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let records: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let record = &records[0];
    assert_eq!(record["mapping"]["l_shoulder"], "Shoulder_L");
    let curves = record["curves"].as_array().unwrap();
    assert_eq!(curves.len(), edited.curve_count());
    for (k, c) in curves.iter().enumerate() {
        assert_eq!(c["bone"], names[k]);
        let (min, max, mean) = summary(edited.curve(k));
        for (cli, app) in [("min_deg", min), ("max_deg", max), ("mean_deg", mean)] {
            let cli = c[cli].as_f64().unwrap();
            assert!((cli - app).abs() < 1e-9, "{} {cli} vs {app}", names[k]);
        }
    }
    // Automatic mapping brings the automatic curves back.
    harness
        .get_by_role_and_label(Role::Button, "Automatic mapping")
        .click();
    settle(&mut harness);
    assert!(harness.state().explorer.applied_mapping().is_none());
    let library = harness.state().explorer.library().unwrap();
    assert_eq!(library.curves[motion_index(&harness, WALK)], automatic);
    let report = library.report.as_ref().unwrap();
    assert_eq!((report.reused, report.parsed), (3, 0), "its index was kept");
    harness.get_by_label("The library is read with the automatic mapping.");
    // A mapping applied to one library is dropped when another opens (its rigs may differ).
    shoulder_on_the_clavicle(&mut harness);
    assert!(harness.state().explorer.applied_mapping().is_some());
    menu(&mut harness, "File", "Open the demo library");
    let explorer = &harness.state().explorer;
    assert!(explorer.applied_mapping().is_none());
    let library = explorer.library().unwrap();
    assert_eq!((library.clips.len(), library.failures.len()), (35, 0));
}

#[test]
fn the_rig_window_on_the_demo_library() {
    let (opener, _) = opener(Vec::new());
    let mut harness = harness(Source::Demo, None, opener);
    select(&mut harness, "walk_normal_001.bvh");
    menu(&mut harness, "View", "Rig hierarchy");
    harness.get_by_label_contains("Rig of walk_normal_001.bvh");
    // Each canonical joint has its combo.
    for canonical in mocurve::motion::CanonicalJoint::ALL {
        harness.get_by_role_and_label(Role::ComboBox, canonical.name());
    }
    harness.snapshot("explorer_rig_window");
    // Closing it is one click.
    harness
        .get_by_role_and_label(Role::Button, "Close window")
        .click();
    settle(&mut harness);
    assert!(
        harness
            .query_by_label_contains("Rig of walk_normal_001.bvh")
            .is_none()
    );
    // At 800 x 600 the window fits: every combo and button of it on screen.
    let (opener, _) = crate::opener(Vec::new());
    let mut harness = harness_at(Source::Demo, None, opener, [800.0, 600.0]);
    menu(&mut harness, "View", "Rig hierarchy");
    let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(800.0, 600.0));
    let mut rects: Vec<egui::Rect> = mocurve::motion::CanonicalJoint::ALL
        .iter()
        .map(|c| {
            harness
                .get_by_role_and_label(Role::ComboBox, c.name())
                .rect()
        })
        .collect();
    for button in ["Apply to the library", "Save mapping…", "Automatic mapping"] {
        rects.push(harness.get_by_role_and_label(Role::Button, button).rect());
    }
    for rect in rects {
        assert!(
            screen.contains_rect(rect),
            "{rect:?} off the 800 x 600 screen"
        );
    }
    // Where no dialog can open, each new request says what to do instead.
    let no_portal = mocurve::app::dialogs::availability(|_| None, |_| false);
    let (opener, asked) = crate::opener(Vec::new());
    let mut harness = harness_with(Source::Demo, None, opener, [1500.0, 950.0], no_portal);
    menu(&mut harness, "File", "Add folder…");
    harness.get_by_label_contains("Cannot add a folder: no file dialog can open here");
    harness.get_by_label_contains("start with `mocurve --open A --open B`");
    menu(&mut harness, "File", "Export frames 0..");
    harness.get_by_label_contains("Cannot export the frames as BVH");
    menu(&mut harness, "View", "Rig hierarchy");
    harness
        .get_by_role_and_label(Role::Button, "Save mapping…")
        .click();
    settle(&mut harness);
    harness.get_by_label_contains("copy the mapping file's text shown in the rig panel");
    assert!(asked.lock().unwrap().is_empty(), "no dialog was opened");
}

/// Drags across the curves plot from `from` to `to` (fractions of its width).
fn drag_on_plot(harness: &mut Harness<'static, WithDialogs>, from: f32, to: f32) {
    let rect = harness.get_by_label("curves plot").rect();
    let at = |f: f32| egui::pos2(rect.left() + f * rect.width(), rect.center().y);
    harness.hover_at(at(from));
    harness.step();
    harness.drag_at(at(from));
    harness.step();
    for k in 1..=6 {
        harness.hover_at(at(from + (to - from) * k as f32 / 6.0));
        harness.step();
    }
    harness.drop_at(at(to));
    settle(harness);
}

#[test]
fn frames_and_a_match_exported_as_bvh_reload_to_the_same_curves() {
    let Some(data) = bandai_copies(&[BOW, WALK, RUN]) else {
        return;
    };
    let out = tempfile::tempdir().unwrap();
    let exported = out.path().join("frames.bvh");
    let (opener, asked) = opener(vec![(DialogRequest::ExportBvh, exported.clone())]);
    let mut harness = harness(Source::Path(data.path().to_path_buf()), None, opener);
    select(&mut harness, WALK);
    drag_on_plot(&mut harness, 0.2, 0.6);
    let (a, b) = harness
        .state()
        .explorer
        .selection()
        .expect("frames selected");
    assert!(a > 0 && b > a + 10, "selected {a}..{b}");
    menu(
        &mut harness,
        "File",
        &format!("Export frames {a}..{b} as BVH…"),
    );
    assert_eq!(asked.lock().unwrap().as_slice(), [DialogRequest::ExportBvh]);
    assert!(
        harness
            .state()
            .explorer
            .status()
            .contains(&format!("Exported frames {a}..{b} of {WALK} to")),
        "{}",
        harness.state().explorer.status()
    );
    let source = load_clip(&data.path().join(WALK), &LoadOptions::default()).unwrap();
    let trimmed = load_clip(&exported, &LoadOptions::default()).unwrap();
    // The same rig, the source's frame time, the frames asked for.
    assert_eq!(trimmed.motion.frame_count(), b - a);
    assert_eq!(
        trimmed.motion.frame_time_secs,
        source.motion.frame_time_secs
    );
    assert_eq!(
        trimmed.motion.skeleton.joint_names(),
        source.motion.skeleton.joint_names()
    );
    assert_eq!(common::declared_frames(&exported), b - a);
    let expected = source.curves.slice(a..b);
    assert_eq!(trimmed.curves.names(), expected.names());
    for k in 0..expected.curve_count() {
        for (x, y) in trimmed.curves.curve(k).iter().zip(expected.curve(k)) {
            assert!((x - y).abs() < 1e-9, "curve {k}: {x} vs {y}");
        }
    }
    // The match the comparison shows, all of it.
    harness
        .get_by_role_and_label(Role::Button, "Use as query")
        .click();
    settle(&mut harness);
    let first = harness.state().explorer.results().unwrap().result.matches[0].motion;
    harness.state_mut().explorer.compare(first);
    settle(&mut harness);
    assert_eq!(harness.state().explorer.view(), View::Comparison);
    menu(&mut harness, "File", "Export the match as BVH…");
    let library = harness.state().explorer.library().unwrap();
    let info = library.clips.info(first).unwrap().clone();
    let matched = load_clip(&data.path().join(&info.name), &LoadOptions::default()).unwrap();
    let reread = load_clip(&exported, &LoadOptions::default()).unwrap();
    assert_eq!(reread.motion.frame_count(), info.frames);
    assert_eq!(
        reread.curves, matched.curves,
        "a BVH rig round-trips exactly"
    );
}

/// Copies of the named clips into `dir` with a labels.csv naming each by `label`.
fn folder_of(dir: &Path, names: &[&str], label: &str) {
    let bandai = common::mocap_dir().unwrap().join("bandai1");
    let mut labels = String::from("file,content\n");
    for name in names {
        std::fs::copy(bandai.join(name), dir.join(name)).unwrap();
        labels.push_str(&format!("{name},{label}\n"));
    }
    std::fs::write(dir.join("labels.csv"), labels).unwrap();
}

/// Every file under `dir` (relative paths).
fn files_under(dir: &Path) -> BTreeSet<PathBuf> {
    let mut all = BTreeSet::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(d) = pending.pop() {
        for entry in std::fs::read_dir(&d).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                pending.push(path);
            } else {
                all.insert(path.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    all
}

#[test]
fn two_folders_open_as_one_library_and_a_query_ranks_across_both() {
    if common::mocap_dir().is_none() {
        return;
    }
    let root = tempfile::tempdir().unwrap();
    let (a, b) = (root.path().join("studio_a"), root.path().join("studio_b"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    // The same file name in both folders: the names stay distinct by folder.
    folder_of(&a, &[WALK, BOW, "dataset-1_walk_old_001.bvh"], "from_a");
    folder_of(&b, &[WALK, RUN, "dataset-1_walk_giant_001.bvh"], "from_b");
    let before = (files_under(&a), files_under(&b));
    let cache = root.path().join("cache");
    let add = root.path().join("studio_b");
    let (opener, _) = opener(vec![(DialogRequest::AddFolder, add)]);
    let mut harness = harness(Source::Path(a.clone()), Some(&cache), opener);
    assert_eq!(harness.state().explorer.library().unwrap().clips.len(), 3);
    menu(&mut harness, "File", "Add folder…");
    let library = harness.state().explorer.library().unwrap();
    assert_eq!(library.source, Source::Folders(vec![a.clone(), b.clone()]));
    assert_eq!(library.clips.len(), 6, "the sum of both folders' clips");
    let names: Vec<&str> = library
        .clips
        .infos()
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert!(
        names.contains(&"studio_a/dataset-1_walk_normal_001.bvh"),
        "{names:?}"
    );
    assert!(
        names.contains(&"studio_b/dataset-1_walk_normal_001.bvh"),
        "{names:?}"
    );
    // labels.csv per folder.
    let labels: Vec<Option<&str>> = library
        .clips
        .infos()
        .iter()
        .map(|c| c.label.as_deref())
        .collect();
    assert_eq!(labels.iter().filter(|l| **l == Some("from_a")).count(), 3);
    assert_eq!(labels.iter().filter(|l| **l == Some("from_b")).count(), 3);
    // The library panel names each clip by its folder.
    harness.get_by_label_contains("studio_b — 6 motions, 0 failed");
    select(&mut harness, "studio_b/dataset-1_walk_giant_001.bvh");
    harness
        .get_by_role_and_label(Role::Button, "Use as query")
        .click();
    settle(&mut harness);
    let explorer = &harness.state().explorer;
    let results = explorer.results().expect("the query ran");
    let library = explorer.library().unwrap();
    let folders: BTreeSet<&str> = results
        .result
        .matches
        .iter()
        .map(|m| {
            library
                .clips
                .info(m.motion)
                .unwrap()
                .name
                .split('/')
                .next()
                .unwrap()
        })
        .collect();
    assert_eq!(results.result.matches.len(), 5, "all but the query itself");
    assert_eq!(folders, BTreeSet::from(["studio_a", "studio_b"]));
    // Walks come first.
    let ranked: Vec<&str> = results
        .result
        .matches
        .iter()
        .map(|m| library.clips.info(m.motion).unwrap().name.as_str())
        .collect();
    let walks = ranked.iter().take(2).filter(|n| n.contains("walk")).count();
    assert_eq!(walks, 2, "{ranked:?}");
    // One feature index per folder, in the cache folder; nothing written into the folders.
    let indexes = std::fs::read_dir(&cache).unwrap().count();
    assert_eq!(indexes, 2, "one index per folder");
    assert_eq!((files_under(&a), files_under(&b)), before);
    // Quit and start again: both folders come back as one library.
    let mut storage = common::storage::MemoryStorage::default();
    mocurve::app::save_settings(harness.state().explorer.settings(), &mut storage);
    let settings = mocurve::app::load_settings(Some(&storage));
    assert_eq!(
        mocurve::app::start_source(None, &settings),
        Source::Folders(vec![a.clone(), b.clone()])
    );
    // The same through the command line's --open A --open B.
    use clap::Parser as _;
    let cli = mocurve::cli::Cli::try_parse_from([
        "mocurve".as_ref(),
        "--open".as_ref(),
        a.as_os_str(),
        "--open".as_ref(),
        b.as_os_str(),
    ])
    .unwrap();
    assert_eq!(cli.gui.open, [a.clone(), b.clone()]);
    let source = mocurve::app::folders::start_sources(cli.gui.open, &Settings::default());
    assert_eq!(source, Source::Folders(vec![a.clone(), b.clone()]));
    // And by dropping both folders on the window at once.
    drop(harness);
    let (opener, _) = crate::opener(Vec::new());
    let mut harness = crate::harness(Source::Demo, Some(&cache), opener);
    for folder in [&a, &b] {
        harness
            .input_mut()
            .dropped_files
            .push(Arc::new(Dropped(folder.clone())));
    }
    settle(&mut harness);
    let library = harness.state().explorer.library().unwrap();
    assert_eq!(library.source, Source::Folders(vec![a.clone(), b.clone()]));
    assert_eq!(library.clips.len(), 6);
    let report = library.report.as_ref().unwrap();
    assert_eq!(
        (report.reused, report.parsed),
        (6, 0),
        "both folders' indexes reused"
    );
    assert_eq!((files_under(&a), files_under(&b)), before);
}

/// A file dropped on the window.
#[derive(Debug)]
struct Dropped(PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

/// A CMU-like ASF: (name, parent, direction, length, axis XYZ in degrees, dofs).
type Bone = (
    &'static str,
    &'static str,
    [f64; 3],
    f64,
    [f64; 3],
    &'static str,
);

fn asf_bones(axes: bool) -> Vec<Bone> {
    let a = |x: f64, y: f64, z: f64| if axes { [x, y, z] } else { [0.0; 3] };
    let d = "rx ry rz";
    vec![
        (
            "lhipjoint",
            "root",
            [1.0, -0.3, 0.0],
            1.0,
            a(0.0, 0.0, 0.0),
            "",
        ),
        (
            "lfemur",
            "lhipjoint",
            [0.0, -1.0, 0.0],
            4.0,
            a(0.0, 0.0, 20.0),
            d,
        ),
        (
            "ltibia",
            "lfemur",
            [0.0, -1.0, 0.0],
            4.0,
            a(0.0, 0.0, 20.0),
            "rx",
        ),
        (
            "lfoot",
            "ltibia",
            [0.0, 0.0, 1.0],
            1.0,
            a(-90.0, 7.0, 20.0),
            "rx rz",
        ),
        (
            "rhipjoint",
            "root",
            [-1.0, -0.3, 0.0],
            1.0,
            a(0.0, 0.0, 0.0),
            "",
        ),
        (
            "rfemur",
            "rhipjoint",
            [0.0, -1.0, 0.0],
            4.0,
            a(0.0, 0.0, -20.0),
            d,
        ),
        (
            "rtibia",
            "rfemur",
            [0.0, -1.0, 0.0],
            4.0,
            a(0.0, 0.0, -20.0),
            "rx",
        ),
        (
            "rfoot",
            "rtibia",
            [0.0, 0.0, 1.0],
            1.0,
            a(-90.0, -7.0, -20.0),
            "rx rz",
        ),
        (
            "lowerback",
            "root",
            [0.0, 1.0, 0.0],
            2.0,
            a(0.0, 0.0, 0.0),
            d,
        ),
        (
            "thorax",
            "lowerback",
            [0.0, 1.0, 0.0],
            2.0,
            a(0.0, 0.0, 0.0),
            d,
        ),
        (
            "lclavicle",
            "thorax",
            [1.0, 0.2, 0.0],
            1.5,
            a(0.0, 0.0, -20.0),
            "ry rz",
        ),
        (
            "lhumerus",
            "lclavicle",
            [1.0, 0.0, 0.0],
            3.0,
            a(0.0, 0.0, 90.0),
            d,
        ),
        (
            "lradius",
            "lhumerus",
            [1.0, 0.0, 0.0],
            2.5,
            a(0.0, 0.0, 90.0),
            "rx",
        ),
        (
            "lwrist",
            "lradius",
            [1.0, 0.0, 0.0],
            0.5,
            a(0.0, 0.0, 90.0),
            "ry",
        ),
        (
            "rclavicle",
            "thorax",
            [-1.0, 0.2, 0.0],
            1.5,
            a(0.0, 0.0, 20.0),
            "ry rz",
        ),
        (
            "rhumerus",
            "rclavicle",
            [-1.0, 0.0, 0.0],
            3.0,
            a(0.0, 0.0, -90.0),
            d,
        ),
        (
            "rradius",
            "rhumerus",
            [-1.0, 0.0, 0.0],
            2.5,
            a(0.0, 0.0, -90.0),
            "rx",
        ),
        (
            "rwrist",
            "rradius",
            [-1.0, 0.0, 0.0],
            0.5,
            a(0.0, 0.0, -90.0),
            "ry",
        ),
    ]
}

/// An ASF and an AMC of `frames` frames of smooth motion in `dir`; returns the AMC's path.
fn write_acclaim(dir: &Path, axes: bool, frames: usize) -> PathBuf {
    use std::fmt::Write as _;
    let bones = asf_bones(axes);
    let mut asf = String::from(
        ":version 1.10\n:name tiny\n:units\n  mass 1.0\n  length 1.0\n  angle deg\n:root\n  \
         order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n:bonedata\n",
    );
    for (id, (name, _, dir, len, axis, dof)) in bones.iter().enumerate() {
        let _ = writeln!(
            asf,
            "  begin\n    id {}\n    name {name}\n    direction {} {} {}\n    length {len}\n    \
             axis {} {} {} XYZ",
            id + 1,
            dir[0],
            dir[1],
            dir[2],
            axis[0],
            axis[1],
            axis[2]
        );
        if !dof.is_empty() {
            let limits = vec!["(-180.0 180.0)"; dof.split(' ').count()].join("\n  ");
            let _ = writeln!(asf, "    dof {dof}\n    limits {limits}");
        }
        asf.push_str("  end\n");
    }
    asf.push_str(":hierarchy\n  begin\n");
    let mut parents: Vec<&str> = vec!["root"];
    for (_, parent, ..) in &bones {
        if !parents.contains(parent) {
            parents.push(parent);
        }
    }
    for parent in parents {
        let kids: Vec<&str> = bones
            .iter()
            .filter(|b| b.1 == parent)
            .map(|b| b.0)
            .collect();
        let _ = writeln!(asf, "    {parent} {}", kids.join(" "));
    }
    asf.push_str("  end\n");
    let mut amc = String::from("#!OML:ASF tiny.asf\n:FULLY-SPECIFIED\n:DEGREES\n");
    for f in 0..frames {
        let t = f as f64 * 0.05;
        let _ = writeln!(
            amc,
            "{}\nroot {} 9 {} {} {} {}",
            f + 1,
            t,
            0.3 * t,
            5.0 * t.sin(),
            40.0 * t,
            3.0 * t.cos()
        );
        for (b, (name, .., dof)) in bones.iter().enumerate() {
            if dof.is_empty() {
                continue;
            }
            let v: Vec<String> = (0..dof.split(' ').count())
                .map(|k| (35.0 * (t * (1.0 + 0.1 * b as f64) + k as f64).sin()).to_string())
                .collect();
            let _ = writeln!(amc, "{name} {}", v.join(" "));
        }
    }
    std::fs::write(dir.join("tiny.asf"), asf).unwrap();
    let path = dir.join("tiny_01.amc");
    std::fs::write(&path, amc).unwrap();
    path
}

#[test]
fn asf_amc_frames_export_as_bvh_to_the_same_curves() {
    use mocurve::motion::export::{exact_for, trimmed_bvh};
    for axes in [false, true] {
        let dir = tempfile::tempdir().unwrap();
        let amc = write_acclaim(dir.path(), axes, 60);
        let source = load_clip(&amc, &LoadOptions::default()).unwrap();
        assert_eq!(exact_for(&source.motion.skeleton), !axes);
        let text = trimmed_bvh(&source.motion, 10..50).unwrap();
        let written = dir.path().join("tiny.bvh");
        std::fs::write(&written, &text).unwrap();
        let reread = load_clip(&written, &LoadOptions::default()).unwrap();
        assert_eq!(reread.motion.frame_count(), 40);
        assert_eq!(reread.motion.frame_time_secs, source.motion.frame_time_secs);
        assert_eq!(
            reread.mapping.describe(&reread.motion.skeleton),
            source.mapping.describe(&source.motion.skeleton)
        );
        // The same joint positions and curves: exactly without axes, to rounding with them.
        let (p, q) = (
            source.motion.joint_positions(),
            reread.motion.joint_positions(),
        );
        let expected = source.curves.slice(10..50);
        let mut worst: f64 = 0.0;
        for k in 0..expected.curve_count() {
            for (x, y) in reread.curves.curve(k).iter().zip(expected.curve(k)) {
                worst = worst.max((x - y).abs());
            }
        }
        eprintln!("ASF axes {axes}: curves differ by at most {worst:e}°");
        assert!(worst < 1e-9, "axes {axes}: curves differ by {worst}°");
        if !axes {
            assert_eq!(worst, 0.0, "zero axes: written exactly");
        }
        let spread = summary(expected.curve(1));
        assert!(spread.1 - spread.0 > 10.0, "the clip moves");
        for (j, joint) in source.motion.skeleton.joints.iter().enumerate() {
            if joint.end_site {
                continue;
            }
            let r = reread.motion.skeleton.find(&joint.name).unwrap();
            for f in 0..40 {
                let (a, b) = (p.get(10 + f, j).unwrap(), q.get(f, r).unwrap());
                assert!(
                    (a - b).length() < 1e-9,
                    "{} frame {f}: {a} vs {b}",
                    joint.name
                );
            }
        }
    }
    // A range outside the motion is refused with its reason.
    let dir = tempfile::tempdir().unwrap();
    let source = load_clip(
        &write_acclaim(dir.path(), true, 20),
        &LoadOptions::default(),
    )
    .unwrap();
    let error = trimmed_bvh(&source.motion, 10..30).unwrap_err();
    assert_eq!(
        error.to_string(),
        "frames 10..30 are not a range within the motion's 20 frames"
    );
}

#[test]
fn the_odd_rigs_export_as_bvh_exactly() {
    use mocurve::motion::export::{exact_for, trimmed_bvh};
    let Some(mocap) = common::mocap_dir() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let files = mocurve::library::motion_files(&mocap.join("odd")).unwrap();
    assert!(files.len() >= 4, "{files:?}");
    for file in files {
        let source = load_clip(&file, &LoadOptions::default()).unwrap();
        assert!(exact_for(&source.motion.skeleton), "{}", file.display());
        let frames = source.motion.frame_count();
        let (a, b) = (frames / 4, frames / 2);
        let written = dir.path().join("trimmed.bvh");
        std::fs::write(&written, trimmed_bvh(&source.motion, a..b).unwrap()).unwrap();
        let reread = load_clip(&written, &LoadOptions::default()).unwrap();
        assert_eq!(
            reread.motion.skeleton,
            source.motion.skeleton,
            "{}",
            file.display()
        );
        assert_eq!(reread.motion.frame_time_secs, source.motion.frame_time_secs);
        assert_eq!(
            reread.curves,
            source.curves.slice(a..b),
            "{}",
            file.display()
        );
    }
}

/// The glTF folder of ../shared/mocap (Blender's GLB exports of bandai1 and odd/) as a person
/// opens it: every clip listed, a skeleton that plays, a query answered among them, and a frame
/// range exported as BVH that re-reads to the same curves.
#[test]
fn a_folder_of_glb_files_lists_plays_queries_and_exports_as_bvh() {
    let Some(mocap) = common::mocap_dir() else {
        return;
    };
    let gltf = mocap.join("gltf");
    let cache = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    let exported = out.path().join("frames.bvh");
    let (opener, _) = opener(vec![(DialogRequest::ExportBvh, exported.clone())]);
    let mut harness = harness(Source::Path(gltf.clone()), Some(cache.path()), opener);
    let library = harness.state().explorer.library().unwrap();
    assert_eq!(library.clips.len(), 31);
    assert!(library.failures.is_empty());
    let walk = "dataset-1_walk_active_001.glb";
    select(&mut harness, walk);
    harness.key_press(egui::Key::Space);
    harness.run_steps(4);
    assert!(harness.state().explorer.player().playing);
    assert!(
        harness.state().explorer.player().frame > 0,
        "playback advances"
    );
    harness.key_press(egui::Key::Space);
    harness.run_steps(1);
    harness
        .get_by_role_and_label(Role::Button, "Use as query")
        .click();
    settle(&mut harness);
    let results = harness.state().explorer.results().unwrap();
    assert!(results.result.exact);
    assert!(!results.result.matches.is_empty());
    let library = harness.state().explorer.library().unwrap();
    let first = library
        .clips
        .info(results.result.matches[0].motion)
        .unwrap();
    // The nearest to a walk among these clips is a walk.
    assert!(first.name.contains("walk"), "first match {}", first.name);
    drag_on_plot(&mut harness, 0.2, 0.6);
    let (a, b) = harness
        .state()
        .explorer
        .selection()
        .expect("frames selected");
    menu(
        &mut harness,
        "File",
        &format!("Export frames {a}..{b} as BVH…"),
    );
    let source = load_clip(&gltf.join(walk), &LoadOptions::default()).unwrap();
    let trimmed = load_clip(&exported, &LoadOptions::default()).unwrap();
    assert_eq!(trimmed.motion.frame_count(), b - a);
    let expected = source.curves.slice(a..b);
    for k in 0..expected.curve_count() {
        for (x, y) in trimmed.curves.curve(k).iter().zip(expected.curve(k)) {
            assert!((x - y).abs() < 1e-9, "curve {k}: {x} vs {y}");
        }
    }
}

/// A file of another exporter than Blender (Maya's FBX of a humanoid, committed under
/// tests/data/exporters): listed with its frames and rate, its skeleton drawn with the 14-joint
/// model's bones in colour (the snapshot, looked at: a running figure, arms and legs coloured
/// like their curves, the rig's foot and knee controls in grey).
#[test]
fn a_maya_fbx_opens_with_its_skeleton_and_curves() {
    let cache = tempfile::tempdir().unwrap();
    let (opener, _) = opener(Vec::new());
    // A folder of the same path on every machine, so that the snapshot's layout (the path
    // shown in the library panel and the status line) is the same.
    let folder = std::env::temp_dir().join("mocurve-test-exporters");
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).unwrap();
    let name = "maya_kenney_character_7700_binary.fbx";
    std::fs::copy(
        common::test_data().join("exporters").join(name),
        folder.join(name),
    )
    .unwrap();
    let mut harness = harness(Source::Path(folder.clone()), Some(cache.path()), opener);
    let library = harness.state().explorer.library().unwrap();
    assert_eq!(library.clips.len(), 1);
    let info = library.clips.info(0).unwrap();
    assert_eq!(info.name, "maya_kenney_character_7700_binary.fbx");
    assert_eq!(info.frames, 21);
    harness.get_by_label_contains("Motion: maya_kenney_character_7700_binary.fbx");
    for bone in mocurve::curve::DEFAULT_BONE_NAMES {
        harness.get_by_role_and_label(Role::CheckBox, bone);
    }
    harness.snapshot("explorer_maya_fbx");
    let _ = std::fs::remove_dir_all(&folder);
}
