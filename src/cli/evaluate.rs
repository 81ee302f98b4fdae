//! `mocurve evaluate DIR`: leave-one-out retrieval over labelled clips for every distance,
//! printed as a table or JSON; with `--out`, also the confusion matrices (CSV, SVG) and a
//! markdown summary.

use super::{CliError, EXIT_OK, LoadArgs, print_json};
use crate::eval::chart::heat_map;
use crate::eval::evaluate::{Item, Method, Scores, score, top_confusions};
use crate::eval::rotate::rotate_takes;
use crate::library::LoadOptions;
use crate::search::IndexParams;
use clap::Args;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `mocurve evaluate DIR`: what to evaluate.
#[derive(Args, Debug)]
pub struct EvaluateCommand {
    /// Folder of clips (searched recursively).
    pub dir: PathBuf,
    /// A CSV with a `file` column and a label column (default: labels.csv beside clips).
    #[arg(long, value_name = "CSV")]
    pub labels: Option<PathBuf>,
    /// The label column.
    #[arg(long, default_value = "content")]
    pub label_column: String,
    /// Precision at these k, comma-separated.
    #[arg(long = "k", default_value = "1,5,10", value_delimiter = ',')]
    pub ks: Vec<usize>,
    /// Working length m.
    #[arg(long, default_value_t = 128)]
    pub length: usize,
    /// Band: r = floor(epsilon * m).
    #[arg(long, default_value_t = 0.2)]
    pub epsilon: f64,
    /// Also write confusion matrices (CSV, SVG) and evaluation.md here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Move every take before its features are computed (in memory; nothing is written):
    /// turned about its up axis by a random angle drawn from this seed and shifted sideways, so
    /// anyone can check which methods depend on where a take faced or stood.
    #[arg(long, value_name = "SEED")]
    pub rotate_takes: Option<u64>,
    /// Count these labels as one (the first one's), comma-separated, e.g.
    /// `--merge walk,walk-left,walk-right` for labels that differ only by the direction in the
    /// capture space; repeat for more groups.
    #[arg(long, value_name = "LABELS")]
    pub merge: Vec<String>,
    /// Print JSON (one object per method) instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

impl EvaluateCommand {
    pub fn run(&self, out: &mut dyn std::io::Write) -> Result<u8, CliError> {
        let options = self.load.options()?;
        let (scores, clips, failed) = run(self, &options)?;
        // The exit code of the files that failed is Command::run's (load_clips counts them).
        eprintln!(
            "mocurve: evaluated {clips} labelled clips; {failed} input file{} failed",
            if failed == 1 { "" } else { "s" }
        );
        if self.json {
            print_json(out, &scores)?;
        } else {
            write!(out, "{}", table(&scores, clips, &self.note())).map_err(CliError::stdout)?;
        }
        if let Some(dir) = &self.out {
            write_outputs(&scores, clips, &self.note(), dir)
                .map_err(CliError::io("write into", dir))?;
        }
        Ok(EXIT_OK)
    }
}

impl EvaluateCommand {
    /// What was done to the takes and labels, for the table's last line ("" when nothing).
    fn note(&self) -> String {
        let mut note = String::new();
        if let Some(seed) = self.rotate_takes {
            let _ = write!(
                note,
                " Every take turned about its up axis by a random angle (seed {seed}) and \
                 shifted before its features were computed."
            );
        }
        for group in &self.merge {
            let _ = write!(note, " Labels {group} counted as one.");
        }
        note
    }
}

/// Reads `file -> label` from a CSV with a header naming `file` and `column`.
pub fn read_label_column(path: &Path, column: &str) -> Result<HashMap<String, String>, CliError> {
    let text = std::fs::read_to_string(path).map_err(CliError::io("read", path))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(str::trim)
        .collect();
    let find = |name: &str| {
        header.iter().position(|c| *c == name).ok_or_else(|| {
            CliError::usage(format!(
                "{}:1: no column {name:?} (columns: {})",
                path.display(),
                header.join(", ")
            ))
        })
    };
    let (file, label) = (find("file")?, find(column)?);
    Ok(lines
        .filter_map(|line| {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            Some((
                fields.get(file)?.to_string(),
                fields.get(label)?.to_string(),
            ))
        })
        .collect())
}

/// Runs every method; returns the scores, how many clips were labelled and how many files
/// failed to load (each named on stderr).
pub fn run(
    args: &EvaluateCommand,
    options: &LoadOptions,
) -> Result<(Vec<Scores>, usize, usize), CliError> {
    IndexParams {
        length: args.length,
        epsilon: args.epsilon,
        ..IndexParams::default()
    }
    .validate()?;
    if args.ks.is_empty() || args.ks.contains(&0) {
        return Err(CliError::usage("--k: every k must be at least 1"));
    }
    let mut library = super::load_clips(&args.dir, options)?;
    if let Some(seed) = args.rotate_takes {
        library.clips = rotate_takes(&library.clips, seed, options)
            .map_err(|e| CliError::usage(e.to_string()))?;
    }
    let merged = merged_labels(&args.merge);
    let labels = match (&args.labels, args.label_column.as_str()) {
        (Some(path), column) => Some(read_label_column(path, column)?),
        (None, "content") => None,
        (None, column) => Some(read_label_column(&args.dir.join("labels.csv"), column)?),
    };
    let items: Vec<Item> = library
        .clips
        .iter()
        .filter_map(|clip| {
            let label = match &labels {
                Some(map) => crate::library::label_of(map, &clip.file_name()),
                None => clip.label.clone(),
            }?;
            let label = merged.get(&label).cloned().unwrap_or(label);
            Some(Item::new(clip, label, args.length))
        })
        .collect();
    if items.len() < 2 {
        return Err(CliError::usage(format!(
            "{}: fewer than two labelled clips (labels from a `file,{}` CSV)",
            args.dir.display(),
            args.label_column
        )));
    }
    let scores = Method::ALL
        .iter()
        .map(|&m| score(&items, m, args.length, args.epsilon, &args.ks))
        .collect();
    Ok((scores, items.len(), library.failures.len()))
}

/// Label -> the label it counts as, from `--merge` groups.
fn merged_labels(groups: &[String]) -> HashMap<String, String> {
    let mut map = HashMap::new();
    for group in groups {
        let labels: Vec<&str> = group
            .split(',')
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
        if let Some(first) = labels.first() {
            for label in &labels[1..] {
                map.insert((*label).to_string(), (*first).to_string());
            }
        }
    }
    map
}

/// A readable table of the scores.
pub fn table(scores: &[Scores], clips: usize, note: &str) -> String {
    let mut out = String::new();
    let ks: Vec<usize> = scores
        .first()
        .map(|s| s.precision.iter().map(|p| p.0).collect())
        .unwrap_or_default();
    let _ = write!(out, "| method | 1-NN accuracy |");
    for k in &ks {
        let _ = write!(out, " P@{k} |");
    }
    let _ = writeln!(out, " MAP | ms | what |");
    let _ = writeln!(out, "|---|---:|{}---:|---:|---|", "---:|".repeat(ks.len()));
    for s in scores {
        let _ = write!(out, "| {} | {:.3} |", s.method, s.one_nn_accuracy);
        for (_, p) in &s.precision {
            let _ = write!(out, " {p:.3} |");
        }
        let _ = writeln!(
            out,
            " {:.3} | {:.0} | {} |",
            s.mean_average_precision,
            s.elapsed_ms,
            s.description.replace('|', "\\|")
        );
    }
    let _ = writeln!(out, "\n{clips} labelled clips, leave-one-out.{note}");
    out
}

/// Writes the confusion matrices and a summary into `dir`.
pub fn write_outputs(
    scores: &[Scores],
    clips: usize,
    note: &str,
    dir: &Path,
) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    let mut md = String::from("# mocurve evaluate\n\n");
    let _ = writeln!(md, "Machine: {}.\n", crate::eval::report::machine_line());
    md.push_str(&table(scores, clips, note));
    md.push_str("\n## Most confused label pairs (true -> 1-NN), per method\n\n");
    for s in scores {
        let name = s.method.replace('+', "_");
        let mut csv = format!("label,{}\n", s.labels.join(","));
        for (label, row) in s.labels.iter().zip(&s.confusion) {
            let cells: Vec<String> = row.iter().map(usize::to_string).collect();
            let _ = writeln!(csv, "{label},{}", cells.join(","));
        }
        let path = dir.join(format!("confusion_{name}.csv"));
        std::fs::write(&path, csv)?;
        written.push(path);
        let svg = heat_map(
            &format!("1-NN confusion: {}", s.method),
            &s.labels,
            &s.confusion,
        )
        .map_err(std::io::Error::other)?;
        let path = dir.join(format!("confusion_{name}.svg"));
        std::fs::write(&path, svg)?;
        written.push(path);
        let pairs: Vec<String> = top_confusions(s, 5)
            .into_iter()
            .map(|(a, b, c)| format!("{a} -> {b} ({c})"))
            .collect();
        let _ = writeln!(
            md,
            "- {}: {} ([matrix](confusion_{name}.svg))",
            s.method,
            if pairs.is_empty() {
                "none".into()
            } else {
                pairs.join(", ")
            }
        );
    }
    let path = dir.join("evaluation.md");
    std::fs::write(&path, md)?;
    written.push(path);
    Ok(written)
}
