//! Architecture (issue 23): no import circle between sibling modules of `whirl`, read from the source tree.
//!
//! Every `.rs` file under `src/` is a module (`solve/transient/newmark.rs` →
//! `solve::transient::newmark`, `mod.rs` → its folder). Its references to
//! other modules of the crate (`use crate::…`, `use super::{…}`, `self::…`,
//! and `crate::…` / `super::…` paths in code) resolve to the longest module
//! prefix that exists. A reference from A to B adds the edge
//! child-of-P-containing-A → child-of-P-containing-B, P their lowest common
//! ancestor; references to a module's own ancestors or descendants are
//! ignored, and so are comments, string literals, `#[cfg(test)]` items and
//! the files `tests.rs` / folders `tests/`. A strongly connected component of
//! more than one module is a circle; the test fails on any circle not made
//! only of [`ALLOWED`] edges. Run with `--nocapture` to see the report and
//! the top-level dependency matrix.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;

/// Edges (from, to) of circles tolerated while they are being cut: none
/// (issue 23 cut the last ones: model ↔ forces, newmark ↔ newmark_drive,
/// system::assemble ↔ system::lumped, validation::contact ↔
/// validation::transient).
const ALLOWED: &[(&str, &str)] = &[];

/// The top-level modules of the dependency matrix.
const TOP: &[&str] = &[
    "model",
    "elements",
    "forces",
    "system",
    "solve",
    "signal",
    "sweep",
    "validation",
    "linalg",
];

/// One reference of a file to a module of the crate.
struct Reference {
    from: Vec<String>,
    to: Vec<String>,
    file: String,
    line: usize,
    text: String,
}

