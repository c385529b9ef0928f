//! `cargo xtask module-cycles`: the import graph of every library crate's modules, read
//! from the source, and the circles in it (ARCHITECTURE.md promises there are none).
//!
//! A module is a file of `src/` (`a/mod.rs` and `a.rs` are module `a`). Module `m`
//! depends on module `n` when code of `m` (comments, doc comments and `#[cfg(test)]`
//! modules left out) names a path `crate::n…`, or `super::…` that resolves to `n`, or a
//! name the crate root re-exports from `n` (`pub use n::{…}`). A module's own children
//! and its parent are not edges of the circle test: a parent declares its children and
//! may re-export them, and a child may use its parent's helpers.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The crates whose modules are checked, by their directory.
pub const CRATES: [&str; 7] = [
    "model",
    "solvers",
    "analysis",
    "sweep",
    "validation",
    "cli",
    "python",
];

/// One module: its path from the crate root (`["checks", "arrhenius"]`) and its code.
struct Module {
    path: Vec<String>,
    code: String,
}

/// The code of a file without comments, string literals and `#[cfg(test)]` items.
fn code_of(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '/' if chars.peek() == Some(&'/') => {
                for d in chars.by_ref() {
                    if d == '\n' {
                        out.push('\n');
                        break;
                    }
                }
            }
            '/' if chars.peek() == Some(&'*') => {
                let mut last = ' ';
                for d in chars.by_ref() {
                    if last == '*' && d == '/' {
                        break;
                    }
                    last = d;
                }
            }
            '"' => {
                let mut escaped = false;
                for d in chars.by_ref() {
                    if d == '"' && !escaped {
                        break;
                    }
                    escaped = d == '\\' && !escaped;
                }
                out.push_str("\"\"");
            }
            _ => out.push(c),
        }
    }
    strip_test_modules(&out)
}

/// `code` without the items that follow `#[cfg(test)]` (a test module: its braces).
fn strip_test_modules(code: &str) -> String {
    let mut out = String::new();
    let mut rest = code;
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let after = &rest[at..];
        // The item ends at the brace that closes its first `{`, or at a `;` before any.
        let mut depth = 0usize;
        let mut end = after.len();
        for (i, c) in after.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth = depth.saturating_sub(1);
                    if depth == 0 {
                        end = i + 1;
                        break;
                    }
                }
                ';' if depth == 0 => {
                    end = i + 1;
                    break;
                }
                _ => {}
            }
        }
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

/// Every `.rs` file under `dir`, sorted.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            out.extend(files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out.sort();
    out
}

/// The modules of the crate whose sources are in `src`.
fn modules(src: &Path) -> Vec<Module> {
    files(src)
        .into_iter()
        .filter_map(|file| {
            let relative = file.strip_prefix(src).ok()?;
            let mut path: Vec<String> = relative
                .with_extension("")
                .iter()
                .map(|p| p.to_string_lossy().into_owned())
                .collect();
            if matches!(
                path.last().map(String::as_str),
                Some("mod" | "lib" | "main")
            ) {
                path.pop();
            }
            let code = code_of(&std::fs::read_to_string(&file).ok()?);
            Some(Module { path, code })
        })
        .collect()
}

/// The identifiers after each occurrence of `prefix` in `code` (`crate::a::b` gives
/// `["a", "b"]`); a braced group gives one path per item (`crate::a::{b, c::d}` gives
/// `["a", "b"]` and `["a", "c", "d"]`).
fn paths_after<'a>(code: &'a str, prefix: &str) -> Vec<Vec<&'a str>> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(at) = code[from..].find(prefix) {
        let start = from + at;
        from = start + prefix.len();
        // Not inside a longer name or path (`super::super::` is read from its first).
        let before = code[..start].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        path_tree(&code[from..], Vec::new(), &mut out);
    }
    out
}

