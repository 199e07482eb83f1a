//! What every fuzz target checks alike (each uses part of it).
#![allow(dead_code)]

use cpgmotion_core::mocap::Limits;

/// Limits small enough that fuzzed inputs reach them.
pub const TIGHT: Limits = Limits { max_depth: 4, max_joints: 8, max_frames: 16, max_values: 64 };

/// Lines as an editor counts them (a final terminator does not start a line); at least 1.
pub fn line_count(input: &[u8]) -> usize {
    let newlines = input.iter().filter(|&&b| b == b'\n').count();
    (newlines + usize::from(input.last().is_some_and(|&b| b != b'\n'))).max(1)
}

/// A refusal of `input` names one of its lines and says what is wrong on one line.
pub fn assert_line_error(input: &[u8], line: usize, message: &str) {
    let last = line_count(input);
    assert!((1..=last).contains(&line), "line {line} outside 1..={last}: {message}");
    assert!(!message.is_empty() && !message.contains(['\n', '\r']), "not one line: {message:?}");
}
