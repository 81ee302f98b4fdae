//! The Acclaim skeleton (ASF) and motion (AMC) formats, as CMU's motion database uses them
//! (SPEC §1).
//!
//! A bone's `axis` and its AMC rotation read in Acclaim order, the other way from a BVH channel
//! list: order `XYZ` applies X first, so M = Rz * Ry * Rx, and C likewise from the axis angles.
//! The local rotation is C * M * C^-1, chained parent first; a bone's end is its start plus the
//! world rotation times direction times length. The skeleton becomes joints at the bones' starts
//! (joint `lhumerus` is the shoulder), plus an end point for each leaf bone.

use super::error::{LoadErrorKind, ParseError, excerpt, syntax};
use super::skeleton::{Channel, Joint, Skeleton};
use super::text::parse_finite;
use glam::{DQuat, DVec3};
use std::collections::HashMap;

/// The most bones an ASF may declare.
pub const MAX_BONES: usize = 10_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum AngleUnit {
    Degrees,
    Radians,
}

impl AngleUnit {
    fn to_degrees(self, value: f64) -> f64 {
        match self {
            AngleUnit::Degrees => value,
            AngleUnit::Radians => value.to_degrees(),
        }
    }
}

/// A degree of freedom of an Acclaim bone, as `dof` lists it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Dof {
    Rotation(Channel),
    Translation(Channel),
    /// `l`: bone length change; read and ignored.
    Length,
}

impl Dof {
    fn parse(word: &str) -> Option<Dof> {
        Some(match word.to_ascii_lowercase().as_str() {
            "rx" => Dof::Rotation(Channel::Xrotation),
            "ry" => Dof::Rotation(Channel::Yrotation),
            "rz" => Dof::Rotation(Channel::Zrotation),
            "tx" => Dof::Translation(Channel::Xposition),
            "ty" => Dof::Translation(Channel::Yposition),
            "tz" => Dof::Translation(Channel::Zposition),
            "l" => Dof::Length,
            _ => return None,
        })
    }
}

#[derive(Debug, Clone)]
struct Bone {
    name: String,
    direction: DVec3,
    length: f64,
    /// C as a rotation (from the axis angles in their order).
    axis: DQuat,
    dofs: Vec<Dof>,
    line: usize,
}

/// A parsed ASF skeleton.
#[derive(Debug, Clone)]
pub struct AsfSkeleton {
    angle_unit: AngleUnit,
    root_order: Vec<Dof>,
    root_axis: DQuat,
    root_position: DVec3,
    bones: Vec<Bone>,
    /// (parent, children) as :hierarchy lists them; "root" is the root.
    hierarchy: Vec<(String, Vec<String>, usize)>,
}

/// Composes rotations in Acclaim order: the first axis listed is applied first (innermost).
fn acclaim_rotation(axes: &[Channel], angles_deg: &[f64]) -> DQuat {
    let mut q = DQuat::IDENTITY;
    for (axis, angle) in axes.iter().zip(angles_deg) {
        q = axis.rotation(angle.to_radians()) * q;
    }
    q
}

fn axis_order(word: &str) -> Option<Vec<Channel>> {
    if word.len() != 3 {
        return None;
    }
    let mut axes = Vec::with_capacity(3);
    for c in word.chars() {
        let channel = match c.to_ascii_uppercase() {
            'X' => Channel::Xrotation,
            'Y' => Channel::Yrotation,
            'Z' => Channel::Zrotation,
            _ => return None,
        };
        if axes.contains(&channel) {
            return None;
        }
        axes.push(channel);
    }
    Some(axes)
}

fn numbers<const N: usize>(
    words: &[&str],
    line: usize,
    what: &str,
) -> Result<[f64; N], ParseError> {
    let mut out = [0.0; N];
    if words.len() < N {
        return Err(syntax(
            line,
            &format!("{N} numbers after {what}"),
            &words.join(" "),
        ));
    }
    for (slot, word) in out.iter_mut().zip(words) {
        *slot = parse_finite(word, line)?;
    }
    Ok(out)
}

