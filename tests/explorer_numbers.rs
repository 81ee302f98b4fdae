//! The explorer's numbers, tables and lists (issue 13, problems 6 and 9): units and tooltips on
//! every column, sortable matches, rows that keep their place while a new search runs, label
//! counts, a compared motion that drops out of the results, the ranked list's bound rebuilt
//! in the comparison, and k the same in the CLI and the app. Driven headless with
//! egui_kittest: widgets found by role and label, input through the harness.

#![cfg(feature = "gui")]
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use common::ui::{run_query_on, settle};
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use mocurve::app::jobs::Source;
use mocurve::app::{Explorer, Settings, View};
use std::collections::HashMap;
use std::time::{Duration, Instant};

fn harness_at(source: Source, size: [f32; 2]) -> Harness<'static, Explorer> {
    let harness = common::ui::harness_at(source, size);
    // Tooltips at once when hovered (the default waits half a second).
    harness
        .ctx
        .all_styles_mut(|s| s.interaction.tooltip_delay = 0.0);
    harness
}

fn harness(source: Source) -> Harness<'static, Explorer> {
    harness_at(source, [1500.0, 950.0])
}

/// The left edge of the query panel (its "Run query" button).
fn panel_left(harness: &Harness<'static, Explorer>) -> f32 {
    harness
        .get_by_role_and_label(Role::Button, "Run query")
        .rect()
        .left()
}

/// Motion `i`'s file name.
fn name_of(harness: &Harness<'static, Explorer>, i: usize) -> String {
    let library = harness.state().library().unwrap();
    library.clips.info(i).unwrap().name.clone()
}

/// Clicks the match `name` in the ranked list (not in the library list), then settles.
fn click_match(harness: &mut Harness<'static, Explorer>, name: &str) {
    let left = panel_left(harness);
    harness
        .get_all_by_role_and_label(Role::Button, name)
        .find(|n| n.rect().left() >= left)
        .unwrap_or_else(|| panic!("no match {name} in the list"))
        .click();
    settle(harness);
}

/// The matches' names as the table shows them, top to bottom, with their row rectangles.
fn shown_rows(harness: &Harness<'static, Explorer>) -> Vec<(String, egui::Rect)> {
    let explorer = harness.state();
    let library = explorer.library().unwrap();
    let left = panel_left(harness);
    let mut rows: Vec<(String, egui::Rect)> = explorer
        .results()
        .unwrap()
        .result
        .matches
        .iter()
        .filter_map(|m| {
            let name = library.clips.info(m.motion).unwrap().name.clone();
            let rect = harness
                .get_all_by_role_and_label(Role::Button, &name)
                .map(|n| n.rect())
                .find(|r| r.left() >= left)?;
            Some((name, rect))
        })
        .collect();
    rows.sort_by(|a, b| a.1.top().total_cmp(&b.1.top()));
    rows
}

/// Each match's (distance, lower bound) by name.
fn numbers_by_name(harness: &Harness<'static, Explorer>) -> HashMap<String, (f64, f64)> {
    let explorer = harness.state();
    let library = explorer.library().unwrap();
    explorer
        .results()
        .unwrap()
        .result
        .matches
        .iter()
        .map(|m| {
            let name = library.clips.info(m.motion).unwrap().name.clone();
            (name, (m.distance, m.lower_bound))
        })
        .collect()
}

/// Hovers `node`'s centre, then returns whether a text containing `tip` shows.
fn tooltip_shows(harness: &mut Harness<'static, Explorer>, at: egui::Pos2, tip: &str) -> bool {
    // Away first, so each hover starts a new tooltip.
    harness.hover_at(egui::pos2(2.0, 500.0));
    harness.run_steps(2);
    harness.hover_at(at);
    harness.run_steps(3);
    harness.query_all_by_label_contains(tip).next().is_some()
}

/// Clicks the matches table's header that starts with `name`.
fn click_header(harness: &mut Harness<'static, Explorer>, name: &str) {
    let left = panel_left(harness);
    harness
        .get_all_by_role(Role::Button)
        .find(|n| {
            n.rect().left() >= left
                && n.accesskit_node()
                    .label()
                    .is_some_and(|l| l == name || l.starts_with(&format!("{name} ")))
        })
        .unwrap_or_else(|| panic!("no header {name}"))
        .click();
    harness.run_steps(2);
}

