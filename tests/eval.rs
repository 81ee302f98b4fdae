//! `mocurve experiment` and `mocurve evaluate`: complete, self-consistent outputs; exact modes
//! agree with brute force; every method is invariant to where a take faced, and the heading
//! curves see walking backwards.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use std::collections::HashMap;
use std::path::Path;

/// A CSV file as header -> column values.
fn read_csv(path: &Path) -> (Vec<String>, Vec<HashMap<String, String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect();
    (header, rows)
}

fn num(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap()
}

#[test]
fn a_small_experiment_writes_complete_consistent_files() {
    let Some(mocap) = common::mocap_dir() else {
        return;
    };
    let out = tempfile::tempdir().unwrap();
    let dir = mocap.join("bandai1");
    let (code, stdout, stderr) = common::mocurve(&[
        "experiment",
        dir.to_str().unwrap(),
        "--out",
        out.path().to_str().unwrap(),
        "--motions",
        "40",
        "--queries",
        "6",
        "--lengths",
        "32,64",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stderr}");
    for name in [
        "p1.csv",
        "queries.csv",
        "modes.csv",
        "tightness.csv",
        "fig13a_p1_curves.svg",
        "fig13b_p1_upper.svg",
        "fig13c_p1_lower.svg",
        "fig14_p2.svg",
        "fig15_time.svg",
        "report.md",
    ] {
        let path = out.path().join(name);
        assert!(stdout.contains(name), "{name} not reported");
        let text = std::fs::read_to_string(&path).unwrap();
        if name.ends_with(".svg") {
            assert!(
                text.starts_with("<svg") && text.contains("polyline"),
                "{name}"
            );
        }
    }
    let (_, p1) = read_csv(&out.path().join("p1.csv"));
    assert_eq!(p1.len(), 2 * 6, "two lengths, six sigmas");
    for r in &p1 {
        for k in ["curve_pct", "upper_pct", "lower_pct"] {
            let v = num(r, k);
            assert!(v > 0.0 && v <= 100.0, "{k} = {v}");
        }
    }
    // A larger sigma keeps fewer points.
    for length in ["32", "64"] {
        let kept: Vec<f64> = p1
            .iter()
            .filter(|r| r["length"] == length)
            .map(|r| num(r, "curve_pct"))
            .collect();
        assert!(kept.windows(2).all(|w| w[1] <= w[0]), "{kept:?}");
    }
    let (_, queries) = read_csv(&out.path().join("queries.csv"));
    let modes_run = mocurve::eval::experiment::MODES.len();
    assert_eq!(
        queries.len(),
        2 * 6 * modes_run,
        "lengths x queries x modes"
    );
    for r in &queries {
        let p2 = num(r, "p2");
        assert!((0.0..=1.0).contains(&p2), "P2 {p2}");
        let (d, brute) = (num(r, "distance"), num(r, "brute_distance"));
        assert!(
            d >= brute * (1.0 - 1e-9),
            "no answer beats brute force: {r:?}"
        );
        if r["exact"] == "true" {
            assert!(
                (d - brute).abs() <= 1e-9 * brute.max(1.0),
                "exact mode differs: {r:?}"
            );
            assert_eq!(r["dismissed"], "false");
        }
        assert_eq!(r["dismissed"] == "true", d > brute * (1.0 + 1e-9) + 1e-9);
    }
    let (_, modes) = read_csv(&out.path().join("modes.csv"));
    assert_eq!(modes.len(), 2 * modes_run);
    for m in &modes {
        let rows: Vec<_> = queries
            .iter()
            .filter(|q| q["length"] == m["length"] && q["mode"] == m["mode"])
            .collect();
        assert_eq!(num(m, "queries") as usize, rows.len());
        let dismissed = rows.iter().filter(|q| q["dismissed"] == "true").count();
        assert_eq!(num(m, "dismissals") as usize, dismissed);
        let mean = rows.iter().map(|q| num(q, "p2")).sum::<f64>() / rows.len() as f64;
        assert!((num(m, "p2_mean") - mean).abs() < 1e-9);
        if m["mode"] == "none" {
            assert_eq!(num(m, "p2_mean"), 0.0, "brute force computes everything");
        }
    }
    let (_, tight) = read_csv(&out.path().join("tightness.csv"));
    assert_eq!(tight.len(), 2);
    for t in &tight {
        let (k, lv) = (num(t, "keogh"), num(t, "time_levels"));
        assert!(
            k > 0.0 && k <= lv && lv <= 1.0,
            "LB_Keogh {k} <= levelled {lv} <= 1"
        );
    }
    let report = std::fs::read_to_string(out.path().join("report.md")).unwrap();
    assert!(report.contains("67%") && report.contains("Machine:"));
}

#[test]
fn evaluate_scores_the_demo_library() {
    let out = tempfile::tempdir().unwrap();
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo");
    let (code, stdout, stderr) = common::mocurve(&[
        "evaluate",
        demo.to_str().unwrap(),
        "--json",
        "--k",
        "1,3",
        "--length",
        "64",
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let scores: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let scores = scores.as_array().unwrap();
    assert_eq!(scores.len(), 6);
    for s in scores {
        let acc = s["one_nn_accuracy"].as_f64().unwrap();
        assert_eq!(
            s["precision"][0][1].as_f64().unwrap(),
            acc,
            "P@1 is 1-NN accuracy"
        );
        let map = s["mean_average_precision"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&map));
        let total: u64 = s["confusion"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|r| r.as_array().unwrap().iter().map(|c| c.as_u64().unwrap()))
            .sum();
        assert_eq!(total, 35);
        let name = s["method"].as_str().unwrap().replace('+', "_");
        assert!(out.path().join(format!("confusion_{name}.svg")).is_file());
    }
    let paper = scores.iter().find(|s| s["method"] == "cdtw-paper").unwrap();
    assert!(
        paper["one_nn_accuracy"].as_f64().unwrap() >= 0.85,
        "{paper}"
    );
    // Another label column: the style of each take.
    let (code, stdout, stderr) = common::mocurve(&[
        "evaluate",
        demo.to_str().unwrap(),
        "--json",
        "--label-column",
        "style",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let scores: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(scores[0]["labels"].as_array().unwrap().len(), 5);
    let (code, _, stderr) =
        common::mocurve(&["evaluate", demo.to_str().unwrap(), "--label-column", "mood"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("labels.csv:1: no column \"mood\""),
        "{stderr}"
    );
}

/// A folder with one broken file: `evaluate` scores the rest, names the broken file and the
/// counts on stderr, keeps stdout to the answer, and exits 1.
#[test]
fn evaluate_on_a_folder_with_a_broken_file_exits_1_and_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo");
    for entry in std::fs::read_dir(&demo).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, dir.path().join(path.file_name().unwrap())).unwrap();
    }
    let broken = dir.path().join("walk_normal_001.bvh");
    let text = std::fs::read_to_string(&broken).unwrap();
    std::fs::write(&broken, &text[..text.len() / 2]).unwrap();
    let (code, stdout, stderr) =
        common::mocurve(&["evaluate", dir.path().to_str().unwrap(), "--json"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("walk_normal_001.bvh"), "{stderr}");
    assert!(
        stderr.contains("evaluated 34 labelled clips; 1 input file failed"),
        "{stderr}"
    );
    let scores: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(scores.as_array().unwrap().len(), 6);
}

/// Every batch command that reads a folder through the same loader says what it skipped and
/// exits 1: export-curves writes the clips that loaded.
#[test]
fn export_curves_on_a_folder_with_a_broken_file_exits_1_and_writes_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo");
    for name in [
        "walk_normal_001.bvh",
        "run_normal_001.bvh",
        "bow_big_001.bvh",
    ] {
        std::fs::copy(demo.join(name), dir.path().join(name)).unwrap();
    }
    std::fs::write(dir.path().join("broken.glb"), b"glTF not really").unwrap();
    let out = tempfile::tempdir().unwrap();
    let npy = out.path().join("curves.npy");
    let (code, _, stderr) = common::mocurve(&[
        "export-curves",
        dir.path().to_str().unwrap(),
        "--out",
        npy.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("broken.glb"), "{stderr}");
    assert!(stderr.contains("3 clips loaded, 1 file failed"), "{stderr}");
    let set = mocurve::cli::curves_io::read_npy(&npy).unwrap();
    assert_eq!(set.motions(), 3);
}

fn evaluate_json(dir: &Path, extra: &[&str]) -> Vec<serde_json::Value> {
    let mut args = vec!["evaluate", dir.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    let (code, stdout, stderr) = common::mocurve(&args);
    assert_eq!(code, 0, "{stderr}");
    serde_json::from_str::<serde_json::Value>(&stdout)
        .unwrap()
        .as_array()
        .unwrap()
        .clone()
}

/// 1-NN confusions from label `from` to label `to`.
fn confusions(scores: &serde_json::Value, from: &str, to: &str) -> u64 {
    let labels: Vec<&str> = scores["labels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap())
        .collect();
    let at = |l: &str| labels.iter().position(|x| *x == l).unwrap();
    scores["confusion"][at(from)][at(to)].as_u64().unwrap()
}

#[test]
fn every_method_scores_the_same_with_the_takes_rotated_and_heading_beats_the_paper() {
    let Some(mocap) = common::mocap_dir() else {
        return;
    };
    let dir = mocap.join("bandai1");
    let plain = evaluate_json(&dir, &[]);
    let rotated = evaluate_json(&dir, &["--rotate-takes", "1"]);
    assert_eq!(plain.len(), 6);
    for (a, b) in plain.iter().zip(&rotated) {
        assert_eq!(a["method"], b["method"]);
        assert!(
            a["description"]
                .as_str()
                .unwrap()
                .contains("heading-invariant"),
            "{}",
            a["description"]
        );
        for field in [
            "one_nn_accuracy",
            "mean_average_precision",
            "precision",
            "confusion",
        ] {
            assert_eq!(a[field], b[field], "{} {field}", a["method"]);
        }
    }
    let get = |name: &str| rotated.iter().find(|s| s["method"] == name).unwrap();
    let (paper, heading) = (get("cdtw-paper"), get("cdtw-paper+heading"));
    let back = |s: &serde_json::Value| confusions(s, "walk-back", "walk");
    eprintln!(
        "rotated takes: 1-NN paper {} heading {}; walk-back -> walk paper {} heading {}",
        paper["one_nn_accuracy"],
        heading["one_nn_accuracy"],
        back(paper),
        back(heading)
    );
    assert!(heading["one_nn_accuracy"].as_f64() > paper["one_nn_accuracy"].as_f64());
    assert!(back(paper) >= 5, "the ten curves take walks back for walks");
    assert!(
        back(heading) * 3 <= back(paper),
        "heading sees walking backwards"
    );
}

#[test]
fn query_with_heading_puts_walks_back_first_wherever_the_query_faced() {
    let Some(mocap) = common::mocap_dir() else {
        return;
    };
    let dir = mocap.join("bandai1");
    let query = dir.join("dataset-1_walk-back_normal_001.bvh");
    let turned = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(&query).unwrap();
    let clip = mocurve::library::Clip::from_motion(
        mocurve::motion::parse_bvh_text(&query, &text).unwrap(),
        &mocurve::library::LoadOptions::default(),
    )
    .unwrap();
    let moved = mocurve::motion::transform::move_take(
        &clip.motion,
        clip.up_axis,
        90.0,
        clip.up_axis.vector().any_orthonormal_vector() * 250.0,
    )
    .unwrap();
    let turned_query = turned.path().join("walk-back_turned.bvh");
    std::fs::write(&turned_query, moved.to_bvh()).unwrap();
    let run = |query: &Path, extra: &[&str]| {
        let mut args = vec![
            "query",
            "--library",
            dir.to_str().unwrap(),
            "--query",
            query.to_str().unwrap(),
            "-k",
            "5",
            "--json",
        ];
        args.extend_from_slice(extra);
        let (code, stdout, stderr) = common::mocurve(&args);
        assert_eq!(code, 0, "{stderr}");
        serde_json::from_str::<serde_json::Value>(&stdout).unwrap()
    };
    let plain = run(&query, &[]);
    assert_ne!(
        plain["matches"][0]["label"], "walk-back",
        "the ten curves miss walking backwards"
    );
    let heading = run(&query, &["--heading"]);
    assert_eq!(heading["params"]["heading"], true);
    for m in heading["matches"].as_array().unwrap() {
        assert_eq!(m["label"], "walk-back", "{m}");
    }
    // The same walk turned a quarter and moved: the same matches at the same distances (the
    // original among them, at 0, as the query itself is when kept).
    let heading = run(&query, &["--heading", "--include-self"]);
    let turned = run(&turned_query, &["--heading"]);
    assert_eq!(turned["matches"][0]["file"], query.to_str().unwrap());
    let (a, b) = (
        heading["matches"].as_array().unwrap(),
        turned["matches"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x["file"], y["file"]);
        let (dx, dy) = (
            x["distance"].as_f64().unwrap(),
            y["distance"].as_f64().unwrap(),
        );
        assert!((dx - dy).abs() < 1e-6 * dx.max(1.0), "{dx} vs {dy}");
    }
}

#[test]
fn exported_curves_are_the_scanned_curves_and_knn_matches_brute_force() {
    let out = tempfile::tempdir().unwrap();
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo");
    let npy = out.path().join("curves.npy");
    let (code, _, stderr) = common::mocurve(&[
        "export-curves",
        demo.to_str().unwrap(),
        "--length",
        "48",
        "--out",
        npy.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let set = mocurve::cli::curves_io::read_npy(&npy).unwrap();
    let library = mocurve::library::demo::library();
    assert_eq!(set.motions(), library.clips.len());
    assert_eq!(set.length, 48);
    for (i, clip) in library.clips.iter().enumerate() {
        assert_eq!(set.files[i], clip.file_name());
        assert_eq!(set.motion(i).unwrap(), clip.curves.resampled(48));
    }
    let csv = out.path().join("curves.csv");
    let (code, _, _) = common::mocurve(&[
        "export-curves",
        demo.to_str().unwrap(),
        "--length",
        "48",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 1 + 35 * 10);
    assert_eq!(text.lines().next().unwrap().split(',').count(), 2 + 48);
    let knn = |bound: &str| {
        let (code, stdout, stderr) = common::mocurve(&[
            "knn",
            npy.to_str().unwrap(),
            "--queries",
            "8",
            "--bound",
            bound,
        ]);
        assert_eq!(code, 0, "{stderr}");
        serde_json::from_str::<serde_json::Value>(&stdout).unwrap()
    };
    let (cascade, brute) = (knn("cascade"), knn("none"));
    assert_eq!(cascade["answers"].as_array().unwrap().len(), 8);
    for (a, b) in cascade["answers"]
        .as_array()
        .unwrap()
        .iter()
        .zip(brute["answers"].as_array().unwrap())
    {
        let (da, db) = (
            a["distance"].as_f64().unwrap(),
            b["distance"].as_f64().unwrap(),
        );
        assert!((da - db).abs() <= 1e-9 * db.max(1.0), "{a} vs {b}");
    }
}

#[test]
fn export_curves_writes_both_spec9_sets_and_knn_reports_pruning() {
    let out = tempfile::tempdir().unwrap();
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo");
    let library = mocurve::library::demo::library();
    let clips: Vec<_> = library.clips.iter().map(|c| c.curves.clone()).collect();
    for (set, length) in [("clip", 64), ("spec9", 256)] {
        let npy = out.path().join(format!("{set}.npy"));
        let (code, _, stderr) = common::mocurve(&[
            "export-curves",
            demo.to_str().unwrap(),
            "--set",
            set,
            "--length",
            &length.to_string(),
            "--motions",
            "50",
            "--out",
            npy.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{stderr}");
        let written = mocurve::cli::curves_io::read_npy(&npy).unwrap();
        let kind = match set {
            "clip" => mocurve::eval::dataset::SetKind::Clip,
            _ => mocurve::eval::dataset::SetKind::Spec9,
        };
        let built = mocurve::eval::dataset::build(kind, &clips, 50, length, 1);
        assert_eq!(written.motions(), 50);
        for (i, motion) in built.iter().enumerate() {
            assert_eq!(
                written.motion(i).unwrap(),
                motion.curves,
                "{set} motion {i}"
            );
        }
        if set == "clip" {
            // The clip set starts with every clip as it is, then pairs of two clips.
            for (i, clip) in library.clips.iter().enumerate() {
                assert_eq!(built[i].clips, vec![i]);
                assert!(written.files[i].ends_with(&clip.file_name()));
            }
            assert!(built[35..].iter().all(|m| m.clips.len() == 2));
            assert!(built[35..].iter().all(|m| m.clips[0] != m.clips[1]));
        } else {
            assert!(
                built.iter().all(|m| m.clips.len() >= 2),
                "256 > every demo clip"
            );
        }
        let (code, stdout, stderr) =
            common::mocurve(&["knn", npy.to_str().unwrap(), "--queries", "5"]);
        assert_eq!(code, 0, "{stderr}");
        let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        for answer in report["answers"].as_array().unwrap() {
            let counted = answer["pruned_by_bound"].as_u64().unwrap()
                + answer["abandoned"].as_u64().unwrap()
                + answer["full_dtw"].as_u64().unwrap();
            assert_eq!(counted, 49, "every other motion accounted for: {answer}");
        }
    }
}
