//! The core's modules depend one way (ARCHITECTURE.md, "The module chain"), and the
//! bindings use only the crate root's re-exports.
//!
//! Reads every `.rs` under `crates/core/src`, finds each path that leaves its own
//! top-level module (`crate::NAME`, `super::` reaching the crate root) and checks that it
//! goes to a module earlier in the chain; reads every `.rs` of the two bindings and
//! checks that none names a module of the core. The checker works on the source text
//! with comments and literals blanked (code is rustfmt-formatted, which the inline-module
//! tracking relies on), and its own tests below show that it catches each kind of escape.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// The chain, in levels: a module may use the modules of lower levels only. The base
/// utilities (level 0) are usable by all and by each other; `fit` and `player` share a
/// level, so neither uses the other.
const CHAIN: &[&[&str]] = &[
    &["error", "math", "random"],
    &["mocap"],
    &["signals"],
    &["cpg"],
    &["conversion"],
    &["model"],
    &["fit", "player"],
    &["front"],
];

fn level(module: &str) -> Option<usize> {
    CHAIN.iter().position(|l| l.contains(&module))
}

fn allowed(from: &str, to: &str) -> bool {
    match (level(from), level(to)) {
        (Some(0), Some(0)) => true,
        (Some(a), Some(b)) => b < a,
        _ => false,
    }
}

fn below(from: &str) -> String {
    let a = level(from).unwrap_or(0);
    let names: Vec<&str> = CHAIN
        .iter()
        .enumerate()
        .filter(|&(b, _)| b < a || b == 0)
        .flat_map(|(_, l)| l.iter().copied())
        .filter(|m| *m != from)
        .collect();
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// `text` with comments, string and character literals replaced by spaces (newlines
/// kept), so offsets and line numbers stay those of the source.
fn blank(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out: Vec<char> = b.clone();
    let mut i = 0;
    let wipe = |out: &mut Vec<char>, from: usize, to: usize| {
        for c in &mut out[from..to] {
            if *c != '\n' {
                *c = ' ';
            }
        }
    };
    while i < b.len() {
        let next = b.get(i + 1).copied();
        if b[i] == '/' && next == Some('/') {
            let end = (i..b.len()).find(|&j| b[j] == '\n').unwrap_or(b.len());
            wipe(&mut out, i, end);
            i = end;
        } else if b[i] == '/' && next == Some('*') {
            let (mut depth, mut j) = (1, i + 2);
            while j < b.len() && depth > 0 {
                if b[j] == '/' && b.get(j + 1) == Some(&'*') {
                    depth += 1;
                    j += 2;
                } else if b[j] == '*' && b.get(j + 1) == Some(&'/') {
                    depth -= 1;
                    j += 2;
                } else {
                    j += 1;
                }
            }
            wipe(&mut out, i, j);
            i = j;
        } else if b[i] == 'r' && (next == Some('"') || next == Some('#')) && (i == 0 || !ident_char(b[i - 1])) {
            let hashes = (i + 1..b.len()).take_while(|&j| b[j] == '#').count();
            if b.get(i + 1 + hashes) != Some(&'"') {
                i += 1;
                continue;
            }
            let close: Vec<char> = std::iter::once('"').chain(std::iter::repeat_n('#', hashes)).collect();
            let start = i + 2 + hashes;
            let end = (start..b.len()).find(|&j| b[j..].starts_with(&close)).map_or(b.len(), |j| j + close.len());
            wipe(&mut out, i, end);
            i = end;
        } else if b[i] == '"' {
            let mut j = i + 1;
            while j < b.len() && b[j] != '"' {
                j += if b[j] == '\\' { 2 } else { 1 };
            }
            wipe(&mut out, i, (j + 1).min(b.len()));
            i = j + 1;
        } else if b[i] == '\'' {
            // A character literal ('x', '\n', '\u{..}'), not a lifetime ('a).
            let end = if next == Some('\\') {
                (i + 2..b.len()).find(|&j| b[j] == '\'').map(|j| j + 1)
            } else if b.get(i + 2) == Some(&'\'') {
                Some(i + 3)
            } else {
                None
            };
            match end {
                Some(end) => {
                    wipe(&mut out, i, end);
                    i = end;
                }
                None => i += 1,
            }
        } else {
            i += 1;
        }
    }
    out.into_iter().collect()
}

fn ident_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The identifier at the start of `s` (after spaces), if any.
fn ident(s: &str) -> Option<&str> {
    let s = s.trim_start();
    let end = s.find(|c: char| !ident_char(c)).unwrap_or(s.len());
    (end > 0).then_some(&s[..end])
}

/// The text of the `{...}` group `s` starts with (after spaces), without the braces.
fn group(s: &str) -> Option<&str> {
    let s = s.trim_start();
    if !s.starts_with('{') {
        return None;
    }
    let mut depth = 0;
    for (i, c) in s.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return Some(&s[1..i]);
                }
            }
            _ => {}
        }
    }
    None
}

