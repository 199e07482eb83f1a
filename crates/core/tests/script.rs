//! The player's control script: the example file, every error with its line and
//! message, the limits, and the rules shared with programmatic controls.

use cpgmotion_core::cpg::{Controller, NetworkParams, DEFAULT_DT, DEFAULT_STIFFNESS, HUMANOID_CONTROLLERS};
use cpgmotion_core::error::Error;
use cpgmotion_core::player::controls::{
    check_blend, check_controller, check_noise, check_push, check_ramp, check_speed, check_time, check_tonic,
    groups_of, parse_target, Action, Event, Group, Noise, Target, TargetKind, GROUPS,
};
use cpgmotion_core::player::script::{Script, MAX_EVENTS, MAX_SCRIPT_BYTES};

// ---------------------------------------------------------------------------------------
// Helpers

/// The humanoid network, whose controller and group names the scripts here use.
fn humanoid() -> NetworkParams {
    NetworkParams::humanoid(DEFAULT_STIFFNESS)
}

/// `text` parsed for a model of the humanoid network.
fn parse(text: &str) -> cpgmotion_core::Result<Script> {
    Script::parse(text, &humanoid())
}

/// The parse error of `text`: (line, message). Panics if it parses or fails otherwise.
fn parse_error(text: &str) -> (usize, String) {
    match parse(text) {
        Err(Error::Parse { line, message }) => (line, message),
        other => panic!("expected a parse error for\n{text}\ngot {other:?}"),
    }
}

/// Asserts that each (script, line, text) fails on `line` with a one-line message
/// containing `text`.
fn assert_errors(cases: &[(&str, usize, &str)]) {
    for &(script, line, expected) in cases {
        let (got_line, message) = parse_error(script);
        assert!(message.contains(expected), "script\n{script}\nmessage {message:?} lacks {expected:?}");
        assert_eq!(got_line, line, "script\n{script}\nmessage {message:?}: wrong line");
        assert!(!message.contains('\n'), "message is not one line: {message:?}");
    }
}

/// The single action of a one-event script.
fn action(text: &str) -> Action {
    action_for(text, &humanoid())
}

/// The single action of a one-event script for a model of `network`.
fn action_for(text: &str, network: &NetworkParams) -> Action {
    let script = Script::parse(text, network).unwrap_or_else(|e| panic!("{text}: {e}"));
    assert_eq!(script.events.len(), 1);
    script.events[0].action.clone()
}

fn example_text() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/control-script-example.toml");
    std::fs::read_to_string(path).expect("docs/control-script-example.toml")
}

// ---------------------------------------------------------------------------------------
// The example and the accepted forms

#[test]
fn example_file_parses_to_the_expected_events() {
    let text = example_text();
    let script = parse(&text).unwrap_or_else(|e| panic!("docs/control-script-example.toml:{e}"));
    // Each event's line is that of its [[event]] header in the file.
    let header_lines: Vec<usize> =
        text.lines().enumerate().filter(|(_, l)| l.trim() == "[[event]]").map(|(i, _)| i + 1).collect();
    let actions = [
        (2.0, Action::Speed { factor: 1.5, ramp: 1.0 }),
        (4.0, Action::Tonic { target: Target::Group(Group::Hips), c1: 1.2, c2: 0.8, ramp: 0.5 }),
        (5.0, Action::Tonic { target: Target::Controller("knee_l".into()), c1: 1.1, c2: 1.1, ramp: 0.0 }),
        (6.0, Action::Push { controller: "hip_l".into(), theta: 0.5, dtheta: 0.0 }),
        (6.0, Action::Push { controller: "hip_r".into(), theta: 0.0, dtheta: -0.5 }),
        (8.0, Action::Blend { weight: 1.0, time_constant: 0.5 }),
        (10.0, Action::Noise(Noise::Calibrated)),
        (14.0, Action::Noise(Noise::Scale(0.2))),
        (16.0, Action::Speed { factor: 1.0, ramp: 0.0 }),
    ];
    assert_eq!(header_lines.len(), actions.len());
    let expected: Vec<Event> =
        actions.into_iter().zip(header_lines).map(|((time, action), line)| Event { time, action, line }).collect();
    assert_eq!(script.events, expected);
}

#[test]
fn example_file_is_the_one_in_the_documentation() {
    // docs/control-script.md shows the example file verbatim.
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/control-script.md"))
        .expect("docs/control-script.md");
    assert!(doc.contains(example_text().trim_end()), "docs/control-script.md does not show the example file verbatim");
}

