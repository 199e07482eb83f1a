//! The BVH reader. It accepts what real files contain (any rotation order, position
//! channels on any joint, End Sites, keywords in any case, CRLF or LF, tabs, scientific
//! notation, a UTF-8 byte-order mark) and refuses everything else with
//! [`Error::Parse`] naming the line. Sizes are bounded by [`Limits`] and nothing is
//! allocated from a count the file merely claims; the hierarchy is parsed with an
//! explicit stack, so deep nesting cannot overflow the call stack. The MOTION section is
//! read line by line from any [`BufRead`], so a clip takes the memory of its values (8
//! bytes each) and of one line (at most [`MAX_LINE_BYTES`]), not of its text. It never
//! panics.

use crate::error::{Error, Result, Short};
use crate::mocap::limits::{HEADER_WORDS_PER_JOINT, MAX_LINE_BYTES};
use crate::mocap::motion::{joint_name_problem, Channel, Joint, Motion, Skeleton};
use std::io::{BufRead, Read};

/// Shortest frame time accepted, s (a million frames per second).
pub const MIN_FRAME_TIME: f64 = 1e-6;
/// Longest frame time accepted, s.
pub const MAX_FRAME_TIME: f64 = 3600.0;

pub use crate::mocap::limits::Limits;

fn err<T>(line: usize, message: impl Into<String>) -> Result<T> {
    Err(Error::Parse { line, message: message.into() })
}

/// A header token with its 1-based line.
#[derive(Debug, Clone, Copy)]
struct Token<'a> {
    line: usize,
    text: &'a str,
}

/// The lines of a file, numbered from 1, as text without their terminator (and the
/// first without a byte-order mark), one at a time in a buffer of at most
/// [`MAX_LINE_BYTES`].
struct Lines<R> {
    reader: R,
    buffer: Vec<u8>,
    number: usize,
}

impl<R: BufRead> Lines<R> {
    fn new(reader: R) -> Self {
        Lines { reader, buffer: Vec::new(), number: 0 }
    }

    /// The next line and its number; `None` at the end of the file.
    fn next_line(&mut self) -> Result<Option<(usize, &str)>> {
        self.buffer.clear();
        let limit = MAX_LINE_BYTES as u64 + 1;
        let read = (&mut self.reader).take(limit).read_until(b'\n', &mut self.buffer);
        let n = self.number + 1;
        match read {
            Ok(0) => return Ok(None),
            Ok(_) => {}
            Err(e) => return err(n, format!("cannot read the file: {e}")),
        }
        self.number = n;
        let mut bytes = &self.buffer[..];
        if bytes.len() > MAX_LINE_BYTES {
            return err(n, format!("line longer than the limit of {MAX_LINE_BYTES} bytes"));
        }
        if n == 1 {
            bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        }
        let bytes = bytes.strip_suffix(b"\n").unwrap_or(bytes);
        let bytes = bytes.strip_suffix(b"\r").unwrap_or(bytes);
        match std::str::from_utf8(bytes) {
            Ok(text) => Ok(Some((n, text))),
            Err(_) => err(n, "not text (invalid UTF-8)"),
        }
    }
}

fn words(s: &str) -> impl Iterator<Item = &str> {
    s.split(|c: char| c.is_ascii_whitespace()).filter(|w| !w.is_empty())
}

/// A token or name for an error message: in quotes, at most 40 characters, so one
/// megabyte of garbage gives a one-line message, not a megabyte.
fn quote(s: &str) -> String {
    const MAX: usize = 40;
    match s.char_indices().nth(MAX) {
        None => format!("'{s}'"),
        Some((cut, _)) => format!("'{}...' ({} bytes)", &s[..cut], s.len()),
    }
}

fn number(t: Token<'_>, what: &str) -> Result<f64> {
    match t.text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => err(t.line, format!("{what} is not finite: {}", quote(t.text))),
        Err(_) => err(t.line, format!("{what} is not a number: {}", quote(t.text))),
    }
}