/// The items of a use group at its top level, split at commas outside braces.
fn items(group: &str) -> Vec<&str> {
    let (mut out, mut depth, mut start) = (vec![], 0, 0);
    for (i, c) in group.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(group[start..i].trim());
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(group[start..].trim());
    out.into_iter().filter(|s| !s.is_empty()).collect()
}

/// The first segments a path continuing at `rest` names, each with its offset in
/// `rest`: one identifier, or each item of a `{...}` group (`*` for a glob).
fn first_segments(rest: &str) -> Vec<(String, usize)> {
    let offset = |part: &str| part.as_ptr() as usize - rest.as_ptr() as usize;
    let segment = |part: &str| -> Option<(String, usize)> {
        let part = part.trim_start();
        if part.starts_with('*') {
            Some(("*".into(), offset(part)))
        } else {
            ident(part).map(|n| (n.to_string(), offset(part)))
        }
    };
    match group(rest) {
        Some(g) => items(g).into_iter().filter_map(segment).collect(),
        None => segment(rest).into_iter().collect(),
    }
}

/// The names a use tree brings in (each leaf's last segment or its alias).
fn leaf_names(tree: &str, out: &mut Vec<String>) {
    let tree = tree.trim();
    if let Some(open) = tree.find('{') {
        for it in items(group(&tree[open..]).unwrap_or("")) {
            leaf_names(it, out);
        }
    } else if let Some((_, alias)) = tree.rsplit_once(" as ") {
        out.push(alias.trim().into());
    } else if let Some(last) = tree.rsplit("::").next() {
        out.push(last.trim().into());
    }
}

/// Root name -> the top-level module it comes from, from `lib.rs`'s `pub use` lines.
fn root_items(lib: &str) -> BTreeMap<String, String> {
    let lib = blank(lib);
    let mut map = BTreeMap::new();
    for (at, _) in lib.match_indices("pub use ") {
        let stmt = &lib[at + 8..];
        let stmt = &stmt[..stmt.find(';').unwrap_or(stmt.len())];
        let Some(module) = ident(stmt) else { continue };
        let mut names = vec![];
        leaf_names(stmt, &mut names);
        for n in names {
            map.insert(n, module.to_string());
        }
    }
    map
}

fn line_of(text: &str, at: usize) -> usize {
    text[..at].matches('\n').count() + 1
}

/// Whether `text[at..]` starts a path token (not the tail of a longer identifier).
fn starts_token(text: &str, at: usize) -> bool {
    !text[..at].chars().next_back().is_some_and(|c| ident_char(c) || c == ':' || c == '$')
}

/// Module path of a source file relative to `src`: `fit/mod.rs` -> [fit],
/// `fit/cycle.rs` -> [fit, cycle].
fn module_path(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let file = parts.pop().unwrap_or_default();
    if file != "mod.rs" {
        parts.push(file.trim_end_matches(".rs").to_string());
    }
    parts
}

