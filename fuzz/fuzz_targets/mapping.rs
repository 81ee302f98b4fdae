//! The joint mapping on arbitrary rigs: the bytes choose each joint's name (from names real
//! rigs use, with prefixes, sides and suffixes) and its parent; the rig goes through BVH text
//! into the full clip. The last bytes, as text, are tried as a user mapping file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocurve::library::{Clip, LoadOptions};
use mocurve::motion::{UserMapping, parse_bvh_text};
use std::fmt::Write as _;
use std::path::Path;

const WORDS: [&str; 32] = [
    "Hips", "Spine", "Spine1", "Chest", "Neck", "Head", "Shoulder", "Arm", "UpperArm", "ForeArm",
    "LowerArm", "Hand", "Wrist", "Elbow", "UpLeg", "UpperLeg", "Leg", "LowerLeg", "Thigh", "Calf",
    "Knee", "Foot", "Ankle", "Toe", "Clavicle", "Collar", "humerus", "radius", "femur", "tibia",
    "Twist", "Nub",
];
const PREFIX: [&str; 8] = [
    "",
    "Left",
    "Right",
    "mixamorig:Left",
    "Bip01 L ",
    "Bip01 R ",
    "L_",
    "R_",
];
const SUFFIX: [&str; 6] = ["", "_L", "_R", ".L", ".R", "1"];

fuzz_target!(|data: &[u8]| {
    let count = (data.len() / 3).min(60);
    if count == 0 {
        return;
    }
    let mut parents = vec![None];
    let mut names = Vec::with_capacity(count);
    for i in 0..count {
        let (a, b, c) = (data[3 * i], data[3 * i + 1], data[3 * i + 2]);
        let name = format!(
            "{}{}{}",
            PREFIX[usize::from(a) % PREFIX.len()],
            WORDS[usize::from(b) % WORDS.len()],
            SUFFIX[usize::from(c) % SUFFIX.len()]
        );
        names.push(format!("{name}{i}").replace(char::is_whitespace, "_"));
        if i > 0 {
            parents.push(Some(usize::from(c) % i));
        }
    }
    let mut children = vec![Vec::new(); count];
    for (i, p) in parents.iter().enumerate() {
        if let Some(p) = p {
            children[*p].push(i);
        }
    }
    fn write(out: &mut String, j: usize, names: &[String], children: &[Vec<usize>], data: &[u8]) {
        let kind = if j == 0 { "ROOT" } else { "JOINT" };
        let d = |k: usize| f64::from(data.get(k).copied().unwrap_or(1)) / 16.0 - 8.0;
        let _ = writeln!(
            out,
            "{kind} {}\n{{\nOFFSET {} {} {}",
            names[j],
            d(j),
            d(j + 1) - 4.0,
            d(j + 2)
        );
        if j == 0 {
            out.push_str(
                "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n",
            );
        } else {
            out.push_str("CHANNELS 3 Zrotation Xrotation Yrotation\n");
        }
        if children[j].is_empty() {
            out.push_str("End Site\n{\nOFFSET 0 -1 0\n}\n");
        }
        for &c in &children[j] {
            write(out, c, names, children, data);
        }
        out.push_str("}\n");
    }
    let mut text = String::from("HIERARCHY\n");
    write(&mut text, 0, &names, &children, data);
    let values = 6 + 3 * (count - 1);
    let _ = writeln!(text, "MOTION\nFrames: 2\nFrame Time: 0.033333");
    for f in 0..2 {
        let row: Vec<String> = (0..values)
            .map(|k| format!("{}", f64::from(data[(k + f) % data.len()]) - 128.0))
            .collect();
        let _ = writeln!(text, "{}", row.join(" "));
    }
    let Ok(motion) = parse_bvh_text(Path::new("fuzz.bvh"), &text) else {
        return;
    };
    let mut options = LoadOptions::default();
    let tail = &data[3 * count..];
    if let Ok(user) = std::str::from_utf8(tail).map(UserMapping::parse) {
        options.mapping = user.ok();
    }
    let _ = Clip::from_motion(motion, &options);
});
