//! Role overrides from a TOML file (`[roles]` table).

use super::{unknown_role_message, Role, RoleMap};
use crate::error::{Error, Result};
use crate::mocap::motion::Skeleton;
use serde::Deserialize;
use std::collections::BTreeMap;

// ---------------------------------------------------------------------------------------
// Overrides from a TOML file

/// One entry of a roles file: `role` goes to `joint` (`None`: to no joint).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Override {
    /// The role.
    pub role: Role,
    /// Index of its joint in the skeleton, or `None` to leave the role without a joint.
    pub joint: Option<usize>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RolesFile {
    #[serde(default)]
    roles: BTreeMap<toml::Spanned<String>, toml::Spanned<String>>,
}

/// Reads a roles file: a `[roles]` table whose keys are role names and whose values are
/// joint names of `skeleton` (exact), or `""` for no joint. Returns the overrides in file
/// order. Errors ([`Error::Parse`], one line, with the 1-based line): malformed TOML,
/// anything but the `[roles]` table, a value that is not a string, an unknown role, an
/// unknown joint, a joint given to two roles.
pub fn roles_from_toml(text: &str, skeleton: &Skeleton) -> Result<Vec<Override>> {
    let file: RolesFile = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
    let mut entries: Vec<_> = file.roles.into_iter().collect();
    // The map is sorted by name; report and apply in file order instead.
    entries.sort_by_key(|(key, _)| key.span().start);
    let mut overrides: Vec<Override> = Vec::with_capacity(entries.len());
    for (key, value) in entries {
        let line = line_at(text, key.span().start);
        let role = Role::parse(key.get_ref())
            .ok_or_else(|| Error::Parse { line, message: unknown_role_message(key.get_ref()) })?;
        let joint = joint_by_name(skeleton, value.get_ref(), role, line)?;
        if let Some(other) = overrides.iter().find(|o| joint.is_some() && o.joint == joint) {
            let message =
                format!("joint `{}` given to both {} and {}", value.get_ref().escape_debug(), other.role, role);
            return Err(Error::Parse { line, message });
        }
        overrides.push(Override { role, joint });
    }
    Ok(overrides)
}

/// Applies `overrides` in order (see [`RoleMap::set`]).
pub fn apply_overrides(map: &mut RoleMap, overrides: &[Override]) {
    for o in overrides {
        map.set(o.role, o.joint);
    }
}

fn joint_by_name(skeleton: &Skeleton, name: &str, role: Role, line: usize) -> Result<Option<usize>> {
    if name.is_empty() {
        return Ok(None);
    }
    match skeleton.index_of(name) {
        Some(j) => Ok(Some(j)),
        None => Err(Error::Parse { line, message: format!("unknown joint `{}` for role {role}", name.escape_debug()) }),
    }
}

fn toml_error(text: &str, e: &toml::de::Error) -> Error {
    let line = e.span().map_or(1, |s| line_at(text, s.start));
    // toml's messages can span lines; ours are one line.
    let message = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
    Error::Parse { line, message: format!("roles file: {message}") }
}

/// 1-based line of byte `offset` in `text`.
fn line_at(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    1 + text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count()
}