/// Lines without comments, with their 1-based numbers.
fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.split('\n').enumerate().filter_map(|(index, raw)| {
        let line = raw.split('#').next().unwrap_or("").trim();
        (!line.is_empty()).then_some((index + 1, line))
    })
}

#[derive(PartialEq)]
enum Section {
    Other,
    Units,
    Root,
    BoneData,
    Hierarchy,
}

/// Parses ASF text.
pub(crate) fn parse_asf(text: &str) -> Result<AsfSkeleton, ParseError> {
    let mut skeleton = AsfSkeleton {
        angle_unit: AngleUnit::Degrees,
        root_order: Vec::new(),
        root_axis: DQuat::IDENTITY,
        root_position: DVec3::ZERO,
        bones: Vec::new(),
        hierarchy: Vec::new(),
    };
    let mut section = Section::Other;
    let mut seen_bonedata = false;
    let mut seen_hierarchy = false;
    let mut root_axis_order = vec![Channel::Xrotation, Channel::Yrotation, Channel::Zrotation];
    let mut root_orientation = [0.0; 3];
    let mut bone: Option<Bone> = None;
    let mut bone_axis: Option<(Vec<Channel>, [f64; 3])> = None;
    let mut last_line = 0;
    for (line, content) in lines(text) {
        last_line = line;
        let words: Vec<&str> = content.split_ascii_whitespace().collect();
        let Some(&key) = words.first() else { continue };
        if let Some(name) = key.strip_prefix(':') {
            if bone.is_some() {
                return Err(syntax(line, "'end' closing the bone", key));
            }
            section = match name.to_ascii_lowercase().as_str() {
                "units" => Section::Units,
                "root" => Section::Root,
                "bonedata" => {
                    seen_bonedata = true;
                    Section::BoneData
                }
                "hierarchy" => {
                    seen_hierarchy = true;
                    Section::Hierarchy
                }
                _ => Section::Other,
            };
            continue;
        }
        let key_lower = key.to_ascii_lowercase();
        let args = words.get(1..).unwrap_or(&[]);
        match section {
            Section::Other => {}
            Section::Units => {
                if key_lower == "angle" {
                    skeleton.angle_unit = match args.first().map(|a| a.to_ascii_lowercase()) {
                        Some(u) if u.starts_with("deg") => AngleUnit::Degrees,
                        Some(u) if u.starts_with("rad") => AngleUnit::Radians,
                        _ => return Err(syntax(line, "angle deg or angle rad", content)),
                    };
                }
            }
            Section::Root => match key_lower.as_str() {
                "order" => {
                    skeleton.root_order = args
                        .iter()
                        .map(|w| Dof::parse(w).ok_or_else(|| syntax(line, "TX TY TZ RX RY RZ", w)))
                        .collect::<Result<_, _>>()?;
                }
                "axis" => {
                    let word = args.first().copied().unwrap_or("");
                    root_axis_order = axis_order(word)
                        .ok_or_else(|| syntax(line, "an axis order such as XYZ", word))?;
                }
                "position" => {
                    skeleton.root_position =
                        DVec3::from_array(numbers::<3>(args, line, "position")?);
                }
                "orientation" => {
                    root_orientation = numbers::<3>(args, line, "orientation")?;
                }
                _ => {}
            },
            Section::BoneData => {
                if key_lower == "begin" {
                    if bone.is_some() {
                        return Err(syntax(line, "'end' closing the bone", key));
                    }
                    bone = Some(Bone {
                        name: String::new(),
                        direction: DVec3::ZERO,
                        length: 0.0,
                        axis: DQuat::IDENTITY,
                        dofs: Vec::new(),
                        line,
                    });
                    bone_axis = None;
                    continue;
                }
                let Some(current) = bone.as_mut() else {
                    // Continuation lines of `limits` and anything outside begin/end.
                    if key.starts_with('(') {
                        continue;
                    }
                    return Err(syntax(line, "begin", key));
                };
                match key_lower.as_str() {
                    "end" => {
                        let Some(mut done) = bone.take() else {
                            continue;
                        };
                        if done.name.is_empty() {
                            return Err(syntax(done.line, "a bone name", "a bone without one"));
                        }
                        if let Some((order, angles)) = bone_axis.take() {
                            let angles: Vec<f64> = angles
                                .iter()
                                .map(|&a| skeleton.angle_unit.to_degrees(a))
                                .collect();
                            done.axis = acclaim_rotation(&order, &angles);
                        }
                        if skeleton.bones.iter().any(|b| b.name == done.name) {
                            return Err(ParseError::at(
                                done.line,
                                LoadErrorKind::DuplicateBone { name: done.name },
                            ));
                        }
                        if skeleton.bones.len() >= MAX_BONES {
                            return Err(ParseError::at(
                                line,
                                LoadErrorKind::TooManyJoints { limit: MAX_BONES },
                            ));
                        }
                        skeleton.bones.push(done);
                    }
                    "name" => {
                        let name = args.join(" ");
                        if name.is_empty() || name.eq_ignore_ascii_case("root") {
                            return Err(syntax(line, "a bone name other than root", &name));
                        }
                        current.name = name;
                    }
                    "direction" => {
                        current.direction =
                            DVec3::from_array(numbers::<3>(args, line, "direction")?);
                    }
                    "length" => {
                        current.length = numbers::<1>(args, line, "length")?[0];
                    }
                    "axis" => {
                        let angles = numbers::<3>(args, line, "axis")?;
                        let word = args.get(3).copied().unwrap_or("XYZ");
                        let order = axis_order(word)
                            .ok_or_else(|| syntax(line, "an axis order such as XYZ", word))?;
                        bone_axis = Some((order, angles));
                    }
                    "dof" => {
                        current.dofs = args
                            .iter()
                            .map(|w| {
                                Dof::parse(w)
                                    .ok_or_else(|| syntax(line, "rx, ry, rz, tx, ty, tz or l", w))
                            })
                            .collect::<Result<_, _>>()?;
                    }
                    _ => {}
                }
            }
            Section::Hierarchy => match key_lower.as_str() {
                "begin" | "end" => {}
                _ => {
                    let children: Vec<String> = args.iter().map(|s| s.to_string()).collect();
                    skeleton.hierarchy.push((key.to_string(), children, line));
                }
            },
        }
    }
    if bone.is_some() {
        return Err(ParseError::at(
            last_line,
            LoadErrorKind::UnexpectedEof {
                expected: "'end' closing the bone".into(),
            },
        ));
    }
    if !seen_bonedata {
        return Err(ParseError {
            line: None,
            kind: LoadErrorKind::MissingSection {
                section: ":bonedata".into(),
            },
        });
    }
    if !seen_hierarchy {
        return Err(ParseError {
            line: None,
            kind: LoadErrorKind::MissingSection {
                section: ":hierarchy".into(),
            },
        });
    }
    if skeleton.root_order.is_empty() {
        skeleton.root_order = ["tx", "ty", "tz", "rx", "ry", "rz"]
            .iter()
            .filter_map(|w| Dof::parse(w))
            .collect();
    }
    let orientation: Vec<f64> = root_orientation
        .iter()
        .map(|&a| skeleton.angle_unit.to_degrees(a))
        .collect();
    skeleton.root_axis = acclaim_rotation(&root_axis_order, &orientation);
    Ok(skeleton)
}

