//! The AMC file: frames of dof values, converted per bone.

use super::asf::*;
use super::skeleton::*;
use super::*;
use crate::error::{Result, Short};
use std::collections::HashMap;

// ---------------------------------------------------------------------------------------
// The AMC file

/// Reads AMC frames into channel values, frame-major.
pub(super) struct AmcReader<'s> {
    pub(super) segments: &'s [Segment],
    pub(super) tree: &'s Tree,
    pub(super) limits: &'s Limits,
    pub(super) names: HashMap<&'s str, usize>,
    /// Where each segment's values start in `raw`.
    pub(super) starts: Vec<usize>,
    /// This frame's AMC values, by segment, in degrees and file units.
    pub(super) raw: Vec<f64>,
    /// The line each segment appeared on in this frame, if it has.
    pub(super) seen: Vec<Option<usize>>,
    pub(super) prev: Vec<Option<[f64; 3]>>,
    pub(super) radians: bool,
    pub(super) width: usize,
    /// The frame being read: its number and line.
    pub(super) frame: Option<(u64, usize)>,
    /// The number of the frame read last.
    pub(super) last_number: Option<u64>,
    pub(super) frames: usize,
    pub(super) values: Vec<f64>,
}

impl<'s> AmcReader<'s> {
    pub(super) fn new(segments: &'s [Segment], tree: &'s Tree, radians: bool, limits: &'s Limits) -> Self {
        let mut starts = Vec::with_capacity(segments.len());
        let mut total = 0;
        for s in segments {
            starts.push(total);
            total += s.dofs.len();
        }
        AmcReader {
            segments,
            tree,
            limits,
            names: segments.iter().enumerate().map(|(i, s)| (s.name.as_str(), i)).collect(),
            starts,
            raw: vec![0.0; total],
            seen: vec![None; segments.len()],
            prev: vec![None; segments.len()],
            radians,
            width: segments.iter().map(|s| s.channels.len()).sum(),
            frame: None,
            last_number: None,
            frames: 0,
            values: Vec::new(),
        }
    }

    pub(super) fn read(mut self, text: &str) -> Result<Vec<f64>> {
        for (line, words) in numbered(text) {
            if words[0].starts_with(':') {
                self.header(line, &words)?;
            } else if words.len() == 1 && words[0].bytes().all(|b| b.is_ascii_digit()) {
                self.finish_frame()?;
                self.start_frame(line, words[0])?;
            } else {
                self.bone_line(line, &words)?;
            }
        }
        self.finish_frame()?;
        if self.frames == 0 {
            return err(File::Amc, last_line(text), "no frames");
        }
        Ok(self.values)
    }

    /// `:FULLY-SPECIFIED`, `:DEGREES`, `:RADIANS` and the like, before the first frame.
    pub(super) fn header(&mut self, line: usize, words: &[&str]) -> Result<()> {
        if self.frame.is_some() || self.last_number.is_some() {
            return err(File::Amc, line, format!("header keyword {} after the first frame", shown(words[0])));
        }
        match words[0].to_ascii_lowercase().as_str() {
            ":degrees" => self.radians = false,
            ":radians" => self.radians = true,
            _ => {}
        }
        Ok(())
    }

    /// A frame-number line: numbers must count up by one (a gap means lost or garbled data).
    pub(super) fn start_frame(&mut self, line: usize, word: &str) -> Result<()> {
        let Ok(number) = word.parse::<u64>() else {
            return err(File::Amc, line, format!("frame number {} is too large", shown(word)));
        };
        if let Some(prev) = self.last_number {
            if Some(number) != prev.checked_add(1) {
                return err(
                    File::Amc,
                    line,
                    format!("frame number {number} follows {prev}, expected {}", prev.saturating_add(1)),
                );
            }
        }
        if self.frames >= self.limits.max_frames {
            return err(File::Amc, line, format!("more than {} frames", self.limits.max_frames));
        }
        if self.values.len() + self.width > self.limits.max_values {
            return err(File::Amc, line, format!("more than {} values", self.limits.max_values));
        }
        self.frame = Some((number, line));
        Ok(())
    }

    pub(super) fn bone_line(&mut self, line: usize, words: &[&str]) -> Result<()> {
        let Some((number, _)) = self.frame else {
            return err(File::Amc, line, format!("{} before the first frame number", shown(words[0])));
        };
        let Some(&s) = self.names.get(words[0]) else {
            return err(File::Amc, line, format!("unknown bone {} (not in the ASF)", shown(words[0])));
        };
        if let Some(first) = self.seen[s] {
            return err(
                File::Amc,
                line,
                format!("frame {number} lists {} twice (first at line {first})", shown(words[0])),
            );
        }
        let seg = &self.segments[s];
        if words.len() - 1 != seg.dofs.len() {
            let (found, expected) = (words.len() - 1, seg.dofs.len());
            return err(
                File::Amc,
                line,
                format!("frame {number} has {found} values for {}, expected {expected}", seg.name),
            );
        }
        for (k, (w, d)) in words[1..].iter().zip(&seg.dofs).enumerate() {
            let v = number_of(line, w, d, &seg.name)?;
            self.raw[self.starts[s] + k] = match d {
                Dof::R(_) if self.radians => v.to_degrees(),
                Dof::R(_) => v,
                Dof::T(a) if (seg.position[a.index()] + v).is_finite() => v,
                Dof::T(_) => return err(File::Amc, line, format!("{} translation {} overflows", seg.name, Short(v))),
            };
        }
        self.seen[s] = Some(line);
        Ok(())
    }

    /// Checks the frame is complete and appends its channel values.
    pub(super) fn finish_frame(&mut self) -> Result<()> {
        let Some((number, line)) = self.frame.take() else { return Ok(()) };
        self.last_number = Some(number);
        if let Some(s) = (0..self.segments.len()).find(|&s| self.seen[s].is_none() && !self.segments[s].dofs.is_empty())
        {
            return err(File::Amc, line, format!("frame {number} has no line for {}", self.segments[s].name));
        }
        for &s in &self.tree.order {
            let raw = &self.raw[self.starts[s]..self.starts[s] + self.segments[s].dofs.len()];
            self.segments[s].emit(raw, &mut self.prev[s], &mut self.values);
        }
        self.seen.iter_mut().for_each(|x| *x = None);
        self.frames += 1;
        Ok(())
    }
}

/// An AMC value: finite; the message says which bone and what.
pub(super) fn number_of(line: usize, word: &str, d: &Dof, bone: &str) -> Result<f64> {
    let what = match d {
        Dof::T(a) => format!("{bone} t{}", a.letter().to_ascii_lowercase()),
        Dof::R(a) => format!("{bone} r{}", a.letter().to_ascii_lowercase()),
    };
    number(File::Amc, line, word, &what)
}