#[test]
fn empty_scripts_are_valid() {
    for text in ["", "\n\n", "# nothing yet\n", "version = 1\n", "event = []\n", "version = 1\nevent = []\n"] {
        assert_eq!(parse(text), Ok(Script { events: vec![] }), "{text:?}");
    }
}

#[test]
fn round_numbers_may_be_integers() {
    let script = parse(
        "[[event]]\ntime = 2\nspeed = 2\nramp = 1\n\
         [[event]]\ntime = 3\ntonic = { controller = \"pelvis\", c1 = 2, c2 = 1 }\n\
         [[event]]\ntime = 0x4\npush = { controller = \"knee_r\", theta = -1 }\n\
         [[event]]\ntime = 5\nblend = { weight = 1, time_constant = 2 }\n\
         [[event]]\ntime = 6\nnoise = 1\n\
         [[event]]\ntime = 7\nnoise = 0\n",
    )
    .unwrap();
    let got: Vec<(f64, Action)> = script.events.into_iter().map(|e| (e.time, e.action)).collect();
    assert_eq!(
        got,
        vec![
            (2.0, Action::Speed { factor: 2.0, ramp: 1.0 }),
            (3.0, Action::Tonic { target: Target::Controller("pelvis".into()), c1: 2.0, c2: 1.0, ramp: 0.0 }),
            (4.0, Action::Push { controller: "knee_r".into(), theta: -1.0, dtheta: 0.0 }),
            (5.0, Action::Blend { weight: 1.0, time_constant: 2.0 }),
            (6.0, Action::Noise(Noise::Scale(1.0))),
            // 0 turns the noise off: one representation for "off".
            (7.0, Action::Noise(Noise::Off)),
        ]
    );
}

#[test]
fn events_at_equal_times_keep_their_order() {
    let script = parse(
        "[[event]]\ntime = 1\nspeed = 2\n\
         [[event]]\ntime = 1.0\nspeed = 0.5\n\
         [[event]]\ntime = 1\nnoise = 0.1\n\
         [[event]]\ntime = 1\nspeed = 1.5\n",
    )
    .unwrap();
    let order: Vec<(f64, usize)> = script.events.iter().map(|e| (e.time, e.line)).collect();
    assert_eq!(order, vec![(1.0, 1), (1.0, 4), (1.0, 7), (1.0, 10)]);
    let speeds: Vec<f64> = script
        .events
        .iter()
        .filter_map(|e| match e.action {
            Action::Speed { factor, .. } => Some(factor),
            _ => None,
        })
        .collect();
    assert_eq!(speeds, vec![2.0, 0.5, 1.5]);
}

#[test]
fn other_toml_spellings_of_the_same_events() {
    // Dotted keys, a sub-table per action, an inline array of events, CRLF line ends.
    let dotted = "[[event]]\ntime = 4\ntonic.group = \"hips\"\ntonic.c1 = 1.2\ntonic.c2 = 0.8\nramp = 0.5\n";
    let sub_table = "[[event]]\ntime = 4\nramp = 0.5\n[event.tonic]\ngroup = \"hips\"\nc1 = 1.2\nc2 = 0.8\n";
    let expected = Action::Tonic { target: Target::Group(Group::Hips), c1: 1.2, c2: 0.8, ramp: 0.5 };
    assert_eq!(action(dotted), expected);
    assert_eq!(action(sub_table), expected);

    let inline = parse("event = [\n  { time = 1, speed = 2 },\n  { time = 2, noise = \"calibrated\" },\n]\n").unwrap();
    let lines: Vec<usize> = inline.events.iter().map(|e| e.line).collect();
    assert_eq!(lines, vec![2, 3]);

    let (line, message) = parse_error("# crlf\r\n[[event]]\r\ntime = 1\r\nspeed = 9\r\n");
    assert_eq!(line, 4, "{message}");
}

// ---------------------------------------------------------------------------------------
// Errors, each with its line

#[test]
fn toml_syntax_errors_name_their_line() {
    assert_errors(&[
        ("[[event]]\ntime = 1\nspeed = \n", 3, "invalid TOML"),
        ("[[event]]\ntime = 1\ntime = 2\nspeed = 1\n", 3, "duplicate key"),
        ("# a\n# b\n[[event]\ntime = 1\n", 3, "invalid TOML"),
        ("[[event]]\ntime = 1\nnoise = \"calibrated\n", 3, "invalid TOML"),
        // Unclosed at the end of the file: the last line, not the one after the final
        // line end (found by the script_parse fuzz target).
        ("[[event]]\ntime = 1\nblend = { weight = \"\"\" 0.5 }\n", 3, "unclosed inline table"),
        ("[[event]]\ntime = 1\nblend = { weight = \"\"\" 0.5 }", 3, "unclosed inline table"),
    ]);
}