#[test]
fn every_column_header_says_what_it_holds_when_hovered() {
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "walk_normal_001.bvh");
    let left = panel_left(&harness);
    // The ranked list: units in the headers, meaning in the tooltips; the bound says which.
    for (header, tip) in [
        ("#", "The engine's rank"),
        ("motion", "compare it with the query"),
        ("label", "labels.csv"),
        ("distance °", "cDTW distance (SPEC §3), in °"),
        ("cascade LB °", "time-aware bound (SPEC §4)"),
        ("stage", "How the scan decided the candidate"),
    ] {
        let at = harness
            .get_all_by_role_and_label(Role::Button, header)
            .find(|n| n.rect().left() >= left)
            .unwrap_or_else(|| panic!("no header {header}"))
            .rect()
            .center();
        assert!(
            tooltip_shows(&mut harness, at, tip),
            "header {header}: no tooltip with {tip:?}"
        );
    }
    // The comparison's per-curve table.
    let first = harness.state().results().unwrap().result.matches[0].motion;
    let name = name_of(&harness, first);
    click_match(&mut harness, &name);
    assert_eq!(harness.state().view(), View::Comparison);
    harness.get_by_label("Per-curve bounds and distances (°)");
    for (header, tip) in [
        ("curve", "click one to plot it"),
        ("LB_Keogh", "with the query's envelope"),
        ("LB_Keogh C", "with the candidate's envelope"),
        ("time-aware", "counts the |i − j| term"),
        ("scan bound", "its total is the ranked list's bound"),
        ("LB_KL (a)", "full candidate curve outside"),
        ("LB_KL (b)", "less Σ e_s × len_s"),
        ("LB_KL paper", "Not a guaranteed lower bound"),
        ("cDTW", "The total is the match's distance"),
    ] {
        let at = harness.get_by_label(header).rect().center();
        assert!(
            tooltip_shows(&mut harness, at, tip),
            "header {header}: no tooltip with {tip:?}"
        );
    }
}

#[test]
fn clicking_a_header_sorts_the_rows_and_again_reverses_them() {
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "walk_normal_001.bvh");
    let numbers = numbers_by_name(&harness);
    assert_eq!(numbers.len(), 10);
    let column = |harness: &Harness<'static, Explorer>, bound: bool| -> Vec<f64> {
        shown_rows(harness)
            .iter()
            .map(|(name, _)| {
                let (d, b) = numbers[name];
                if bound { b } else { d }
            })
            .collect()
    };
    let ascending = |v: &[f64]| v.windows(2).all(|w| w[0] <= w[1]);
    let descending = |v: &[f64]| v.windows(2).all(|w| w[0] >= w[1]);
    // The engine's rank: nearest first; the bounds are in no order.
    assert!(ascending(&column(&harness, false)));
    let bounds = column(&harness, true);
    assert!(!ascending(&bounds) && !descending(&bounds), "{bounds:?}");
    // By bound, then the other way.
    click_header(&mut harness, "cascade LB °");
    assert!(
        ascending(&column(&harness, true)),
        "{:?}",
        column(&harness, true)
    );
    click_header(&mut harness, "cascade LB °");
    assert!(descending(&column(&harness, true)));
    // By distance, twice: the farthest first, and its rank still reads 10.
    click_header(&mut harness, "distance °");
    click_header(&mut harness, "distance °");
    let distances = column(&harness, false);
    assert!(descending(&distances), "{distances:?}");
    let rows = shown_rows(&harness);
    let top = rows[0].1;
    let rank_of_top = harness
        .get_all_by_label("10")
        .find(|n| {
            (n.rect().center().y - top.center().y).abs() < 2.0 && n.rect().right() < top.left()
        })
        .is_some();
    assert!(rank_of_top, "the farthest match keeps its rank 10");
    // The rank header restores the engine's order.
    click_header(&mut harness, "#");
    assert!(ascending(&column(&harness, false)));
}

