//! Export of the current matches as CSV or JSON (the JSON has the shape of `mocurve query
//! --json`: query, params, matches, stats).

use super::Results;
use super::clips::ClipInfo;
use std::fmt::Write as _;

/// An export format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Csv,
    Json,
}

impl Format {
    pub fn extension(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Json => "json",
        }
    }
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// The matches as text in `format`.
pub fn render(results: &Results, clips: &[ClipInfo], format: Format) -> String {
    let name = |i: usize| clips.get(i).map_or_else(String::new, |c| c.name.clone());
    let label = |i: usize| {
        clips
            .get(i)
            .and_then(|c| c.label.clone())
            .unwrap_or_default()
    };
    match format {
        Format::Csv => {
            let mut out = String::from("rank,file,label,distance,lower_bound\n");
            for (rank, m) in results.result.matches.iter().enumerate() {
                let _ = writeln!(
                    out,
                    "{},{},{},{},{}",
                    rank + 1,
                    csv_field(&name(m.motion)),
                    csv_field(&label(m.motion)),
                    m.distance,
                    m.lower_bound
                );
            }
            out
        }
        Format::Json => {
            let s = &results.settings;
            let value = serde_json::json!({
                "query": {
                    "file": name(results.query.motion),
                    "frames": [results.query.frames.0, results.query.frames.1],
                },
                "params": {
                    "length": s.params.length,
                    "epsilon": s.params.epsilon,
                    "sigma_envelope": s.params.sigma_envelope,
                    "sigma_curve": s.params.sigma_curve,
                    "delta": s.delta,
                    "k": if s.range { serde_json::Value::Null } else { s.k.into() },
                    "range": s.range,
                    "bound": s.bound.name(),
                    "cost": s.cost.name(),
                },
                "matches": results.result.matches.iter().enumerate().map(|(rank, m)| {
                    serde_json::json!({
                        "rank": rank + 1,
                        "file": name(m.motion),
                        "label": label(m.motion),
                        "distance": m.distance,
                        "lower_bound": m.lower_bound,
                    })
                }).collect::<Vec<_>>(),
                "stats": {
                    "motions": results.result.stats.motions,
                    "full_dtw": results.result.stats.full_dtw,
                    "pruning_power": results.result.stats.pruning_power,
                    "elapsed_ms": results.result.stats.elapsed_ms,
                    "exact": results.result.exact,
                },
            });
            serde_json::to_string_pretty(&value).unwrap_or_default() + "\n"
        }
    }
}