#[test]
fn unknown_keys_at_any_level_are_named_with_the_allowed_ones() {
    assert_errors(&[
        ("[[event]]\ntime = 1\nsped = 1\n", 3, "unknown key `sped` in event (allowed: `time`, `speed`, `tonic`"),
        (
            "title = \"walk\"\n[[event]]\ntime = 1\nspeed = 1\n",
            1,
            "unknown key `title` at the top level (allowed: `version`, `event`)",
        ),
        ("[[event]]\ntime = 1\nspeed = 1\n\n[events]\n", 5, "unknown key `events` at the top level"),
        (
            "[[event]]\ntime = 4\ntonic = { grup = \"hips\", c1 = 1, c2 = 1 }\n",
            3,
            "unknown key `grup` in `tonic` (allowed: `group`, `controller`, `c1`, `c2`)",
        ),
        ("[[event]]\ntime = 4\n[event.tonic]\ngroup = \"hips\"\nc1 = 1\nc3 = 1\n", 6, "unknown key `c3` in `tonic`"),
        (
            "[[event]]\ntime = 6\npush = { controller = \"hip_l\", phi = 1 }\n",
            3,
            "unknown key `phi` in `push` (allowed: `controller`, `theta`, `dtheta`)",
        ),
        (
            "[[event]]\ntime = 8\nblend = { weight = 1, tau = 1 }\n",
            3,
            "unknown key `tau` in `blend` (allowed: `weight`, `time_constant`)",
        ),
    ]);
}

#[test]
fn missing_time_and_missing_or_double_actions() {
    assert_errors(&[
        ("[[event]]\ntime = 1\nspeed = 1\n\n[[event]]\nspeed = 2\n", 5, "event has no `time`"),
        (
            "[[event]]\ntime = 1\nspeed = 1\n[[event]]\ntime = 2\n",
            4,
            "event at 2 s has no action (one of `speed`, `tonic`, `push`, `blend`, `noise`, `heading`, `turn_rate`, `path`)",
        ),
        ("[[event]]\ntime = 2\nramp = 1\n", 1, "has no action"),
        ("[[event]]\ntime = 1\nspeed = 1\nnoise = 0.5\n", 4, "event has two actions, `speed` and `noise`"),
        ("[[event]]\nnoise = 0.5\ntime = 1\nspeed = 1\n", 4, "event has two actions, `noise` and `speed`"),
    ]);
}

#[test]
fn ramp_only_on_speed_and_tonic() {
    assert_errors(&[
        (
            "[[event]]\ntime = 6\npush = { controller = \"hip_l\", theta = 1 }\nramp = 1\n",
            4,
            "`ramp` is not allowed on `push` (only on `speed` and `tonic`)",
        ),
        (
            "[[event]]\ntime = 6\nramp = 1\nblend = { weight = 1, time_constant = 1 }\n",
            3,
            "`ramp` is not allowed on `blend`",
        ),
        ("[[event]]\ntime = 6\nnoise = 0.1\nramp = 0\n", 4, "`ramp` is not allowed on `noise`"),
        ("[[event]]\ntime = 6\nspeed = 2\nramp = -1\n", 4, "invalid ramp: -1 (must be a finite duration >= 0 s"),
    ]);
}

#[test]
fn nan_and_infinite_numbers_are_refused() {
    assert_errors(&[
        ("[[event]]\ntime = 1\nspeed = nan\n", 3, "invalid speed: NaN (must be a factor from 0.5 to 2"),
        ("[[event]]\ntime = inf\nspeed = 1\n", 2, "invalid time: inf (must be finite and >= 0 s"),
        ("[[event]]\ntime = 1\nspeed = 1\nramp = +inf\n", 4, "invalid ramp: inf"),
        ("[[event]]\ntime = 1\ntonic = { group = \"all\", c1 = -inf, c2 = 1 }\n", 3, "invalid tonic c1: -inf"),
        ("[[event]]\ntime = 1\ntonic = { group = \"all\", c1 = 1,\n  c2 = nan }\n", 4, "invalid tonic c2: NaN"),
        ("[[event]]\ntime = 1\npush = { controller = \"pelvis\", theta = inf }\n", 3, "invalid push theta: inf"),
        ("[[event]]\ntime = 1\npush = { controller = \"pelvis\", dtheta = -nan }\n", 3, "invalid push dtheta: NaN"),
        ("[[event]]\ntime = 1\nblend = { weight = nan, time_constant = 1 }\n", 3, "invalid blend weight: NaN"),
        ("[[event]]\ntime = 1\nblend = { weight = 1, time_constant = inf }\n", 3, "invalid blend time_constant: inf"),
        ("[[event]]\ntime = 1\nnoise = nan\n", 3, "invalid noise: NaN"),
    ]);
}