/// For every line of `code` (blanked), how many inline `mod NAME {` blocks enclose it.
fn inline_depths(code: &str) -> Vec<usize> {
    let mut stack: Vec<usize> = vec![];
    let mut depths = vec![];
    for line in code.lines() {
        let indent = line.len() - line.trim_start().len();
        let t = line.trim();
        let words: Vec<&str> = t.split_whitespace().collect();
        let opens = t.ends_with('{')
            && words
                .iter()
                .position(|w| *w == "mod")
                .is_some_and(|p| words[..p].iter().all(|w| w.starts_with("pub")) && p + 1 < words.len());
        if t == "}" && stack.last() == Some(&indent) {
            stack.pop();
        }
        depths.push(stack.len());
        if opens {
            stack.push(indent);
        }
    }
    depths
}

/// The edges against the chain in the core's sources `files` (path relative to `src`,
/// text), with the root re-exports of `lib`: one message per escape, naming the file,
/// the line and the edge.
fn core_violations(files: &[(PathBuf, String)], lib: &str) -> Vec<String> {
    let roots = root_items(lib);
    let modules: Vec<String> =
        files.iter().filter_map(|(p, _)| module_path(p).first().cloned()).filter(|m| m != "lib").collect();
    let resolve = |name: &str| -> Option<String> {
        if modules.iter().any(|m| m == name) {
            Some(name.into())
        } else {
            roots.get(name).cloned()
        }
    };
    let mut out = vec![];
    for m in &modules {
        if level(m).is_none() {
            out.push(format!(
                "crates/core/src: module `{m}` is not in the chain of tests/module_chain.rs: place it there"
            ));
        }
    }
    out.sort();
    out.dedup();
    for (rel, text) in files {
        let path = module_path(rel);
        let Some(from) = path.first().filter(|m| *m != "lib") else { continue };
        let code = blank(text);
        let depths = inline_depths(&code);
        let shown = format!("crates/core/src/{}", rel.display());
        let mut check = |at: usize, rest: &str, written: &str| {
            for (name, offset) in first_segments(rest) {
                let line = line_of(&code, at + written.len() + offset);
                if name == "*" {
                    out.push(format!("{shown}:{line}: {from} imports the whole crate root (`{written}*`)"));
                    continue;
                }
                let Some(to) = resolve(&name) else { continue };
                if to != *from && !allowed(from, &to) {
                    out.push(format!(
                        "{shown}:{line}: {from} -> {to} (`{written}{name}`) is against the module chain: {from} may use only {}",
                        below(from)
                    ));
                }
            }
        };
        for (at, _) in code.match_indices("crate::") {
            if starts_token(&code, at) {
                check(at, &code[at + 7..], "crate::");
            }
        }
        for (at, _) in code.match_indices("super::") {
            if !starts_token(&code, at) {
                continue;
            }
            let mut k = 0;
            let mut rest = &code[at..];
            while let Some(r) = rest.strip_prefix("super::") {
                k += 1;
                rest = r;
            }
            let depth = path.len() + depths[line_of(&code, at) - 1];
            if k >= depth {
                check(at, rest, &"super::".repeat(k));
            }
        }
    }
    out
}

