//! `mocurve export-curves` and `mocurve knn`: the very curves a scan sees, written as NumPy
//! `.npy` (shape motions x curves x m, little-endian f64, with the file names in a sidecar
//! `.files.txt`) or CSV, and read back for leave-one-out 1-NN timing against peers.

use super::{CliError, EXIT_OK, LoadArgs, load_clips, print_files, print_json};
use crate::curve::BoneAngleCurves;
use crate::eval::dataset::{SetKind, build};
use crate::library::LoadOptions;
use crate::search::{
    BoundMode, CostMode, IndexParams, NoSink, QueryKind, ScanOptions, SearchIndex, scan,
};
use clap::Args;
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// `mocurve export-curves DIR --out FILE`.
#[derive(Args, Debug)]
pub struct ExportCommand {
    /// Folder of clips (searched recursively).
    pub dir: PathBuf,
    #[arg(long, default_value_t = 128)]
    pub length: usize,
    /// Output file: .npy, else CSV.
    #[arg(long)]
    pub out: PathBuf,
    /// Add the heading curves.
    #[arg(long)]
    pub heading: bool,
    /// Write a set of SPEC §9 instead of the clips: `clip` (every clip, then pairs of clips)
    /// or `spec9` (each motion at least --length original frames), as the benchmarks use.
    #[arg(long, value_enum)]
    pub set: Option<SetKind>,
    /// Motions of the set (with --set).
    #[arg(long, default_value_t = 270, requires = "set")]
    pub motions: usize,
    /// Seed of the set (with --set).
    #[arg(long, default_value_t = 1, requires = "set")]
    pub seed: u64,
    #[command(flatten)]
    pub load: LoadArgs,
}

impl ExportCommand {
    pub fn run(&self, out: &mut dyn Write) -> Result<u8, CliError> {
        let options = self.load.options()?;
        let clips = CurveSet::from_folder(&self.dir, self.length, self.heading, &options)?;
        let set = match self.set {
            None => clips,
            Some(kind) => {
                let curves = CurveSet::from_folder_unresampled(&self.dir, self.heading, &options)?;
                clips.as_set(kind, &curves, self.motions, self.seed)
            }
        };
        print_files(out, &write(&set, &self.out)?)
    }
}

/// `mocurve knn CURVES.npy`.
#[derive(Args, Debug)]
pub struct KnnCommand {
    /// A .npy written by export-curves.
    pub curves: PathBuf,
    #[arg(long, default_value_t = 50)]
    pub queries: usize,
    #[arg(long, default_value_t = 0.2)]
    pub epsilon: f64,
    #[arg(long, value_enum, default_value_t = CostMode::Squared)]
    pub cost: CostMode,
    #[arg(long, value_enum, default_value_t = BoundMode::Cascade)]
    pub bound: BoundMode,
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

impl KnnCommand {
    pub fn run(&self, out: &mut dyn Write) -> Result<u8, CliError> {
        let set = read_npy(&self.curves)?;
        let report = knn(
            &set,
            self.queries,
            self.epsilon,
            self.cost,
            self.bound,
            self.threads,
        )?;
        print_json(out, &report)?;
        Ok(EXIT_OK)
    }
}

/// Curves of many motions at one length, with their file names.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSet {
    pub files: Vec<String>,
    pub names: Vec<String>,
    pub length: usize,
    /// Motion-major, then curve, then sample.
    pub values: Vec<f64>,
}