#[test]
fn out_of_range_values_name_the_value_and_the_range() {
    assert_errors(&[
        ("[[event]]\ntime = 1\nspeed = 0\n", 3, "invalid speed: 0 (must be a factor from 0.5 to 2"),
        ("[[event]]\ntime = 1\nspeed = -1.5\n", 3, "invalid speed: -1.5 (must be a factor from 0.5 to 2"),
        ("[[event]]\ntime = 1\nspeed = 2.5\n", 3, "invalid speed: 2.5 (must be a factor from 0.5 to 2"),
        ("[[event]]\ntime = 1\nspeed = 0.2\n", 3, "invalid speed: 0.2"),
        (
            "[[event]]\ntime = 1\ntonic = { group = \"knees\", c1 = 0, c2 = 1 }\n",
            3,
            "invalid tonic c1: 0 (must be > 0 and <= 10)",
        ),
        (
            "[[event]]\ntime = 1\ntonic = { group = \"knees\", c1 = 1, c2 = 10.5 }\n",
            3,
            "invalid tonic c2: 10.5 (must be > 0 and <= 10)",
        ),
        (
            "[[event]]\ntime = 1\npush = { controller = \"hip_l\", theta = 5.5 }\n",
            3,
            "invalid push theta: 5.5 (must be finite, from -5 to 5)",
        ),
        ("[[event]]\ntime = 1\npush = { controller = \"hip_l\", dtheta = -6 }\n", 3, "invalid push dtheta: -6"),
        (
            "[[event]]\ntime = 1\npush = { controller = \"hip_l\", theta = 0, dtheta = 0.0 }\n",
            3,
            "at least one must be non-zero",
        ),
        ("[[event]]\ntime = 1\n\npush = { controller = \"hip_l\" }\n", 4, "at least one must be non-zero"),
        (
            "[[event]]\ntime = 1\nblend = { weight = 1.5, time_constant = 1 }\n",
            3,
            "invalid blend weight: 1.5 (must be from 0 (the first model) to 1 (the second))",
        ),
        ("[[event]]\ntime = 1\nblend = { weight = -0.1, time_constant = 1 }\n", 3, "invalid blend weight: -0.1"),
        (
            "[[event]]\ntime = 1\nblend = { weight = 1, time_constant = 0 }\n",
            3,
            "invalid blend time_constant: 0 (must be > 0 and <= 60 s)",
        ),
        ("[[event]]\ntime = 1\nblend = { weight = 1, time_constant = 61 }\n", 3, "invalid blend time_constant: 61"),
        (
            "[[event]]\ntime = 1\nnoise = 1.5\n",
            3,
            "invalid noise: 1.5 (must be \"calibrated\" or a number from 0 (off) to 1)",
        ),
        ("[[event]]\ntime = 1\nnoise = -0.1\n", 3, "invalid noise: -0.1"),
        (
            "[[event]]\ntime = 1\nnoise = \"loud\"\n",
            3,
            "`noise` must be \"calibrated\" or a number from 0 (off) to 1, not `loud`",
        ),
    ]);
}

#[test]
fn wrong_types_are_named() {
    assert_errors(&[
        ("[[event]]\ntime = 1\nspeed = \"fast\"\n", 3, "`speed` must be a number, not a string"),
        ("[[event]]\ntime = \"1 s\"\nspeed = 1\n", 2, "`time` must be a number, not a string"),
        (
            "[[event]]\ntime = 1\ntonic = 1.2\n",
            3,
            "`tonic` must be a table like { group = \"hips\", c1 = 1.2, c2 = 0.8 }, not a float",
        ),
        (
            "[[event]]\ntime = 1\ntonic = { group = 2, c1 = 1, c2 = 1 }\n",
            3,
            "`tonic.group` must be a string, not an integer",
        ),
        ("[[event]]\ntime = 1\nnoise = true\n", 3, "not a boolean"),
        ("[event]\ntime = 1\nspeed = 1\n", 1, "`event` must be an array of tables (write [[event]]), not a table"),
        ("\nevent = [1]\n", 2, "each event must be a table, not an integer"),
    ]);
}