/// Reads a BVH file with the default [`Limits`].
pub fn read(bytes: &[u8]) -> Result<Motion> {
    read_with(bytes, &Limits::default())
}

/// Reads a BVH file.
pub fn read_with(bytes: &[u8], limits: &Limits) -> Result<Motion> {
    read_from(bytes, limits)
}

/// Reads a BVH file from `reader`, line by line.
pub fn read_from(reader: impl BufRead, limits: &Limits) -> Result<Motion> {
    let mut lines = Lines::new(reader);
    // The header: every line up to the MOTION line, kept to be parsed as tokens.
    let mut header: Vec<(usize, String)> = Vec::new();
    let mut words_read = 0usize;
    let max_words = limits.max_joints.saturating_mul(HEADER_WORDS_PER_JOINT).saturating_add(64);
    let mut motion_line = None;
    while let Some((n, line)) = lines.next_line()? {
        let mut ws = words(line).peekable();
        if ws.peek().is_some_and(|w| w.eq_ignore_ascii_case("MOTION")) {
            if ws.nth(1).is_some() {
                return err(n, "unexpected text after MOTION");
            }
            motion_line = Some(n);
            break;
        }
        words_read += ws.count();
        if words_read > max_words {
            return err(
                n,
                format!(
                    "hierarchy too long: more than {max_words} words before MOTION (the limit: \
                     {HEADER_WORDS_PER_JOINT} per joint for up to {} joints)",
                    limits.max_joints
                ),
            );
        }
        header.push((n, line.to_string()));
    }
    let tokens: Vec<Token<'_>> =
        header.iter().flat_map(|(n, l)| words(l).map(move |w| Token { line: *n, text: w })).collect();
    let skeleton = hierarchy(&tokens, limits)?;
    let Some(motion_line) = motion_line else {
        let last = tokens.last().map_or(1, |t| t.line);
        return err(last, "file ends before MOTION");
    };
    drop(tokens);
    drop(header);
    let width = skeleton.n_channels();
    let (frames, frame_time, mut line_no) = motion_header(&mut lines, motion_line, width, limits)?;
    // Capacity from what the file holds, never from what it claims: it doubles as frames
    // arrive, up to the claimed total and never beyond, so no copy is left over.
    let total = frames * width;
    let mut values: Vec<f64> = Vec::new();
    let mut read_frames = 0;
    while let Some((n, line)) = lines.next_line()? {
        if values.capacity() - values.len() < width && values.len() < total {
            values.reserve_exact(values.len().max(width << 10).min(total - values.len()));
        }
        let mut count = 0;
        for w in words(line) {
            if count == width {
                return err(n, format!("more than {width} values on a frame line"));
            }
            values.push(number(Token { line: n, text: w }, "channel value")?);
            count += 1;
        }
        if count == 0 {
            continue;
        }
        // Errors about the whole table point at its last line with content.
        line_no = n;
        if read_frames == frames {
            return err(n, format!("more frame lines than 'Frames: {frames}'"));
        }
        if count != width {
            return err(n, format!("{count} values on a frame line, expected {width}"));
        }
        read_frames += 1;
    }
    if read_frames != frames {
        return err(line_no, format!("file ends after {read_frames} of {frames} frames"));
    }
    Motion::new(skeleton, frame_time, values).or_else(|e| err(line_no, e.to_string()))
}

