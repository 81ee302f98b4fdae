//! The AMC motion file, read against an ASF rig: keywords, then frames of a number line followed
//! by one line per bone.

use super::rig::{AcclaimRig, BoneSlots};
use super::{AngleUnit, lines};
use crate::motion::error::{LoadErrorKind, ParseError, excerpt, syntax};
use crate::motion::text::parse_finite;
use std::collections::HashMap;
use std::str::SplitAsciiWhitespace;

impl AcclaimRig {
    /// Parses AMC text against this rig: the values of every frame, in the skeleton's layout,
    /// rotations in degrees.
    pub(crate) fn parse_amc(&self, text: &str) -> Result<Vec<f64>, ParseError> {
        let mut reader = AmcReader::new(self);
        for (line, content) in lines(text) {
            let mut words = content.split_ascii_whitespace();
            let Some(first) = words.next() else { continue };
            reader.line(line, content, first, words)?;
        }
        reader.finish()
    }
}

/// The frames read so far and the state of the current one.
struct AmcReader<'r> {
    rig: &'r AcclaimRig,
    per_frame: usize,
    unit: AngleUnit,
    values: Vec<f64>,
    in_frame: bool,
    frame_start_line: usize,
    /// Per bone (in `names` order), whether the current frame has its line.
    seen: Vec<bool>,
    names: Vec<&'r String>,
    order: HashMap<&'r str, usize>,
}

impl<'r> AmcReader<'r> {
    fn new(rig: &'r AcclaimRig) -> Self {
        // Sorted, so that an incomplete frame always names the same missing bone.
        let mut names: Vec<&String> = rig.slots.keys().collect();
        names.sort();
        let order: HashMap<&str, usize> = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.as_str(), i))
            .collect();
        Self {
            rig,
            per_frame: rig.skeleton.values_per_frame,
            unit: rig.angle_unit,
            values: Vec::new(),
            in_frame: false,
            frame_start_line: 0,
            seen: Vec::new(),
            names,
            order,
        }
    }

    /// One line without its comment, whose first word is `first` and the rest `words`.
    fn line(
        &mut self,
        line: usize,
        content: &str,
        first: &str,
        mut words: SplitAsciiWhitespace<'_>,
    ) -> Result<(), ParseError> {
        if let Some(keyword) = first.strip_prefix(':') {
            return self.keyword(line, first, keyword);
        }
        if first.bytes().all(|b| b.is_ascii_digit()) {
            if words.next().is_some() {
                return Err(syntax(line, "a frame number alone on its line", content));
            }
            return self.start_frame(line);
        }
        if !self.in_frame {
            return Err(syntax(line, "a frame number", first));
        }
        self.bone_line(line, first, words)
    }

    /// `:DEGREES`, `:RADIANS` and other keywords, before the first frame.
    fn keyword(&mut self, line: usize, first: &str, keyword: &str) -> Result<(), ParseError> {
        if self.in_frame {
            return Err(syntax(line, "a bone line or a frame number", first));
        }
        match keyword.to_ascii_uppercase().as_str() {
            "DEGREES" => self.unit = AngleUnit::Degrees,
            "RADIANS" => self.unit = AngleUnit::Radians,
            _ => {}
        }
        Ok(())
    }

    /// A frame number: the previous frame must be complete; the new one starts at zeros.
    fn start_frame(&mut self, line: usize) -> Result<(), ParseError> {
        if self.in_frame {
            self.check_complete(self.frame_start_line)?;
        }
        self.in_frame = true;
        self.frame_start_line = line;
        self.seen.clear();
        self.seen.resize(self.names.len(), false);
        self.values.resize(self.values.len() + self.per_frame, 0.0);
        Ok(())
    }

    /// `bone v1 v2 ...`: once per frame, exactly as many values as the bone has dofs.
    fn bone_line(
        &mut self,
        line: usize,
        first: &str,
        words: SplitAsciiWhitespace<'_>,
    ) -> Result<(), ParseError> {
        let (Some(slot), Some(&index)) = (self.rig.slots.get(first), self.order.get(first)) else {
            return Err(ParseError::at(
                line,
                LoadErrorKind::UnknownBone {
                    name: excerpt(first),
                },
            ));
        };
        if let Some(flag) = self.seen.get_mut(index) {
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
        let found = self.store(slot, line, words)?;
        if found != slot.dof_count {
            return Err(ParseError::at(
                line,
                LoadErrorKind::ValueCount {
                    expected: slot.dof_count,
                    found,
                },
            ));
        }
        Ok(())
    }

    /// Puts a bone line's values into the current frame (rotations in degrees); returns how
    /// many values the line holds.
    fn store(
        &mut self,
        slot: &BoneSlots,
        line: usize,
        words: SplitAsciiWhitespace<'_>,
    ) -> Result<usize, ParseError> {
        let frame_base = self.values.len() - self.per_frame;
        let mut found = 0;
        for (dof, word) in words.enumerate() {
            found += 1;
            let Some(target) = slot.targets.get(dof) else {
                continue;
            };
            let value = parse_finite(word, line)?;
            if let Some((target, is_rotation)) = *target
                && let Some(v) = self.values.get_mut(frame_base + target)
            {
                *v = if is_rotation {
                    self.unit.to_degrees(value)
                } else {
                    value
                };
            }
        }
        Ok(found)
    }

    /// Every bone with dofs has its line in the frame that started at `line`.
    fn check_complete(&self, line: usize) -> Result<(), ParseError> {
        let slots = &self.rig.slots;
        if let Some(missing) = self
            .seen
            .iter()
            .zip(&self.names)
            .find(|(s, n)| !**s && slots.get(n.as_str()).is_some_and(|b| b.dof_count > 0))
        {
            return Err(ParseError::at(
                line,
                LoadErrorKind::Syntax {
                    expected: format!("values for bone {} in this frame", missing.1),
                    found: "a frame without them".into(),
                },
            ));
        }
        Ok(())
    }

    /// The end of the text: at least one frame, the last one complete.
    fn finish(self) -> Result<Vec<f64>, ParseError> {
        if !self.in_frame {
            return Err(ParseError {
                line: None,
                kind: LoadErrorKind::NoFrames,
            });
        }
        self.check_complete(self.frame_start_line)?;
        Ok(self.values)
    }
}
