//! Files of the experiment: CSV tables, SVG figures and a markdown report with the paper's
//! numbers beside ours.

use super::chart::{Axes, Scale, Series, line_chart};
use super::experiment::{ExperimentConfig, ExperimentResults, MODES, ModeRow};
use crate::search::BoundMode;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The machine the numbers come from: CPU model and cores.
pub fn machine_line() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{model}, {cores} cores available")
}

/// Writes rows as CSV with a header from the first row's serde field names.
pub fn csv<T: serde::Serialize>(rows: &[T]) -> String {
    let mut out = String::new();
    let values: Vec<serde_json::Value> = rows
        .iter()
        .filter_map(|r| serde_json::to_value(r).ok())
        .collect();
    let Some(serde_json::Value::Object(first)) = values.first() else {
        return out;
    };
    let keys: Vec<String> = first.keys().cloned().collect();
    out.push_str(&keys.join(","));
    out.push('\n');
    for v in &values {
        let fields: Vec<String> = keys
            .iter()
            .map(|k| match &v[k] {
                serde_json::Value::String(s) => s.clone(),
                other => other.to_string(),
            })
            .collect();
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

fn write(dir: &Path, name: &str, text: &str, written: &mut Vec<PathBuf>) -> std::io::Result<()> {
    let path = dir.join(name);
    std::fs::write(&path, text)?;
    written.push(path);
    Ok(())
}

/// The paper's numbers (§6.2): pruning power of LB_Keogh_Lowe and mean query times.
const PAPER_P2: [(usize, &str); 2] = [(32, "67%"), (1024, "92%")];
const PAPER_TIMES: [(usize, &str, &str); 2] =
    [(256, "2.99 s", "4.84 s"), (1024, "20.92 s", "64.96 s")];

/// Writes every file of the experiment into `dir`; returns their paths.
pub fn write_experiment(
    results: &ExperimentResults,
    config: &ExperimentConfig,
    dir: &Path,
    elapsed_secs: f64,
) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    write(dir, "p1.csv", &csv(&results.p1), &mut written)?;
    write(dir, "queries.csv", &csv(&results.queries), &mut written)?;
    write(dir, "modes.csv", &csv(&results.modes), &mut written)?;
    write(dir, "tightness.csv", &csv(&results.tightness), &mut written)?;
    write_p1_figures(results, config, dir, &mut written)?;
    write_mode_figures(results, dir, &mut written)?;
    write(
        dir,
        "report.md",
        &report(results, config, elapsed_secs),
        &mut written,
    )?;
    Ok(written)
}

fn chart_err(e: String) -> std::io::Error {
    std::io::Error::other(e)
}

/// Figure 13 a/b/c: P1 against length, one line per sigma.
fn write_p1_figures(
    results: &ExperimentResults,
    config: &ExperimentConfig,
    dir: &Path,
    written: &mut Vec<PathBuf>,
) -> std::io::Result<()> {
    for (file, title, pick) in [
        (
            "fig13a_p1_curves.svg",
            "Fig. 13a: P1 of the curves (Lowe)",
            0usize,
        ),
        (
            "fig13b_p1_upper.svg",
            "Fig. 13b: P1 of the upper envelopes (modified Lowe)",
            1,
        ),
        (
            "fig13c_p1_lower.svg",
            "Fig. 13c: P1 of the lower envelopes (modified Lowe)",
            2,
        ),
    ] {
        let series: Vec<Series> = config
            .sigmas
            .iter()
            .map(|&sigma| Series {
                name: format!("sigma {sigma}°"),
                points: results
                    .p1
                    .iter()
                    .filter(|r| r.sigma == sigma)
                    .map(|r| {
                        let v = [r.curve_pct, r.upper_pct, r.lower_pct][pick];
                        (r.length as f64, v)
                    })
                    .collect(),
                dashed: false,
            })
            .collect();
        let svg = line_chart(
            &Axes {
                title,
                x_label: "length m",
                y_label: "P1, % of points kept",
                x_scale: Scale::Log2,
                y_scale: Scale::Linear,
                y_range: Some((0.0, 100.0)),
            },
            &series,
        )
        .map_err(chart_err)?;
        write(dir, file, &svg, written)?;
    }
    Ok(())
}

/// One line per mode (brute force left out if `skip_none`) of `value` against length; the
/// approximate modes dashed.
fn mode_series(
    results: &ExperimentResults,
    value: &dyn Fn(&ModeRow) -> f64,
    skip_none: bool,
) -> Vec<Series> {
    MODES
        .iter()
        .filter(|m| !(skip_none && **m == BoundMode::None))
        .map(|m| Series {
            name: if m.is_exact() {
                m.name().to_string()
            } else {
                format!("{} (approximate, 1 thread)", m.name())
            },
            points: results
                .modes
                .iter()
                .filter(|r| r.mode == m.name())
                .map(|r| (r.length as f64, value(r)))
                .collect(),
            dashed: !m.is_exact(),
        })
        .collect()
}

/// Figures 14 (P2) and 15 (query time) against length, one line per mode.
fn write_mode_figures(
    results: &ExperimentResults,
    dir: &Path,
    written: &mut Vec<PathBuf>,
) -> std::io::Result<()> {
    let svg = line_chart(
        &Axes {
            title: "Fig. 14: P2 (motions needing no full cDTW) against length, 1-NN",
            x_label: "length m",
            y_label: "P2, %",
            x_scale: Scale::Log2,
            y_scale: Scale::Linear,
            y_range: Some((0.0, 100.0)),
        },
        &mode_series(results, &|r| 100.0 * r.p2_mean, true),
    )
    .map_err(chart_err)?;
    write(dir, "fig14_p2.svg", &svg, written)?;
    let svg = line_chart(
        &Axes {
            title: "Fig. 15: mean 1-NN query time against length",
            x_label: "length m",
            y_label: "ms per query (log)",
            x_scale: Scale::Log2,
            y_scale: Scale::Log10,
            y_range: None,
        },
        &mode_series(results, &|r| r.time_mean_ms.max(1e-3), false),
    )
    .map_err(chart_err)?;
    write(dir, "fig15_time.svg", &svg, written)
}

fn mode_row<'a>(results: &'a ExperimentResults, length: usize, mode: &str) -> Option<&'a ModeRow> {
    results
        .modes
        .iter()
        .find(|r| r.length == length && r.mode == mode)
}

