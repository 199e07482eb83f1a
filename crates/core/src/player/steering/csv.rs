//! A path file: CSV of ground points `x,z`, one a line, in the clip's file units, with
//! an optional header line (`x,z`); blank lines are skipped. Every error is an
//! [`Error::Parse`] with its 1-based line; the front that knows the file name prints
//! `FILE:LINE: message`.

use super::super::controls::{check_path_point, path_points, MAX_PATH_POINTS};
use crate::error::{Error, Result};

/// Largest path file accepted, bytes (16 MiB: the most points a path may have, written
/// with generous precision, is about a third of it).
pub const MAX_PATH_FILE_BYTES: usize = 16 << 20;

fn at(line: usize, message: impl Into<String>) -> Error {
    Error::Parse { line, message: message.into() }
}

/// The points of a path file's `bytes` (see the module), checked as a path's points
/// ([`path_points`]: consecutive duplicates dropped).
pub fn parse_path_csv(bytes: &[u8]) -> Result<Vec<[f64; 2]>> {
    if bytes.len() > MAX_PATH_FILE_BYTES {
        return Err(at(
            1,
            format!("path file is {} bytes, more than the limit of {MAX_PATH_FILE_BYTES} (16 MiB)", bytes.len()),
        ));
    }
    let line_of = |offset: usize| 1 + bytes[..offset].iter().filter(|&&b| b == b'\n').count();
    if let Some(nul) = bytes.iter().position(|&b| b == 0) {
        return Err(at(line_of(nul), "not a text file (a NUL byte): a path file is CSV text, x,z per line"));
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        at(line_of(e.valid_up_to()), "not a text file (invalid UTF-8): a path file is CSV text, x,z per line")
    })?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut points: Vec<[f64; 2]> = Vec::new();
    let mut last_line = 1;
    let mut first = true;
    for (i, raw) in text.split('\n').enumerate() {
        let (line, content) = (i + 1, raw.trim());
        if content.is_empty() {
            continue;
        }
        last_line = line;
        let fields: Vec<&str> = content.split(',').map(str::trim).collect();
        let numbers: Vec<Option<f64>> = fields.iter().map(|f| f.parse::<f64>().ok()).collect();
        if std::mem::take(&mut first) && fields.len() == 2 && numbers.iter().all(Option::is_none) {
            // The header.
            continue;
        }
        if fields.len() != 2 {
            let shown: String = content.chars().take(40).collect();
            return Err(at(
                line,
                format!("expected two values x,z separated by a comma, found {} in `{shown}`", fields.len()),
            ));
        }
        let mut point = [0.0; 2];
        for (k, (field, number)) in fields.iter().zip(&numbers).enumerate() {
            let Some(x) = number else {
                let shown: String = field.chars().take(40).collect();
                return Err(at(line, format!("{} `{shown}` is not a number", ["x", "z"][k])));
            };
            point[k] = *x;
        }
        check_path_point(points.len(), &point).map_err(|e| at(line, e.to_string()))?;
        if points.len() == MAX_PATH_POINTS {
            return Err(at(line, format!("more than {MAX_PATH_POINTS} points")));
        }
        points.push(point);
    }
    if points.is_empty() {
        return Err(at(last_line, "no points: a path file has x,z per line (at least 2 distinct points)"));
    }
    path_points(&points).map_err(|e| at(last_line, e.to_string()))
}
