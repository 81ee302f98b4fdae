//! The Biovision hierarchy format (BVH): parser and writer (SPEC §1).
//!
//! Rotations compose in the order their channels are written (`Zrotation Xrotation Yrotation`
//! is R = Rz * Rx * Ry, column vectors); position channels replace the joint's OFFSET. The
//! MOTION section is read line by line into one flat buffer whose capacity is bounded by what
//! the rest of the file can hold, whatever `Frames:` claims.

use super::error::{LoadErrorKind, ParseError, excerpt, syntax};
use super::skeleton::{Channel, Joint, Skeleton};
use super::text::{Cursor, parse_finite};
use glam::{DQuat, DVec3};
use std::fmt::Write as _;

/// The most joints a hierarchy may declare; real rigs have a few hundred at most.
pub const MAX_JOINTS: usize = 100_000;

/// A parsed BVH file: the rig, the frame time and the channel values of every frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhData {
    pub skeleton: Skeleton,
    pub frame_time_secs: f64,
    /// `frames * skeleton.values_per_frame` values, frame after frame.
    pub values: Vec<f64>,
}

/// Parses BVH text.
pub(crate) fn parse(text: &str) -> Result<BvhData, ParseError> {
    let mut cursor = Cursor::new(text);
    let skeleton = parse_hierarchy(&mut cursor)?;
    let (declared, frame_time_secs) = parse_motion_header(&mut cursor)?;
    let values = parse_frames(&mut cursor, skeleton.values_per_frame, declared)?;
    Ok(BvhData {
        skeleton,
        frame_time_secs,
        values,
    })
}

fn parse_hierarchy(cursor: &mut Cursor<'_>) -> Result<Skeleton, ParseError> {
    let (first, line) = cursor.expect_token("HIERARCHY")?;
    if !first.eq_ignore_ascii_case("HIERARCHY") {
        return Err(ParseError::at(
            line,
            LoadErrorKind::Syntax {
                expected: "HIERARCHY".into(),
                found: excerpt(first),
            },
        ));
    }
    let mut hierarchy = Hierarchy::default();
    loop {
        let Some((token, line)) = cursor.next_token() else {
            return Err(hierarchy.unexpected_eof(cursor.line()));
        };
        let keyword = token.to_ascii_uppercase();
        match keyword.as_str() {
            "ROOT" | "JOINT" => hierarchy.joint(cursor, token, line, keyword == "ROOT")?,
            "END" => hierarchy.end_site(cursor, token, line)?,
            "OFFSET" => hierarchy.offset(cursor, token, line)?,
            "CHANNELS" => hierarchy.channels(cursor, token, line)?,
            "}" => hierarchy.close(line)?,
            "{" => {
                return Err(ParseError::at(
                    line,
                    LoadErrorKind::UnbalancedBraces("'{' with no joint before it".into()),
                ));
            }
            "MOTION" => return hierarchy.finish(line),
            _ => {
                return Err(syntax(
                    line,
                    "ROOT, JOINT, End Site, OFFSET, CHANNELS, '}' or MOTION",
                    token,
                ));
            }
        }
    }
}

/// The HIERARCHY section read so far: one method per keyword.
#[derive(Default)]
struct Hierarchy {
    joints: Vec<Joint>,
    /// The joints whose '}' has not come yet, outermost first.
    open: Vec<usize>,
    /// Per joint, whether its OFFSET has been read.
    has_offset: Vec<bool>,
    values_per_frame: usize,
}

impl Hierarchy {
    /// The innermost open joint.
    fn current(&self) -> Option<&Joint> {
        self.open.last().and_then(|&j| self.joints.get(j))
    }

    /// The error for text ending inside the hierarchy.
    fn unexpected_eof(&self, line: usize) -> ParseError {
        let expected = match self.current() {
            Some(joint) => format!("'}}' closing joint {}", joint.name),
            None => "MOTION".to_string(),
        };
        ParseError::at(line, LoadErrorKind::UnexpectedEof { expected })
    }

    /// Adds a joint under the innermost open one and opens it.
    fn push(&mut self, joint: Joint, line: usize) -> Result<(), ParseError> {
        if self.joints.len() >= MAX_JOINTS {
            return Err(ParseError::at(
                line,
                LoadErrorKind::TooManyJoints { limit: MAX_JOINTS },
            ));
        }
        self.joints.push(joint);
        self.has_offset.push(false);
        self.open.push(self.joints.len() - 1);
        Ok(())
    }