/// Reads one path (or braced tree of paths) from the start of `text`, each appended to
/// `head`, into `out`; returns the text after it.
fn path_tree<'a>(
    mut text: &'a str,
    mut head: Vec<&'a str>,
    out: &mut Vec<Vec<&'a str>>,
) -> &'a str {
    loop {
        text = text.trim_start();
        if let Some(group) = text.strip_prefix('{') {
            let mut rest = group;
            loop {
                rest = path_tree(rest, head.clone(), out).trim_start();
                // Skip `as name` and whatever else precedes the item's end.
                let end = rest.find([',', '}']).unwrap_or(rest.len());
                rest = &rest[end..];
                match rest.chars().next() {
                    Some(',') => rest = &rest[1..],
                    Some('}') => return &rest[1..],
                    _ => return rest,
                }
                if rest.trim_start().starts_with('}') {
                    return &rest.trim_start()[1..];
                }
            }
        }
        let len = text
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(text.len());
        if len == 0 {
            break;
        }
        head.push(&text[..len]);
        text = &text[len..];
        match text.strip_prefix("::") {
            Some(r) => text = r,
            None => break,
        }
    }
    // `crate::name!` is a macro exported at the root, not a module.
    if text.starts_with('!') {
        head.pop();
    }
    out.push(head);
    text
}

/// The names the crate root re-exports, each with the module it comes from.
fn root_exports(root: &str, names: &BTreeSet<Vec<String>>) -> BTreeMap<String, Vec<String>> {
    let mut out = BTreeMap::new();
    let mut rest = root;
    while let Some(at) = rest.find("pub use ") {
        rest = &rest[at + "pub use ".len()..];
        let end = rest.find(';').unwrap_or(rest.len());
        let item = &rest[..end];
        rest = &rest[end..];
        let (module, list) = match item.find("::{") {
            Some(i) => (&item[..i], &item[i + 3..item.len().saturating_sub(1)]),
            None => match item.rfind("::") {
                Some(i) => (&item[..i], &item[i + 2..]),
                None => continue,
            },
        };
        let module: Vec<String> = module
            .trim_start_matches("crate::")
            .split("::")
            .map(|s| s.trim().to_string())
            .collect();
        if !names.contains(&module) {
            continue;
        }
        for name in list.split(',') {
            let name = name.split_whitespace().last().unwrap_or("").trim();
            if !name.is_empty() {
                out.insert(name.to_string(), module.clone());
            }
        }
    }
    out
}

/// The longest prefix of `path` that is a module.
fn module_of(path: &[String], names: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    (1..=path.len())
        .rev()
        .map(|n| path[..n].to_vec())
        .find(|p| names.contains(p))
}

/// Whether `a` is `b`'s parent or child (or the same module).
fn related(a: &[String], b: &[String]) -> bool {
    a.starts_with(b) || b.starts_with(a)
}

/// The module graph of the crate whose sources are in `src`: each module and the
/// modules it depends on (parents, children and itself left out).
fn graph(src: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let modules = modules(src);
    let names: BTreeSet<Vec<String>> = modules.iter().map(|m| m.path.clone()).collect();
    let root = modules
        .iter()
        .find(|m| m.path.is_empty())
        .map_or("", |m| m.code.as_str());
    let exports = root_exports(root, &names);
    let mut out = BTreeMap::new();
    for m in &modules {
        let mut targets = BTreeSet::new();
        for segments in paths_after(&m.code, "crate::") {
            let path: Vec<String> = segments.iter().map(|s| s.to_string()).collect();
            let target = module_of(&path, &names)
                .filter(|p| !p.is_empty())
                .or_else(|| path.first().and_then(|n| exports.get(n).cloned()));
            targets.extend(target);
        }
        for segments in paths_after(&m.code, "super::") {
            // `super::` from module a::b::c names a::b (a file `a/b/c.rs`), each further
            // `super` one level up, then its items.
            let ups = 1 + segments.iter().take_while(|s| **s == "super").count();
            let mut path: Vec<String> = m.path[..m.path.len().saturating_sub(ups)].to_vec();
            path.extend(segments.iter().skip(ups - 1).map(|s| s.to_string()));
            targets.extend(module_of(&path, &names).filter(|p| !p.is_empty()));
        }
        targets.retain(|t| !related(t, &m.path));
        out.insert(m.path.clone(), targets);
    }
    out
}

/// The circles of a graph: its strongly connected components of two or more modules
/// (Tarjan's algorithm), each sorted, in order.
fn circles(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<Vec<Vec<String>>> {
    struct State<'a> {
        graph: &'a BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        index: BTreeMap<&'a Vec<String>, usize>,
        low: BTreeMap<&'a Vec<String>, usize>,
        stack: Vec<&'a Vec<String>>,
        on_stack: BTreeSet<&'a Vec<String>>,
        out: Vec<Vec<Vec<String>>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a Vec<String>) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on_stack.insert(v);
        let graph = s.graph;
        for w in graph.get(v).into_iter().flatten() {
            let Some((w, _)) = graph.get_key_value(w) else {
                continue;
            };
            if !s.index.contains_key(w) {
                visit(s, w);
                let low = s.low[w].min(s.low[v]);
                s.low.insert(v, low);
            } else if s.on_stack.contains(w) {
                let low = s.index[w].min(s.low[v]);
                s.low.insert(v, low);
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                component.push(w.clone());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.out.push(component);
            }
        }
    }
    let mut s = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out.sort();
    s.out
}