#[test]
fn the_label_filter_shows_each_labels_count() {
    let mut harness = harness(Source::Demo);
    let (labels, counts) = {
        let library = harness.state().library().unwrap();
        let labels = library.labels.clone();
        let counts: Vec<usize> = labels
            .iter()
            .map(|l| {
                library
                    .clips
                    .infos()
                    .iter()
                    .filter(|c| c.label.as_deref() == Some(l.as_str()))
                    .count()
            })
            .collect();
        (labels, counts)
    };
    assert!(labels.len() >= 5, "{labels:?}");
    assert_eq!(
        counts.iter().sum::<usize>(),
        35,
        "every demo motion has a label"
    );
    let combo = |harness: &Harness<'static, Explorer>| {
        harness
            .get_by_role_and_label(Role::ComboBox, "label")
            .value()
            .unwrap()
    };
    assert_eq!(combo(&harness), "all (35)");
    harness
        .get_by_role_and_label(Role::ComboBox, "label")
        .click();
    harness.run_steps(2);
    harness.get_by_label("all labels (35)");
    for (label, n) in labels.iter().zip(&counts) {
        harness.get_by_label(&format!("{label} ({n})"));
    }
    // Choosing one shows its count and that many motions.
    let (label, n) = (&labels[0], counts[0]);
    harness.get_by_label(&format!("{label} ({n})")).click();
    harness.run_steps(3);
    assert_eq!(combo(&harness), format!("{label} ({n})"));
    let library = harness.state().library().unwrap();
    let listed = library
        .clips
        .infos()
        .iter()
        .filter(|c| harness.query_all_by_label(&c.name).next().is_some())
        .count();
    assert_eq!(listed, n, "the list shows the {n} motions labelled {label}");
}

#[test]
fn a_re_query_keeps_the_rows_in_place_while_it_runs() {
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "walk_normal_001.bvh");
    let before = shown_rows(&harness);
    assert_eq!(before.len(), 10);
    harness
        .get_by_role_and_label(Role::Button, "Run query")
        .click();
    let started = Instant::now();
    let mut running_frames = 0;
    while {
        harness.step();
        harness.state().is_busy()
    } {
        if harness.query_all_by_role(Role::ProgressIndicator).any(|n| {
            n.accesskit_node()
                .label()
                .is_some_and(|l| l.starts_with("searching:"))
        }) {
            running_frames += 1;
        }
        let now = shown_rows(&harness);
        assert_eq!(
            now.len(),
            before.len(),
            "the rows stay while the search runs"
        );
        for ((name, rect), (was_name, was)) in now.iter().zip(&before) {
            assert_eq!(name, was_name);
            assert!(
                (rect.top() - was.top()).abs() < 0.5,
                "{name} moved from {was:?} to {rect:?} while the search ran"
            );
        }
        assert!(started.elapsed() < Duration::from_secs(60));
    }
    assert!(running_frames >= 1, "the search was seen running");
    harness.run_steps(3);
    let after = shown_rows(&harness);
    for ((_, rect), (_, was)) in after.iter().zip(&before) {
        assert!((rect.top() - was.top()).abs() < 0.5, "{rect:?} vs {was:?}");
    }
}

#[test]
fn a_compared_match_that_drops_out_of_new_results_stays_and_says_so() {
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "walk_normal_001.bvh");
    let last = harness.state().results().unwrap().result.matches[9].motion;
    let last_name = name_of(&harness, last);
    click_match(&mut harness, &last_name);
    assert_eq!(harness.state().compare_with(), Some(last));
    // k from 10 to 3 on the slider, a step at a time (as assistive technology does).
    for _ in 0..7 {
        harness
            .get_by_role_and_label(Role::Slider, "k")
            .decrement_accesskit();
        harness.run_steps(1);
    }
    assert_eq!(harness.state().settings().k, 3);
    settle(&mut harness);
    let explorer = harness.state();
    let matches = &explorer.results().unwrap().result.matches;
    assert_eq!(matches.len(), 3);
    assert!(matches.iter().all(|m| m.motion != last));
    // Still compared, and both panels say it is not among the results.
    assert_eq!(explorer.compare_with(), Some(last));
    assert_eq!(explorer.view(), View::Comparison);
    let first = matches[0].motion;
    harness.get_by_label(&format!(
        "Compared: {last_name}, not in the current results"
    ));
    harness.get_by_label_contains("This motion is not in the current results");
    harness.get_by_label_contains("The search's bound for this motion (cascade LB)");
    // Switching is the person's choice.
    harness
        .get_by_role_and_label(Role::Button, "Compare the first match instead")
        .click();
    settle(&mut harness);
    assert_eq!(harness.state().compare_with(), Some(first));
    assert!(
        harness
            .query_by_label_contains("not in the current results")
            .is_none()
    );
}

