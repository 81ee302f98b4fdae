//! `mocurve evaluate-takes DIR --queries QDIR`: how well `find` finds actions in long takes.
//! For every query clip with a label (QDIR's labels.csv), the k places found in DIR's takes:
//! precision at k (the share whose segment label, from DIR's segments.csv, is the query's) and
//! the mean overlap (the share of each place covered by that segment); as JSON or markdown.

use super::find::{FindBound, FindCommand, FindReport};
use super::{CacheArgs, CliError, EXIT_OK, LoadArgs, load_clips, print_json};
use crate::search::CostMode;
use clap::Args;
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;

/// `mocurve evaluate-takes DIR --queries QDIR`.
#[derive(Args, Debug)]
pub struct EvaluateTakesCommand {
    /// The takes, with a segments.csv beside them.
    pub dir: PathBuf,
    /// Folder of labelled query clips (labels.csv beside them).
    #[arg(long, value_name = "QDIR")]
    pub queries: PathBuf,
    /// Places per query.
    #[arg(short = 'k', default_value_t = 5)]
    pub k: usize,
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    #[arg(long, default_value_t = 0.2)]
    pub epsilon: f64,
    #[arg(long, value_enum, default_value_t = CostMode::Paper)]
    pub cost: CostMode,
    #[arg(long, default_value_t = 0.5)]
    pub exclusion: f64,
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Print JSON instead of markdown.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub cache: CacheArgs,
}

/// One query's score.
#[derive(Debug, Serialize)]
pub struct QueryScore {
    pub file: String,
    pub label: String,
    /// The labels of the places found, in rank order (null: no segment overlaps).
    pub found: Vec<Option<String>>,
    pub precision: f64,
    pub mean_overlap: f64,
}

/// The whole evaluation.
#[derive(Debug, Serialize)]
pub struct TakesEvaluation {
    pub k: usize,
    pub queries: usize,
    pub precision_at_k: f64,
    pub mean_overlap: f64,
    pub per_query: Vec<QueryScore>,
}

impl EvaluateTakesCommand {
    pub fn run(&self, out: &mut dyn Write) -> Result<u8, CliError> {
        let options = LoadArgs {
            mapping: None,
            skeleton: None,
            fps: None,
        }
        .options()?;
        let queries = load_clips(&self.queries, &options)?;
        let mut per_query = Vec::new();
        for clip in queries.clips.iter() {
            let Some(label) = clip.label.clone() else {
                continue;
            };
            let find = FindCommand {
                library: self.dir.clone(),
                query: clip.motion.source.clone(),
                query_frames: None,
                k: self.k,
                range: false,
                delta: 10.0,
                fps: self.fps,
                epsilon: self.epsilon,
                cost: self.cost,
                bound: FindBound::Cascade,
                exclusion: self.exclusion,
                threads: self.threads,
                json: true,
                cache: self.cache.clone(),
                mapping: None,
                skeleton: None,
                amc_fps: None,
                curves: Vec::new(),
                write_curves: None,
            };
            let (report, _) = find.report(&options)?;
            per_query.push(score(clip.file_name(), label, &report));
        }
        if per_query.is_empty() {
            return Err(CliError::usage(format!(
                "{}: no query clip has a label (labels.csv)",
                self.queries.display()
            )));
        }
        let n = per_query.len() as f64;
        let evaluation = TakesEvaluation {
            k: self.k,
            queries: per_query.len(),
            precision_at_k: per_query.iter().map(|q| q.precision).sum::<f64>() / n,
            mean_overlap: per_query.iter().map(|q| q.mean_overlap).sum::<f64>() / n,
            per_query,
        };
        if self.json {
            print_json(out, &evaluation)?;
        } else {
            write!(out, "{}", markdown(&evaluation)).map_err(CliError::stdout)?;
        }
        Ok(EXIT_OK)
    }
}

/// Precision and overlap of one query's places.
fn score(file: String, label: String, report: &FindReport) -> QueryScore {
    let found: Vec<Option<String>> = report.matches.iter().map(|m| m.label.clone()).collect();
    let hits = found
        .iter()
        .filter(|l| l.as_deref() == Some(&label))
        .count();
    let overlaps: Vec<f64> = report.matches.iter().map(|m| m.label_overlap).collect();
    let k = found.len().max(1) as f64;
    QueryScore {
        file,
        precision: hits as f64 / k,
        mean_overlap: overlaps.iter().sum::<f64>() / k,
        label,
        found,
    }
}

fn markdown(e: &TakesEvaluation) -> String {
    let mut out = format!(
        "| queries | P@{} | mean overlap |\n|---:|---:|---:|\n| {} | {:.3} | {:.3} |\n\n",
        e.k, e.queries, e.precision_at_k, e.mean_overlap
    );
    out.push_str(
        "| query | label | precision | overlap | labels found |\n|---|---|---:|---:|---|\n",
    );
    for q in &e.per_query {
        let found: Vec<&str> = q
            .found
            .iter()
            .map(|l| l.as_deref().unwrap_or("-"))
            .collect();
        out.push_str(&format!(
            "| {} | {} | {:.2} | {:.2} | {} |\n",
            q.file,
            q.label,
            q.precision,
            q.mean_overlap,
            found.join(", ")
        ));
    }
    out
}