/// The module circles of every crate under `root`, as lines `crate: a → b → …`.
pub fn find(root: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for name in CRATES {
        let graph = graph(&root.join(name).join("src"));
        for circle in circles(&graph) {
            let names: Vec<String> = circle.iter().map(|p| p.join("::")).collect();
            out.push(format!("{name}: {}", names.join(" ↔ ")));
        }
    }
    out
}

/// `cargo xtask module-cycles`: prints every circle; an error when there is one. (The
/// workspace's tests run the same check.)
pub fn check(root: &Path) -> Result<(), String> {
    let found = find(root);
    if found.is_empty() {
        println!(
            "module-cycles: no circle in the modules of {}",
            CRATES.join(", ")
        );
        return Ok(());
    }
    for line in &found {
        eprintln!("module circle: {line}");
    }
    Err(format!("{} module circle(s)", found.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn graph_of(files: &[(&str, &str)]) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
        let dir = std::env::temp_dir().join(format!("xtask-modules-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for (path, text) in files {
            let file = dir.join(path);
            std::fs::create_dir_all(file.parent().unwrap()).unwrap();
            std::fs::write(file, text).unwrap();
        }
        let g = graph(&dir);
        let _ = std::fs::remove_dir_all(&dir);
        g
    }

    #[test]
    fn a_circle_through_paths_super_and_root_exports_is_found() {
        let g = graph_of(&[
            (
                "lib.rs",
                "pub mod a; pub mod b; pub mod c; pub mod d; pub use c::Thing;",
            ),
            ("a.rs", "use crate::{b::f, c as see};\nfn g() { f() }"),
            (
                "b/mod.rs",
                "pub mod inner; pub fn f() { crate::Thing::new(); }",
            ),
            (
                "b/inner.rs",
                "use super::f; fn h() { super::super::d::g(); }",
            ),
            ("c.rs", "pub struct Thing; fn z() { super::a::g(); }"),
            (
                "d.rs",
                "// crate::a\nfn g() { let _ = \"crate::a\"; crate::named!(x); }",
            ),
        ]);
        let key = |s: &str| s.split("::").map(String::from).collect::<Vec<_>>();
        // a → b (a path), b → c (a name the root re-exports), c → a (`super::`).
        assert_eq!(circles(&g), [vec![key("a"), key("b"), key("c")]]);
        // `super::super::` from b::inner is the root's d; `super::f` its parent's.
        assert_eq!(g[&key("b::inner")], [key("d")].into_iter().collect());
        // A comment, a string and a macro are not edges.
        assert!(g[&key("d")].is_empty());
    }

    #[test]
    fn sibling_modules_named_through_a_group_of_super_are_edges() {
        let g = graph_of(&[
            ("lib.rs", "pub mod checks;"),
            ("checks/mod.rs", "pub mod p; pub mod q; pub fn helper() {}"),
            (
                "checks/p.rs",
                "use super::{helper, q};\nfn f() { q::g(); helper(); }",
            ),
            ("checks/q.rs", "use super::p::{self as pp};"),
        ]);
        let key = |s: &str| s.split("::").map(String::from).collect::<Vec<_>>();
        assert_eq!(circles(&g), [vec![key("checks::p"), key("checks::q")]]);
    }

    #[test]
    fn test_modules_are_not_edges() {
        let g = graph_of(&[
            ("lib.rs", "pub mod a; pub mod b;"),
            ("a.rs", "use crate::b::f;"),
            (
                "b.rs",
                "pub fn f() {}\n#[cfg(test)]\nmod tests { use crate::a::*; }",
            ),
        ]);
        assert!(circles(&g).is_empty());
    }

    /// The promise of ARCHITECTURE.md: no module circle in any crate.
    #[test]
    fn the_workspace_has_no_module_circle() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        assert_eq!(find(&root), Vec::<String>::new());
    }
}
