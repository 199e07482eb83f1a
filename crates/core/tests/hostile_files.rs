//! Files made to hurt the readers and the analysis: no frames or channels, names a take
//! could not carry, hierarchies at the joint limit, huge numbers, long lines; and a take
//! streamed in chunks is the whole take's text.

use cpgmotion_core::error::Short;
use cpgmotion_core::fit::{fit, FitOptions, Silent};
use cpgmotion_core::mocap::limits::MAX_LINE_BYTES;
use cpgmotion_core::mocap::motion::joint_name_problem;
use cpgmotion_core::mocap::roles::assign_roles;
use cpgmotion_core::mocap::synthetic_walk::{synthetic_walk, WalkOptions};
use cpgmotion_core::mocap::{asf_amc, bvh, Limits};
use cpgmotion_core::model::Model;
use cpgmotion_core::player::script::Script;
use cpgmotion_core::player::take::{self, play_take, record_take};
use cpgmotion_core::player::Player;
use cpgmotion_core::signals::inspect::{analyse_motion, inspect};
use cpgmotion_core::Error;
use std::sync::OnceLock;

/// Two joints (9 channels), `frames` rows of zeros, joint 2 called `name`.
fn clip(name: &str, frames: usize) -> String {
    let mut text = format!(
        "HIERARCHY\nROOT Hips\n{{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation \
         Yrotation\n\tJOINT {name}\n\t{{\n\t\tOFFSET 0 -1 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\t\tEnd \
         Site\n\t\t{{\n\t\t\tOFFSET 0 -1 0\n\t\t}}\n\t}}\n}}\nMOTION\nFrames: {frames}\nFrame Time: 0.01\n"
    );
    text.push_str(&"0 0 0 0 0 0 0 0 0\n".repeat(frames));
    text
}

fn parse_error(text: &[u8]) -> (usize, String) {
    match bvh::read(text) {
        Err(Error::Parse { line, message }) => (line, message),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn a_clip_of_no_frames_reads_but_every_analysis_refuses_it_in_one_line() {
    let zero_channels =
        "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 0.01\n";
    for (text, frames, want) in [
        (clip("Leg", 0), 0, "the clip has no frames"),
        (zero_channels.to_string(), 0, "the clip has no frames"),
        (clip("Leg", 1), 1, "clip too short: 1 frame (the analysis needs 2)"),
    ] {
        let motion = bvh::read(text.as_bytes()).unwrap();
        assert_eq!(motion.frames(), frames);
        assert_eq!(analyse_motion(&motion).unwrap_err().to_string(), want);
        assert_eq!(inspect(&motion).unwrap_err().to_string(), want);
        let refused = fit(&motion, assign_roles(&motion), &FitOptions::default(), &mut Silent);
        assert_eq!(refused.unwrap_err().to_string(), want);
    }
    // Two frames are analysed (not cyclic, with the reason), not refused.
    let two = bvh::read(clip("Leg", 2).as_bytes()).unwrap();
    assert!(!inspect(&two).unwrap().cyclic);
}

#[test]
fn an_amc_of_no_frames_is_refused_by_the_reader() {
    let asf = ":root\n order TX TY TZ RX RY RZ\n axis XYZ\n position 0 0 0\n orientation 0 0 0\n";
    let e = asf_amc::read(asf.as_bytes(), b":DEGREES\n").unwrap_err().to_string();
    assert_eq!(e, "line 1: amc: no frames");
}

#[test]
fn joint_names_a_take_could_not_carry_are_refused_where_they_enter() {
    for (name, want) in [
        ("Le\0g", "holds '\\0'"),
        ("Le{g", "holds '{'"),
        ("Le}g", "holds '}'"),
        ("Le\u{7f}g", "holds '\\u{7f}'"),
        ("Le\u{b}g", "holds '\\u{b}'"),
    ] {
        let (line, message) = parse_error(clip(name, 0).as_bytes());
        assert_eq!(line, 6, "{message}");
        assert!(message.contains(want), "expected `{want}` in: {message}");
    }
    // Words split by tabs or runs of spaces are joined by one space, a name that writes.
    let motion = bvh::read(clip("Left \t  Leg", 0).as_bytes()).unwrap();
    assert_eq!(motion.skeleton.joints[1].name, "Left Leg");
    let asf = ":root\n order RX\n axis XYZ\n position 0 0 0\n orientation 0 0 0\n:bonedata\n begin\n  \
               name le{g\n  direction 0 1 0\n  length 1\n end\n:hierarchy\n begin\n  root le{g\n end\n";
    let e = asf_amc::read(asf.as_bytes(), b"1\nroot 0\n").unwrap_err().to_string();
    assert!(e.starts_with("line 8: asf: joint name \"le{g\" holds '{'"), "{e}");
}

#[test]
fn every_name_the_check_accepts_reads_back_from_a_written_take() {
    // Printable ASCII and a few non-ASCII characters, in names of 1 to 12 characters.
    let alphabet: Vec<char> = (' '..='~').chain(['é', '\u{a0}', '日']).collect();
    let mut state = 12345u64;
    let mut accepted = 0;
    for _ in 0..3000 {
        let len = 1 + (state % 12) as usize;
        let name: String = (0..len)
            .map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                alphabet[(state >> 33) as usize % alphabet.len()]
            })
            .collect();
        if joint_name_problem(&name).is_some() || name == "Hips" {
            continue;
        }
        accepted += 1;
        let motion = bvh::read(clip(&name, 1).as_bytes()).unwrap_or_else(|e| panic!("{name:?}: {e}"));
        let again = bvh::read(bvh::write(&motion).as_bytes()).unwrap_or_else(|e| panic!("{name:?} written: {e}"));
        assert_eq!(again.skeleton.joints[1].name, name);
    }
    assert!(accepted > 1000, "{accepted}");
}