/// `src` with comments removed and string/char literals emptied; newlines kept.
fn strip(src: &str) -> String {
    let c: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut i = 0;
    while i < c.len() {
        let at = |k: usize| c.get(k).copied().unwrap_or('\0');
        if c[i] == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if c[i] == '/' && at(i + 1) == '*' {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    if c[i] == '\n' {
                        out.push('\n');
                    }
                    i += 1;
                }
            }
        } else if c[i] == 'r'
            && (i == 0 || !ident(c[i - 1]) || (c[i - 1] == 'b' && (i < 2 || !ident(c[i - 2]))))
            && (at(i + 1) == '"' || at(i + 1) == '#')
            && {
                let mut k = i + 1;
                while at(k) == '#' {
                    k += 1;
                }
                at(k) == '"'
            }
        {
            let mut k = i + 1;
            let mut hashes = 0;
            while c[k] == '#' {
                hashes += 1;
                k += 1;
            }
            k += 1;
            loop {
                if k >= c.len() {
                    break;
                }
                if c[k] == '"' && (1..=hashes).all(|h| at(k + h) == '#') {
                    k += 1 + hashes;
                    break;
                }
                if c[k] == '\n' {
                    out.push('\n');
                }
                k += 1;
            }
            out.push_str("\"\"");
            i = k;
        } else if c[i] == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    i += 1;
                }
                if at(i) == '\n' {
                    out.push('\n');
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if c[i] == '\'' {
            if at(i + 1) == '\\' {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
                out.push_str("' '");
            } else if at(i + 2) == '\'' {
                i += 3;
                out.push_str("' '");
            } else {
                out.push('\'');
                i += 1;
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// Identifiers, `::` and single punctuation characters, with their lines.
fn tokens(code: &str) -> Vec<(String, usize)> {
    let c: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut line = 1;
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch.is_alphanumeric() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push((c[start..i].iter().collect(), line));
        } else if ch == ':' && c.get(i + 1) == Some(&':') {
            out.push(("::".to_string(), line));
            i += 2;
        } else {
            out.push((ch.to_string(), line));
            i += 1;
        }
    }
    out
}

/// The index after the item starting at `i` (through its `;` or its body's `}`).
fn skip_item(t: &[(String, usize)], mut i: usize) -> usize {
    let mut depth = 0i32;
    while i < t.len() {
        match t[i].0.as_str() {
            "(" | "[" | "{" => depth += 1,
            ")" | "]" => depth -= 1,
            "}" => {
                depth -= 1;
                if depth == 0 {
                    return i + 1;
                }
            }
            ";" if depth == 0 => return i + 1,
            _ => {}
        }
        i += 1;
    }
    i
}

/// The index after the bracketed group that opens at `i` (`(`, `[` or `{`).
fn skip_group(t: &[(String, usize)], mut i: usize) -> usize {
    let mut depth = 0i32;
    while i < t.len() {
        match t[i].0.as_str() {
            "(" | "[" | "{" => depth += 1,
            ")" | "]" | "}" => {
                depth -= 1;
                if depth == 0 {
                    return i + 1;
                }
            }
            _ => {}
        }
        i += 1;
    }
    i
}

/// The paths of a `use` tree starting at `i` (after `use`), each with the line
/// of its last segment; returns the index after the tree.
fn use_tree(
    t: &[(String, usize)],
    mut i: usize,
    prefix: &[String],
    out: &mut Vec<(Vec<String>, usize)>,
) -> usize {
    let mut path = prefix.to_vec();
    let mut line = t.get(i).map_or(0, |x| x.1);
    loop {
        let Some((tok, l)) = t.get(i) else { return i };
        match tok.as_str() {
            "::" => i += 1,
            "{" => {
                i += 1;
                loop {
                    match t.get(i).map(|x| x.0.as_str()) {
                        Some("}") => return i + 1,
                        Some(",") => i += 1,
                        None => return i,
                        _ => i = use_tree(t, i, &path, out),
                    }
                }
            }
            "*" => {
                out.push((path, *l));
                return i + 1;
            }
            "as" => {
                out.push((path, line));
                return i + 2;
            }
            "," | "}" | ";" => {
                out.push((path, line));
                return i;
            }
            _ => {
                path.push(tok.clone());
                line = *l;
                i += 1;
            }
        }
    }
}

/// The module paths a file's references point at (unresolved segments), with lines.
fn references(src: &str) -> (Vec<(Vec<String>, usize)>, Vec<String>) {
    let t = tokens(&strip(src));
    let mut refs = Vec::new();
    let mut test_mods = Vec::new();
    let mut test_next = false;
    let mut i = 0;
    while i < t.len() {
        let tok = t[i].0.as_str();
        if tok == "#" {
            // an attribute: `#[…]` or `#![…]`
            let inner = t.get(i + 1).is_some_and(|x| x.0 == "!");
            let open = if inner { i + 2 } else { i + 1 };
            let end = skip_group(&t, open);
            let body: Vec<&str> = t[open..end].iter().map(|x| x.0.as_str()).collect();
            if body == ["[", "cfg", "(", "test", ")", "]"] {
                if inner {
                    return (Vec::new(), Vec::new());
                }
                test_next = true;
            }
            i = end;
            continue;
        }
        if test_next {
            test_next = false;
            // `#[cfg(test)] mod name;` names a test file
            let mut k = i;
            if t[k].0 == "pub" {
                k += 1;
                if t.get(k).is_some_and(|x| x.0 == "(") {
                    k = skip_group(&t, k);
                }
            }
            if t.get(k).is_some_and(|x| x.0 == "mod") && t.get(k + 2).is_some_and(|x| x.0 == ";") {
                test_mods.push(t[k + 1].0.clone());
            }
            i = skip_item(&t, i);
            continue;
        }
        let after_path = i > 0 && t[i - 1].0 == "::";
        if tok == "use" && !after_path {
            let mut paths = Vec::new();
            i = use_tree(&t, i + 1, &[], &mut paths);
            refs.extend(paths);
            continue;
        }
        if matches!(tok, "crate" | "super" | "self")
            && !after_path
            && t.get(i + 1).is_some_and(|x| x.0 == "::")
        {
            let mut path = vec![tok.to_string()];
            let mut line = t[i].1;
            let mut k = i + 1;
            while t.get(k).is_some_and(|x| x.0 == "::")
                && t.get(k + 1).is_some_and(|x| {
                    x.0.chars()
                        .next()
                        .is_some_and(|c| c.is_alphabetic() || c == '_')
                })
            {
                path.push(t[k + 1].0.clone());
                line = t[k + 1].1;
                k += 2;
            }
            refs.push((path, line));
            i = k;
            continue;
        }
        i += 1;
    }
    (refs, test_mods)
}

/// Every module file under `dir`: (module path, file path relative to the crate).
fn module_files(root: &Path, dir: &Path, out: &mut Vec<(Vec<String>, String)>) {
    let mut entries: Vec<_> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        if p.is_dir() {
            if name != "tests" {
                module_files(root, &p, out);
            }
            continue;
        }
        if !name.ends_with(".rs") || name == "tests.rs" {
            continue;
        }
        let rel = p.strip_prefix(root).unwrap();
        let mut module: Vec<String> = rel
            .parent()
            .unwrap()
            .iter()
            .map(|s| s.to_string_lossy().to_string())
            .collect();
        let stem = name.trim_end_matches(".rs");
        if !(stem == "mod" || (module.is_empty() && (stem == "lib" || stem == "main"))) {
            module.push(stem.to_string());
        }
        out.push((module, format!("src/{}", rel.to_string_lossy())));
    }
}

