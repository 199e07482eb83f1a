//! Fuzzes the BVH reader with arbitrary bytes. Properties:
//! - `read` never panics, hangs or exhausts memory (libFuzzer's -timeout / -rss_limit_mb);
//! - a refusal is an `Error::Parse` naming a line of the input (1-based, at most the
//!   number of lines an editor shows) with a one-line message, displayed `line N: message`;
//! - an accepted file survives write-then-read with the same skeleton, frame time and
//!   values (bit for bit), but for the zero rotations the writer adds to a joint with
//!   fewer than three;
//! - reading under tighter `Limits` either refuses or gives the same motion;
//! - reading streamed, through a one-byte buffer, gives what reading the bytes gives;
//! - the analysis of an accepted motion refuses a clip of fewer than `MIN_FRAMES` frames
//!   (zero frames, zero channels: the seeds in `seeds/bvh_read`) with one line, and
//!   never panics.
#![no_main]

use common::{assert_line_error, TIGHT};
use cpgmotion_core::mocap::bvh::{self, read::read_with};
use cpgmotion_core::mocap::{Channel, Limits, Motion};
use cpgmotion_core::signals::inspect::{analyse_motion, MIN_FRAMES};
use cpgmotion_core::Error;
use libfuzzer_sys::fuzz_target;

mod common;

fn check_error(data: &[u8], e: &Error) {
    let Error::Parse { line, message } = e else { panic!("not an Error::Parse: {e:?}") };
    assert_line_error(data, *line, message);
    assert_eq!(e.to_string(), format!("line {line}: {message}"));
}

/// `again` (written then read) is `m` with the writer's padding: every joint the same
/// but for the rotations it appends to a non-root joint with fewer than three, whose
/// values are 0; every other value the same bits.
fn check_round_trip(m: &Motion, again: &Motion) {
    assert_eq!(again.frame_time.to_bits(), m.frame_time.to_bits(), "frame time changed");
    assert_eq!(again.frames(), m.frames(), "frame count changed");
    let (before, after) = (&m.skeleton.joints, &again.skeleton.joints);
    assert_eq!(before.len(), after.len(), "joint count changed");
    let (mut i, mut k) = (0, 0);
    let mut pairs = Vec::new(); // (index in m's frame, index in again's frame or None if padded)
    for (a, b) in before.iter().zip(after) {
        assert_eq!((&a.name, a.parent, a.end_site), (&b.name, b.parent, b.end_site), "joint changed");
        assert_eq!(a.offset.map(f64::to_bits), b.offset.map(f64::to_bits), "offset of {} changed", a.name);
        let n = a.channels.len();
        assert_eq!(&b.channels[..n], &a.channels[..], "channels of {} changed", a.name);
        let added = &b.channels[n..];
        assert!(added.is_empty() || a.parent.is_some(), "channels added to the root");
        assert!(added.iter().all(|c| matches!(c, Channel::Rotation(_))), "non-rotation added to {}", a.name);
        pairs.extend((0..n).map(|c| (Some(i + c), k + c)));
        pairs.extend((n..b.channels.len()).map(|c| (None, k + c)));
        i += n;
        k += b.channels.len();
    }
    for f in 0..m.frames() {
        let (x, y) = (m.frame(f), again.frame(f));
        for &(from, to) in &pairs {
            let want = from.map_or(0.0, |c| x[c]);
            assert_eq!(y[to].to_bits(), want.to_bits(), "frame {f}, value {to}: {want} -> {}", y[to]);
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let first = bvh::read(data);
    match &first {
        Err(e) => check_error(data, e),
        Ok(m) => {
            let text = bvh::write(m);
            let again =
                bvh::read(text.as_bytes()).unwrap_or_else(|e| panic!("written file does not read back: {e}\n{text}"));
            check_round_trip(m, &again);
            match analyse_motion(m) {
                Ok(_) => assert!(m.frames() >= MIN_FRAMES, "{} frames analysed", m.frames()),
                Err(e) => {
                    let message = e.to_string();
                    assert!(m.frames() < MIN_FRAMES, "analysis refused {} frames: {message}", m.frames());
                    assert!(!message.contains('\n'), "not one line: {message:?}");
                }
            }
        }
    }
    let streamed = bvh::read_from(std::io::BufReader::with_capacity(1, data), &Limits::default());
    assert_eq!(streamed, first, "streamed reading differs");
    match (read_with(data, &TIGHT), &first) {
        (Err(e), _) => check_error(data, &e),
        (Ok(tight), Ok(m)) => assert_eq!(&tight, m, "tight limits read differently"),
        (Ok(_), Err(e)) => panic!("accepted under tight limits, refused under default ones: {e}"),
    }
});
