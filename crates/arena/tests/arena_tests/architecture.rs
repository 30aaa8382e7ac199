//! The workspace's shape, checked on its sources (docs/architecture.md): no crate's `src/`
//! over 7 000 lines, and no import cycle between the modules of any crate.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The most lines a crate's `src/` may hold (test modules included) before it is split.
const MAX_SRC_LINES: usize = 7_000;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every crate folder with a `src/`.
fn crates() -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(workspace().join("crates"))
        .expect("crates/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.join("src").is_dir())
        .collect();
    out.sort();
    out
}

/// `crates/<name>` of a crate folder, for messages.
fn name(krate: &Path) -> String {
    format!(
        "crates/{}",
        krate.file_name().expect("a folder").to_string_lossy()
    )
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("readable folder") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// A file's module path below `src/` (`dwm/farm.rs` → `["dwm", "farm"]`, `lib.rs` → `[]`).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).expect("under src");
    let mut parts: Vec<String> = rel
        .with_extension("")
        .iter()
        .map(|s| s.to_string_lossy().into_owned())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

/// The code of a file without its test module and comments.
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or("");
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The paths `crate::a::b`, `super::c`, `self::d` a file's code names (use-groups
/// `crate::{a::X, b::{Y, Z}}` expanded), each resolved to its segments from the crate root.
fn named_paths(module: &[String], code: &str) -> Vec<Vec<String>> {
    let mut out = vec![];
    let bytes = code.as_bytes();
    for kw in ["crate::", "super::", "self::"] {
        let mut from = 0;
        while let Some(i) = code[from..].find(kw) {
            let at = from + i;
            from = at + kw.len();
            if at > 0
                && (bytes[at - 1].is_ascii_alphanumeric() || matches!(bytes[at - 1], b'_' | b':'))
            {
                continue;
            }
            let base: Vec<String> = match kw {
                "crate::" => vec![],
                "super::" => module[..module.len().saturating_sub(1)].to_vec(),
                _ => module.to_vec(),
            };
            use_tree(&code[from..], base, &mut out);
        }
    }
    out
}

/// The paths of one use-tree at the start of `text` (`a::b`, `a::{b, c::d}`), each after
/// `prefix`, into `out`; returns how many bytes the tree took.
fn use_tree(text: &str, mut prefix: Vec<String>, out: &mut Vec<Vec<String>>) -> usize {
    let mut pos = 0;
    loop {
        let rest = &text[pos..];
        let trimmed = rest.trim_start();
        pos += rest.len() - trimmed.len();
        if let Some(group) = trimmed.strip_prefix('{') {
            pos += 1;
            let mut consumed = 0;
            loop {
                let g = &group[consumed..];
                let t = g.trim_start();
                consumed += g.len() - t.len();
                if t.is_empty() {
                    break;
                }
                if let Some(after) = t.strip_prefix(',') {
                    consumed += t.len() - after.len();
                    continue;
                }
                if t.starts_with('}') {
                    consumed += 1;
                    break;
                }
                let took = use_tree(&group[consumed..], prefix.clone(), out);
                if took == 0 {
                    consumed += t.chars().next().map_or(1, char::len_utf8);
                } else {
                    consumed += took;
                }
            }
            return pos + consumed;
        }
        let seg: String = trimmed
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if seg.is_empty() {
            if !prefix.is_empty() {
                out.push(prefix);
            }
            return pos;
        }
        pos += seg.len();
        if seg == "super" {
            prefix.pop();
        } else if seg != "self" {
            prefix.push(seg);
        }
        match text[pos..].strip_prefix("::") {
            Some(_) => pos += 2,
            None => {
                out.push(prefix);
                return pos;
            }
        }
    }
}

/// A cycle in `deps`, if there is one, as the modules along it.
fn find_cycle(deps: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Option<Vec<String>> {
    fn visit(
        u: &Vec<String>,
        deps: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<String>> {
        state.insert(u.clone(), 1);
        stack.push(u.clone());
        for v in deps.get(u).into_iter().flatten() {
            match state.get(v) {
                Some(1) => {
                    let start = stack.iter().position(|m| m == v).expect("on the stack");
                    let mut cycle: Vec<String> =
                        stack[start..].iter().map(|m| m.join("::")).collect();
                    cycle.push(v.join("::"));
                    return Some(cycle);
                }
                None => {
                    if let Some(c) = visit(v, deps, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(u.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for u in deps.keys() {
        if !state.contains_key(u) {
            if let Some(c) = visit(u, deps, &mut state, &mut vec![]) {
                return Some(c);
            }
        }
    }
    None
}

/// The module graph of one crate: an edge from each module to every other module whose items
/// its code names, a module's own ancestors left out (a child using its parent's items is how
/// Rust modules nest, not a cycle).
fn module_graph(src: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let mut files = vec![];
    rust_files(src, &mut files);
    let modules: BTreeMap<Vec<String>, PathBuf> =
        files.into_iter().map(|f| (module_of(src, &f), f)).collect();
    let mut deps = BTreeMap::new();
    for (m, file) in &modules {
        let text = std::fs::read_to_string(file).expect("readable source");
        let mut out = BTreeSet::new();
        for path in named_paths(m, &code(&text)) {
            // The longest prefix of the path that is a module of this crate.
            let Some(target) = (0..=path.len())
                .rev()
                .map(|k| path[..k].to_vec())
                .find(|p| modules.contains_key(p))
            else {
                continue;
            };
            let ancestor = target.len() <= m.len() && m[..target.len()] == target[..];
            if !ancestor {
                out.insert(target);
            }
        }
        deps.insert(m.clone(), out);
    }
    deps
}

#[test]
fn no_crate_source_is_over_the_line_limit() {
    let mut over = vec![];
    for krate in crates() {
        let mut files = vec![];
        rust_files(&krate.join("src"), &mut files);
        let lines: usize = files
            .iter()
            .map(|f| {
                std::fs::read_to_string(f)
                    .expect("readable")
                    .lines()
                    .count()
            })
            .sum();
        if lines > MAX_SRC_LINES {
            over.push(format!("{}: {lines} lines", name(&krate)));
        }
    }
    assert!(
        over.is_empty(),
        "over {MAX_SRC_LINES} lines in src/ (split the crate):\n{}",
        over.join("\n")
    );
}

#[test]
fn no_crate_has_an_import_cycle() {
    let mut cycles = vec![];
    let mut edges = 0;
    for krate in crates() {
        let deps = module_graph(&krate.join("src"));
        edges += deps.values().map(BTreeSet::len).sum::<usize>();
        if let Some(c) = find_cycle(&deps) {
            cycles.push(format!("{}: {}", name(&krate), c.join(" → ")));
        }
    }
    assert!(
        edges > 100,
        "only {edges} imports found: is the scan broken?"
    );
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_cycle_finder_finds_a_cycle() {
    // a → b → c → a, and d → a outside it.
    let m = |s: &str| vec![s.to_string()];
    let mut deps = BTreeMap::new();
    deps.insert(m("a"), BTreeSet::from([m("b")]));
    deps.insert(m("b"), BTreeSet::from([m("c")]));
    deps.insert(m("c"), BTreeSet::from([m("a")]));
    deps.insert(m("d"), BTreeSet::from([m("a")]));
    let cycle = find_cycle(&deps).expect("a cycle");
    assert_eq!(cycle.first(), cycle.last());
    assert_eq!(cycle.len(), 4, "{cycle:?}");
    deps.insert(m("c"), BTreeSet::new());
    assert_eq!(find_cycle(&deps), None);
}

#[test]
fn paths_resolve_from_their_module() {
    let module = vec!["dwm".to_string(), "farm".to_string()];
    let code = "use crate::steady::WakeOffset;\nuse super::particles::Train;\nlet x = self::inner::f();\nmycrate::x\nuse crate::{turbine::Turbine, steady::{a::B, c}};";
    let got = named_paths(&module, code);
    let want: Vec<Vec<String>> = [
        &["steady", "WakeOffset"][..],
        &["turbine", "Turbine"],
        &["steady", "a", "B"],
        &["steady", "c"],
        &["dwm", "particles", "Train"],
        &["dwm", "farm", "inner", "f"],
    ]
    .iter()
    .map(|p| p.iter().map(|s| s.to_string()).collect())
    .collect();
    assert_eq!(got, want);
}