#[test]
fn incomplete_actions_say_what_is_missing() {
    assert_errors(&[
        (
            "[[event]]\ntime = 1\ntonic = { c1 = 1, c2 = 1 }\n",
            3,
            "`tonic` needs a `group` (hips, knees, arms, pelvis, all) or a `controller` (hip_l, hip_r",
        ),
        ("[[event]]\ntime = 1\ntonic = { group = \"hips\", c1 = 1 }\n", 3, "`tonic` needs `c2`"),
        ("[[event]]\ntime = 1\ntonic = { group = \"hips\", c2 = 1 }\n", 3, "`tonic` needs `c1`"),
        (
            "[[event]]\ntime = 1\ntonic = { group = \"hips\", controller = \"hip_l\", c1 = 1, c2 = 1 }\n",
            3,
            "`tonic` has both `group` and `controller`",
        ),
        (
            "[[event]]\ntime = 1\npush = { theta = 1 }\n",
            3,
            "`push` needs a `controller` (hip_l, hip_r, knee_l, knee_r, pelvis, shoulder_l, shoulder_r)",
        ),
        ("[[event]]\ntime = 1\nblend = { time_constant = 1 }\n", 3, "`blend` needs `weight`"),
        ("[[event]]\ntime = 1\nblend = { weight = 1 }\n", 3, "`blend` needs `time_constant`"),
    ]);
}

#[test]
fn unknown_controllers_and_groups_list_the_valid_ones() {
    let all = HUMANOID_CONTROLLERS.join(", ");
    assert_eq!(all, "hip_l, hip_r, knee_l, knee_r, pelvis, shoulder_l, shoulder_r");
    let controllers = format!("(controllers: {all})");
    assert_errors(&[
        ("[[event]]\ntime = 1\ntonic = { controller = \"knee\", c1 = 1, c2 = 1 }\n", 3, "unknown controller `knee`"),
        ("[[event]]\ntime = 1\ntonic = { controller = \"knee\", c1 = 1, c2 = 1 }\n", 3, &controllers),
        ("[[event]]\ntime = 1\npush = { controller = \"Hip_L\", theta = 1 }\n", 3, "unknown controller `Hip_L`"),
        (
            "[[event]]\ntime = 1\ntonic = { group = \"hip\", c1 = 1, c2 = 1 }\n",
            3,
            "unknown group `hip` (groups: hips, knees, arms, pelvis, all)",
        ),
    ]);
}

#[test]
fn times_must_be_in_order_and_not_negative() {
    assert_errors(&[
        (
            "[[event]]\ntime = 4\nspeed = 1\n[[event]]\ntime = 3\nspeed = 2\n",
            4,
            "event at 3 s comes before the previous event at 4 s",
        ),
        (
            "[[event]]\ntime = 1\nspeed = 1\n[[event]]\ntime = 0.5\nspeed = 2\n",
            4,
            "event at 0.5 s comes before the previous event at 1 s",
        ),
        (
            "[[event]]\ntime = -1\nspeed = 1\n",
            2,
            "invalid time: -1 (must be finite and >= 0 s from the start of the take)",
        ),
    ]);
}

#[test]
fn versions_other_than_1_are_refused_before_anything_else() {
    assert_errors(&[
        ("version = 2\n[[event]]\ntime = 1\nspeed = 1\n", 1, "unsupported version 2 (this cpgmotion reads version 1)"),
        // The version is checked first even when it comes after a bad event.
        ("event = [{ time = -1, speed = 1 }]\nversion = 3\n", 2, "unsupported version 3"),
        ("version = \"1\"\n", 1, "`version` must be the integer 1, not a string"),
        ("version = 1.0\n", 1, "`version` must be the integer 1, not a float"),
    ]);
}