/// The markdown report.
pub fn report(results: &ExperimentResults, config: &ExperimentConfig, elapsed_secs: f64) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# mocurve experiment (SPEC §9, paper §6)\n");
    let _ = writeln!(
        md,
        "Machine: {}. Release build; parallel scans on {} threads, the paper's sequential scan \
         (`lowe-paper`) on 1. Whole run: {elapsed_secs:.0} s.\n",
        machine_line(),
        config.threads
    );
    sets_section(&mut md, results, config);
    p1_section(&mut md, results);
    p2_section(&mut md, results, config);
    time_section(&mut md, results, config);
    dismissals_section(&mut md, results, config);
    tightness_section(&mut md, results);
    let _ = writeln!(
        md,
        "\nA bound prunes a candidate only when it reaches the nearest distance; with \
         nearest / mean near 1 and LB / cDTW well below it, few candidates can be pruned."
    );
    md
}

/// How the sets are made, and the clips per motion at each length.
fn sets_section(md: &mut String, results: &ExperimentResults, config: &ExperimentConfig) {
    let _ = writeln!(
        md,
        "## Sets\n\n{} motions per length, from {} clips, seed {}, epsilon {}, paper cost \
         (|dp| + |dt|), sigma_e = 5°, sigma_c = 10°, {} queries per length, each left out of its own \
         search. Motion i starts with clip perm[i mod n] (perm a seeded permutation of the clips) \
         and appends clips drawn at random until it holds at least m original frames; motions past \
         the n-th hold at least two clips. Each curve is the concatenation of its clips' curves, \
         resampled linearly to m (the paper: short sequences by scaling, long ones by \
         concatenating). Clips per motion:\n",
        config.motions, results.clips, config.seed, config.epsilon, config.queries
    );
    let _ = writeln!(md, "| length | clips per motion |\n|---:|---:|");
    for (length, per) in &results.clips_per_motion {
        let _ = writeln!(md, "| {length} | {per:.2} |");
    }
}

