//! The explorer with a 10,000-motion library (a measurement, not an assertion of speed): the
//! frame time while queries run over it and while the comparison plays at working length 1024.
//! The library is bandai1's 174 clips linked 58 times under distinct names into a temporary
//! folder (nothing is written into the data folder).
//!
//! `cargo test --release --test explorer_scale -- --ignored --nocapture`

#![cfg(feature = "gui")]
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use egui_kittest::Harness;
use mocurve::app::jobs::Source;
use mocurve::app::{Explorer, Settings, View};
use mocurve::search::BoundMode;
use std::path::Path;
use std::time::{Duration, Instant};

const MOTIONS: usize = 10_000;

/// Links (or copies, across file systems) the clips of `from` into `to` until `count` files.
fn fill_library(from: &Path, to: &Path, count: usize) {
    let mut clips: Vec<_> = std::fs::read_dir(from)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "bvh"))
        .collect();
    clips.sort();
    for i in 0..count {
        let source = &clips[i % clips.len()];
        let name = source.file_name().unwrap().to_string_lossy();
        let target = to.join(format!("r{:02}_{name}", i / clips.len()));
        if std::fs::hard_link(source, &target).is_err() {
            std::fs::copy(source, &target).unwrap();
        }
    }
}

/// Steps until nothing runs; returns the step times (ms) taken meanwhile.
fn step_until_idle(harness: &mut Harness<'static, Explorer>, limit: Duration) -> Vec<f64> {
    let started = Instant::now();
    let mut times = Vec::new();
    loop {
        let t = Instant::now();
        harness.step();
        times.push(t.elapsed().as_secs_f64() * 1e3);
        if !harness.state().is_busy() {
            return times;
        }
        assert!(started.elapsed() < limit, "the explorer did not settle");
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn timed_steps(harness: &mut Harness<'static, Explorer>, steps: usize) -> Vec<f64> {
    (0..steps)
        .map(|_| {
            let t = Instant::now();
            harness.step();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect()
}

fn report(what: &str, mut times: Vec<f64>) {
    if std::env::var_os("SLOWEST").is_some() {
        let mut order: Vec<usize> = (0..times.len()).collect();
        order.sort_by(|&a, &b| times[b].total_cmp(&times[a]));
        let top: Vec<String> = order
            .iter()
            .take(3)
            .map(|&i| format!("#{i} {:.1} ms", times[i]))
            .collect();
        println!("{what}: slowest {}", top.join(", "));
    }
    times.sort_by(f64::total_cmp);
    let n = times.len();
    println!(
        "{what}: {n} frames, median {:.2} ms, p95 {:.2} ms, worst {:.2} ms",
        times[n / 2],
        times[(n * 95 / 100).min(n - 1)],
        times[n - 1]
    );
}

/// Queries over the library, one after the other; the step times while each ran.
fn queries(harness: &mut Harness<'static, Explorer>, bound: BoundMode, count: usize) -> Vec<f64> {
    harness.state_mut().settings_mut().bound = bound;
    let mut times = Vec::new();
    let mut elapsed = Vec::new();
    for q in 0..count {
        let motion = (q * 997 + 13) % MOTIONS;
        harness.state_mut().select(motion);
        harness.state_mut().set_query_from_selection();
        times.extend(step_until_idle(harness, Duration::from_secs(600)));
        let results = harness.state().results().expect("results");
        assert_eq!(results.query.motion, motion);
        elapsed.push(results.result.stats.elapsed_ms);
    }
    elapsed.sort_by(f64::total_cmp);
    println!(
        "{bound:?}: {count} queries over {MOTIONS} motions, median {:.1} ms per query",
        elapsed[count / 2]
    );
    times
}

#[test]
#[ignore = "a measurement: run by hand"]
fn frame_time_with_10000_motions_while_queries_run_and_the_comparison_plays() {
    let Some(mocap) = common::mocap_dir() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    fill_library(&mocap.join("bandai1"), dir.path(), MOTIONS);
    let started = Instant::now();
    let app = Explorer::new(Source::Path(dir.path().to_path_buf()), Settings::default());
    let mut harness = Harness::builder()
        .with_size([1600.0, 1000.0])
        .build_ui_state(|ui, app: &mut Explorer| app.ui(ui), app);
    let load = step_until_idle(&mut harness, Duration::from_secs(900));
    assert_eq!(harness.state().library().unwrap().clips.len(), MOTIONS);
    println!(
        "opened {MOTIONS} motions (parsed, no index) in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    report("while the library loads", load);
    report("idle, motion view", timed_steps(&mut harness, 120));

    report(
        "while cascade queries run (k = 10, m = 128)",
        queries(&mut harness, BoundMode::Cascade, 20),
    );
    report(
        "while brute-force queries run (m = 128)",
        queries(&mut harness, BoundMode::None, 5),
    );

    // The comparison at working length 1024, playing, with a query re-running meanwhile.
    harness.state_mut().settings_mut().bound = BoundMode::Cascade;
    harness.state_mut().settings_mut().params.length = 1024;
    harness.state_mut().set_query_from_selection();
    let rebuild = step_until_idle(&mut harness, Duration::from_secs(1800));
    report(
        "while the features are rebuilt at m = 1024 and queried",
        rebuild,
    );
    let first = harness.state().results().unwrap().result.matches[0].motion;
    harness.state_mut().compare(first);
    step_until_idle(&mut harness, Duration::from_secs(60));
    assert_eq!(harness.state().view(), View::Comparison);
    harness.state_mut().player_mut().playing = true;
    report(
        "comparison playing, m = 1024",
        timed_steps(&mut harness, 240),
    );
    harness.state_mut().run_query();
    let mut running = Vec::new();
    while harness.state().is_busy() {
        running.extend(timed_steps(&mut harness, 1));
    }
    assert!(harness.state().player().playing);
    report(
        "comparison playing, m = 1024, while the query re-runs",
        running,
    );
}