/// Where one bone's AMC values go in a frame.
struct BoneSlots {
    dof_count: usize,
    /// For each dof, the index in the frame's values and whether it is a rotation, or None
    /// when it is ignored.
    targets: Vec<Option<(usize, bool)>>,
}

/// The generic skeleton of an ASF, plus how to place each AMC line's values.
pub(crate) struct AcclaimRig {
    pub skeleton: Skeleton,
    slots: HashMap<String, BoneSlots>,
    angle_unit: AngleUnit,
}

fn joint_with_dofs(
    name: &str,
    parent: Option<usize>,
    offset: DVec3,
    axis: DQuat,
    dofs: &[Dof],
    first_value: usize,
    keep_translation: bool,
) -> (Joint, Vec<Option<(usize, bool)>>) {
    let mut channels = Vec::new();
    let mut targets = Vec::new();
    for dof in dofs {
        match *dof {
            Dof::Rotation(c) => {
                targets.push(Some((first_value + channels.len(), true)));
                channels.push(c);
            }
            Dof::Translation(c) if keep_translation => {
                targets.push(Some((first_value + channels.len(), false)));
                channels.push(c);
            }
            _ => targets.push(None),
        }
    }
    // Acclaim order: the first rotation listed is applied first, so it is the innermost factor.
    let rotation_order: Vec<usize> = (0..channels.len())
        .rev()
        .filter(|&i| channels.get(i).is_some_and(|c| c.is_rotation()))
        .collect();
    let joint = Joint {
        name: name.to_string(),
        parent,
        offset,
        channels,
        rotation_order,
        first_value,
        pre: axis,
        post: axis.inverse(),
        end_site: false,
    };
    (joint, targets)
}