/// A root with `n - 1` children, each with an End Site.
fn fan(n: usize) -> String {
    let mut text = String::from("HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n");
    for i in 1..n {
        text.push_str(&format!(
            "JOINT J{i}\n{{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{{\nOFFSET 0 1 0\n}}\n}}\n"
        ));
    }
    text + "}\nMOTION\nFrames: 0\nFrame Time: 0.01\n"
}

#[test]
fn a_hierarchy_is_refused_only_beyond_its_limits_and_says_which() {
    assert_eq!(bvh::read(fan(7700).as_bytes()).unwrap().skeleton.joints.len(), 7700);
    assert_eq!(bvh::read(fan(10_000).as_bytes()).unwrap().skeleton.joints.len(), 10_000);
    let (_, message) = parse_error(fan(10_001).as_bytes());
    assert_eq!(message, "more than 10000 joints (the limit)");
    // Words with no joints to hold them.
    let words = format!("HIERARCHY\nROOT Hips\n{{\nOFFSET 0 0 0\n{}", "CHANNELS 0\n".repeat(400_000));
    let (_, message) = parse_error(words.as_bytes());
    assert_eq!(
        message,
        "hierarchy too long: more than 640064 words before MOTION (the limit: 64 per joint for up to 10000 joints)"
    );
}

#[test]
fn numbers_in_errors_are_short() {
    for (value, shown) in [(1e308, "1e308"), (-1e300, "-1e300"), (1e-300, "1e-300"), (0.5, "0.5"), (0.0, "0")] {
        assert_eq!(Short(value).to_string(), shown);
    }
    let text = clip("Leg", 0).replace("Frame Time: 0.01", "Frame Time: 1e308");
    let (line, message) = parse_error(text.as_bytes());
    assert_eq!((line, message.as_str()), (18, "Frame Time must be within 0.000001 to 3600 s, got 1e308"));
    let e = Error::InvalidParameter { name: "speed".into(), value: 1e308, expected: "must be 0.5 to 2".into() };
    assert_eq!(e.to_string(), "invalid speed: 1e308 (must be 0.5 to 2)");
    let asf = ":root\n order RX\n axis XYZ\n position 0 0 0\n orientation 0 0 0\n:bonedata\n begin\n  \
               name leg\n  direction 0 1 0\n  length -1e308\n end\n";
    let e = asf_amc::read(asf.as_bytes(), b"").unwrap_err().to_string();
    assert_eq!(e, "line 10: asf: length must be >= 0, found -1e308");
}

#[test]
fn a_line_beyond_the_limit_is_refused_without_reading_on() {
    let mut text = clip("Leg", 1).into_bytes();
    text.extend(std::iter::repeat_n(b'0', MAX_LINE_BYTES + 1));
    let (line, message) = parse_error(&text);
    assert_eq!((line, message.as_str()), (20, "line longer than the limit of 16777216 bytes"));
}

#[test]
fn reading_streamed_through_any_buffer_gives_the_same_motion() {
    let walk = synthetic_walk(&WalkOptions { cycles: 2, ..WalkOptions::default() }).unwrap();
    let text = bvh::write(&walk);
    let whole = bvh::read(text.as_bytes()).unwrap();
    for capacity in [1, 7, 4096] {
        let reader = std::io::BufReader::with_capacity(capacity, text.as_bytes());
        assert_eq!(bvh::read_from(reader, &Limits::default()).unwrap(), whole);
    }
}

fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        let walk = synthetic_walk(&WalkOptions::default()).unwrap();
        fit(&walk, assign_roles(&walk), &FitOptions::default(), &mut Silent).unwrap()
    })
}

#[test]
fn a_take_streamed_in_chunks_is_the_whole_takes_text() {
    let script = Script::parse("[[event]]\ntime = 1\nspeed = 1.5\nramp = 0.5\n", &model().network).unwrap();
    let (duration, fps) = (4.0, 50.0);
    let whole =
        bvh::write(&record_take(&mut Player::new(model(), None, 1, 3).unwrap(), &script, duration, fps).unwrap());
    for chunk in [1, 7, 1000] {
        let writer = bvh::Writer::new(&model().skeleton);
        let mut text = String::new();
        let mut largest = 0;
        let mut player = Player::new(model(), None, 1, 3).unwrap();
        let recorder = play_take(&mut player, &script, duration, fps, chunk, |r| {
            if text.is_empty() {
                writer.header(take::frame_count(duration, fps), r.frame_time(), &mut text);
            }
            largest = largest.max(r.pending().len());
            writer.frames(r.pending(), &mut text);
            r.clear();
            Ok(())
        })
        .unwrap();
        assert_eq!(recorder.frames(), 200);
        assert!(largest <= chunk * model().skeleton.n_channels(), "held {largest} values");
        assert_eq!(text, whole, "chunks of {chunk}");
    }
}

#[test]
fn the_work_of_a_take_is_bounded_before_it_plays() {
    let mut fine = model().clone();
    fine.network.dt = 5e-4;
    let mut player = Player::new(&fine, None, 1, 0).unwrap();
    let started = std::time::Instant::now();
    let e = record_take(&mut player, &Script::default(), 3600.0, 1.0).unwrap_err().to_string();
    assert_eq!(
        e,
        "a take of 3600 s with the model's step of 0.0005 s is 7198000 engine steps, more than the limit of 5000000"
    );
    assert!(started.elapsed().as_secs_f64() < 1.0);
    assert_eq!(player.time(), 0.0, "nothing was played");
}