impl CurveSet {
    /// The clips of `dir` resampled to `length`.
    pub fn from_folder(
        dir: &Path,
        length: usize,
        heading: bool,
        options: &LoadOptions,
    ) -> Result<Self, CliError> {
        IndexParams {
            length,
            ..IndexParams::default()
        }
        .validate()?;
        let library = load_clips(dir, options)?;
        let Some(first) = library.clips.first() else {
            return Err(CliError::usage(format!(
                "{}: no motion loaded",
                dir.display()
            )));
        };
        let curves_of = |c: &crate::library::Clip| {
            if heading {
                c.with_heading()
            } else {
                c.curves.clone()
            }
        };
        let names = curves_of(first).names().to_vec();
        let mut set = Self {
            files: Vec::new(),
            names,
            length,
            values: Vec::new(),
        };
        for clip in &library.clips {
            let curves = curves_of(clip).resampled(length);
            set.files.push(clip.file_name());
            for k in 0..curves.curve_count() {
                set.values.extend_from_slice(curves.curve(k));
            }
        }
        Ok(set)
    }

    /// The clips of `dir` at their own lengths (for building sets).
    fn from_folder_unresampled(
        dir: &Path,
        heading: bool,
        options: &LoadOptions,
    ) -> Result<Vec<BoneAngleCurves>, CliError> {
        let library = load_clips(dir, options)?;
        Ok(library
            .clips
            .iter()
            .map(|c| c.curves_for(heading))
            .collect())
    }

    /// The set `kind` of SPEC §9 built from `clips` (this set's files name them), at this
    /// set's length; each motion is named after the clips it joins.
    fn as_set(&self, kind: SetKind, clips: &[BoneAngleCurves], count: usize, seed: u64) -> Self {
        let motions = build(kind, clips, count, self.length, seed);
        let mut set = Self {
            files: Vec::with_capacity(motions.len()),
            names: self.names.clone(),
            length: self.length,
            values: Vec::with_capacity(motions.len() * self.names.len() * self.length),
        };
        for (i, motion) in motions.iter().enumerate() {
            let parts: Vec<&str> = motion
                .clips
                .iter()
                .map(|&c| self.files.get(c).map_or("?", String::as_str))
                .collect();
            set.files
                .push(format!("{}_{i:04}_{}", kind.name(), parts.join("+")));
            for k in 0..motion.curves.curve_count() {
                set.values.extend_from_slice(motion.curves.curve(k));
            }
        }
        set
    }

    pub fn motions(&self) -> usize {
        self.files.len()
    }

    /// Motion `i` as curves.
    pub fn motion(&self, i: usize) -> Option<BoneAngleCurves> {
        if self.length == 0 {
            return None;
        }
        let k = self.names.len();
        let per = k * self.length;
        let slice = self.values.get(i * per..(i + 1) * per)?;
        let curves: Vec<Vec<f64>> = slice.chunks(self.length).map(<[f64]>::to_vec).collect();
        BoneAngleCurves::from_curves(self.names.clone(), &curves)
    }

