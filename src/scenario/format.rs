//! The TOML layout of a scenario file, as serde reads it, and where its keys are.

use std::fmt::Write as _;

use serde::Deserialize;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// A whole file. Every table rejects keys it does not know.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct File {
    pub(super) name: Option<String>,
    pub(super) arm: ArmFile,
    pub(super) sigma: SigmaFile,
    pub(super) lattice: LatticeFile,
    pub(super) start: PoseFile,
    pub(super) goal: PoseFile,
    #[serde(default)]
    pub(super) obstacles: Vec<ObstacleFile>,
    #[serde(default)]
    pub(super) collision: CollisionFile,
    #[serde(default)]
    pub(super) planner: crate::planner::SettingsFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ArmFile {
    pub(super) links: Vec<f64>,
    pub(super) limits: Option<Vec<[f64; 2]>>,
    pub(super) posture: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SigmaFile {
    pub(super) std_devs: Option<Vec<f64>>,
    pub(super) matrix: Option<Vec<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LatticeFile {
    pub(super) resolution: f64,
    pub(super) headings: Option<i64>,
    pub(super) x: Option<[f64; 2]>,
    pub(super) y: Option<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PoseFile {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) phi: f64,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub(super) enum ObstacleFile {
    Circle {
        center: [f64; 2],
        radius: f64,
    },
    Box {
        center: [f64; 2],
        size: [f64; 2],
        #[serde(default)]
        angle: f64,
    },
    Polygon {
        vertices: Vec<[f64; 2]>,
    },
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CollisionFile {
    pub(super) thickness: Option<f64>,
    pub(super) resolution: Option<f64>,
    pub(super) self_collision: Option<bool>,
}

/// One step of a key path: a table key or an array index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum Step {
    Key(String),
    Index(usize),
}

/// A key path written the way a user would look for it: `obstacles[2].circle.radius`.
pub(super) fn dotted(path: &[Step]) -> String {
    let mut out = String::new();
    for step in path {
        match step {
            Step::Key(key) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            Step::Index(index) => {
                let _ = write!(out, "[{index}]");
            }
        }
    }
    out
}

/// The byte offset where the value at `path` (or the deepest part of it that exists) starts.
pub(super) fn offset_of(text: &str, path: &[Step]) -> Option<usize> {
    let root = DeTable::parse(text).ok()?;
    let mut current: Option<&Spanned<DeValue<'_>>> = None;
    let mut offset = None;
    for step in path {
        let next = match (step, current.map(Spanned::get_ref)) {
            (Step::Key(key), None) => root.get_ref().get(key.as_str()),
            (Step::Key(key), Some(DeValue::Table(table))) => table.get(key.as_str()),
            (Step::Index(index), Some(DeValue::Array(array))) => array.get(*index),
            _ => None,
        };
        let Some(next) = next else { break };
        offset = Some(next.span().start);
        current = Some(next);
    }
    offset
}

/// The 1-based line and column of byte `offset` in `text`.
pub(super) fn line_and_column(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The key written on line `line` (1-based) of `text`, `table.key` under the nearest table
/// header above it: for naming the key of a line the TOML parser rejects.
pub(super) fn key_on_line(text: &str, line: usize) -> Option<String> {
    let code = |l: &str| l.split('#').next().unwrap_or_default().trim().to_owned();
    let lines: Vec<String> = text.lines().map(code).collect();
    let here = lines.get(line.checked_sub(1)?)?;
    let (key, _) = here.split_once('=')?;
    let key = key.trim();
    if key.is_empty() || key.starts_with('[') {
        return None;
    }
    // A header is a whole line `[name]` or `[[name]]` whose name is a bare or dotted key (not a
    // line of a multi-line array, such as `[1.0, 2.0],`).
    let header = |l: &String| {
        let name = l.strip_prefix('[')?.strip_suffix(']')?;
        let name = name.trim_start_matches('[').trim_end_matches(']').trim();
        let bare = |c: char| c.is_ascii_alphanumeric() || "_-.\"' ".contains(c);
        (!name.is_empty() && name.chars().all(bare)).then(|| name.to_owned())
    };
    let table = lines[..line - 1].iter().rev().find_map(header);
    Some(match table {
        Some(table) => format!("{table}.{key}"),
        None => key.to_owned(),
    })
}

#[cfg(test)]
mod tests {
    use super::key_on_line;

    #[test]
    fn keys_are_named_under_their_table_whatever_the_comments() {
        let text = "name = \"x\"\n[collision]   # optional\nthickness = oops\n[arm]\nlimits = [\n[1, 2],\n]\nposture = bad # here\n[[obstacles]]\ncircle = {\n";
        assert_eq!(key_on_line(text, 1).as_deref(), Some("name"));
        assert_eq!(key_on_line(text, 3).as_deref(), Some("collision.thickness"));
        // A line of a multi-line array is not a table header.
        assert_eq!(key_on_line(text, 8).as_deref(), Some("arm.posture"));
        assert_eq!(key_on_line(text, 10).as_deref(), Some("obstacles.circle"));
        assert_eq!(key_on_line(text, 6), None);
        assert_eq!(key_on_line(text, 99), None);
    }
}