/// The places in the bindings' sources `files` (shown path, text) that name a module of
/// the core (`modules`) instead of a root re-export.
fn front_violations(files: &[(String, String)], modules: &[String]) -> Vec<String> {
    let mut out = vec![];
    let is_module = |n: &str| modules.iter().any(|m| m == n);
    for (shown, text) in files {
        let code = blank(text);
        // Paths into a module, wherever they are written (doc comments included).
        for (at, _) in text.match_indices("cpgmotion_core::") {
            let rest = &text[at + 16..];
            if let Some(name) = ident(rest).filter(|n| is_module(n)) {
                if rest.trim_start()[name.len()..].starts_with("::") {
                    out.push(format!(
                        "{shown}:{}: `cpgmotion_core::{name}::` reaches into the core's module `{name}`: use the crate root's re-export",
                        line_of(text, at)
                    ));
                }
            }
        }
        // A module imported whole, or everything, or the crate under another name.
        for (at, _) in code.match_indices("cpgmotion_core") {
            if !starts_token(&code, at) {
                continue;
            }
            let rest = &code[at + 14..];
            let line = line_of(&code, at);
            if rest.trim_start().starts_with("as ") {
                out.push(format!("{shown}:{line}: `cpgmotion_core as` renames the core: name it `cpgmotion_core`"));
                continue;
            }
            let Some(rest) = rest.strip_prefix("::") else { continue };
            let in_use = code[..at].trim_end().ends_with("use");
            for (name, _) in first_segments(rest) {
                let whole = in_use && !rest.trim_start()[name.len().min(rest.trim_start().len())..].starts_with("::");
                let grouped = group(rest).is_some();
                if name == "*" {
                    out.push(format!(
                        "{shown}:{line}: `use cpgmotion_core::*` imports the core's modules: name the root items"
                    ));
                } else if is_module(&name) && (whole || (grouped && in_use)) {
                    out.push(format!(
                        "{shown}:{line}: imports the core's module `{name}`: use the crate root's re-exports (a root function of the same name is called as `cpgmotion_core::{name}(..)`)"
                    ));
                }
            }
        }
    }
    out.sort();
    out.dedup();
    out
}

fn rust_files(dir: &Path, base: &Path, out: &mut Vec<(PathBuf, String)>) {
    let mut entries: Vec<_> =
        fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())).map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, base, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            let text = fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            out.push((p.strip_prefix(base).unwrap().to_path_buf(), text));
        }
    }
}

fn core_sources() -> (Vec<(PathBuf, String)>, String) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = vec![];
    rust_files(&src, &src, &mut files);
    let lib = fs::read_to_string(src.join("lib.rs")).unwrap();
    (files, lib)
}

fn core_modules(files: &[(PathBuf, String)]) -> Vec<String> {
    let mut m: Vec<String> =
        files.iter().filter_map(|(p, _)| module_path(p).first().cloned()).filter(|m| m != "lib").collect();
    m.sort();
    m.dedup();
    m
}

#[test]
fn every_module_uses_only_modules_before_it_in_the_chain() {
    let (files, lib) = core_sources();
    assert!(files.len() > 50, "found only {} sources under crates/core/src", files.len());
    let violations = core_violations(&files, &lib);
    assert!(violations.is_empty(), "imports against the module chain:\n{}", violations.join("\n"));
}

#[test]
fn the_bindings_use_only_the_crate_root() {
    let (files, _) = core_sources();
    let modules = core_modules(&files);
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut fronts = vec![];
    for front in ["python", "wasm"] {
        let dir = crates.join(front).join("src");
        let mut found = vec![];
        rust_files(&dir, &crates, &mut found);
        assert!(!found.is_empty(), "no sources under {}", dir.display());
        fronts.extend(found.into_iter().map(|(p, t)| (format!("crates/{}", p.display()), t)));
    }
    let violations = front_violations(&fronts, &modules);
    assert!(violations.is_empty(), "the bindings go around the crate root:\n{}", violations.join("\n"));
}

// The checker itself: each kind of escape is caught, with its file, line and edge.

const LIB: &str = "pub mod fit;\npub use error::{Error, Result};\npub use model::{Model, Unit as ChannelUnit};\n";

fn files(list: &[(&str, &str)]) -> Vec<(PathBuf, String)> {
    let mut v: Vec<(PathBuf, String)> = list.iter().map(|(p, t)| (PathBuf::from(p), t.to_string())).collect();
    for m in ["error.rs", "mocap/mod.rs", "cpg/mod.rs", "model/mod.rs", "fit/mod.rs", "player/mod.rs"] {
        if !v.iter().any(|(p, _)| p == Path::new(m)) {
            v.push((PathBuf::from(m), String::new()));
        }
    }
    v
}

