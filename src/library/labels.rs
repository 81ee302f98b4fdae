//! Labels of clips: `labels.csv` beside them (file name -> label).

use std::collections::HashMap;
use std::path::Path;

/// Reads `labels.csv` of a folder: file name -> label (column `content`, else the second).
pub fn read_labels(folder: &Path) -> HashMap<String, String> {
    let Ok(text) = std::fs::read_to_string(folder.join("labels.csv")) else {
        return HashMap::new();
    };
    parse_labels(&text)
}

/// Parses the text of a `labels.csv`: file name -> label (column `content`, else the second).
pub fn parse_labels(text: &str) -> HashMap<String, String> {
    let mut lines = text.lines();
    let Some(header) = lines.next() else {
        return HashMap::new();
    };
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    let file_col = columns.iter().position(|c| *c == "file").unwrap_or(0);
    let label_col = columns.iter().position(|c| *c == "content").unwrap_or(1);
    lines
        .filter_map(|line| {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            Some((
                fields.get(file_col)?.to_string(),
                fields.get(label_col)?.to_string(),
            ))
        })
        .collect()
}

/// The label of a clip by its file name: its own row, else (for a clip `FILE#NAME` of a file of
/// several animations) the file's row.
pub fn label_of(labels: &HashMap<String, String>, name: &str) -> Option<String> {
    labels
        .get(name)
        .or_else(|| name.rsplit_once('#').and_then(|(file, _)| labels.get(file)))
        .cloned()
}