/// Parses `Frames: N` and `Frame Time: t`; returns them and the line of the latter.
fn motion_header(
    lines: &mut Lines<impl BufRead>,
    motion_line: usize,
    width: usize,
    limits: &Limits,
) -> Result<(usize, f64, usize)> {
    let mut next_nonempty = |after: usize, what: &str| -> Result<(usize, String)> {
        while let Some((n, line)) = lines.next_line()? {
            let joined = words(line).collect::<Vec<_>>().join(" ");
            if !joined.is_empty() {
                return Ok((n, joined));
            }
        }
        err(after, format!("file ends before '{what}'"))
    };
    let (n, line) = next_nonempty(motion_line, "Frames:")?;
    let count = labelled_value(n, &line, "frames")?;
    let frames = match count.parse::<u64>() {
        Ok(f) if f as u128 > limits.max_frames as u128 => {
            return err(n, format!("Frames: {f} exceeds the limit of {}", limits.max_frames))
        }
        Ok(f) => f as usize,
        Err(_) => return err(n, format!("Frames must be a whole number >= 0, got {}", quote(count))),
    };
    if frames.saturating_mul(width) > limits.max_values {
        return err(n, format!("{frames} frames of {width} channels exceed the limit of {} values", limits.max_values));
    }
    let (t_line, line) = next_nonempty(n, "Frame Time:")?;
    let value = labelled_value(t_line, &line, "frame time")?;
    let frame_time = number(Token { line: t_line, text: value }, "Frame Time")?;
    if !(MIN_FRAME_TIME..=MAX_FRAME_TIME).contains(&frame_time) {
        return err(
            t_line,
            format!("Frame Time must be within {MIN_FRAME_TIME} to {MAX_FRAME_TIME} s, got {}", Short(frame_time)),
        );
    }
    Ok((frames, frame_time, t_line))
}

/// The value after `label:` on a line (label in any case and spacing).
fn labelled_value<'a>(n: usize, line: &'a str, label: &str) -> Result<&'a str> {
    let compact: String = label.split(' ').collect();
    let (head, value) = match line.rsplit_once(':') {
        Some((h, v)) => (h, v.trim()),
        None => return err(n, format!("expected '{label}:' here, found {}", quote(line))),
    };
    let head_compact: String = words(head).collect();
    if !head_compact.eq_ignore_ascii_case(&compact) || value.is_empty() || value.contains(char::is_whitespace) {
        return err(n, format!("expected '{label}: <value>' here, found {}", quote(line)));
    }
    Ok(value)
}

/// What a `{` opened: a joint, or the End Site of a joint.
enum Open {
    Joint(usize),
    EndSite(usize),
}

