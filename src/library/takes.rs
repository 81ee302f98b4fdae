//! Clips as takes for the subsequence search ([`crate::search::subseq`]): every curve
//! resampled from the file's own frame rate to a common working rate, so takes captured at 30,
//! 60 and 120 fps mix, and the frame numbers of a window mapped back to the file's own.

use super::Clip;
use super::cache::Entry;
use crate::curve::BoneAngleCurves;
use crate::curve::resample::resample_linear;
use crate::search::subseq::Take;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A labelled stretch of a take, from `segments.csv` beside it: file frames [start, end), in
/// the file's own numbering (0-based, end exclusive).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Segment {
    pub start: usize,
    pub end: usize,
    pub label: String,
}

/// Parses the text of a `segments.csv` (`file,start_frame,end_frame,label`, a header first):
/// file name -> its segments; each bad row is skipped and named as `path:line: why`.
pub fn parse_segments(path: &Path, text: &str) -> (HashMap<String, Vec<Segment>>, Vec<String>) {
    let mut segments: HashMap<String, Vec<Segment>> = HashMap::new();
    let mut errors = Vec::new();
    let mut lines = text.lines().enumerate();
    let header = lines.next().map(|(_, h)| h.trim().to_ascii_lowercase());
    if header.as_deref() != Some("file,start_frame,end_frame,label") {
        errors.push(format!(
            "{}:1: expected the header file,start_frame,end_frame,label",
            path.display()
        ));
        return (segments, errors);
    }
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let parsed = match fields[..] {
            [file, start, end, label] if !file.is_empty() && !label.is_empty() => {
                match (start.parse::<usize>(), end.parse::<usize>()) {
                    (Ok(start), Ok(end)) if start < end => Ok((file, start, end, label)),
                    (Ok(_), Ok(_)) => Err("start_frame must be below end_frame".to_string()),
                    _ => Err("frames must be whole numbers from 0".to_string()),
                }
            }
            _ => Err(format!(
                "expected 4 fields file,start_frame,end_frame,label, got {:?}",
                line.chars().take(80).collect::<String>()
            )),
        };
        match parsed {
            Ok((file, start, end, label)) => {
                segments.entry(file.to_string()).or_default().push(Segment {
                    start,
                    end,
                    label: label.to_string(),
                })
            }
            Err(why) => errors.push(format!("{}:{}: {why}", path.display(), i + 1)),
        }
    }
    (segments, errors)
}

/// The segments of every take, from the `segments.csv` of each take's folder, keyed by the
/// take's path; and every bad row met.
pub fn read_segments<'a>(
    paths: impl IntoIterator<Item = &'a Path>,
) -> (HashMap<PathBuf, Vec<Segment>>, Vec<String>) {
    let mut by_folder: HashMap<PathBuf, HashMap<String, Vec<Segment>>> = HashMap::new();
    let mut errors = Vec::new();
    let mut out = HashMap::new();
    for path in paths {
        let folder = path.parent().unwrap_or(Path::new("")).to_path_buf();
        let segments = by_folder.entry(folder.clone()).or_insert_with(|| {
            let file = folder.join("segments.csv");
            match std::fs::read_to_string(&file) {
                Ok(text) => {
                    let (segments, bad) = parse_segments(&file, &text);
                    errors.extend(bad);
                    segments
                }
                Err(_) => HashMap::new(),
            }
        });
        let name = path.file_name().map(|n| n.to_string_lossy().to_string());
        if let Some(s) = name.and_then(|n| segments.get(&n)) {
            out.insert(path.to_path_buf(), s.clone());
        }
    }
    (out, errors)
}

/// How a file's frames map onto the working rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Frames in the file.
    pub frames: usize,
    /// Seconds per frame in the file.
    pub frame_time_secs: f64,
    /// Frames at the working rate.
    pub working_frames: usize,
}

impl Timing {
    /// The timing of `frames` frames of `frame_time_secs` at `fps` working frames per second:
    /// as many working frames as the duration holds (at least one per file frame when the file
    /// has a single frame).
    pub fn new(frames: usize, frame_time_secs: f64, fps: f64) -> Self {
        let seconds = frames.saturating_sub(1) as f64 * frame_time_secs.max(0.0);
        let working = if frames < 2 {
            frames
        } else {
            ((seconds * fps).round() as usize + 1).max(2)
        };
        Self {
            frames,
            frame_time_secs,
            working_frames: working,
        }
    }