/// Figure 13: P1 per length and sigma.
fn p1_section(md: &mut String, results: &ExperimentResults) {
    let _ = writeln!(
        md,
        "\n## Figure 13: P1 (points kept by simplification, %)\n\n\
         ![13a](fig13a_p1_curves.svg) ![13b](fig13b_p1_upper.svg) ![13c](fig13c_p1_lower.svg)\n\n\
         The paper gives these only as plots (its fig. 13): P1 falls as the length grows, and \
         for the envelopes the thresholds differ little.\n"
    );
    let _ = write!(
        md,
        "| length | sigma | curves | upper | lower |\n|---:|---:|---:|---:|---:|\n"
    );
    for r in &results.p1 {
        let _ = writeln!(
            md,
            "| {} | {} | {:.1} | {:.1} | {:.1} |",
            r.length, r.sigma, r.curve_pct, r.upper_pct, r.lower_pct
        );
    }
}

/// A table header and its rule: `first` then one column per mode of `modes`.
fn mode_header(first: &str, modes: &[BoundMode]) -> (String, String) {
    let mut header = String::from(first);
    let mut rule = String::from("|---:|---:|");
    for m in modes {
        let _ = write!(header, " {} |", m.name());
        rule.push_str("---:|");
    }
    (header, rule)
}

