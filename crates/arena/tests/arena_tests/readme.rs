//! Every `windarena …` command written in the README and in docs/ parses as the binary's command
//! line: the docs name no flag, value or subcommand that does not exist. Commands are taken from
//! inline code spans and from shell code blocks. A span that only names a subcommand, or shows
//! alternatives (`a|b`) or an ellipsis, is a reference rather than a command and is skipped; a
//! span may leave out a required argument or end on a flag whose value it describes in words
//! (`simulate --csv` writes …), but every flag and value it does give must exist.

use clap::Parser;

/// Fewest repository paths the README and docs/ are expected to name (87 on 2026-12-24): fewer
/// means the span extraction broke, and the path check would pass on nothing.
const MIN_PATHS: usize = 50;

/// The repository's Markdown files the test reads: the README and everything in docs/, its
/// folders included (the dated results in docs/results/).
fn documents() -> Vec<(String, String)> {
    fn markdown_in(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        for p in std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()) {
            if p.is_dir() {
                markdown_in(&p, out);
            } else if p.extension().is_some_and(|e| e == "md") {
                out.push(p);
            }
        }
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = vec![root.join("README.md")];
    let mut docs = vec![];
    markdown_in(&root.join("docs"), &mut docs);
    docs.sort();
    files.extend(docs);
    files
        .into_iter()
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect()
}

/// The `windarena …` commands of one Markdown text: inline spans and lines of sh code blocks
/// (a trailing `\` joins the next line; `#` starts a comment).
fn commands(text: &str) -> Vec<String> {
    let mut out = vec![];
    let mut in_sh = false;
    let mut pending = String::new();
    for line in text.lines() {
        let t = line.trim();
        if let Some(lang) = t.strip_prefix("```") {
            in_sh = !in_sh && (lang == "sh" || lang == "bash");
            continue;
        }
        if in_sh {
            let code = t.split(" #").next().unwrap_or("").trim();
            pending.push_str(code.trim_end_matches('\\'));
            pending.push(' ');
            if !code.ends_with('\\') {
                let c = pending.trim().to_string();
                if c.starts_with("windarena ") || c.starts_with("cargo run --release -- ") {
                    out.push(c.replacen("cargo run --release --", "windarena", 1));
                }
                pending.clear();
            }
            continue;
        }
        for (k, span) in line.split('`').enumerate() {
            if k % 2 == 1 && span.starts_with("windarena ") {
                out.push(span.to_string());
            }
        }
    }
    out
}

#[test]
fn every_documented_command_parses() {
    let mut checked = 0;
    for (file, text) in documents() {
        for cmd in commands(&text) {
            let words: Vec<&str> = cmd.split_whitespace().collect();
            if words.len() < 3 || cmd.contains('|') || cmd.contains('…') {
                continue;
            }
            if let Err(e) = arena::cli::Cli::try_parse_from(&words) {
                use clap::error::ErrorKind;
                let partial = e.kind() == ErrorKind::MissingRequiredArgument
                    || (e.kind() == ErrorKind::InvalidValue
                        && words.last().is_some_and(|w| w.starts_with("--")));
                assert!(partial, "{file}: `{cmd}` does not parse:\n{e}");
            }
            checked += 1;
        }
    }
    assert!(
        checked >= 15,
        "only {checked} commands found: is the extraction broken?"
    );
}

/// Every repository path the README and docs/ name in a code span (`crates/…`, `docs/…`,
/// `tools/…`, `python/…`, `examples/…`) exists, so that "where to change what" stays true
/// when code moves. A `:line` or `#anchor` suffix is ignored; spans with `*`, `<` or `{` are
/// patterns, not paths.
#[test]
fn every_documented_path_exists() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let (mut missing, mut checked) = (vec![], 0);
    for (file, text) in documents() {
        for span in text.split('`').skip(1).step_by(2) {
            let path = span.split([':', '#', ' ']).next().unwrap_or("");
            let named = ["crates/", "docs/", "tools/", "python/", "examples/"]
                .iter()
                .any(|p| path.starts_with(p));
            if !named || path.contains(['*', '<', '{', '…']) {
                continue;
            }
            if !root.join(path).exists() {
                missing.push(format!("{file}: `{span}`"));
            }
            checked += 1;
        }
    }
    eprintln!("{checked} documented paths checked");
    assert!(
        checked >= MIN_PATHS,
        "only {checked} paths found: is the extraction broken?"
    );
    assert!(
        missing.is_empty(),
        "paths that do not exist:\n{}",
        missing.join("\n")
    );
}
