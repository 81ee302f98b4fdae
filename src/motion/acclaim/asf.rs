//! The ASF skeleton file: units, root, bone data and hierarchy sections.

use super::{AngleUnit, Dof, MAX_BONES, acclaim_rotation, axis_order, lines, numbers};
use crate::motion::error::{LoadErrorKind, ParseError, syntax};
use crate::motion::skeleton::Channel;
use glam::{DQuat, DVec3};

#[derive(Debug, Clone)]
pub(super) struct Bone {
    pub(super) name: String,
    pub(super) direction: DVec3,
    pub(super) length: f64,
    /// C as a rotation (from the axis angles in their order).
    pub(super) axis: DQuat,
    pub(super) dofs: Vec<Dof>,
    pub(super) line: usize,
}

/// A parsed ASF skeleton.
#[derive(Debug, Clone)]
pub struct AsfSkeleton {
    pub(super) angle_unit: AngleUnit,
    pub(super) root_order: Vec<Dof>,
    pub(super) root_axis: DQuat,
    pub(super) root_position: DVec3,
    pub(super) bones: Vec<Bone>,
    /// (parent, children) as :hierarchy lists them; "root" is the root.
    pub(super) hierarchy: Vec<(String, Vec<String>, usize)>,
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
    let mut parser = AsfParser::new();
    let mut last_line = 0;
    for (line, content) in lines(text) {
        last_line = line;
        parser.line(line, content)?;
    }
    parser.finish(last_line)
}

/// The ASF read so far: the skeleton, the section the lines are in, and the bone between
/// `begin` and `end`.
struct AsfParser {
    skeleton: AsfSkeleton,
    section: Section,
    seen_bonedata: bool,
    seen_hierarchy: bool,
    root_axis_order: Vec<Channel>,
    root_orientation: [f64; 3],
    bone: Option<Bone>,
    /// The open bone's `axis` line (order and angles), made a rotation at its `end` in the
    /// angle unit known then.
    bone_axis: Option<(Vec<Channel>, [f64; 3])>,
}

impl AsfParser {
    fn new() -> Self {
        Self {
            skeleton: AsfSkeleton {
                angle_unit: AngleUnit::Degrees,
                root_order: Vec::new(),
                root_axis: DQuat::IDENTITY,
                root_position: DVec3::ZERO,
                bones: Vec::new(),
                hierarchy: Vec::new(),
            },
            section: Section::Other,
            seen_bonedata: false,
            seen_hierarchy: false,
            root_axis_order: vec![Channel::Xrotation, Channel::Yrotation, Channel::Zrotation],
            root_orientation: [0.0; 3],
            bone: None,
            bone_axis: None,
        }
    }

    /// One line without its comment, not empty.
    fn line(&mut self, line: usize, content: &str) -> Result<(), ParseError> {
        let words: Vec<&str> = content.split_ascii_whitespace().collect();
        let Some(&key) = words.first() else {
            return Ok(());
        };
        if let Some(name) = key.strip_prefix(':') {
            return self.start_section(line, key, name);
        }
        let key_lower = key.to_ascii_lowercase();
        let args = words.get(1..).unwrap_or(&[]);
        match self.section {
            Section::Other => Ok(()),
            Section::Units => self.units(line, content, &key_lower, args),
            Section::Root => self.root(line, &key_lower, args),
            Section::BoneData => self.bone_data(line, key, &key_lower, args),
            Section::Hierarchy => {
                if key_lower != "begin" && key_lower != "end" {
                    let children: Vec<String> = args.iter().map(|s| s.to_string()).collect();
                    self.skeleton
                        .hierarchy
                        .push((key.to_string(), children, line));
                }
                Ok(())
            }
        }
    }

    /// `:name` starts a section; never inside a bone.
    fn start_section(&mut self, line: usize, key: &str, name: &str) -> Result<(), ParseError> {
        if self.bone.is_some() {
            return Err(syntax(line, "'end' closing the bone", key));
        }
        self.section = match name.to_ascii_lowercase().as_str() {
            "units" => Section::Units,
            "root" => Section::Root,
            "bonedata" => {
                self.seen_bonedata = true;
                Section::BoneData
            }
            "hierarchy" => {
                self.seen_hierarchy = true;
                Section::Hierarchy
            }
            _ => Section::Other,
        };
        Ok(())
    }

    /// `:units`: only `angle deg|rad` matters.
    fn units(
        &mut self,
        line: usize,
        content: &str,
        key_lower: &str,
        args: &[&str],
    ) -> Result<(), ParseError> {
        if key_lower == "angle" {
            self.skeleton.angle_unit = match args.first().map(|a| a.to_ascii_lowercase()) {
                Some(u) if u.starts_with("deg") => AngleUnit::Degrees,
                Some(u) if u.starts_with("rad") => AngleUnit::Radians,
                _ => return Err(syntax(line, "angle deg or angle rad", content)),
            };
        }
        Ok(())
    }