#[test]
fn size_limits() {
    // More than 1 MiB is refused before parsing (here with a comment, valid TOML).
    let big = format!("#{}\n", "x".repeat(MAX_SCRIPT_BYTES));
    let (line, message) = parse_error(&big);
    assert_eq!(line, 1);
    assert!(message.contains(&format!("more than the limit of {MAX_SCRIPT_BYTES}")), "{message}");
    // Exactly at the limit is read.
    let at_limit = format!("#{}\n", "x".repeat(MAX_SCRIPT_BYTES - 2));
    assert_eq!(at_limit.len(), MAX_SCRIPT_BYTES);
    assert_eq!(parse(&at_limit), Ok(Script::default()));

    // More than MAX_EVENTS events are refused before any is validated; empty inline
    // tables fit under the byte limit.
    let many = format!("event = [\n{}]\n", "{},\n".repeat(MAX_EVENTS + 1));
    let (line, message) = parse_error(&many);
    assert!(message.contains(&format!("more than {MAX_EVENTS} events")), "{message}");
    assert_eq!(line, MAX_EVENTS + 2, "the line of the first event over the limit");

    // As many valid events as fit in the byte limit parse, each with its line (looked
    // up by binary search: a linear count per event would take minutes here).
    let n = 40_000;
    let mut text = String::from("event = [\n");
    for i in 0..n {
        text.push_str(&format!("{{time={},speed=1}},\n", i / 100));
    }
    text.push_str("]\n");
    assert!(text.len() <= MAX_SCRIPT_BYTES);
    let start = std::time::Instant::now();
    let script = parse(&text).unwrap();
    assert_eq!(script.events.len(), n);
    assert_eq!(script.events.last().unwrap().line, n + 1);
    assert!(start.elapsed().as_secs_f64() < 5.0, "{:?} for {n} events", start.elapsed());
}

#[test]
fn error_display_has_the_line() {
    let e = parse("[[event]]\ntime = 1\nspeed = 0\n").unwrap_err();
    assert_eq!(e.to_string(), "line 3: invalid speed: 0 (must be a factor from 0.5 to 2; 1 plays as captured)");
}

