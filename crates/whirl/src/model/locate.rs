//! Mapping between byte offsets / line numbers of a TOML document and dotted
//! field paths (`rotor[0].section[2].length`), so that every input error can
//! name both the field and its line/column.
//!
//! A small line scanner is enough here: whirl model files use headers
//! (`[x]`, `[[x.y]]`) and `key = value` lines, with inline tables for short
//! sub-records. The toml crate gives spans for syntax/type errors but no path,
//! and validation errors have a path but no span; this module joins the two.

use std::collections::{HashMap, HashSet};

/// One significant line of the document.
struct Line<'a> {
    /// 1-based line number.
    number: usize,
    /// Byte offset of the line start.
    start: usize,
    /// The line text.
    text: &'a str,
    /// Resolved path of the table this line belongs to (or is the header of).
    table: String,
    /// Whether the line is a header.
    header: bool,
}

fn strip_comment(s: &str) -> &str {
    // Comments start at a '#' outside a string.
    let mut in_str: Option<char> = None;
    for (i, c) in s.char_indices() {
        match (in_str, c) {
            (None, '"') | (None, '\'') => in_str = Some(c),
            (Some(q), c) if c == q => in_str = None,
            (None, '#') => return &s[..i],
            _ => {}
        }
    }
    s
}

fn clean_key(k: &str) -> String {
    k.split('.')
        .map(|p| p.trim().trim_matches('"').trim_matches('\''))
        .collect::<Vec<_>>()
        .join(".")
}

fn scan(src: &str) -> Vec<Line<'_>> {
    let mut out = Vec::new();
    let mut counts: HashMap<String, usize> = HashMap::new();
    let mut arrays: HashSet<String> = HashSet::new();
    let mut table = String::new();
    let mut offset = 0;
    for (i, raw) in src.split_inclusive('\n').enumerate() {
        let start = offset;
        offset += raw.len();
        let text = raw.trim_end_matches(['\n', '\r']);
        let t = strip_comment(text).trim();
        if t.is_empty() {
            continue;
        }
        let is_array = t.starts_with("[[");
        if t.starts_with('[') {
            let inner = t.trim_start_matches('[').trim_end_matches(']');
            let segs: Vec<String> = clean_key(inner).split('.').map(String::from).collect();
            let mut resolved = String::new();
            let mut plain = String::new();
            for (k, s) in segs.iter().enumerate() {
                if !resolved.is_empty() {
                    resolved.push('.');
                    plain.push('.');
                }
                resolved.push_str(s);
                plain.push_str(s);
                let last = k + 1 == segs.len();
                if last && is_array {
                    let c = counts.entry(resolved.clone()).or_insert(0);
                    *c += 1;
                    arrays.insert(plain.clone());
                    resolved = format!("{resolved}[{}]", *c - 1);
                } else if arrays.contains(&plain) {
                    let c = counts.get(&resolved).copied().unwrap_or(1);
                    resolved = format!("{resolved}[{}]", c.saturating_sub(1));
                }
            }
            table = resolved;
            out.push(Line {
                number: i + 1,
                start,
                text,
                table: table.clone(),
                header: true,
            });
        } else {
            out.push(Line {
                number: i + 1,
                start,
                text,
                table: table.clone(),
                header: false,
            });
        }
    }
    out
}

fn join(a: &str, b: &str) -> String {
    if a.is_empty() {
        b.to_string()
    } else {
        format!("{a}.{b}")
    }
}