    /// `:root`: order, axis, position and orientation.
    fn root(&mut self, line: usize, key_lower: &str, args: &[&str]) -> Result<(), ParseError> {
        match key_lower {
            "order" => {
                self.skeleton.root_order = args
                    .iter()
                    .map(|w| Dof::parse(w).ok_or_else(|| syntax(line, "TX TY TZ RX RY RZ", w)))
                    .collect::<Result<_, _>>()?;
            }
            "axis" => {
                let word = args.first().copied().unwrap_or("");
                self.root_axis_order = axis_order(word)
                    .ok_or_else(|| syntax(line, "an axis order such as XYZ", word))?;
            }
            "position" => {
                self.skeleton.root_position =
                    DVec3::from_array(numbers::<3>(args, line, "position")?);
            }
            "orientation" => {
                self.root_orientation = numbers::<3>(args, line, "orientation")?;
            }
            _ => {}
        }
        Ok(())
    }

    /// `:bonedata`: `begin`, the fields of one bone, `end`.
    fn bone_data(
        &mut self,
        line: usize,
        key: &str,
        key_lower: &str,
        args: &[&str],
    ) -> Result<(), ParseError> {
        if key_lower == "begin" {
            if self.bone.is_some() {
                return Err(syntax(line, "'end' closing the bone", key));
            }
            self.bone = Some(Bone {
                name: String::new(),
                direction: DVec3::ZERO,
                length: 0.0,
                axis: DQuat::IDENTITY,
                dofs: Vec::new(),
                line,
            });
            self.bone_axis = None;
            return Ok(());
        }
        let Some(current) = self.bone.as_mut() else {
            // Continuation lines of `limits` and anything outside begin/end.
            if key.starts_with('(') {
                return Ok(());
            }
            return Err(syntax(line, "begin", key));
        };
        match key_lower {
            "end" => return self.end_bone(line),
            "name" => {
                let name = args.join(" ");
                if name.is_empty() || name.eq_ignore_ascii_case("root") {
                    return Err(syntax(line, "a bone name other than root", &name));
                }
                current.name = name;
            }
            "direction" => {
                current.direction = DVec3::from_array(numbers::<3>(args, line, "direction")?);
            }
            "length" => {
                current.length = numbers::<1>(args, line, "length")?[0];
            }
            "axis" => {
                let angles = numbers::<3>(args, line, "axis")?;
                let word = args.get(3).copied().unwrap_or("XYZ");
                let order = axis_order(word)
                    .ok_or_else(|| syntax(line, "an axis order such as XYZ", word))?;
                self.bone_axis = Some((order, angles));
            }
            "dof" => {
                current.dofs = args
                    .iter()
                    .map(|w| {
                        Dof::parse(w).ok_or_else(|| syntax(line, "rx, ry, rz, tx, ty, tz or l", w))
                    })
                    .collect::<Result<_, _>>()?;
            }
            _ => {}
        }
        Ok(())
    }

    /// `end`: the open bone, named and unique, joins the skeleton.
    fn end_bone(&mut self, line: usize) -> Result<(), ParseError> {
        let Some(mut done) = self.bone.take() else {
            return Ok(());
        };
        if done.name.is_empty() {
            return Err(syntax(done.line, "a bone name", "a bone without one"));
        }
        let unit = self.skeleton.angle_unit;
        if let Some((order, angles)) = self.bone_axis.take() {
            let angles: Vec<f64> = angles.iter().map(|&a| unit.to_degrees(a)).collect();
            done.axis = acclaim_rotation(&order, &angles);
        }
        let bones = &mut self.skeleton.bones;
        if bones.iter().any(|b| b.name == done.name) {
            return Err(ParseError::at(
                done.line,
                LoadErrorKind::DuplicateBone { name: done.name },
            ));
        }
        if bones.len() >= MAX_BONES {
            return Err(ParseError::at(
                line,
                LoadErrorKind::TooManyJoints { limit: MAX_BONES },
            ));
        }
        bones.push(done);
        Ok(())
    }

    /// The end of the text: no bone left open, both required sections seen; the root's
    /// defaults and rotation filled in.
    fn finish(self, last_line: usize) -> Result<AsfSkeleton, ParseError> {
        if self.bone.is_some() {
            return Err(ParseError::at(
                last_line,
                LoadErrorKind::UnexpectedEof {
                    expected: "'end' closing the bone".into(),
                },
            ));
        }
        if !self.seen_bonedata {
            return Err(missing_section(":bonedata"));
        }
        if !self.seen_hierarchy {
            return Err(missing_section(":hierarchy"));
        }
        let mut skeleton = self.skeleton;
        if skeleton.root_order.is_empty() {
            skeleton.root_order = ["tx", "ty", "tz", "rx", "ry", "rz"]
                .iter()
                .filter_map(|w| Dof::parse(w))
                .collect();
        }
        let orientation: Vec<f64> = self
            .root_orientation
            .iter()
            .map(|&a| skeleton.angle_unit.to_degrees(a))
            .collect();
        skeleton.root_axis = acclaim_rotation(&self.root_axis_order, &orientation);
        Ok(skeleton)
    }
}

fn missing_section(section: &str) -> ParseError {
    ParseError {
        line: None,
        kind: LoadErrorKind::MissingSection {
            section: section.into(),
        },
    }
}