    /// The file frame at (or nearest to) working frame `w`.
    pub fn file_frame(&self, w: usize) -> usize {
        if self.working_frames < 2 || self.frames < 2 {
            return 0;
        }
        let scale = (self.frames - 1) as f64 / (self.working_frames - 1) as f64;
        ((w as f64 * scale).round() as usize).min(self.frames - 1)
    }

    /// The file frames `[start, end)` of the working window `[w, w + n)`.
    pub fn file_range(&self, w: usize, n: usize) -> (usize, usize) {
        let last = w + n.max(1) - 1;
        (self.file_frame(w), self.file_frame(last) + 1)
    }

    /// Seconds from the file's start to file frame `frame`.
    pub fn seconds(&self, frame: usize) -> f64 {
        frame as f64 * self.frame_time_secs
    }
}

/// `curves` (one value per file frame) at the working rate of `timing`.
pub fn at_rate(curves: &BoneAngleCurves, timing: &Timing) -> Vec<Vec<f64>> {
    (0..curves.curve_count())
        .map(|k| resample_linear(curves.curve(k), timing.working_frames))
        .collect()
}

/// A take of the feature index ([`super::cache`]) at `fps`, with its timing: searched
/// without parsing its file.
pub fn take_of_entry(entry: &Entry, fps: f64) -> (Take, Timing) {
    let timing = Timing::new(entry.curves.len(), entry.frame_time_secs, fps);
    let take = Take::new(at_rate(&entry.curves, &timing)).unwrap_or_default();
    (take, timing)
}

/// `curves` of a clip (one value per frame of the clip's rate, e.g. its bone angles, with or
/// without the heading curves) as a take at `fps` working frames per second, with its timing.
pub fn take_of(clip: &Clip, curves: &BoneAngleCurves, fps: f64) -> (Take, Timing) {
    let timing = Timing::new(curves.len(), clip.motion.frame_time_secs, fps);
    let take = Take::new(at_rate(curves, &timing)).unwrap_or_default();
    (take, timing)
}

#[cfg(test)]
mod tests {
    use super::{Segment, Timing, parse_segments};
    use std::path::Path;

    #[test]
    fn segments_csv_rows_are_read_and_bad_rows_named_with_their_line() {
        let text = "file,start_frame,end_frame,label\na.bvh,0,30,walk\na.bvh,30,20,bad\n\
                    b.bvh,x,9,run\nb.bvh,5,9\nb.bvh,5,9,run\n";
        let (segments, errors) = parse_segments(Path::new("s.csv"), text);
        assert_eq!(
            segments["a.bvh"],
            vec![Segment {
                start: 0,
                end: 30,
                label: "walk".into()
            }]
        );
        assert_eq!(segments["b.bvh"].len(), 1);
        assert_eq!(errors.len(), 3, "{errors:?}");
        assert!(errors[0].starts_with("s.csv:3: start_frame"), "{errors:?}");
        assert!(errors[1].starts_with("s.csv:4: frames"), "{errors:?}");
        assert!(
            errors[2].starts_with("s.csv:5: expected 4 fields"),
            "{errors:?}"
        );
        let (_, errors) = parse_segments(Path::new("s.csv"), "name,from,to\n");
        assert!(
            errors[0].starts_with("s.csv:1: expected the header"),
            "{errors:?}"
        );
    }

    #[test]
    fn working_frames_follow_the_duration_and_map_back() {
        // 121 frames at 120 fps are one second: 31 frames at 30 fps.
        let t = Timing::new(121, 1.0 / 120.0, 30.0);
        assert_eq!(t.working_frames, 31);
        assert_eq!(t.file_frame(0), 0);
        assert_eq!(t.file_frame(30), 120);
        assert_eq!(t.file_frame(15), 60);
        assert_eq!(t.file_range(10, 11), (40, 81));
        // The same rate maps one to one.
        let same = Timing::new(90, 1.0 / 30.0, 30.0);
        assert_eq!(same.working_frames, 90);
        assert!((0..90).all(|f| same.file_frame(f) == f));
        assert_eq!(Timing::new(1, 0.1, 30.0).working_frames, 1);
    }
}