/// Keys (with their byte column) that appear on a `key = value` line, the
/// first being the line's own key and later ones keys inside inline tables.
fn keys_on_line(text: &str) -> Vec<(usize, String)> {
    let t = strip_comment(text);
    let mut keys = Vec::new();
    let bytes = t.as_bytes();
    let mut depth_str: Option<u8> = None;
    let mut token_start: Option<usize> = None;
    for (i, &b) in bytes.iter().enumerate() {
        if let Some(q) = depth_str {
            if b == q {
                depth_str = None;
            }
            continue;
        }
        match b {
            b'"' | b'\'' => depth_str = Some(b),
            b'=' => {
                // the key is the identifier run before '='
                let before = &t[..i];
                let k_end = before.trim_end().len();
                let k_start = before[..k_end]
                    .rfind(|c: char| !(c.is_alphanumeric() || c == '_' || c == '-' || c == '.'))
                    .map(|p| p + 1)
                    .unwrap_or(0);
                if k_start < k_end {
                    keys.push((k_start, clean_key(&before[k_start..k_end])));
                }
                token_start = None;
            }
            _ => {
                if token_start.is_none() {
                    token_start = Some(i);
                }
            }
        }
    }
    keys
}

/// The dotted path of the field at byte `offset`, best effort.
pub fn path_at(src: &str, offset: usize) -> String {
    let lines = scan(src);
    let Some(line) = lines.iter().rev().find(|l| l.start <= offset) else {
        return String::new();
    };
    if line.header {
        return line.table.clone();
    }
    let col = offset - line.start;
    let keys = keys_on_line(line.text);
    let Some((_, first)) = keys.first() else {
        return line.table.clone();
    };
    let mut path = join(&line.table, first);
    // a key inside an inline table, before the offset
    if let Some((_, inner)) = keys.iter().skip(1).rfind(|(c, _)| *c <= col) {
        path = join(&path, inner);
    }
    path
}

/// 1-based (line, column) of a byte offset.
pub fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(src.len());
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map(|p| offset - p).unwrap_or(offset + 1);
    (line, col)
}

/// Position of the field `path` (as produced by validation) in the document:
/// the key itself when present, else the header of its table.
pub fn locate(src: &str, path: &str) -> Option<(usize, usize)> {
    if path.is_empty() {
        return None;
    }
    let lines = scan(src);
    let mut best: Option<(usize, (usize, usize))> = None;
    let mut consider = |len: usize, pos: (usize, usize)| {
        if best.map(|(l, _)| len > l).unwrap_or(true) {
            best = Some((len, pos));
        }
    };
    for l in &lines {
        if l.header {
            if path == l.table || path.starts_with(&format!("{}.", l.table)) {
                consider(l.table.len(), (l.number, 1));
            }
            continue;
        }
        let keys = keys_on_line(l.text);
        if let Some((c0, k0)) = keys.first() {
            let full = join(&l.table, k0);
            if path == full
                || path.starts_with(&format!("{full}."))
                || path.starts_with(&format!("{full}["))
            {
                consider(full.len(), (l.number, c0 + 1));
                for (c, k) in keys.iter().skip(1) {
                    let nested = join(&full, k);
                    if path == nested {
                        consider(nested.len(), (l.number, c + 1));
                    }
                }
            }
        }
    }
    best.map(|(_, p)| p)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "[meta]\nname = \"x\"\n\n[[rotor]]\nname = \"a\"\n[[rotor.section]]\nlength = 1.0\n[[rotor.section]]\nlength = -2.0 # bad\n\n[[disk]]\nnode = 3\n[[link]]\na = { node = 2, body = \"s\" }\n";

    #[test]
    fn paths_round_trip() {
        let off = DOC.find("length = -2.0").unwrap();
        assert_eq!(path_at(DOC, off), "rotor[0].section[1].length");
        assert_eq!(locate(DOC, "rotor[0].section[1].length"), Some((9, 1)));
        assert_eq!(locate(DOC, "disk[0].node"), Some((12, 1)));
        assert_eq!(locate(DOC, "disk[0]"), Some((11, 1)));
        let off = DOC.find("body =").unwrap();
        assert_eq!(path_at(DOC, off), "link[0].a.body");
        assert_eq!(locate(DOC, "link[0].a.body").map(|p| p.0), Some(14));
        assert_eq!(line_col(DOC, 0), (1, 1));
    }
}