/// Figure 14: P2 per length and mode beside the paper's, then the part pruned by a bound alone.
fn p2_section(md: &mut String, results: &ExperimentResults, config: &ExperimentConfig) {
    let _ = writeln!(
        md,
        "\n## Figure 14: P2 (motions needing no full cDTW, %), 1-NN\n\n![14](fig14_p2.svg)\n"
    );
    let bounded = MODES.get(1..).unwrap_or(&[]);
    let (header, rule) = mode_header("| length | paper (LB_Keogh_Lowe) |", bounded);
    let _ = writeln!(md, "{header}\n{rule}");
    for &length in &config.lengths {
        let paper = PAPER_P2
            .iter()
            .find(|(l, _)| *l == length)
            .map_or("", |(_, v)| v);
        let _ = write!(md, "| {length} | {paper} |");
        for m in bounded {
            let v = mode_row(results, length, m.name()).map_or(f64::NAN, |r| 100.0 * r.p2_mean);
            let _ = write!(md, " {v:.1} |");
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(
        md,
        "\nP2 counts a candidate whose cDTW was abandoned early as pruned (the paper's definition: \
         it did not need a full cDTW). Pruned by a bound alone, before any cDTW (%):\n"
    );
    let _ = writeln!(md, "{header}\n{rule}");
    for &length in &config.lengths {
        let _ = write!(md, "| {length} | |");
        for m in bounded {
            let v = mode_row(results, length, m.name())
                .map_or(f64::NAN, |r| 100.0 * r.bound_pruned_mean);
            let _ = write!(md, " {v:.1} |");
        }
        let _ = writeln!(md);
    }
}

/// Figure 15: mean query time per length and mode beside the paper's.
fn time_section(md: &mut String, results: &ExperimentResults, config: &ExperimentConfig) {
    let _ = writeln!(
        md,
        "\n## Figure 15: mean 1-NN query time (ms)\n\n![15](fig15_time.svg)\n"
    );
    let (header, rule) = mode_header("| length | paper: with / without bound |", &MODES);
    let _ = writeln!(md, "{header}\n{rule}");
    for &length in &config.lengths {
        let paper = PAPER_TIMES
            .iter()
            .find(|(l, _, _)| *l == length)
            .map_or(String::new(), |(_, a, b)| format!("{a} / {b}"));
        let _ = write!(md, "| {length} | {paper} |");
        for m in MODES {
            let v = mode_row(results, length, m.name()).map_or(f64::NAN, |r| r.time_mean_ms);
            let _ = write!(md, " {v:.2} |");
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(
        md,
        "\nMedians are in modes.csv (`time_median_ms`). `none` is brute force (four candidates \
         per pass of the cDTW kernel); `cascade` the project's best exact mode.\n"
    );
}

/// False dismissals per length and bounded mode.
fn dismissals_section(md: &mut String, results: &ExperimentResults, config: &ExperimentConfig) {
    let _ = writeln!(
        md,
        "## False dismissals (1-NN answer worse than brute force's)\n\n| length | queries | {} |\n|---:|---:|{}",
        MODES
            .iter()
            .skip(1)
            .map(|m| m.name())
            .collect::<Vec<_>>()
            .join(" | "),
        "---:|".repeat(MODES.len() - 1)
    );
    for &length in &config.lengths {
        let n = mode_row(results, length, "none").map_or(0, |r| r.queries);
        let _ = write!(md, "| {length} | {n} |");
        for m in MODES.iter().skip(1) {
            let v = mode_row(results, length, m.name()).map_or(0, |r| r.dismissals);
            let _ = write!(md, " {v} |");
        }
        let _ = writeln!(md);
    }
}

/// The tightness table, and why the paper's bound prunes less here when it does.
fn tightness_section(md: &mut String, results: &ExperimentResults) {
    let _ = writeln!(
        md,
        "\n## Tightness: mean LB / cDTW over every (query, candidate) pair\n\n\
         LB_Keogh_Lowe in three forms (SPEC §7): the paper's S(V̄, Û, L̂) (not a bound: it can \
         exceed cDTW), the exact (a) S(V, Û, L̂) and the exact (b) S(V̄, Û, L̂) less Σ e_s·len_s; \
         in brackets each over LB_Keogh.\n\n\
         | length | band r | LB_Keogh | paper form | (a) full | (b) per-segment | time-aware (levelled) | nearest / mean distance |\n|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for t in &results.tightness {
        let _ = writeln!(
            md,
            "| {} | {} | {:.3} | {:.3} ({:.3}) | {:.3} ({:.3}) | {:.3} ({:.3}) | {:.3} | {:.3} |",
            t.length,
            t.band,
            t.keogh,
            t.lowe_paper,
            t.paper_over_keogh,
            t.lowe_full,
            t.full_over_keogh,
            t.lowe_seg,
            t.seg_over_keogh,
            t.time_levels,
            t.nearest_over_mean
        );
    }
    if let (Some(first), Some(last)) = (results.tightness.first(), results.tightness.last())
        && let Some(paper) = mode_row(results, last.length, "lowe-paper")
        && paper.p2_mean < 0.92
    {
        let _ = writeln!(
            md,
            "\nWhy the paper's bound prunes less here than the paper's 92% at 1024: at length {} \
             its P2 is {:.1}%. LB_Keogh_Lowe is an area measured against LB_Keogh's envelope, and \
             LB_Keogh ignores the paper cost's time term w_t |i - j|, which grows with the band \
             (r = {} at {}): LB_Keogh / cDTW falls from {:.2} at length {} to {:.2}, and LB_Keogh_Lowe \
             / cDTW from {:.2} to {:.2}, while the nearest motion stands out less from the rest \
             (nearest / mean distance {:.2} -> {:.2}). A bound must reach the nearest distance to \
             prune; at {:.2} of cDTW against a nearest at {:.2} of the mean it almost never does. \
             The time-aware bound, which counts the time term, stays at {:.2} of cDTW.",
            last.length,
            100.0 * paper.p2_mean,
            last.band,
            last.length,
            first.keogh,
            first.length,
            last.keogh,
            first.lowe_paper,
            last.lowe_paper,
            first.nearest_over_mean,
            last.nearest_over_mean,
            last.lowe_paper,
            last.nearest_over_mean,
            last.time_levels
        );
    }
}
