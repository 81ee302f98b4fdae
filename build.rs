//! Embeds the committed demo library (assets/demo) in the binary: writes a Rust file that
//! `include_str!`s every file there, so `cargo run --release` opens the explorer on it from any
//! folder.

use std::fmt::Write as _;
use std::path::Path;

fn main() {
    // The manifest folder of this build, read at run time: a build script compiled for one
    // checkout can be reused by another sharing the target folder.
    let manifest = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let dir = Path::new(&manifest).join("assets").join("demo");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "bvh"))
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    let mut out = String::from("/// The demo library's BVH files: (file name, text).\n");
    out.push_str("pub const FILES: &[(&str, &str)] = &[\n");
    for path in &files {
        println!("cargo:rerun-if-changed={}", path.display());
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "    ({name:?}, include_str!({:?})),",
            path.display().to_string()
        );
    }
    out.push_str("];\n");
    let labels = dir.join("labels.csv");
    println!("cargo:rerun-if-changed={}", labels.display());
    if labels.is_file() {
        let _ = writeln!(
            out,
            "/// The demo library's labels.csv.\npub const LABELS: &str = include_str!({:?});",
            labels.display().to_string()
        );
    } else {
        out.push_str("/// The demo library's labels.csv (missing when this was built).\npub const LABELS: &str = \"\";\n");
    }
    let target =
        Path::new(&std::env::var("OUT_DIR").unwrap_or_else(|_| ".".into())).join("demo.rs");
    if let Err(error) = std::fs::write(&target, out) {
        println!("cargo:warning=cannot write {}: {error}", target.display());
    }
}