#[test]
fn the_checker_names_file_line_and_edge_of_each_escape() {
    let found = core_violations(
        &files(&[
            ("model/schema.rs", "//! A model.\n\nuse crate::fit::Problem;\n"),
            ("player/take.rs", "use crate::{error::Error, model::Model,\n    fit::Silent};\n"),
            ("cpg/mod.rs", "fn f() -> crate::Model { todo!() }\n"),
            ("mocap/mod.rs", "use super::cpg::Network;\n"),
            ("fit/drivers.rs", "use super::super::player::Player;\n"),
        ]),
        LIB,
    );
    let expect = [
        "crates/core/src/model/schema.rs:3: model -> fit (`crate::fit`) is against the module chain",
        "crates/core/src/player/take.rs:2: player -> fit (`crate::fit`) is against the module chain",
        "crates/core/src/cpg/mod.rs:1: cpg -> model (`crate::Model`) is against the module chain",
        "crates/core/src/mocap/mod.rs:1: mocap -> cpg (`super::cpg`) is against the module chain",
        "crates/core/src/fit/drivers.rs:1: fit -> player (`super::super::player`) is against the module chain",
    ];
    for e in expect {
        assert!(found.iter().any(|f| f.starts_with(e)), "missing `{e}` in:\n{}", found.join("\n"));
    }
    assert_eq!(found.len(), expect.len(), "{}", found.join("\n"));
    assert!(
        found[0].ends_with("model may use only error, math, random, mocap, signals, cpg, conversion"),
        "{}",
        found[0]
    );
}

#[test]
fn the_checker_allows_the_chain_tests_comments_and_literals() {
    let found = core_violations(
        &files(&[
            ("fit/mod.rs", "use crate::model::Model;\nuse crate::{cpg, Result};\n// crate::player::Player\n"),
            ("fit/cycle.rs", "use super::Problem;\nconst S: &str = \"crate::player\";\n"),
            ("player/mod.rs", "#[cfg(test)]\nmod tests {\n    use super::*;\n    use crate::ChannelUnit;\n}\n"),
            ("model/mod.rs", "pub fn c() -> char { '{' }\nuse crate::mocap::Skeleton;\n"),
        ]),
        LIB,
    );
    assert!(found.is_empty(), "{}", found.join("\n"));
    let unplaced = core_violations(&files(&[("steering/mod.rs", "")]), LIB);
    assert_eq!(
        unplaced,
        ["crates/core/src: module `steering` is not in the chain of tests/module_chain.rs: place it there"]
    );
}

#[test]
fn the_checker_catches_a_binding_that_goes_around_the_root() {
    let modules: Vec<String> = ["fit", "mocap", "player"].map(String::from).to_vec();
    let cases = [
        ("use cpgmotion_core::fit::Silent;\n", "a.rs:1: `cpgmotion_core::fit::` reaches into the core's module `fit`"),
        ("use cpgmotion_core::{\n    mocap, Model,\n};\n", "a.rs:1: imports the core's module `mocap`"),
        ("use cpgmotion_core::{player::Player};\n", "a.rs:1: imports the core's module `player`"),
        ("use cpgmotion_core::*;\n", "a.rs:1: `use cpgmotion_core::*`"),
        ("use cpgmotion_core as core_;\n", "a.rs:1: `cpgmotion_core as` renames the core"),
        ("\n/// See [`cpgmotion_core::mocap::Motion`].\nfn f() {}\n", "a.rs:2: `cpgmotion_core::mocap::` reaches"),
    ];
    for (text, expect) in cases {
        let found = front_violations(&[("a.rs".into(), text.into())], &modules);
        assert!(found.iter().any(|f| f.starts_with(expect)), "`{text}`: expected `{expect}`, found {found:?}");
    }
    let fine =
        "use cpgmotion_core::{Model, Silent};\nfn g() { cpgmotion_core::fit(); let _: cpgmotion_core::Model; }\n";
    let found = front_violations(&[("a.rs".into(), fine.into())], &modules);
    assert!(found.is_empty(), "{found:?}");
}