#[test]
fn events_after_the_end_of_the_take_name_their_line() {
    let text = example_text();
    let script = parse(&text).unwrap();
    let last = script.events.last().unwrap();
    assert_eq!(script.validate_duration(16.0), Ok(()), "an event exactly at the end is accepted");
    assert_eq!(script.validate_duration(100.0), Ok(()));
    match script.validate_duration(15.0) {
        Err(Error::Parse { line, message }) => {
            assert_eq!(line, last.line);
            assert_eq!(message, "event at 16 s is after the end of the take at 15 s");
        }
        other => panic!("{other:?}"),
    }
    // The first event after the end is named, not the last.
    match script.validate_duration(9.0) {
        Err(Error::Parse { line, message }) => {
            assert_eq!(line, script.events[6].line);
            assert!(message.starts_with("event at 10 s"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(script.validate_duration(f64::NAN), Err(Error::InvalidParameter { .. })));
    assert_eq!(Script::default().validate_duration(0.0), Ok(()));
}

// ---------------------------------------------------------------------------------------
// Groups, targets and the rules for programmatic controls

/// The names of controllers `indices` of `network`.
fn names(network: &NetworkParams, indices: &[usize]) -> Vec<String> {
    indices.iter().map(|&i| network.controllers[i].name.clone()).collect()
}

#[test]
fn groups_and_targets() {
    let net = humanoid();
    let names_of = |g: Group| names(&net, &g.controllers(&net));
    let group_names: Vec<&str> = GROUPS.iter().map(|g| g.name()).collect();
    assert_eq!(group_names, ["hips", "knees", "arms", "pelvis", "all"]);
    assert_eq!(groups_of(&net), GROUPS, "the humanoid has every group");
    for g in GROUPS {
        assert_eq!(parse_target(g.name(), TargetKind::Group, &net), Ok(Target::Group(g)));
        assert_eq!(parse_target(g.name(), TargetKind::Any, &net), Ok(Target::Group(g)));
        assert!(names_of(g).iter().all(|c| HUMANOID_CONTROLLERS.contains(&c.as_str())), "{g}");
    }
    assert_eq!(names_of(Group::Hips), ["hip_l", "hip_r"]);
    assert_eq!(names_of(Group::Knees), ["knee_l", "knee_r"]);
    assert_eq!(names_of(Group::Arms), ["shoulder_l", "shoulder_r"]);
    assert_eq!(names_of(Group::Pelvis), ["pelvis"]);
    assert_eq!(names_of(Group::All), HUMANOID_CONTROLLERS);
    assert_eq!(Group::Hips.members(), Some(&["hip_l", "hip_r"][..]));
    assert_eq!(Group::All.members(), None);
    for name in ["Hips", "hip"] {
        let err = parse_target(name, TargetKind::Group, &net).unwrap_err().to_string();
        assert_eq!(err, format!("unknown group `{name}` (groups: hips, knees, arms, pelvis, all)"));
    }

    let knee = parse_target("knee_l", TargetKind::Controller, &net).unwrap();
    assert_eq!(knee, Target::Controller("knee_l".into()));
    assert_eq!(knee.controllers(&net), Ok(vec![2]));
    assert_eq!(parse_target("knee_l", TargetKind::Any, &net), Ok(knee));
    // A group's name is not a controller's.
    assert!(parse_target("hips", TargetKind::Controller, &net).is_err());
    let err = parse_target("knee", TargetKind::Controller, &net).unwrap_err().to_string();
    assert_eq!(
        err,
        "unknown controller `knee` (controllers: hip_l, hip_r, knee_l, knee_r, pelvis, shoulder_l, shoulder_r)"
    );
    let err = parse_target("elbow\n", TargetKind::Any, &net).unwrap_err().to_string();
    assert!(err.starts_with("unknown controller or group `elbow\\n` (controllers: hip_l, "), "{err}");
    assert!(err.ends_with("groups: hips, knees, arms, pelvis, all)"), "{err}");
    assert_eq!(names(&net, &Target::Group(Group::Arms).controllers(&net).unwrap()), ["shoulder_l", "shoulder_r"]);
    // A controller built by hand that the network lacks is refused, not silently empty.
    let err = Target::Controller("nose".into()).controllers(&net).unwrap_err().to_string();
    assert!(err.starts_with("unknown controller `nose` (controllers: hip_l, "), "{err}");
}

/// A network of another graph than the humanoid's: both hips and a tail, uncoupled.
fn hips_and_tail() -> NetworkParams {
    let controllers = ["hip_l", "hip_r", "tail"].map(|name| Controller::with_defaults(name, DEFAULT_STIFFNESS));
    let net = NetworkParams { controllers: controllers.to_vec(), couplings: vec![], dt: DEFAULT_DT };
    net.validate().unwrap();
    net
}

#[test]
fn names_are_those_of_the_models_own_network() {
    let net = hips_and_tail();
    assert_eq!(groups_of(&net), [Group::Hips, Group::All]);
    // A controller the network lacks is refused on its line, naming the network's own.
    let text = "[[event]]\ntime = 1\npush = { controller = \"shoulder_l\", theta = 0.5 }\n";
    assert!(Script::parse(text, &humanoid()).is_ok());
    let refused = "unknown controller `shoulder_l` (controllers: hip_l, hip_r, tail)";
    assert_eq!(Script::parse(text, &net), Err(Error::Parse { line: 3, message: refused.into() }));
    // Its own names are taken, though the humanoid has none of them.
    let text = "[[event]]\ntime = 1\npush = { controller = \"tail\", theta = 0.5 }\n";
    assert_eq!(action_for(text, &net), Action::Push { controller: "tail".into(), theta: 0.5, dtheta: 0.0 });
    let (line, message) = match Script::parse(text, &humanoid()) {
        Err(Error::Parse { line, message }) => (line, message),
        other => panic!("{other:?}"),
    };
    assert_eq!(line, 3);
    assert!(message.starts_with("unknown controller `tail` (controllers: hip_l, hip_r, knee_l"), "{message}");
    // A group of none of its controllers is refused, listing what it has.
    let text = "[[event]]\ntime = 1\ntonic = { group = \"arms\", c1 = 1, c2 = 1 }\n";
    let refused = "group `arms` (shoulder_l, shoulder_r) has none of this model's controllers \
                   (groups: hips, all; controllers: hip_l, hip_r, tail)";
    assert_eq!(Script::parse(text, &net), Err(Error::Parse { line: 3, message: refused.into() }));
    // A missing target lists what the network has.
    let text = "[[event]]\ntime = 1\ntonic = { c1 = 1, c2 = 1 }\n";
    let needs = "`tonic` needs a `group` (hips, all) or a `controller` (hip_l, hip_r, tail)";
    assert_eq!(Script::parse(text, &net), Err(Error::Parse { line: 3, message: needs.into() }));
    // The groups it has work, `all` being its own controllers.
    for (group, expected) in [("hips", vec![0, 1]), ("all", vec![0, 1, 2])] {
        let text = format!("[[event]]\ntime = 1\ntonic = {{ group = \"{group}\", c1 = 1.2, c2 = 0.8 }}\n");
        match action_for(&text, &net) {
            Action::Tonic { target, .. } => assert_eq!(target.controllers(&net), Ok(expected), "{group}"),
            other => panic!("{other:?}"),
        }
    }
    // The programmatic rules check the same names.
    assert_eq!(check_controller("tail", &net), Ok(2));
    assert!(check_controller("knee_l", &net).unwrap_err().to_string().ends_with("(controllers: hip_l, hip_r, tail)"));
    let tonic = Action::Tonic { target: Target::Group(Group::Arms), c1: 1.0, c2: 1.0, ramp: 0.0 };
    assert_eq!(tonic.check(&humanoid()), Ok(()));
    assert!(matches!(tonic.check(&net), Err(Error::Invalid(m)) if m.starts_with("group `arms`")));
    let err = parse_target("tails", TargetKind::Any, &net).unwrap_err().to_string();
    assert_eq!(err, "unknown controller or group `tails` (controllers: hip_l, hip_r, tail; groups: hips, all)");
}

/// The parameter name of an `InvalidParameter` error.
fn invalid_name(result: cpgmotion_core::Result<()>) -> String {
    match result {
        Err(Error::InvalidParameter { name, .. }) => name,
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

#[test]
fn programmatic_controls_use_the_same_rules() {
    assert_eq!(check_speed(0.5), Ok(()));
    assert_eq!(check_speed(2.0), Ok(()));
    assert_eq!(invalid_name(check_speed(0.0)), "speed");
    assert_eq!(invalid_name(check_speed(f64::NAN)), "speed");
    assert_eq!(invalid_name(check_speed(-2.0)), "speed");
    assert_eq!(
        check_speed(5.0).unwrap_err().to_string(),
        "invalid speed: 5 (must be a factor from 0.5 to 2; 1 plays as captured)"
    );
    assert_eq!(check_ramp(0.0), Ok(()));
    assert_eq!(invalid_name(check_ramp(f64::INFINITY)), "ramp");
    assert_eq!(check_time(0.0), Ok(()));
    assert_eq!(invalid_name(check_time(-0.1)), "time");
    assert_eq!(check_tonic(10.0, 0.01), Ok(()));
    assert_eq!(invalid_name(check_tonic(1.0, 0.0)), "tonic c2");
    assert_eq!(invalid_name(check_tonic(f64::NAN, 1.0)), "tonic c1");
    assert_eq!(check_push(-5.0, 0.0), Ok(()));
    assert_eq!(check_push(0.0, 5.0), Ok(()));
    assert_eq!(invalid_name(check_push(0.0, 0.0)), "push");
    assert_eq!(invalid_name(check_push(1.0, f64::NEG_INFINITY)), "push dtheta");
    assert_eq!(check_blend(0.0, 60.0), Ok(()));
    assert_eq!(invalid_name(check_blend(0.5, 0.0)), "blend time_constant");
    assert_eq!(invalid_name(check_blend(2.0, 1.0)), "blend weight");
    assert_eq!(check_noise(Noise::Off), Ok(()));
    assert_eq!(check_noise(Noise::Calibrated), Ok(()));
    assert_eq!(check_noise(Noise::Scale(0.0)), Ok(()));
    assert_eq!(check_noise(Noise::Scale(1.0)), Ok(()));
    assert_eq!(invalid_name(check_noise(Noise::Scale(1.01))), "noise");
    let net = humanoid();
    assert_eq!(check_controller("shoulder_r", &net), Ok(6));
    assert!(
        matches!(check_controller("elbow_l", &net), Err(Error::Invalid(m)) if m.contains("controllers: hip_l, hip_r"))
    );

    // Action::check applies every rule of the action, the controller name included.
    assert_eq!(Action::Speed { factor: 1.5, ramp: 1.0 }.check(&net), Ok(()));
    assert_eq!(invalid_name(Action::Speed { factor: 1.5, ramp: -1.0 }.check(&net)), "ramp");
    let tonic = Action::Tonic { target: Target::Controller("hip".into()), c1: 1.0, c2: 1.0, ramp: 0.0 };
    assert!(matches!(tonic.check(&net), Err(Error::Invalid(_))));
    let push = Action::Push { controller: "hip_l".into(), theta: 0.0, dtheta: 0.0 };
    assert_eq!(invalid_name(push.check(&net)), "push");
    assert_eq!(Action::Blend { weight: 1.0, time_constant: 0.5 }.check(&net), Ok(()));
    assert_eq!(invalid_name(Action::Noise(Noise::Scale(-1.0)).check(&net)), "noise");
    assert_eq!(Action::Noise(Noise::Calibrated).name(), "noise");
}
