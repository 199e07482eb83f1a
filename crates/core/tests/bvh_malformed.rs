//! The BVH reader against a corpus of malformed files (tests/data/bvh_malformed): each
//! is refused with a one-line `Error::Parse` naming a line of the file and saying what is
//! wrong, quickly, without a huge allocation and without a panic; the valid-but-tricky
//! files of the same folder read to exactly what they say and survive write-then-read.

use cpgmotion_core::mocap::bvh::{self, Limits};
use cpgmotion_core::mocap::{Axis, Channel, Joint, Motion, Skeleton};
use cpgmotion_core::Error;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

// ---------------------------------------------------------------------------------------
// A global allocator that tracks, per thread, the bytes live and their peak, so a test can
// show that a claim of 10^9 frames is refused without allocating for it.

struct Tracking;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn track(delta: isize) {
    let _ = LIVE.try_with(|live| {
        let now = live.get() + delta;
        live.set(now);
        let _ = PEAK.try_with(|peak| peak.set(peak.get().max(now)));
    });
}

unsafe impl GlobalAlloc for Tracking {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        track(layout.size() as isize);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        track(layout.size() as isize);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        track(-(layout.size() as isize));
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        track(new_size as isize - layout.size() as isize);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Tracking = Tracking;

/// Runs `f`, returning its result, the peak of bytes allocated on this thread above what
/// was live before, and the time taken.
fn measured<T>(f: impl FnOnce() -> T) -> (T, usize, Duration) {
    let start = LIVE.with(|l| l.get());
    PEAK.with(|p| p.set(start));
    let t0 = Instant::now();
    let out = f();
    let elapsed = t0.elapsed();
    let peak = PEAK.with(|p| p.get()) - start;
    (out, peak.max(0) as usize, elapsed)
}

// ---------------------------------------------------------------------------------------
// Helpers.

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bvh_malformed")
}