/// A reference's module: the longest existing prefix of its absolute path
/// (None for other crates and for items in scope).
fn resolve(
    cur: &[String],
    path: &[String],
    modules: &BTreeSet<Vec<String>>,
) -> Option<Vec<String>> {
    let mut base: Vec<String>;
    let mut rest = path;
    match path.first()?.as_str() {
        "crate" => {
            base = Vec::new();
            rest = &path[1..];
        }
        "super" | "self" => {
            base = cur.to_vec();
            while let Some(s) = rest.first() {
                match s.as_str() {
                    "super" => {
                        base.pop();
                    }
                    "self" => {}
                    _ => break,
                }
                rest = &rest[1..];
            }
        }
        _ => return None,
    }
    for s in rest {
        if s != "self" {
            base.push(s.clone());
        }
    }
    while !modules.contains(&base) {
        base.pop();
    }
    Some(base)
}

fn is_prefix(a: &[String], b: &[String]) -> bool {
    a.len() <= b.len() && a == &b[..a.len()]
}

fn name(m: &[String]) -> String {
    if m.is_empty() {
        "crate".to_string()
    } else {
        m.join("::")
    }
}

/// Strongly connected components (Tarjan) of more than one node.
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct State<'a> {
        g: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a str) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on.insert(v);
        if let Some(next) = s.g.get(v) {
            for w in next {
                let w = w.as_str();
                if !s.index.contains_key(w) {
                    visit(s, w);
                    let lw = s.low[w];
                    let lv = s.low.get_mut(v).unwrap();
                    *lv = (*lv).min(lw);
                } else if s.on.contains(w) {
                    let iw = s.index[w];
                    let lv = s.low.get_mut(v).unwrap();
                    *lv = (*lv).min(iw);
                }
            }
        }
        if s.low[v] == s.index[v] {
            let mut comp = Vec::new();
            loop {
                let w = s.stack.pop().unwrap();
                s.on.remove(w);
                comp.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                s.out.push(comp);
            }
        }
    }
    let mut s = State {
        g: graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    let nodes: BTreeSet<&str> = graph
        .iter()
        .flat_map(|(a, bs)| std::iter::once(a.as_str()).chain(bs.iter().map(|b| b.as_str())))
        .collect();
    for v in nodes {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out.sort();
    s.out
}

#[test]
fn no_import_circle_between_sibling_modules() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src_dir = root.join("src");
    let mut files = Vec::new();
    module_files(&src_dir, &src_dir, &mut files);
    let mut parsed = Vec::new();
    let mut test_modules = BTreeSet::new();
    for (module, file) in &files {
        let src = fs::read_to_string(root.join(file)).unwrap();
        let (refs, tests) = references(&src);
        for t in tests {
            let mut m = module.clone();
            m.push(t);
            test_modules.insert(m);
        }
        parsed.push((module.clone(), file.clone(), refs));
    }
    parsed.retain(|(m, _, _)| !test_modules.iter().any(|t| is_prefix(t, m)));
    let modules: BTreeSet<Vec<String>> = parsed.iter().map(|(m, _, _)| m.clone()).collect();
    assert!(modules.len() > 50, "too few modules found under src/");

    let mut all = Vec::new();
    for (module, file, refs) in &parsed {
        for (path, line) in refs {
            if let Some(to) = resolve(module, path, &modules) {
                all.push(Reference {
                    from: module.clone(),
                    to,
                    file: file.clone(),
                    line: *line,
                    text: path.join("::"),
                });
            }
        }
    }

    // sibling edges, with the references that make them
    let mut evidence: BTreeMap<(String, String), Vec<String>> = BTreeMap::new();
    for r in &all {
        if is_prefix(&r.to, &r.from) || is_prefix(&r.from, &r.to) {
            continue;
        }
        let p = r.from.iter().zip(&r.to).take_while(|(a, b)| a == b).count();
        let a = name(&r.from[..=p]);
        let b = name(&r.to[..=p]);
        evidence
            .entry((a, b))
            .or_default()
            .push(format!("{}:{} `{}`", r.file, r.line, r.text));
    }
    let graph = |skip_allowed: bool| {
        let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for (a, b) in evidence.keys() {
            if skip_allowed && ALLOWED.contains(&(a.as_str(), b.as_str())) {
                continue;
            }
            g.entry(a.clone()).or_default().insert(b.clone());
        }
        g
    };

    let found = cycles(&graph(false));
    println!("import circles between sibling modules: {}", found.len());
    for comp in &found {
        println!("circle: {}", comp.join(" ↔ "));
        for ((a, b), ev) in &evidence {
            if comp.contains(a) && comp.contains(b) {
                let allowed = ALLOWED.contains(&(a.as_str(), b.as_str()));
                println!("  {a} → {b}{}", if allowed { "  (allowed)" } else { "" });
                for e in ev {
                    println!("      {e}");
                }
            }
        }
    }
    for (a, b) in ALLOWED {
        if !evidence.contains_key(&(a.to_string(), b.to_string())) {
            println!("note: allow-list entry {a} → {b} no longer exists: remove it");
        }
    }

    // the top-level dependency matrix (references, row → column)
    let mut counts: BTreeMap<(&str, &str), usize> = BTreeMap::new();
    for r in &all {
        let (Some(a), Some(b)) = (r.from.first(), r.to.first()) else {
            continue;
        };
        if a != b {
            if let (Some(&a), Some(&b)) = (
                TOP.iter().find(|t| **t == a.as_str()),
                TOP.iter().find(|t| **t == b.as_str()),
            ) {
                *counts.entry((a, b)).or_default() += 1;
            }
        }
    }
    println!("\ntop-level dependencies (references from row to column):");
    print!("{:>11}", "");
    for b in TOP {
        print!("{:>11}", b);
    }
    println!();
    for a in TOP {
        print!("{:>11}", a);
        for b in TOP {
            match counts.get(&(*a, *b)) {
                Some(n) => print!("{n:>11}"),
                None if a == b => print!("{:>11}", "·"),
                None => print!("{:>11}", ""),
            }
        }
        println!();
    }

    let left = cycles(&graph(true));
    assert!(
        left.is_empty(),
        "import circles between sibling modules (not in the allow-list): {}",
        left.iter()
            .map(|c| c.join(" ↔ "))
            .collect::<Vec<_>>()
            .join("; ")
    );
}