    /// `ROOT name {` or `JOINT name {` (the brace on the same line or the next).
    fn joint(
        &mut self,
        cursor: &mut Cursor<'_>,
        token: &str,
        line: usize,
        is_root: bool,
    ) -> Result<(), ParseError> {
        if is_root && !self.open.is_empty() {
            return Err(syntax(line, "JOINT or '}'", token));
        }
        if !is_root && self.open.is_empty() {
            if self.joints.is_empty() {
                return Err(syntax(line, "ROOT before any JOINT", token));
            }
            return Err(ParseError::at(
                line,
                LoadErrorKind::UnbalancedBraces(
                    "JOINT outside every joint (a '}' too many before it?)".into(),
                ),
            ));
        }
        if self.current().is_some_and(|j| j.end_site) {
            return Err(syntax(line, "'}' closing the End Site", token));
        }
        let mut name = cursor.rest_of_line().trim();
        let brace_on_line = name.ends_with('{');
        if brace_on_line {
            name = name.trim_end_matches('{').trim_end();
        }
        if name.is_empty() {
            return Err(syntax(line, "a joint name", "end of line"));
        }
        let parent = self.open.last().copied();
        self.push(new_joint(name.to_string(), parent, false), line)?;
        if !brace_on_line {
            cursor.expect_exact("{")?;
        }
        Ok(())
    }

    /// `End Site {`.
    fn end_site(
        &mut self,
        cursor: &mut Cursor<'_>,
        token: &str,
        line: usize,
    ) -> Result<(), ParseError> {
        let Some(&parent) = self.open.last() else {
            return Err(syntax(line, "ROOT", token));
        };
        let (site, site_line) = cursor.expect_token("Site")?;
        if !site.eq_ignore_ascii_case("Site") {
            return Err(syntax(site_line, "Site", site));
        }
        let parent_name = self
            .joints
            .get(parent)
            .map(|j| j.name.as_str())
            .unwrap_or("");
        let name = format!("{parent_name} End Site");
        self.push(new_joint(name, Some(parent), true), line)?;
        cursor.expect_exact("{")?;
        Ok(())
    }

    /// `OFFSET x y z`, once per joint.
    fn offset(
        &mut self,
        cursor: &mut Cursor<'_>,
        token: &str,
        line: usize,
    ) -> Result<(), ParseError> {
        let Some(&current) = self.open.last() else {
            return Err(syntax(line, "ROOT", token));
        };
        let mut xyz = [0.0; 3];
        for value in &mut xyz {
            let (text, at) = cursor.expect_token("an OFFSET value")?;
            *value = parse_finite(text, at)?;
        }
        if self.has_offset.get(current).copied().unwrap_or(false) {
            return Err(syntax(line, "one OFFSET per joint", "a second OFFSET"));
        }
        if let (Some(joint), Some(flag)) = (
            self.joints.get_mut(current),
            self.has_offset.get_mut(current),
        ) {
            joint.offset = DVec3::from_array(xyz);
            *flag = true;
        }
        Ok(())
    }

    /// `CHANNELS n name...` (n is 3 or 6), once per joint and never in an End Site.
    fn channels(
        &mut self,
        cursor: &mut Cursor<'_>,
        token: &str,
        line: usize,
    ) -> Result<(), ParseError> {
        let Some(&current) = self.open.last() else {
            return Err(syntax(line, "ROOT", token));
        };
        let (count_text, count_line) = cursor.expect_token("a channel count")?;
        let count = match count_text.parse::<usize>() {
            Ok(n @ (3 | 6)) => n,
            _ => {
                return Err(ParseError::at(
                    count_line,
                    LoadErrorKind::ChannelCount {
                        count: excerpt(count_text),
                    },
                ));
            }
        };
        let Some(joint) = self.joints.get_mut(current) else {
            return Err(syntax(line, "ROOT", token));
        };
        if joint.end_site {
            return Err(syntax(line, "OFFSET (an End Site has no channels)", token));
        }
        if !joint.channels.is_empty() {
            return Err(syntax(line, "one CHANNELS per joint", "a second CHANNELS"));
        }
        for _ in 0..count {
            let (name, at) = cursor.expect_token("a channel name")?;
            add_channel(joint, name, at)?;
        }
        joint.first_value = self.values_per_frame;
        self.values_per_frame += count;
        Ok(())
    }