fn load(name: &str) -> Vec<u8> {
    let path = data_dir().join(format!("{name}.bvh"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Lines as an editor counts them: a final line terminator does not start a new line.
/// At least 1, so that an empty file has a line 1 to blame.
fn line_count(bytes: &[u8]) -> usize {
    let newlines = bytes.iter().filter(|&&b| b == b'\n').count();
    let unterminated = usize::from(bytes.last().is_some_and(|&b| b != b'\n'));
    (newlines + unterminated).max(1)
}

/// `read` behind `catch_unwind`: a panic becomes a described failure.
fn read_guarded(bytes: &[u8]) -> Result<cpgmotion_core::Result<Motion>, String> {
    catch_unwind(AssertUnwindSafe(|| bvh::read(bytes))).map_err(|payload| {
        let what = payload
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "non-string panic payload".into());
        format!("PANIC: {what}")
    })
}

/// Checks the shape of an error: a `Parse` error on a line of `bytes`, with a one-line
/// message whose `Display` is `line N: message`. Returns (line, message).
fn check_error_shape(bytes: &[u8], e: &Error) -> Result<(usize, String), String> {
    let Error::Parse { line, message } = e else {
        return Err(format!("not an Error::Parse: {e:?}"));
    };
    let lines = line_count(bytes);
    if *line < 1 || *line > lines {
        return Err(format!("line {line} is outside the file's lines 1..={lines} (message: {message:?})"));
    }
    if message.is_empty() || message.contains('\n') || message.contains('\r') {
        return Err(format!("message is not one non-empty line: {message:?}"));
    }
    let shown = e.to_string();
    if shown != format!("line {line}: {message}") {
        return Err(format!("Display gives {shown:?}"));
    }
    Ok((*line, message.clone()))
}

/// Write, read again, and demand the very same motion (values compared bit for bit).
fn check_round_trip(m: &Motion) -> Result<(), String> {
    let text = bvh::write(m);
    let again = match read_guarded(text.as_bytes()) {
        Err(panic) => return Err(format!("reading the written file: {panic}")),
        Ok(Err(e)) => return Err(format!("the written file does not read: {e}\n{text}")),
        Ok(Ok(again)) => again,
    };
    if again.skeleton != m.skeleton {
        return Err(format!("skeleton changed: {:?} -> {:?}", m.skeleton, again.skeleton));
    }
    if again.frame_time.to_bits() != m.frame_time.to_bits() {
        return Err(format!("frame time changed: {} -> {}", m.frame_time, again.frame_time));
    }
    if again.values.len() != m.values.len() {
        return Err(format!("{} values became {}", m.values.len(), again.values.len()));
    }
    if let Some(i) = (0..m.values.len()).find(|&i| m.values[i].to_bits() != again.values[i].to_bits()) {
        return Err(format!("value {i} changed: {} -> {}", m.values[i], again.values[i]));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// The malformed files: name (without `malformed_` and `.bvh`), the line the error must
// name, and a substring the message must contain.

const MALFORMED: &[(&str, usize, &str)] = &[
    ("empty", 1, r#"empty"#),
    ("whitespace_only", 1, r#"HIERARCHY"#),
    ("binary_garbage", 1, r#"UTF-8"#),
    ("binary_garbage_valid_utf8", 1, r#"expected HIERARCHY"#),
    ("missing_hierarchy_keyword", 1, r#"expected HIERARCHY"#),
    ("motion_without_hierarchy", 1, r#"HIERARCHY"#),
    ("only_hierarchy", 1, r#"no ROOT joint"#),
    ("truncated_inside_joint", 8, r#"unclosed"#),
    ("truncated_inside_offset", 8, r#"OFFSET z"#),
    ("truncated_after_root_name", 2, r#"'{'"#),
    ("truncated_before_motion", 15, r#"before MOTION"#),
    ("truncated_after_motion_keyword", 16, r#"Frames:"#),
    ("truncated_before_frame_time", 17, r#"Frame Time:"#),
    ("truncated_motion_fewer_frames", 20, r#"2 of 3 frames"#),
    ("truncated_motion_no_frames", 18, r#"0 of 2 frames"#),
    ("extra_frame_lines", 20, r#"more frame lines"#),
    ("frame_too_few_values", 20, r#"8 values on a frame line, expected 9"#),
    ("frame_too_many_values", 19, r#"more than 9 values"#),
    ("frame_value_nan", 20, r#"not finite: 'nan'"#),
    ("frame_value_inf", 19, r#"not finite: 'inf'"#),
    ("frame_value_neg_inf", 20, r#"not finite: '-inf'"#),
    ("frame_value_overflows_to_inf", 19, r#"not finite: '1e400'"#),
    ("frame_value_non_numeric", 19, r#"not a number: 'x20.0'"#),
    ("frame_value_decimal_comma", 20, r#"not a number: '1,5'"#),
    ("frame_line_invalid_utf8", 20, r#"UTF-8"#),
    ("offset_non_numeric", 8, r#"not a number: 'abc'"#),
    ("offset_nan", 4, r#"OFFSET x is not finite: 'NaN'"#),
    ("offset_two_numbers", 9, r#"OFFSET z is not a number: 'CHANNELS'"#),
    ("end_site_offset_without_numbers", 13, r#"OFFSET x is not a number: '}'"#),
    ("missing_open_brace_joint", 7, r#"expected '{', found 'OFFSET'"#),
    ("missing_open_brace_end_site", 11, r#"expected '{', found 'OFFSET'"#),
    ("missing_close_brace", 14, r#"1 unclosed"#),
    ("extra_close_brace", 16, r#"without a matching '{'"#),
    ("open_brace_without_joint", 4, r#"'{' without a joint"#),
    ("frames_negative", 17, r#"whole number >= 0, got '-3'"#),
    ("frames_fractional", 17, r#"whole number >= 0, got '2.5'"#),
    ("frames_not_a_number", 17, r#"whole number >= 0, got 'two'"#),
    ("frames_overflows_u64", 17, r#"got '99999999999999999999999'"#),
    ("frames_billion", 17, r#"1000000000 exceeds the limit of 10000000"#),
    ("frames_missing_colon", 17, r#"'frames:'"#),
    ("frames_line_missing", 17, r#"expected 'frames: <value>'"#),
    ("frames_exceed_values_limit", 48, r#"30 channels exceed the limit of 268435456 values"#),
    ("frames_claim_large_truncated", 20, r#"2 of 9999999 frames"#),
    ("frame_time_zero", 18, r#"Frame Time must be within"#),
    ("frame_time_negative", 18, r#"to 3600 s, got -0.033333"#),
    ("frame_time_nan", 18, r#"Frame Time is not finite: 'NaN'"#),
    ("frame_time_missing_value", 18, r#"found 'Frame Time:'"#),
    ("frame_time_two_values", 18, r#"found 'Frame Time: 0.03 0.04'"#),
    ("duplicate_joint_names", 15, r#"'Chest' is used twice"#),
    ("channels_unknown_name", 9, r#"unknown channel 'Wrotation'"#),
    ("channels_misspelled_name", 5, r#"unknown channel 'Xrotaton'"#),
    ("channels_count_exceeds_names", 10, r#"unknown channel 'End'"#),
    ("channels_count_seven", 5, r#"0 to 6, got '7'"#),
    ("channels_count_not_a_number", 9, r#"0 to 6, got 'three'"#),
    ("channels_duplicate_channel", 9, r#"appears twice"#),
    ("channels_twice_on_joint", 10, r#"two CHANNELS"#),
    ("joint_outside_braces", 16, r#"JOINT outside"#),
    ("joint_without_name", 6, r#"without a name"#),
    ("joint_inside_end_site", 13, r#"JOINT outside"#),
    ("end_site_outside_joint", 2, r#"End Site outside"#),
    ("end_site_twice", 14, r#"two End Sites"#),
    ("end_without_site", 10, r#"expected 'End Site'"#),
    ("two_roots", 16, r#"second ROOT"#),
    ("unknown_keyword", 8, r#"unexpected 'OFSET'"#),
    ("text_after_motion", 16, r#"after MOTION"#),
    ("joint_name_invalid_utf8", 6, r#"UTF-8"#),
    ("bom_in_middle", 6, "unexpected '\u{feff}'"),
];

#[test]
fn corpus_is_large_and_every_file_is_classified() {
    let mut malformed = 0;
    let mut unlisted = Vec::new();
    for entry in std::fs::read_dir(data_dir()).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let Some(stem) = name.strip_suffix(".bvh") else { continue };
        if let Some(m) = stem.strip_prefix("malformed_") {
            malformed += 1;
            if !MALFORMED.iter().any(|(n, _, _)| *n == m) {
                unlisted.push(name.clone());
            }
        } else if !VALID.contains(&stem) {
            unlisted.push(name.clone());
        }
    }
    assert!(unlisted.is_empty(), "files with no expectation in this test: {unlisted:?}");
    assert_eq!(malformed, MALFORMED.len(), "every table entry has its file");
    assert!(malformed >= 30, "only {malformed} malformed files");
    for (i, (n, _, _)) in MALFORMED.iter().enumerate() {
        assert!(!MALFORMED[..i].iter().any(|(m, _, _)| m == n), "{n} listed twice");
    }
}

#[test]
fn malformed_files_give_a_one_line_error_naming_the_line() {
    let mut failures = Vec::new();
    for &(name, want_line, want_text) in MALFORMED {
        let file = format!("malformed_{name}.bvh");
        let bytes = load(&format!("malformed_{name}"));
        let (result, peak, elapsed) = measured(|| read_guarded(&bytes));
        let outcome = match result {
            Err(panic) => Err(panic),
            Ok(Ok(m)) => Err(format!("accepted ({} joints, {} frames)", m.skeleton.joints.len(), m.frames())),
            Ok(Err(e)) => check_error_shape(&bytes, &e).and_then(|(line, message)| {
                let mut wrong = Vec::new();
                if line != want_line {
                    wrong.push(format!("line {line}, expected line {want_line}"));
                }
                if !message.contains(want_text) {
                    wrong.push(format!("message lacks {want_text:?}"));
                }
                if wrong.is_empty() {
                    Ok(())
                } else {
                    Err(format!("{} (got: {e})", wrong.join("; ")))
                }
            }),
        };
        if let Err(why) = outcome {
            failures.push(format!("{file}: {why}"));
        }
        // Every file is a few hundred bytes: refusing it is instant and needs little memory,
        // whatever it claims.
        if elapsed > Duration::from_millis(500) {
            failures.push(format!("{file}: took {elapsed:?}"));
        }
        if peak > 1 << 20 {
            failures.push(format!("{file}: allocated {peak} bytes at peak"));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} malformed files misread:\n{}",
        failures.len(),
        MALFORMED.len(),
        failures.join("\n")
    );
}

// ---------------------------------------------------------------------------------------
// The valid tricky files.

const VALID: &[&str] = &[
    "valid_crlf",
    "valid_tabs",
    "valid_lowercase_keywords",
    "valid_scientific_notation",
    "valid_utf8_bom",
    "valid_no_trailing_newline",
    "valid_blank_lines",
    "valid_brace_on_name_line",
    "valid_one_line_hierarchy",
    "valid_position_channels_every_joint",
    "valid_rotation_order_zxy",
    "valid_rotation_order_yxz",
    "valid_zero_frames",
    "valid_joint_name_with_spaces_and_unicode",
];

use Axis::{X, Y, Z};
const PX: Channel = Channel::Position(X);
const PY: Channel = Channel::Position(Y);
const PZ: Channel = Channel::Position(Z);
const RX: Channel = Channel::Rotation(X);
const RY: Channel = Channel::Rotation(Y);
const RZ: Channel = Channel::Rotation(Z);

const FRAME_1: [f64; 9] = [1.0, 90.0, -2.5, 10.0, 20.0, 30.0, -5.0, 0.5, 45.0];
const FRAME_2: [f64; 9] = [1.5, 90.5, -2.0, 11.0, 21.0, 31.0, -6.0, 1.5, 46.0];

/// What the base skeleton of the folder reads to: Hips (6 channels, ZXY) -> Chest
/// (ZXY, offset 0 5 0) -> End Site (0 4 0), two frames at 0.033333 s.
fn base() -> Motion {
    Motion {
        skeleton: Skeleton {
            joints: vec![
                Joint {
                    name: "Hips".into(),
                    parent: None,
                    offset: [0.0; 3],
                    channels: vec![PX, PY, PZ, RZ, RX, RY],
                    end_site: None,
                },
                Joint {
                    name: "Chest".into(),
                    parent: Some(0),
                    offset: [0.0, 5.0, 0.0],
                    channels: vec![RZ, RX, RY],
                    end_site: Some([0.0, 4.0, 0.0]),
                },
            ],
        },
        frame_time: 0.033333,
        values: [FRAME_1, FRAME_2].concat(),
    }
}

fn expected(name: &str) -> Motion {
    let mut m = base();
    match name {
        "valid_crlf"
        | "valid_tabs"
        | "valid_utf8_bom"
        | "valid_no_trailing_newline"
        | "valid_blank_lines"
        | "valid_brace_on_name_line"
        | "valid_one_line_hierarchy"
        | "valid_rotation_order_zxy" => {}
        "valid_lowercase_keywords" => {
            m.skeleton.joints[0].name = "hips".into();
            m.skeleton.joints[1].name = "chest".into();
        }
        "valid_scientific_notation" => {
            // `-0.0` in the Chest's offset and `.2e2`, `30.`, `+0.5` in frame 1.
            m.skeleton.joints[1].offset = [0.0, 5.0, -0.0];
            m.values[4] = 20.0;
        }
        "valid_position_channels_every_joint" => {
            m.skeleton.joints[1].channels = vec![RZ, PX, RY, PY, RX, PZ];
            m.values = [&FRAME_1[..], &[7.0, 8.0, 9.0], &FRAME_2[..], &[7.5, 8.5, 9.5]].concat();
        }
        "valid_rotation_order_yxz" => {
            m.skeleton.joints[0].channels = vec![PX, PY, PZ, RY, RX, RZ];
            m.skeleton.joints[1].channels = vec![RY, RX, RZ];
        }
        "valid_zero_frames" => m.values.clear(),
        "valid_joint_name_with_spaces_and_unicode" => {
            m.skeleton.joints[0].name = "Hüfte Mitte".into();
            m.skeleton.joints[1].name = "Left Up Leg".into();
        }
        other => panic!("no expectation for {other}"),
    }
    m
}

#[test]
fn valid_tricky_files_read_exactly_and_survive_a_round_trip() {
    let mut failures = Vec::new();
    for &name in VALID {
        let bytes = load(name);
        let want = expected(name);
        match read_guarded(&bytes) {
            Err(panic) => failures.push(format!("{name}: {panic}")),
            Ok(Err(e)) => failures.push(format!("{name}: refused: {e}")),
            Ok(Ok(m)) => {
                if m != want {
                    failures.push(format!("{name}: read\n  {m:?}\nexpected\n  {want:?}"));
                }
                if let Err(why) = check_round_trip(&m) {
                    failures.push(format!("{name}: round trip: {why}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn valid_files_spot_checks() {
    // A few facts stated independently of `expected`, so a wrong `base()` cannot hide a
    // wrong reader.
    let m = bvh::read(&load("valid_rotation_order_yxz")).unwrap();
    assert_eq!(m.skeleton.joints[1].channels, [RY, RX, RZ]);
    assert_eq!(m.frame(1)[8], 46.0);
    let m = bvh::read(&load("valid_scientific_notation")).unwrap();
    assert_eq!(m.frame(0), &[1.0, 90.0, -2.5, 10.0, 20.0, 30.0, -5.0, 0.5, 45.0]);
    assert!(m.skeleton.joints[1].offset[2].is_sign_negative(), "-0.0 keeps its sign");
    let m = bvh::read(&load("valid_zero_frames")).unwrap();
    assert_eq!((m.frames(), m.skeleton.n_channels()), (0, 9));
    let m = bvh::read(&load("valid_position_channels_every_joint")).unwrap();
    assert_eq!(m.skeleton.n_channels(), 12);
    assert_eq!(m.frame(0)[9..], [7.0, 8.0, 9.0]);
    let m = bvh::read(&load("valid_utf8_bom")).unwrap();
    assert_eq!(m.skeleton.joints[0].name, "Hips", "the BOM is not part of a name");
    let m = bvh::read(&load("valid_crlf")).unwrap();
    assert!(m.skeleton.joints.iter().all(|j| !j.name.contains('\r')));
    assert_eq!(m.frame(1)[8], 46.0, "no '\\r' on the last value");
}

/// Every prefix of every valid file, and every file with one byte replaced by one of a
/// few troublesome bytes: never a panic; an error is well formed; a success round-trips.
#[test]
fn truncations_and_byte_substitutions_of_valid_files() {
    let mut failures = Vec::new();
    let mut checked = 0usize;
    let mut check = |label: String, bytes: &[u8]| {
        checked += 1;
        let outcome = match read_guarded(bytes) {
            Err(panic) => Err(panic),
            Ok(Ok(m)) => check_round_trip(&m),
            Ok(Err(e)) => check_error_shape(bytes, &e).map(|_| ()),
        };
        if let Err(why) = outcome {
            failures.push(format!("{label}: {why}"));
        }
    };
    for &name in VALID {
        let bytes = load(name);
        for cut in 0..bytes.len() {
            check(format!("{name} cut to {cut} bytes"), &bytes[..cut]);
        }
        for at in 0..bytes.len() {
            for &b in b"x\n{}:-.9 \xff" {
                let mut changed = bytes.clone();
                changed[at] = b;
                check(format!("{name} with byte {at} = {b:#04x}"), &changed);
            }
        }
    }
    let n = failures.len();
    failures.truncate(12);
    assert!(n == 0, "{n} of {checked} variants misread; the first ones:\n{}", failures.join("\n"));
}

// ---------------------------------------------------------------------------------------
// Generated cases: too big to commit, or about limits.

/// A chain of `depth` joints, one `JOINT name {` per line (the root on line 2), each
/// with 3 channels, then `frames` frames.
fn chain(depth: usize, frames: usize) -> String {
    let mut s = String::from("HIERARCHY\n");
    for i in 0..depth {
        s += &format!(
            "{} j{i} {{ OFFSET 0 1 0 CHANNELS 3 Zrotation Xrotation Yrotation\n",
            if i == 0 { "ROOT" } else { "JOINT" }
        );
    }
    s += "End Site { OFFSET 0 1 0 }\n";
    s += &"} ".repeat(depth);
    s += &format!("\nMOTION\nFrames: {frames}\nFrame Time: 0.01\n");
    let row = vec!["1.5"; 3 * depth].join(" ");
    for _ in 0..frames {
        s += &row;
        s += "\n";
    }
    s
}

/// A root with `children` leaf joints, one per line from line 3.
fn fan(children: usize) -> String {
    let mut s = String::from("HIERARCHY\nROOT r {\n");
    for i in 0..children {
        s += &format!("JOINT c{i} {{ OFFSET 0 1 0 }}\n");
    }
    s + "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n1 2 3 4 5 6\n"
}

fn refused(bytes: &[u8], want_line: Option<usize>, want_text: &[&str]) -> (usize, String) {
    let e = match read_guarded(bytes) {
        Err(panic) => panic!("{panic}"),
        Ok(Ok(m)) => panic!("accepted ({} joints)", m.skeleton.joints.len()),
        Ok(Err(e)) => e,
    };
    let (line, message) = check_error_shape(bytes, &e).unwrap();
    if let Some(want) = want_line {
        assert_eq!(line, want, "{e}");
    }
    assert!(want_text.iter().any(|t| message.contains(t)), "{e}: expected one of {want_text:?}");
    (line, message)
}

#[test]
fn nesting_100000_deep_is_refused_fast() {
    let text = chain(100_000, 0);
    let ((_, _), peak, elapsed) = measured(|| refused(text.as_bytes(), None, &["nested deeper", "hierarchy too long"]));
    assert!(elapsed < Duration::from_secs(2), "took {elapsed:?}");
    assert!(peak < 64 << 20, "peak allocation {peak} bytes for a {} byte file", text.len());
    // Braces alone, 100,000 deep, after a joint (closing them would pass the hierarchy's
    // token limit, refused first; this way the stray '{' on line 3 is the error).
    let braces = format!("HIERARCHY\nROOT a {{\n{}\n}}\nMOTION\nFrames: 0\nFrame Time: 1\n", "{ ".repeat(100_000));
    let (_, _, elapsed) = measured(|| refused(braces.as_bytes(), Some(3), &["'{' without a joint"]));
    assert!(elapsed < Duration::from_secs(2), "took {elapsed:?}");
}

#[test]
fn depth_limit_is_exact() {
    // Joint i is on line i + 2; joint 256 is the 257th level.
    refused(chain(257, 1).as_bytes(), Some(258), &["nested deeper than 256"]);
    let m = bvh::read(chain(256, 2).as_bytes()).unwrap();
    assert_eq!(m.skeleton.joints.len(), 256);
    assert_eq!(m.skeleton.joints[255].parent, Some(254));
    assert_eq!(m.skeleton.joints[255].end_site, Some([0.0, 1.0, 0.0]));
    assert_eq!(m.values.len(), 2 * 3 * 256);
    check_round_trip(&m).unwrap();
}

#[test]
fn deep_nesting_under_raised_limits_does_not_overflow_the_stack() {
    // The hierarchy is parsed with an explicit stack: 20,000 levels read fine when the
    // limits allow them (on a 2 MiB test thread, recursion would have overflowed).
    let depth = 20_000;
    let limits = Limits { max_depth: depth, max_joints: depth, ..Limits::default() };
    let text = chain(depth, 1);
    let (m, _, elapsed) = measured(|| bvh::read::read_with(text.as_bytes(), &limits));
    let m = m.unwrap();
    assert_eq!(m.skeleton.joints.len(), depth);
    assert_eq!(m.skeleton.joints[depth - 1].parent, Some(depth - 2));
    assert!(elapsed < Duration::from_secs(5), "took {elapsed:?}");
}

#[test]
fn joint_count_limit_is_exact_and_fast() {
    // Child i is joint i + 1, on line i + 3; joint 10,000 is the 10,001st.
    let (_, _, elapsed) = measured(|| refused(fan(10_000).as_bytes(), Some(10_002), &["more than 10000 joints"]));
    assert!(elapsed < Duration::from_secs(2), "took {elapsed:?}");
    let (m, _, elapsed) = measured(|| bvh::read(fan(9_999).as_bytes()));
    let m = m.unwrap();
    assert_eq!(m.skeleton.joints.len(), 10_000);
    assert_eq!(m.skeleton.joints[9_999].name, "c9998");
    assert!(elapsed < Duration::from_secs(2), "took {elapsed:?}");
}

#[test]
fn absurd_frame_claims_are_refused_without_allocating() {
    for name in ["frames_billion", "frames_claim_large_truncated", "frames_exceed_values_limit", "frames_overflows_u64"]
    {
        let bytes = load(&format!("malformed_{name}"));
        let (r, peak, elapsed) = measured(|| bvh::read(&bytes));
        assert!(matches!(r, Err(Error::Parse { .. })), "{name}: {r:?}");
        assert!(elapsed < Duration::from_millis(100), "{name}: took {elapsed:?}");
        // The file is under 1 KB; a frame table for the claim would be gigabytes.
        assert!(peak < 256 << 10, "{name}: peak allocation {peak} bytes");
    }
}

#[test]
fn a_long_valid_file_allocates_about_its_values() {
    // 20,000 frames of 9 channels: the table is 1.44 MB; reading needs little more.
    let mut text = String::from_utf8(load("valid_rotation_order_zxy")).unwrap();
    text = text.replace("Frames: 2", "Frames: 20000");
    let row = format!("{}\n", FRAME_1.map(|v| v.to_string()).join(" "));
    text += &row.repeat(19_998);
    let (m, peak, _) = measured(|| bvh::read(text.as_bytes()));
    let m = m.unwrap();
    assert_eq!(m.frames(), 20_000);
    assert_eq!(m.frame(19_999), FRAME_1);
    let table = 20_000 * 9 * 8;
    assert!(peak < 3 * table, "peak allocation {peak} bytes for a {table} byte table");
}

#[test]
fn limits_are_exact() {
    let bytes = load("valid_rotation_order_zxy");
    let d = Limits::default();
    let cases: [(Limits, Option<(usize, &str)>); 8] = [
        (Limits { max_frames: 1, ..d }, Some((17, "exceeds the limit of 1"))),
        (Limits { max_frames: 2, ..d }, None),
        (Limits { max_values: 17, ..d }, Some((17, "exceed the limit of 17 values"))),
        (Limits { max_values: 18, ..d }, None),
        (Limits { max_depth: 1, ..d }, Some((6, "deeper than 1"))),
        (Limits { max_depth: 2, ..d }, None),
        (Limits { max_joints: 1, ..d }, Some((6, "more than 1 joints"))),
        (Limits { max_joints: 2, ..d }, None),
    ];
    for (limits, want) in cases {
        let r = bvh::read::read_with(&bytes, &limits);
        match (want, r) {
            (None, Ok(m)) => assert_eq!(m, expected("valid_rotation_order_zxy")),
            (Some((line, text)), Err(Error::Parse { line: l, message })) => {
                assert_eq!(l, line, "{limits:?}: {message}");
                assert!(message.contains(text), "{limits:?}: {message}");
            }
            (want, got) => panic!("{limits:?}: expected {want:?}, got {got:?}"),
        }
    }
}

#[test]
fn error_messages_quote_long_tokens_briefly() {
    // A message is for a terminal: quoting a 100,000-byte token whole makes a 100 KB
    // "line". Each case puts the long token where a different message quotes it.
    let long = "x".repeat(100_000);
    let base = String::from_utf8(load("valid_rotation_order_zxy")).unwrap();
    let cases = [
        (format!("{long}\n"), 1, "HIERARCHY"),
        (base.replace("\t\tOFFSET 0.0 5.0 0.0", &format!("\t\t{long} 0.0 5.0 0.0")), 8, "unexpected"),
        (base.replace("\t\tOFFSET 0.0 5.0 0.0", &format!("\t\tOFFSET 0.0 {long} 0.0")), 8, "OFFSET y"),
        (
            base.replace("Zrotation Xrotation Yrotation\n\t\tEnd", &format!("Zrotation {long} Yrotation\n\t\tEnd")),
            9,
            "channel",
        ),
        (base.replace("Frames: 2", &format!("Frames: {long}")), 17, "Frames"),
        (base.replace("-5.0 0.5 45.0\n", &format!("-5.0 {long} 45.0\n")), 19, "channel value"),
    ];
    let mut failures = Vec::new();
    for (text, line, keyword) in cases {
        let (_, message) = refused(text.as_bytes(), Some(line), &[keyword]);
        if message.len() > 300 {
            failures.push(format!("line {line}: a {} byte message: {}...", message.len(), &message[..80]));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn limits_at_their_maximum_do_not_overflow() {
    // "No limit" spelt usize::MAX must not overflow the reader's own arithmetic (a panic
    // in builds with overflow checks: debug, cargo-fuzz). Each limit separately, so a
    // failure says which.
    let d = Limits::default();
    let base = load("valid_rotation_order_zxy");
    // (No final newline: this test is about overflow, not about the line named at EOF.)
    let claim = String::from_utf8(base.clone())
        .unwrap()
        .replace("Frames: 2", &format!("Frames: {}", u64::MAX))
        .trim_end()
        .to_string();
    let mut failures = Vec::new();
    for (what, limits) in [
        ("max_joints", Limits { max_joints: usize::MAX, ..d }),
        ("max_depth", Limits { max_depth: usize::MAX, ..d }),
        ("max_frames and max_values", Limits { max_frames: usize::MAX, max_values: usize::MAX, ..d }),
    ] {
        match catch_unwind(|| bvh::read::read_with(&base, &limits)) {
            Err(_) => failures.push(format!("{what} = usize::MAX: panic on a valid file")),
            Ok(r) => assert_eq!(r.unwrap(), expected("valid_rotation_order_zxy")),
        }
        match catch_unwind(|| bvh::read::read_with(claim.as_bytes(), &limits)) {
            Err(_) => failures.push(format!("{what} = usize::MAX: panic on a claim of u64::MAX frames")),
            Ok(r) => {
                let e = r.expect_err("u64::MAX frames cannot be there");
                check_error_shape(claim.as_bytes(), &e).unwrap();
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