impl AsfSkeleton {
    /// Builds the generic skeleton: a joint at the start of each bone, parents first.
    pub(crate) fn rig(&self) -> Result<AcclaimRig, ParseError> {
        let mut children: HashMap<&str, Vec<(&str, usize)>> = HashMap::new();
        for (parent, kids, line) in &self.hierarchy {
            for kid in kids {
                children
                    .entry(parent.as_str())
                    .or_default()
                    .push((kid.as_str(), *line));
            }
        }
        let bones: HashMap<&str, &Bone> = self.bones.iter().map(|b| (b.name.as_str(), b)).collect();
        for (parent, _, line) in &self.hierarchy {
            if !parent.eq_ignore_ascii_case("root") && !bones.contains_key(parent.as_str()) {
                return Err(ParseError::at(
                    *line,
                    LoadErrorKind::UnknownBone {
                        name: excerpt(parent),
                    },
                ));
            }
        }
        let mut joints = Vec::new();
        let mut slots = HashMap::new();
        let (root, root_targets) = joint_with_dofs(
            "root",
            None,
            self.root_position,
            self.root_axis,
            &self.root_order,
            0,
            true,
        );
        let mut values = root.channels.len();
        joints.push(root);
        slots.insert(
            "root".to_string(),
            BoneSlots {
                dof_count: self.root_order.len(),
                targets: root_targets,
            },
        );
        // Breadth-first from the root; (bone name, parent joint index, parent bone)
        let root_kids = children
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case("root"))
            .map(|(_, v)| v.clone())
            .unwrap_or_default();
        let mut queue: std::collections::VecDeque<(&str, usize, Option<&Bone>, usize)> = root_kids
            .into_iter()
            .map(|(kid, line)| (kid, 0usize, None, line))
            .collect();
        while let Some((name, parent_joint, parent_bone, line)) = queue.pop_front() {
            let Some(&bone) = bones.get(name) else {
                return Err(ParseError::at(
                    line,
                    LoadErrorKind::UnknownBone {
                        name: excerpt(name),
                    },
                ));
            };
            if slots.contains_key(name) {
                return Err(ParseError::at(
                    line,
                    LoadErrorKind::DuplicateBone {
                        name: excerpt(name),
                    },
                ));
            }
            let offset = parent_bone
                .map(|p| p.direction * p.length)
                .unwrap_or(DVec3::ZERO);
            let (joint, targets) = joint_with_dofs(
                name,
                Some(parent_joint),
                offset,
                bone.axis,
                &bone.dofs,
                values,
                false,
            );
            values += joint.channels.len();
            joints.push(joint);
            let index = joints.len() - 1;
            slots.insert(
                name.to_string(),
                BoneSlots {
                    dof_count: bone.dofs.len(),
                    targets,
                },
            );
            let kids = children.get(name).cloned().unwrap_or_default();
            if kids.is_empty() {
                joints.push(Joint {
                    name: format!("{name} end"),
                    parent: Some(index),
                    offset: bone.direction * bone.length,
                    channels: Vec::new(),
                    rotation_order: Vec::new(),
                    first_value: values,
                    pre: DQuat::IDENTITY,
                    post: DQuat::IDENTITY,
                    end_site: true,
                });
            }
            for (kid, kid_line) in kids {
                queue.push_back((kid, index, Some(bone), kid_line));
            }
        }
        Ok(AcclaimRig {
            skeleton: Skeleton {
                joints,
                values_per_frame: values,
            },
            slots,
            angle_unit: self.angle_unit,
        })
    }
}

