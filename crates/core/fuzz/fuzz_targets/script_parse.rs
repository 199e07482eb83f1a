//! Fuzzes the control-script parser (TOML, docs/control-script.md) with arbitrary text.
//! Properties:
//! - `Script::parse` never panics, hangs or exhausts memory;
//! - a refusal is an `Error::Parse` naming a line of the text (1-based, at most its number
//!   of lines), on one line;
//! - an accepted script's events are in time order, at finite times >= 0, each on a line
//!   of the text, and each passes its own check.
#![no_main]

use cpgmotion_core::cpg::{NetworkParams, DEFAULT_STIFFNESS};
use cpgmotion_core::player::script::Script;
use cpgmotion_core::Error;
use libfuzzer_sys::fuzz_target;

mod common;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let last = common::line_count(data);
    // The humanoid's names: the parser checks them against a model's network.
    let network = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    match Script::parse(text, &network) {
        Err(Error::Parse { line, message }) => common::assert_line_error(data, line, &message),
        Err(e) => panic!("not an Error::Parse: {e:?}"),
        Ok(script) => {
            for pair in script.events.windows(2) {
                assert!(pair[0].time <= pair[1].time, "events out of order");
            }
            for e in &script.events {
                assert!(e.time.is_finite() && e.time >= 0.0, "event time {}", e.time);
                assert!((1..=last).contains(&e.line), "event line {} outside 1..={last}", e.line);
                e.action.check(&network).unwrap_or_else(|err| panic!("accepted event fails its check: {err}"));
            }
        }
    }
});
