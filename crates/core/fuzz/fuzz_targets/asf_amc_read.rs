//! Fuzzes the ASF/AMC reader with arbitrary bytes: the input up to its first 0xFF byte is
//! the ASF file, the rest the AMC (no 0xFF: an empty AMC). Seed it with a real pair, the
//! AMC cut to a few frames, joined by one 0xFF byte. Properties:
//! - `asf_amc::read` never panics, hangs or exhausts memory;
//! - a refusal is an `Error::Parse` tagged `asf:` or `amc:`, naming a line of that file
//!   (1-based, at most its number of lines), on one line;
//! - an accepted motion writes to BVH that reads back with the same joints and frames;
//! - reading under tighter `Limits` either refuses or gives the same motion.
#![no_main]

use common::{assert_line_error, TIGHT};
use cpgmotion_core::mocap::asf_amc::{self, read_with, CMU_FRAME_TIME};
use cpgmotion_core::mocap::bvh;
use cpgmotion_core::Error;
use libfuzzer_sys::fuzz_target;

mod common;

fn check_error(asf: &[u8], amc: &[u8], e: &Error) {
    let Error::Parse { line, message } = e else { panic!("not an Error::Parse: {e:?}") };
    let file = if message.starts_with("asf: ") {
        asf
    } else if message.starts_with("amc: ") {
        amc
    } else {
        panic!("message names neither file: {message:?}")
    };
    assert_line_error(file, *line, message);
}

fuzz_target!(|data: &[u8]| {
    let (asf, amc) = match data.iter().position(|&b| b == 0xFF) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &data[data.len()..]),
    };
    let first = asf_amc::read(asf, amc);
    match &first {
        Err(e) => check_error(asf, amc, e),
        Ok(m) => {
            let again = bvh::read(bvh::write(m).as_bytes()).unwrap_or_else(|e| panic!("its BVH does not read: {e}"));
            let names = |m: &cpgmotion_core::mocap::Motion| {
                m.skeleton.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>()
            };
            assert_eq!(names(&again), names(m), "joints changed by the BVH round trip");
            assert_eq!(again.frames(), m.frames(), "frame count changed by the BVH round trip");
        }
    }
    match (read_with(asf, amc, CMU_FRAME_TIME, &TIGHT), &first) {
        (Err(e), _) => check_error(asf, amc, &e),
        (Ok(tight), Ok(m)) => assert_eq!(&tight, m, "tight limits read differently"),
        (Ok(_), Err(e)) => panic!("accepted under tight limits, refused under default ones: {e}"),
    }
});