#[test]
fn range_mode_shows_the_distance_threshold_its_delta_implies() {
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "walk_normal_001.bvh");
    harness.get_by_role_and_label(Role::Button, "range").click();
    harness.run_steps(2);
    // delta 10° at m = 128 over the ten curves.
    let threshold = "distance ≤ 10.0° × 128 × 10 = 12800.0 °";
    harness.get_by_label(threshold);
    settle(&mut harness);
    harness.get_by_label(&format!("Range: every motion with {threshold}"));
    let results = harness.state().results().unwrap();
    assert!(results.settings.range);
    assert!(!results.result.matches.is_empty());
    assert!(results.result.matches.iter().all(|m| m.distance <= 12800.0));
}

#[test]
fn the_stage_list_reads_in_the_body_font() {
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "walk_normal_001.bvh");
    harness.get_by_label("Every candidate's stage").click();
    harness.run_steps(3);
    let body = harness.ctx.global_style().text_styles[&egui::TextStyle::Body].size;
    let line = harness.get_all_by_label_contains("(bound ").next().unwrap();
    assert!(
        line.rect().height() >= body,
        "a stage line is {} tall, the body font {body}",
        line.rect().height()
    );
    let lines = harness.query_all_by_label_contains("(bound ").count();
    assert!(lines >= 10, "{lines} lines in view");
}

#[test]
fn the_cli_asks_for_as_many_matches_as_the_app_and_finds_the_same() {
    let k = Settings::default().k;
    let (code, help, _) = common::mocurve(&["query", "--help"]);
    assert_eq!(code, 0);
    // The option's lines: "-k <K>" and its help, up to the next option.
    let k_help: String = help
        .lines()
        .skip_while(|l| !l.trim_start().starts_with("-k"))
        .take_while(|l| !l.trim_start().starts_with("--range"))
        .collect();
    assert!(k_help.contains(&format!("[default: {k}]")), "{help}");
    assert!(k_help.contains("explorer"), "{k_help}");
    // Without -k the CLI answers the demo's walk with the app's ten matches, in its order.
    let data = tempfile::tempdir().unwrap();
    let demo: Vec<&str> = mocurve::library::demo::FILES.iter().map(|f| f.0).collect();
    common::write_demo_files(data.path(), &demo);
    let labels = data.path().join("labels.csv");
    std::fs::write(labels, mocurve::library::demo::LABELS).unwrap();
    let query = data.path().join("walk_normal_001.bvh");
    let (code, out, err) = common::mocurve(&[
        "query",
        "--library",
        data.path().to_str().unwrap(),
        "--query",
        query.to_str().unwrap(),
        "--json",
        "--no-cache",
    ]);
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let cli: Vec<String> = json["matches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            let file = std::path::PathBuf::from(m["file"].as_str().unwrap());
            file.file_name().unwrap().to_string_lossy().to_string()
        })
        .collect();
    assert_eq!(cli.len(), k);
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "walk_normal_001.bvh");
    let explorer = harness.state();
    let library = explorer.library().unwrap();
    let app: Vec<String> = explorer
        .results()
        .unwrap()
        .result
        .matches
        .iter()
        .map(|m| library.clips.info(m.motion).unwrap().name.clone())
        .collect();
    assert_eq!(app, cli);
}

#[test]
fn on_bandai1_the_ranked_lists_bound_is_the_comparisons_scan_bound_total() {
    let Some(mocap) = common::mocap_dir() else {
        return;
    };
    let mut harness = harness(Source::Path(mocap.join("bandai1")));
    run_query_on(&mut harness, "dataset-1_walk_normal_001.bvh");
    let m = harness.state().results().unwrap().result.matches[0];
    let (first, bound) = (m.motion, m.lower_bound);
    let name = name_of(&harness, first);
    assert_eq!(name, "dataset-1_walk_chimpira_001.bvh");
    click_match(&mut harness, &name);
    assert_eq!(harness.state().compare_with(), Some(first));
    // 6165.5 in the list (6167.2 with the time-aware bound in f64: the cascade takes it in the
    // first-pass table's steps now, a little lower); the comparison rebuilds it curve by curve.
    assert!((bound - 6165.5).abs() < 0.05, "{bound}");
    harness.get_by_label_contains(&format!(
        "The ranked list's bound for this motion (cascade LB), {bound:.1} °, is the “scan bound” total below."
    ));
    let comparison = harness.state().comparison().unwrap();
    let [keogh, full, seg, _, cdtw] = comparison.totals;
    // LB_Keogh on the query's envelope alone is far lower: the time-aware bound makes the rest.
    assert!((keogh - 3387.5).abs() < 0.05, "{keogh}");
    let distance = harness.state().results().unwrap().result.matches[0].distance;
    assert!((cdtw - distance).abs() < 1e-6 * distance);
    assert!(
        harness.query_all_by_label(&format!("{bound:.1}")).count() >= 2,
        "the list's bound and the scan bound total read the same"
    );
    // The exact LB_Keogh_Lowe forms: (b) <= (a) <= LB_Keogh.
    assert!(
        seg <= full + 1e-9 && full <= keogh + 1e-9,
        "{seg} {full} {keogh}"
    );
}