/// Parses the HIERARCHY section's tokens into a skeleton.
fn hierarchy(tokens: &[Token<'_>], limits: &Limits) -> Result<Skeleton> {
    let mut it = tokens.iter().copied().peekable();
    match it.next() {
        Some(t) if t.text.eq_ignore_ascii_case("HIERARCHY") => {}
        Some(t) => return err(t.line, format!("expected HIERARCHY, found {}", quote(t.text))),
        None => return err(1, "empty file (expected HIERARCHY)"),
    }
    let mut joints: Vec<Joint> = Vec::new();
    let mut names = std::collections::HashSet::new();
    let mut stack: Vec<Open> = Vec::new();
    let mut seen_root = false;
    while let Some(t) = it.next() {
        let kw = t.text.to_ascii_uppercase();
        match kw.as_str() {
            "ROOT" | "JOINT" => {
                if kw == "ROOT" && (seen_root || !stack.is_empty()) {
                    return err(t.line, "a second ROOT (one skeleton per file is supported)");
                }
                if kw == "JOINT" && !matches!(stack.last(), Some(Open::Joint(_))) {
                    return err(t.line, "JOINT outside a joint's braces");
                }
                seen_root = true;
                let name = joint_name(&mut it, t)?;
                if !names.insert(name.clone()) {
                    return err(t.line, format!("joint name {} is used twice", quote(&name)));
                }
                if joints.len() == limits.max_joints {
                    return err(t.line, format!("more than {} joints (the limit)", limits.max_joints));
                }
                if stack.len() >= limits.max_depth {
                    return err(t.line, format!("joints nested deeper than {}", limits.max_depth));
                }
                let parent = match stack.last() {
                    Some(Open::Joint(p)) => Some(*p),
                    _ => None,
                };
                expect_brace(&mut it, t)?;
                joints.push(Joint { name, parent, offset: [0.0; 3], channels: Vec::new(), end_site: None });
                stack.push(Open::Joint(joints.len() - 1));
            }
            "END" => {
                match it.next() {
                    Some(s) if s.text.eq_ignore_ascii_case("SITE") => {}
                    _ => return err(t.line, "expected 'End Site'"),
                }
                let Some(Open::Joint(p)) = stack.last() else {
                    return err(t.line, "End Site outside a joint's braces");
                };
                if joints[*p].end_site.is_some() {
                    return err(t.line, format!("joint {} has two End Sites", quote(&joints[*p].name)));
                }
                let p = *p;
                joints[p].end_site = Some([0.0; 3]);
                expect_brace(&mut it, t)?;
                stack.push(Open::EndSite(p));
            }
            "OFFSET" => {
                let offset = [
                    number_after(&mut it, t, "OFFSET x")?,
                    number_after(&mut it, t, "OFFSET y")?,
                    number_after(&mut it, t, "OFFSET z")?,
                ];
                match stack.last() {
                    Some(Open::Joint(j)) => joints[*j].offset = offset,
                    Some(Open::EndSite(p)) => joints[*p].end_site = Some(offset),
                    None => return err(t.line, "OFFSET outside braces"),
                }
            }
            "CHANNELS" => {
                let Some(Open::Joint(j)) = stack.last() else {
                    return err(t.line, "CHANNELS outside a joint's braces");
                };
                let j = *j;
                if !joints[j].channels.is_empty() {
                    return err(t.line, format!("joint {} has two CHANNELS lines", quote(&joints[j].name)));
                }
                let count = match it.next() {
                    Some(c) => c.text.parse::<usize>().ok().filter(|&c| c <= 6).ok_or_else(|| Error::Parse {
                        line: c.line,
                        message: format!("CHANNELS count must be 0 to 6, got {}", quote(c.text)),
                    })?,
                    None => return err(t.line, "CHANNELS without a count"),
                };
                for _ in 0..count {
                    let Some(c) = it.next() else { return err(t.line, "file ends inside CHANNELS") };
                    let channel = Channel::parse_bvh(c.text).ok_or_else(|| Error::Parse {
                        line: c.line,
                        message: format!("unknown channel {}", quote(c.text)),
                    })?;
                    if joints[j].channels.contains(&channel) {
                        return err(c.line, format!("channel {} appears twice", quote(c.text)));
                    }
                    joints[j].channels.push(channel);
                }
            }
            "}" => {
                if stack.pop().is_none() {
                    return err(t.line, "'}' without a matching '{'");
                }
            }
            "{" => return err(t.line, "'{' without a joint or End Site before it"),
            _ => return err(t.line, format!("unexpected {} in the hierarchy", quote(t.text))),
        }
    }
    let last = tokens.last().map_or(1, |t| t.line);
    if !stack.is_empty() {
        return err(last, format!("{} unclosed '{{' before MOTION", stack.len()));
    }
    if joints.is_empty() {
        return err(last, "no ROOT joint");
    }
    Ok(Skeleton { joints })
}

/// A joint's name: the tokens after ROOT/JOINT on its line, up to an optional `{`.
fn joint_name<'a, I: Iterator<Item = Token<'a>>>(it: &mut std::iter::Peekable<I>, kw: Token<'a>) -> Result<String> {
    let mut parts = Vec::new();
    while let Some(t) = it.peek() {
        if t.line != kw.line || t.text == "{" {
            break;
        }
        parts.push(t.text);
        it.next();
    }
    if parts.is_empty() {
        return err(kw.line, format!("{} without a name", kw.text));
    }
    let name = parts.join(" ");
    match joint_name_problem(&name) {
        Some(problem) => err(kw.line, problem),
        None => Ok(name),
    }
}

fn expect_brace<'a>(it: &mut impl Iterator<Item = Token<'a>>, after: Token<'a>) -> Result<()> {
    match it.next() {
        Some(t) if t.text == "{" => Ok(()),
        Some(t) => err(t.line, format!("expected '{{', found {}", quote(t.text))),
        None => err(after.line, "file ends before '{'"),
    }
}

fn number_after<'a>(it: &mut impl Iterator<Item = Token<'a>>, after: Token<'a>, what: &str) -> Result<f64> {
    match it.next() {
        Some(t) => number(t, what),
        None => err(after.line, format!("file ends before {what}")),
    }
}