    /// `}` closing the innermost open joint.
    fn close(&mut self, line: usize) -> Result<(), ParseError> {
        if self.open.pop().is_none() {
            return Err(ParseError::at(
                line,
                LoadErrorKind::UnbalancedBraces("'}' with no open joint".into()),
            ));
        }
        Ok(())
    }

    /// `MOTION`: the hierarchy is complete if every joint is closed and it has channels.
    fn finish(self, line: usize) -> Result<Skeleton, ParseError> {
        if let Some(joint) = self.current() {
            return Err(ParseError::at(
                line,
                LoadErrorKind::UnbalancedBraces(format!(
                    "MOTION while joint {} is still open",
                    joint.name
                )),
            ));
        }
        if self.joints.is_empty() {
            return Err(ParseError::at(line, LoadErrorKind::NoRoot));
        }
        if self.values_per_frame == 0 {
            return Err(ParseError::at(
                line,
                LoadErrorKind::Skeleton("the hierarchy declares no channels".into()),
            ));
        }
        Ok(Skeleton {
            joints: self.joints,
            values_per_frame: self.values_per_frame,
        })
    }
}

/// Appends the channel `name` (read at line `at`) to a joint; a rotation also joins its
/// rotation order.
fn add_channel(joint: &mut Joint, name: &str, at: usize) -> Result<(), ParseError> {
    let Some(channel) = Channel::from_bvh_name(name) else {
        return Err(ParseError::at(
            at,
            LoadErrorKind::UnknownChannel {
                name: excerpt(name),
            },
        ));
    };
    if joint.channels.contains(&channel) {
        return Err(ParseError::at(
            at,
            LoadErrorKind::DuplicateChannel {
                name: channel.bvh_name().into(),
            },
        ));
    }
    if channel.is_rotation() {
        joint.rotation_order.push(joint.channels.len());
    }
    joint.channels.push(channel);
    Ok(())
}

fn new_joint(name: String, parent: Option<usize>, end_site: bool) -> Joint {
    Joint {
        name,
        parent,
        offset: DVec3::ZERO,
        channels: Vec::new(),
        rotation_order: Vec::new(),
        first_value: 0,
        pre: DQuat::IDENTITY,
        post: DQuat::IDENTITY,
        end_site,
    }
}

/// Reads `Frames: N` and `Frame Time: T` (either spelled with or without a space before the number).
fn parse_motion_header(cursor: &mut Cursor<'_>) -> Result<(u64, f64), ParseError> {
    let (count_text, count_line) = labelled_value(cursor, &["Frames:"])?;
    let declared = match count_text.parse::<u64>() {
        Ok(n) if n >= 1 => n,
        _ => {
            return Err(ParseError::at(
                count_line,
                LoadErrorKind::BadFrameCount {
                    value: excerpt(count_text),
                },
            ));
        }
    };
    let (time_text, time_line) = labelled_value(cursor, &["Frame", "Time:"])?;
    let frame_time_secs = match time_text.parse::<f64>() {
        Ok(t) if t.is_finite() && t > 0.0 => t,
        _ => {
            return Err(ParseError::at(
                time_line,
                LoadErrorKind::BadFrameTime {
                    value: excerpt(time_text),
                },
            ));
        }
    };
    let rest = cursor.rest_of_line();
    if !rest.trim().is_empty() {
        return Err(syntax(
            time_line,
            "end of line after Frame Time",
            rest.trim(),
        ));
    }
    Ok((declared, frame_time_secs))
}

/// Reads the words of a label (the last ending in ':') and the value after it, which may be
/// glued to the label (`Frames:195`).
fn labelled_value<'a>(
    cursor: &mut Cursor<'a>,
    words: &[&str],
) -> Result<(&'a str, usize), ParseError> {
    let label = words.join(" ");
    let last = words.len().saturating_sub(1);
    for (index, word) in words.iter().enumerate() {
        let (token, line) = cursor.expect_token(&label)?;
        let glued = token.len() > word.len()
            && token.is_char_boundary(word.len())
            && token[..word.len()].eq_ignore_ascii_case(word);
        if index == last && glued && word.ends_with(':') {
            return Ok((&token[word.len()..], line));
        }
        if !token.eq_ignore_ascii_case(word) {
            return Err(syntax(line, &label, token));
        }
    }
    cursor.expect_token(&format!("a value after {label}"))
}