    /// The `.npy` bytes (format 1.0).
    pub fn to_npy(&self) -> Vec<u8> {
        let mut header = format!(
            "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, {}, {}), }}",
            self.motions(),
            self.names.len(),
            self.length
        );
        // Magic (6) + version (2) + length (2) + header, padded with spaces to 64, then \n.
        let total = 10 + header.len() + 1;
        header.push_str(&" ".repeat((64 - total % 64) % 64));
        header.push('\n');
        let mut out = Vec::with_capacity(10 + header.len() + 8 * self.values.len());
        out.extend_from_slice(b"\x93NUMPY\x01\x00");
        out.extend_from_slice(&(header.len() as u16).to_le_bytes());
        out.extend_from_slice(header.as_bytes());
        for v in &self.values {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    /// Reads `.npy` bytes written by [`Self::to_npy`] (files and names come separately).
    pub fn from_npy(bytes: &[u8], files: Vec<String>, names: Vec<String>) -> Result<Self, String> {
        if bytes.len() < 10 || &bytes[..8] != b"\x93NUMPY\x01\x00" {
            return Err("not a version 1.0 .npy file".into());
        }
        let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        let header = bytes
            .get(10..10 + len)
            .and_then(|h| std::str::from_utf8(h).ok())
            .ok_or("truncated .npy header")?;
        if !header.contains("'<f8'") || header.contains("'fortran_order': True") {
            return Err("expected little-endian f64 in C order".into());
        }
        let shape: Vec<usize> = header
            .split_once("'shape': (")
            .and_then(|(_, rest)| rest.split_once(')'))
            .map(|(dims, _)| {
                dims.split(',')
                    .filter_map(|d| d.trim().parse().ok())
                    .collect()
            })
            .ok_or("no shape in the .npy header")?;
        let [n, k, m] = shape[..] else {
            return Err(format!("expected a 3-d array, got shape {shape:?}"));
        };
        if k == 0 || m < 2 {
            return Err(format!(
                "shape ({n}, {k}, {m}): expected at least one curve of at least 2 samples"
            ));
        }
        let data = &bytes[10 + len..];
        let count = n
            .checked_mul(k)
            .and_then(|x| x.checked_mul(m))
            .ok_or("shape overflows")?;
        if data.len() != count.saturating_mul(8) || files.len() != n || names.len() != k {
            return Err(format!(
                "shape ({n}, {k}, {m}) does not match {} bytes, {} files, {} curve names",
                data.len(),
                files.len(),
                names.len()
            ));
        }
        let values = data
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect();
        Ok(Self {
            files,
            names,
            length: m,
            values,
        })
    }

    /// CSV: one row per motion and curve: file, curve, then the m values.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("file,curve");
        for i in 0..self.length {
            let _ = write!(out, ",v{i}");
        }
        out.push('\n');
        let k = self.names.len();
        for (i, file) in self.files.iter().enumerate() {
            for (c, name) in self.names.iter().enumerate() {
                let start = (i * k + c) * self.length;
                let _ = write!(out, "{file},{name}");
                for v in &self.values[start..start + self.length] {
                    let _ = write!(out, ",{v}");
                }
                out.push('\n');
            }
        }
        out
    }
}

/// The sidecar of an `.npy` file: file names, then a blank line, then curve names.
fn sidecar(path: &Path) -> PathBuf {
    path.with_extension("files.txt")
}

/// Writes `set` to `out` (`.npy` plus sidecar, or CSV); returns the files written.
pub fn write(set: &CurveSet, out: &Path) -> Result<Vec<PathBuf>, CliError> {
    if out.extension().is_some_and(|e| e == "npy") {
        std::fs::write(out, set.to_npy()).map_err(CliError::io("write", out))?;
        let side = sidecar(out);
        let text = format!("{}\n\n{}\n", set.files.join("\n"), set.names.join("\n"));
        std::fs::write(&side, text).map_err(CliError::io("write", &side))?;
        Ok(vec![out.to_path_buf(), side])
    } else {
        std::fs::write(out, set.to_csv()).map_err(CliError::io("write", out))?;
        Ok(vec![out.to_path_buf()])
    }
}

/// Reads an `.npy` written by [`write`], with its sidecar.
pub fn read_npy(path: &Path) -> Result<CurveSet, CliError> {
    let fail = |e: String| CliError::usage(format!("{}: {e}", path.display()));
    let bytes = std::fs::read(path).map_err(CliError::io("read", path))?;
    let side_path = sidecar(path);
    let side = std::fs::read_to_string(&side_path).map_err(CliError::io("read", &side_path))?;
    let (files, names) = side
        .split_once("\n\n")
        .ok_or_else(|| fail("sidecar without its blank line".into()))?;
    let lines = |t: &str| {
        t.lines()
            .map(String::from)
            .filter(|l| !l.is_empty())
            .collect()
    };
    CurveSet::from_npy(&bytes, lines(files), lines(names)).map_err(fail)
}

/// One leave-one-out 1-NN answer.
#[derive(Debug, Serialize)]
pub struct KnnAnswer {
    pub query: usize,
    pub nearest: usize,
    pub distance: f64,
    pub seconds: f64,
    /// Candidates a bound ruled out before any cDTW (in the first pass or at a visit).
    pub pruned_by_bound: usize,
    /// Candidates whose cDTW was abandoned early.
    pub abandoned: usize,
    /// Candidates whose cDTW ran to the end.
    pub full_dtw: usize,
}

/// The timing of `knn`.
#[derive(Debug, Serialize)]
pub struct KnnReport {
    pub motions: usize,
    pub length: usize,
    pub band: usize,
    pub cost: &'static str,
    pub bound: &'static str,
    pub threads: usize,
    pub index_seconds: f64,
    pub seconds_per_query_median: f64,
    pub seconds_per_query_mean: f64,
    pub answers: Vec<KnnAnswer>,
}

/// Leave-one-out 1-NN of the first `queries` motions of `set` under `bound`.
pub fn knn(
    set: &CurveSet,
    queries: usize,
    epsilon: f64,
    cost: CostMode,
    bound: BoundMode,
    threads: usize,
) -> Result<KnnReport, CliError> {
    let curves: Vec<BoneAngleCurves> = (0..set.motions()).filter_map(|i| set.motion(i)).collect();
    let params = IndexParams {
        length: set.length,
        epsilon,
        ..IndexParams::default()
    };
    let started = Instant::now();
    let index = SearchIndex::build(&curves, params)?;
    let index_seconds = started.elapsed().as_secs_f64();
    let cancel = AtomicBool::new(false);
    let mut answers = Vec::new();
    for q in 0..queries.min(set.motions()) {
        let options = ScanOptions {
            kind: QueryKind::Nearest(1),
            bound,
            cost,
            threads,
            exclude: vec![q],
            ..ScanOptions::default()
        };
        let t = Instant::now();
        let r = scan(&index, &index.motions[q], &options, &cancel, &NoSink)?;
        let seconds = t.elapsed().as_secs_f64();
        if let Some(best) = r.matches.first() {
            answers.push(KnnAnswer {
                query: q,
                nearest: best.motion,
                distance: best.distance,
                seconds,
                pruned_by_bound: r.stats.pruned_by_order + r.stats.pruned_by_bound,
                abandoned: r.stats.abandoned,
                full_dtw: r.stats.full_dtw,
            });
        }
    }
    let mut times: Vec<f64> = answers.iter().map(|a| a.seconds).collect();
    times.sort_by(f64::total_cmp);
    let median = times.get(times.len() / 2).copied().unwrap_or(0.0);
    let mean = times.iter().sum::<f64>() / times.len().max(1) as f64;
    Ok(KnnReport {
        motions: set.motions(),
        length: set.length,
        band: params.band(),
        cost: cost.name(),
        bound: bound.name(),
        threads,
        index_seconds,
        seconds_per_query_median: median,
        seconds_per_query_mean: mean,
        answers,
    })
}

#[cfg(test)]
mod tests {
    use super::CurveSet;

    fn set(length: usize) -> CurveSet {
        CurveSet {
            files: vec!["a".into(), "b".into()],
            names: vec!["c0".into(), "c1".into()],
            length,
            values: (0..2 * 2 * length).map(|v| v as f64).collect(),
        }
    }

    #[test]
    fn npy_round_trips() {
        let s = set(5);
        let back = CurveSet::from_npy(&s.to_npy(), s.files.clone(), s.names.clone());
        assert_eq!(back, Ok(s.clone()));
        let motion = s.motion(1).map(|m| m.curve(1).to_vec());
        assert_eq!(motion, Some(vec![15.0, 16.0, 17.0, 18.0, 19.0]));
    }

    #[test]
    fn npy_without_samples_or_curves_is_an_error_not_a_panic() {
        for (length, names) in [(0, 2), (1, 2), (4, 0)] {
            let mut s = set(length);
            s.names.truncate(names);
            if names == 0 {
                s.values.clear();
            }
            let result = CurveSet::from_npy(&s.to_npy(), s.files.clone(), s.names.clone());
            assert!(
                result.is_err(),
                "length {length}, {names} curves: {result:?}"
            );
        }
    }
}