/// Issue 17: two different actions (the demo's walk and slow bow, as the issue looked at them):
/// on every curve whose paper LB_Keogh_Lowe is not zero, the exact form (a) is not zero either,
/// and stays below LB_Keogh and cDTW; (b) stays below (a).
#[test]
fn the_exact_lb_keogh_lowe_is_not_zero_where_the_papers_is_and_below_lb_keogh() {
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "walk_normal_001.bvh");
    let bow = harness
        .state()
        .library()
        .unwrap()
        .clips
        .infos()
        .iter()
        .position(|c| c.name == "bow_slow_001.bvh")
        .unwrap();
    harness.state_mut().compare(bow);
    settle(&mut harness);
    let comparison = harness.state().comparison().unwrap();
    assert_eq!(comparison.key.candidate, bow);
    let mut nonzero = 0;
    for (c, view) in comparison.curves.iter().enumerate() {
        let n = &view.numbers;
        let tol = 1e-9 * n.cdtw.max(1.0);
        assert!(
            n.lb_keogh_lowe <= n.lb_keogh + tol,
            "curve {c}: (a) above LB_Keogh"
        );
        assert!(n.lb_keogh <= n.cdtw + tol, "curve {c}");
        assert!(
            n.lb_keogh_lowe_seg <= n.lb_keogh_lowe + tol,
            "curve {c}: (b) above (a)"
        );
        if n.lb_keogh_lowe_paper > 1e-6 {
            assert!(
                n.lb_keogh_lowe > 0.0,
                "curve {c}: (a) is 0 where the paper's is {}",
                n.lb_keogh_lowe_paper
            );
            nonzero += 1;
        }
    }
    assert!(
        nonzero >= 5,
        "most curves of a walk against a bow lie outside: {nonzero}"
    );
    let [keogh, full, seg, paper, _] = comparison.totals;
    eprintln!("walk vs bow: LB_Keogh {keogh:.1}, paper {paper:.1}, (a) {full:.1}, (b) {seg:.1}");
    assert!(
        full > 0.5 * paper,
        "(a) {full} is no longer vacuous beside the paper's {paper}"
    );
}

#[test]
fn in_every_bound_mode_the_comparison_rebuilds_the_ranked_lists_bound() {
    let mut harness = harness(Source::Demo);
    run_query_on(&mut harness, "walk_normal_001.bvh");
    for (option, name) in [
        ("keogh (exact)", "LB_Keogh"),
        ("lowe (exact LB_Keogh_Lowe, full curve)", "LB_KL (a)"),
        ("lowe-seg (exact LB_Keogh_Lowe, per segment)", "LB_KL (b)"),
        ("kim (exact)", "LB_Kim"),
        ("lowe-paper (approximate, the paper's)", "LB_KL paper"),
        ("cascade (exact, fastest)", "cascade LB"),
    ] {
        harness
            .get_by_role_and_label(Role::ComboBox, "bound")
            .click();
        harness.run_steps(2);
        harness.get_by_label(option).click();
        settle(&mut harness);
        // The list's header names the bound; the comparison of the first match rebuilds it.
        let left = panel_left(&harness);
        let header = format!("{name} °");
        assert!(
            harness
                .get_all_by_role_and_label(Role::Button, &header)
                .any(|n| n.rect().left() >= left),
            "no header {header}"
        );
        let m = harness.state().results().unwrap().result.matches[0];
        let first = name_of(&harness, m.motion);
        click_match(&mut harness, &first);
        harness.get_by_label_contains(&format!(
            "The ranked list's bound for this motion ({name}), {:.1} °, is the “scan bound” total below.",
            m.lower_bound
        ));
    }
}