fn parse_frames(
    cursor: &mut Cursor<'_>,
    values_per_frame: usize,
    declared: u64,
) -> Result<Vec<f64>, ParseError> {
    // Each value takes at least two bytes ("0 "): never reserve more than the rest can hold.
    let remaining = cursor.remaining().len();
    let frames_that_fit = (remaining / (2 * values_per_frame).max(1)) as u64 + 1;
    let reserve_frames = declared.min(frames_that_fit);
    let mut values =
        Vec::with_capacity(usize::try_from(reserve_frames).unwrap_or(0) * values_per_frame);
    let mut frames_read: u64 = 0;
    let first_line = cursor.line() + 1;
    let body = cursor.skip_line();
    for (offset, raw_line) in body.split('\n').enumerate() {
        let line = first_line + offset;
        let mut tokens = raw_line.split_ascii_whitespace().peekable();
        if tokens.peek().is_none() {
            continue;
        }
        if frames_read == declared {
            return Err(ParseError::at(
                line,
                LoadErrorKind::ExtraFrames { declared },
            ));
        }
        let start = values.len();
        let mut found = 0usize;
        for token in tokens {
            found += 1;
            if found > values_per_frame {
                continue;
            }
            values.push(parse_finite(token, line)?);
        }
        if found != values_per_frame {
            values.truncate(start);
            return Err(ParseError::at(
                line,
                LoadErrorKind::ValueCount {
                    expected: values_per_frame,
                    found,
                },
            ));
        }
        frames_read += 1;
    }
    if frames_read < declared {
        return Err(ParseError::at(
            cursor.line_count(),
            LoadErrorKind::MissingFrames {
                declared,
                found: frames_read,
            },
        ));
    }
    Ok(values)
}

/// Writes a skeleton and its frames as BVH text; values use the shortest form that reads back
/// to the same f64, so parse(write(x)) == x.
pub fn write(skeleton: &Skeleton, frame_time_secs: f64, values: &[f64]) -> String {
    let mut out = String::from("HIERARCHY\n");
    let children = skeleton.children();
    // Iterative depth-first walk: (joint, depth, closing?)
    let mut stack: Vec<(usize, usize, bool)> = Vec::new();
    for (index, joint) in skeleton.joints.iter().enumerate().rev() {
        if joint.parent.is_none() {
            stack.push((index, 0, false));
        }
    }
    while let Some((index, depth, closing)) = stack.pop() {
        let indent = "\t".repeat(depth);
        if closing {
            let _ = writeln!(out, "{indent}}}");
            continue;
        }
        let Some(joint) = skeleton.joints.get(index) else {
            continue;
        };
        if joint.end_site {
            let _ = writeln!(out, "{indent}End Site");
        } else if joint.parent.is_none() {
            let _ = writeln!(out, "{indent}ROOT {}", joint.name);
        } else {
            let _ = writeln!(out, "{indent}JOINT {}", joint.name);
        }
        let _ = writeln!(out, "{indent}{{");
        let o = joint.offset;
        let _ = writeln!(out, "{indent}\tOFFSET {} {} {}", o.x, o.y, o.z);
        if !joint.channels.is_empty() {
            let names: Vec<&str> = joint.channels.iter().map(|c| c.bvh_name()).collect();
            let _ = writeln!(
                out,
                "{indent}\tCHANNELS {} {}",
                joint.channels.len(),
                names.join(" ")
            );
        }
        stack.push((index, depth, true));
        if let Some(kids) = children.get(index) {
            for &child in kids.iter().rev() {
                stack.push((child, depth + 1, false));
            }
        }
    }
    let per_frame = skeleton.values_per_frame.max(1);
    let _ = writeln!(out, "MOTION\nFrames: {}", values.len() / per_frame);
    let _ = writeln!(out, "Frame Time: {frame_time_secs}");
    for frame in values.chunks(per_frame) {
        let mut first = true;
        for value in frame {
            if !first {
                out.push(' ');
            }
            first = false;
            let _ = write!(out, "{value}");
        }
        out.push('\n');
    }
    out
}
