//! Fuzzes the BVH reader with arbitrary bytes. Properties:
//! - `read` never panics, hangs or exhausts memory (libFuzzer's -timeout / -rss_limit_mb);
//! - a refusal is an `Error::Parse` naming a line of the input (1-based, at most the
//!   number of lines an editor shows) with a one-line message, displayed `line N: message`;
//! - an accepted file survives write-then-read with the same skeleton, frame time and
//!   values (bit for bit);
//! - reading under tighter `Limits` either refuses or gives the same motion.
//!
//! Set `BVH_FUZZ_ALLOW_EOF_LINE=1` to tolerate the reader naming the line *after* a final
//! line terminator at end of file (a known reader bug, so that a run can look past it).
#![no_main]

use cpgmotion_core::mocap::bvh::{self, read::read_with, Limits};
use cpgmotion_core::Error;
use libfuzzer_sys::fuzz_target;
use std::sync::LazyLock;

static ALLOW_EOF_LINE: LazyLock<bool> = LazyLock::new(|| std::env::var_os("BVH_FUZZ_ALLOW_EOF_LINE").is_some_and(|v| v == "1"));

const TIGHT: Limits = Limits { max_depth: 4, max_joints: 8, max_frames: 16, max_values: 64 };

/// Lines as an editor counts them (a final terminator does not start a line); at least 1.
fn line_count(data: &[u8]) -> usize {
    let newlines = data.iter().filter(|&&b| b == b'\n').count();
    (newlines + usize::from(data.last().is_some_and(|&b| b != b'\n'))).max(1)
}

fn check_error(data: &[u8], e: &Error) {
    let Error::Parse { line, message } = e else { panic!("not an Error::Parse: {e:?}") };
    let mut last = line_count(data);
    if *ALLOW_EOF_LINE && data.last() == Some(&b'\n') {
        last += 1;
    }
    assert!((1..=last).contains(line), "line {line} outside 1..={last}: {message}");
    assert!(!message.is_empty() && !message.contains(['\n', '\r']), "not one line: {message:?}");
    assert_eq!(e.to_string(), format!("line {line}: {message}"));
}

fuzz_target!(|data: &[u8]| {
    let first = bvh::read(data);
    match &first {
        Err(e) => check_error(data, e),
        Ok(m) => {
            let text = bvh::write(m);
            let again = bvh::read(text.as_bytes()).unwrap_or_else(|e| panic!("written file does not read back: {e}\n{text}"));
            assert_eq!(again.skeleton, m.skeleton, "skeleton changed by write-then-read");
            assert_eq!(again.frame_time.to_bits(), m.frame_time.to_bits(), "frame time changed");
            assert_eq!(again.values.len(), m.values.len(), "value count changed");
            for (i, (a, b)) in m.values.iter().zip(&again.values).enumerate() {
                assert_eq!(a.to_bits(), b.to_bits(), "value {i} changed: {a} -> {b}");
            }
        }
    }
    match (read_with(data, &TIGHT), &first) {
        (Err(e), _) => check_error(data, &e),
        (Ok(tight), Ok(m)) => assert_eq!(&tight, m, "tight limits read differently"),
        (Ok(_), Err(e)) => panic!("accepted under tight limits, refused under default ones: {e}"),
    }
});
