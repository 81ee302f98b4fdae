//! Bad FBX and glTF input: truncated and byte-flipped copies of real files, files with a mesh
//! and no skeletal animation. Each gives a clip or a typed error naming the file, never a panic.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests fail loudly")]

mod common;

use common::gltf_writer::{Clip as GltfClip, Storage, write};
use mocurve::library::{LoadOptions, load_clip, load_clips};
use mocurve::motion::LoadErrorKind as K;
use mocurve::rng::SplitMix64;
use std::path::{Path, PathBuf};

/// A mesh and no skeleton, as ASCII FBX 7.4.
const MESH_ONLY_FBX: &str = r#"; FBX 7.4.0 project file
FBXHeaderExtension:  {
	FBXHeaderVersion: 1003
	FBXVersion: 7400
}
GlobalSettings:  {
	Version: 1000
}
Objects:  {
	Geometry: 1000, "Geometry::Triangle", "Mesh" {
		Vertices: *9 {
			a: 0,0,0,1,0,0,0,1,0
		}
		PolygonVertexIndex: *3 {
			a: 0,1,-3
		}
	}
	Model: 2000, "Model::Triangle", "Mesh" {
		Version: 232
	}
}
Connections:  {
	C: "OO",1000,2000
	C: "OO",2000,0
}
"#;

/// A GLB with one triangle mesh and no animation.
fn mesh_only_glb() -> Vec<u8> {
    let mut bin = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    let doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "Triangle"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36}],
    });
    common::gltf_writer::glb(&doc, &bin)
}

#[test]
fn files_with_a_mesh_and_no_skeletal_animation_say_so() {
    let dir = tempfile::tempdir().unwrap();
    let fbx = dir.path().join("triangle.fbx");
    std::fs::write(&fbx, MESH_ONLY_FBX).unwrap();
    let glb = dir.path().join("triangle.glb");
    std::fs::write(&glb, mesh_only_glb()).unwrap();
    for path in [&fbx, &glb] {
        let error = load_clip(path, &LoadOptions::default()).unwrap_err();
        assert_eq!(&error.path, path);
        assert!(matches!(error.kind, K::NoAnimation { .. }), "{error}");
        let text = error.to_string();
        assert!(text.contains("no skeletal animation"), "{text}");
        assert!(text.contains(&path.display().to_string()), "{text}");
    }
}

/// The real files the copies are made of: an FBX and a GLB of ../shared/mocap (else the
/// committed Maya FBX and a GLB written from the committed BVH), and a .gltf with its buffer
/// embedded, written from the same clip.
fn originals(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let maya = common::test_data().join("exporters/maya_kenney_character_7700_binary.fbx");
    let (fbx, bvh) = match common::mocap_dir() {
        Some(data) => (
            data.join("fbx/dataset-1_byebye_angry_001.fbx"),
            data.join("bandai1/dataset-1_byebye_angry_001.bvh"),
        ),
        None => (maya.clone(), common::test_data().join("good/minimal.bvh")),
    };
    let motion = load_clip(&bvh, &LoadOptions::default()).unwrap().motion;
    let frames = motion.frame_count();
    let clip = [GltfClip {
        name: "take",
        frames: 0..frames,
        interpolation: "LINEAR",
    }];
    let glb = match common::mocap_dir() {
        Some(data) => std::fs::read(data.join("gltf/dataset-1_byebye_angry_001.glb")).unwrap(),
        None => write(&motion, &clip, Storage::Glb).0,
    };
    let _ = dir;
    vec![
        ("take.fbx".into(), std::fs::read(&fbx).unwrap()),
        ("maya.fbx".into(), std::fs::read(&maya).unwrap()),
        ("take.glb".into(), glb),
        (
            "take.gltf".into(),
            write(&motion, &clip, Storage::Embedded).0,
        ),
    ]
}

/// Loads a damaged copy: a clip (the damage missed what matters) or a typed error naming it.
fn load_copy(path: &PathBuf) -> bool {
    match load_clips(path, &LoadOptions::default()) {
        Ok(clips) => {
            assert!(!clips.is_empty());
            true
        }
        Err(error) => {
            assert_eq!(&error.path, path, "{error}");
            assert!(
                error.to_string().contains(&path.display().to_string()),
                "{error}"
            );
            false
        }
    }
}

#[test]
fn truncated_and_byte_flipped_copies_give_a_clip_or_a_typed_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = SplitMix64::new(30);
    for (name, bytes) in originals(dir.path()) {
        let (mut loaded, mut failed) = (0, 0);
        for i in 1..=10 {
            let path = dir.path().join(format!("cut{i}_{name}"));
            std::fs::write(&path, &bytes[..bytes.len() * i / 11]).unwrap();
            if load_copy(&path) {
                loaded += 1;
            } else {
                failed += 1;
            }
        }
        for i in 1..=10 {
            let mut copy = bytes.clone();
            for _ in 0..i {
                let at = (rng.next_u64() % copy.len() as u64) as usize;
                copy[at] ^= 1 << (rng.next_u64() % 8);
            }
            let path = dir.path().join(format!("flip{i}_{name}"));
            std::fs::write(&path, &copy).unwrap();
            if load_copy(&path) {
                loaded += 1;
            } else {
                failed += 1;
            }
        }
        // Every truncation of a binary file is refused, at least.
        assert!(failed >= 10, "{name}: {failed} of 20 refused");
        eprintln!("{name}: {loaded} of 20 damaged copies still load, {failed} refused");
    }
}

/// What a person reads: a cut GLB says it is truncated, bytes that are no GLB say so (not a
/// JSON parser's complaint), an FBX cut short says so too.
#[test]
fn truncated_and_foreign_files_say_what_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let glb = mesh_only_glb();
    let cut = dir.path().join("cut.glb");
    std::fs::write(&cut, &glb[..glb.len() - 8]).unwrap();
    let garbage = dir.path().join("garbage.glb");
    std::fs::write(&garbage, [0x8b, 0x1f, 0x00, 0x08, 0x42, 0x42, 0x42, 0x42]).unwrap();
    let fbx = dir.path().join("cut.fbx");
    let maya =
        std::fs::read(common::test_data().join("exporters/maya_kenney_character_7700_binary.fbx"))
            .unwrap();
    std::fs::write(&fbx, &maya[..maya.len() / 2]).unwrap();
    for (path, words) in [
        (&cut, "truncated: the GLB header declares"),
        (&garbage, "no GLB header"),
        (&fbx, "Truncated file"),
    ] {
        let error = load_clip(path, &LoadOptions::default()).unwrap_err();
        let text = error.to_string();
        assert!(text.contains(words), "{text}");
        assert!(text.contains(&path.display().to_string()), "{text}");
    }
}