impl AcclaimRig {
    /// Parses AMC text against this rig: the values of every frame, in the skeleton's layout,
    /// rotations in degrees.
    pub(crate) fn parse_amc(&self, text: &str) -> Result<Vec<f64>, ParseError> {
        let per_frame = self.skeleton.values_per_frame;
        let mut unit = self.angle_unit;
        let mut values: Vec<f64> = Vec::new();
        let mut in_frame = false;
        let mut frame_start_line = 0;
        let mut seen: Vec<bool> = Vec::new();
        let names: Vec<&String> = self.slots.keys().collect();
        let order: HashMap<&str, usize> = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.as_str(), i))
            .collect();
        let check_complete =
            |seen: &[bool], line: usize| -> Result<(), ParseError> {
                if let Some(missing) = seen.iter().zip(&names).find(|(s, n)| {
                    !**s && self.slots.get(n.as_str()).is_some_and(|b| b.dof_count > 0)
                }) {
                    return Err(ParseError::at(
                        line,
                        LoadErrorKind::Syntax {
                            expected: format!("values for bone {} in this frame", missing.1),
                            found: "a frame without them".into(),
                        },
                    ));
                }
                Ok(())
            };
        for (line, content) in lines(text) {
            let mut words = content.split_ascii_whitespace();
            let Some(first) = words.next() else { continue };
            if let Some(keyword) = first.strip_prefix(':') {
                if in_frame {
                    return Err(syntax(line, "a bone line or a frame number", first));
                }
                match keyword.to_ascii_uppercase().as_str() {
                    "DEGREES" => unit = AngleUnit::Degrees,
                    "RADIANS" => unit = AngleUnit::Radians,
                    _ => {}
                }
                continue;
            }
            if first.bytes().all(|b| b.is_ascii_digit()) {
                if words.next().is_some() {
                    return Err(syntax(line, "a frame number alone on its line", content));
                }
                if in_frame {
                    check_complete(&seen, frame_start_line)?;
                }
                in_frame = true;
                frame_start_line = line;
                seen.clear();
                seen.resize(names.len(), false);
                values.resize(values.len() + per_frame, 0.0);
                continue;
            }
            if !in_frame {
                return Err(syntax(line, "a frame number", first));
            }
            let (Some(slot), Some(&index)) = (self.slots.get(first), order.get(first)) else {
                return Err(ParseError::at(
                    line,
                    LoadErrorKind::UnknownBone {
                        name: excerpt(first),
                    },
                ));
            };
            if let Some(flag) = seen.get_mut(index) {
                if *flag {
                    return Err(ParseError::at(
                        line,
                        LoadErrorKind::DuplicateBone {
                            name: excerpt(first),
                        },
                    ));
                }
                *flag = true;
            }
            let frame_base = values.len() - per_frame;
            let mut found = 0;
            for (dof, word) in words.enumerate() {
                found += 1;
                let Some(target) = slot.targets.get(dof) else {
                    continue;
                };
                let value = parse_finite(word, line)?;
                if let Some((target, is_rotation)) = *target
                    && let Some(v) = values.get_mut(frame_base + target)
                {
                    *v = if is_rotation {
                        unit.to_degrees(value)
                    } else {
                        value
                    };
                }
            }
            if found != slot.dof_count {
                return Err(ParseError::at(
                    line,
                    LoadErrorKind::ValueCount {
                        expected: slot.dof_count,
                        found,
                    },
                ));
            }
        }
        if !in_frame {
            return Err(ParseError {
                line: None,
                kind: LoadErrorKind::NoFrames,
            });
        }
        check_complete(&seen, frame_start_line)?;
        Ok(values)
    }
}
